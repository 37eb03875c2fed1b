"""Anytime behaviour of RRT* and Bi-RRT*: the best cost never increases, the returned path has the best
cost, rewiring keeps every node's cost equal to its parent's cost plus the edge (descendants updated),
and the cost threshold stops the search."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from ompl import base as ob
from planner_toyworlds import solution_array, wall_2d

from planners import make_planner


def _run(name: str, params: dict[str, object], seed: int) -> tuple[np.ndarray, object]:
    world = wall_2d()
    ss, si = world.simple_setup()
    planner = make_planner(name, si, {"range": 0.2, **params}, checker=world.checker(), seed=seed)  # type: ignore[dict-item]
    ss.setPlanner(planner)
    ss.solve(10.0)
    assert ss.haveExactSolutionPath()
    return solution_array(ss), planner


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar"])
@pytest.mark.parametrize("use_k", [False, True])
@pytest.mark.parametrize("seed", [0, 1])
def test_best_cost_never_increases_and_tree_costs_are_consistent(name: str, use_k: bool, seed: int) -> None:
    path, planner = _run(name, {"max_iterations": 1200, "use_k_nearest": use_k}, seed)
    stats = planner.last_stats  # type: ignore[attr-defined]
    history = stats.best_cost_history
    assert len(history) >= 2, "expected the solution to improve at least once"
    times = [t for t, _ in history]
    costs = [c for _, c in history]
    assert times == sorted(times)
    assert all(b < a for a, b in itertools.pairwise(costs))
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    assert length == pytest.approx(costs[-1], rel=1e-9)
    for tree in planner.trees:  # type: ignore[attr-defined]
        parents, children = tree.edges()
        expected = tree.cost[parents] + tree.edge_lengths()
        np.testing.assert_allclose(tree.cost[children], expected, rtol=0, atol=1e-9)
        roots = tree.parent[: len(tree)] < 0
        assert np.all(tree.cost[: len(tree)][roots] == 0.0)


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar"])
def test_more_iterations_do_not_worsen_the_path(name: str) -> None:
    short, _ = _run(name, {"max_iterations": 400}, seed=3)
    long, _ = _run(name, {"max_iterations": 1600}, seed=3)
    length = lambda p: float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))  # noqa: E731
    assert length(long) <= length(short) + 1e-9  # same seed: the same run, continued


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar"])
def test_cost_threshold_setting_stops_early(name: str) -> None:
    _, planner = _run(name, {"max_iterations": 20000, "cost_threshold": 10.0}, seed=4)
    stats = planner.last_stats  # type: ignore[attr-defined]
    assert stats.iterations < 20000 and stats.best_cost <= 10.0


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar"])
def test_objective_threshold_stops_early(name: str) -> None:
    world = wall_2d()
    ss, si = world.simple_setup()
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(5.0))
    ss.setOptimizationObjective(objective)
    planner = make_planner(name, si, {"range": 0.2}, checker=world.checker(), seed=4)
    ss.setPlanner(planner)
    ss.solve(10.0)
    assert ss.haveExactSolutionPath() and planner.last_stats.solve_time_s < 5.0
