"""``connection_threshold``, the source project's joining rule: the other tree takes one step toward the
new node and the trees join (RRT*: reach the goal) only within the threshold, through a checked edge."""

from __future__ import annotations

import numpy as np
import pytest
from planner_toyworlds import World, free, solution_array, wall_2d

from planners import PlannerSettingsError, make_planner

OURS = ["birrt", "rrtstar", "birrtstar", "psbirrt"]
STEP, THRESHOLD = 0.05, 0.02


BUDGET = {"birrt": 20000, "psbirrt": 20000, "rrtstar": 3000, "birrtstar": 1500}


def _solve(name: str, params: dict[str, object], seed: int, world: World | None = None) -> tuple[np.ndarray, object]:
    world = world or wall_2d()
    ss, si = world.simple_setup()
    params = {"range": STEP, "max_iterations": BUDGET[name], **params}
    planner = make_planner(name, si, params, checker=world.checker(), seed=seed)
    ss.setPlanner(planner)
    ss.solve(20.0)
    assert ss.haveExactSolutionPath(), name
    path = solution_array(ss)
    assert world.dense_path_ok(path)
    return path, planner


@pytest.mark.parametrize("name", OURS)
def test_threshold_joins_only_by_short_checked_edges(name: str) -> None:
    extra = {"theta_cut": False} if name == "psbirrt" else {}  # θ-cut shortcuts may be longer than a step
    for seed in range(2):
        path, planner = _solve(name, {"connection_threshold": THRESHOLD, **extra}, seed)
        edges = np.linalg.norm(np.diff(path, axis=0), axis=1)
        assert np.all(edges <= STEP + 1e-9), "with a threshold no edge is longer than one step"
        stats = planner.last_stats  # type: ignore[attr-defined]
        if name in ("birrt", "psbirrt"):  # one step (and at most one gap edge) per connection attempt
            assert stats.counters.connect_nodes <= 2 * stats.counters.connects
        if name == "birrtstar":  # both trees step in each iteration
            assert stats.counters.extends > 1.5 * stats.iterations


@pytest.mark.parametrize("name", ["birrt", "psbirrt"])
def test_connect_is_greedy_without_a_threshold_and_one_step_with_it(name: str) -> None:
    world = free(2)  # 0.85 apart: a greedy CONNECT walks the whole way in one go
    _, planner = _solve(name, {}, seed=0, world=world)
    stats = planner.last_stats  # type: ignore[attr-defined]
    assert stats.counters.connect_nodes > 10 * stats.counters.connects
    _, planner = _solve(name, {"connection_threshold": THRESHOLD}, seed=0, world=world)
    stats = planner.last_stats  # type: ignore[attr-defined]
    assert stats.counters.connect_nodes <= 2 * stats.counters.connects and stats.iterations > 5


def test_birrtstar_without_threshold_may_join_over_a_long_edge() -> None:
    path, _ = _solve("birrtstar", {"max_iterations": 300}, seed=0)
    assert np.linalg.norm(np.diff(path, axis=0), axis=1).max() > STEP + 1e-9


def test_threshold_must_be_positive() -> None:
    _, si = wall_2d().simple_setup()
    with pytest.raises(PlannerSettingsError, match=r"`connection_threshold` must be within \(0, inf\)"):
        make_planner("birrt", si, {"connection_threshold": "0"})
