"""Path and tree invariants of every tamp planner on seeded 2-D, 3-D and free toy worlds."""

from __future__ import annotations

import numpy as np
import pytest
from planner_toyworlds import World, boxes_3d, free, solution_array, wall_2d

from planners import make_planner

OURS = ["birrt", "rrtstar", "birrtstar", "psbirrt"]
# anytime planners get an iteration budget so the tests stay fast
BUDGET = {"birrt": {}, "psbirrt": {}, "rrtstar": {"max_iterations": 1000}, "birrtstar": {"max_iterations": 1000}}
RANGE = 0.2


def _solve(
    name: str, world: World, seed: int, timeout: float = 5.0, step: float | None = RANGE
) -> tuple[np.ndarray, object]:
    ss, si = world.simple_setup()
    budget = {k: v * (3 if world.dof == 3 else 1) for k, v in BUDGET[name].items()}  # the 3-D maze is harder
    planner = make_planner(name, si, {"range": step, **budget}, checker=world.checker(), seed=seed)
    ss.setPlanner(planner)
    status = ss.solve(timeout)
    assert ss.haveExactSolutionPath(), f"{name} seed {seed}: {status.asString()}"
    return solution_array(ss), planner


def _check_invariants(path: np.ndarray, planner: object, world: World, step: float = RANGE) -> None:
    np.testing.assert_allclose(path[0], world.start, atol=1e-12)
    np.testing.assert_allclose(path[-1], world.goal, atol=1e-12)
    assert world.dense_path_ok(path), "a path edge fails the dense check"
    for tree in planner.trees:  # type: ignore[attr-defined]
        assert np.all(tree.edge_lengths() <= step + 1e-9), "a tree edge is longer than range"
        parents, children = tree.edges()
        for p, c in zip(parents, children, strict=True):
            assert world.dense_edge_ok(tree.q[p], tree.q[c]), "a tree edge fails the dense check"


@pytest.mark.parametrize("name", OURS)
@pytest.mark.parametrize("world_fn", [wall_2d, boxes_3d], ids=["wall2d", "boxes3d"])
def test_path_and_tree_invariants(name: str, world_fn: object) -> None:
    world = world_fn()  # type: ignore[operator]
    for seed in (1, 2):
        path, planner = _solve(name, world, seed)
        _check_invariants(path, planner, world)
        stats = planner.last_stats  # type: ignore[attr-defined]
        assert stats.iterations > 0 and stats.n_checks > 0 and stats.first_solution_time_s is not None
        assert stats.best_cost == pytest.approx(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


@pytest.mark.parametrize("name", OURS)
@pytest.mark.parametrize("dof", [2, 3, 7])
def test_trivial_free_space(name: str, dof: int) -> None:
    world = free(dof)
    path, planner = _solve(name, world, seed=3, step=None)  # default range (star planners: 15 x resolution)
    _check_invariants(path, planner, world, step=planner.range)  # type: ignore[attr-defined]
    straight = float(np.linalg.norm(world.goal - world.start))
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    # a sanity bound only: 1000 RRT* iterations in 7-D are far from converged, and θ-cut keeps sharp turns
    assert length <= {"rrtstar": 2.0, "birrtstar": 2.0, "psbirrt": 3.0, "birrt": 3.0}[name] * straight


@pytest.mark.parametrize("name", OURS)
def test_same_seed_same_path(name: str) -> None:
    world = wall_2d()
    a, _ = _solve(name, world, seed=42)
    b, _ = _solve(name, world, seed=42)
    c, _ = _solve(name, world, seed=43)
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)


@pytest.mark.parametrize("name", OURS)
def test_start_equals_goal(name: str) -> None:
    world = wall_2d()
    ss, si = world.simple_setup(start=[0.2, 0.2], goal=[0.2, 0.2])
    ss.setPlanner(make_planner(name, si, BUDGET[name], checker=world.checker(), seed=0))
    ss.solve(1.0)
    assert ss.haveExactSolutionPath()
    path = solution_array(ss)
    np.testing.assert_allclose(path[0], [0.2, 0.2])
    np.testing.assert_allclose(path[-1], [0.2, 0.2])


@pytest.mark.parametrize("name", OURS)
def test_invalid_start_reported(name: str) -> None:
    world = wall_2d()
    ss, si = world.simple_setup(start=[0.5, 0.5], goal=[0.9, 0.1])  # inside the wall
    planner = make_planner(name, si, checker=world.checker(), seed=0)
    ss.setPlanner(planner)
    status = ss.solve(0.5)
    assert not ss.haveSolutionPath()
    assert "Invalid start" in status.asString()


@pytest.mark.parametrize("name", ["birrt", "psbirrt", "rrtstar", "birrtstar"])
def test_unsolvable_returns_approximate_or_timeout(name: str) -> None:
    world = World(
        lower=np.zeros(2),
        upper=np.ones(2),
        box_lo=np.array([[0.45, 0.0]]),
        box_hi=np.array([[0.55, 1.0]]),
        start=np.array([0.1, 0.1]),
        goal=np.array([0.9, 0.1]),
    )
    ss, si = world.simple_setup()
    planner = make_planner(name, si, {"range": RANGE, "max_iterations": 300}, checker=world.checker(), seed=0)
    ss.setPlanner(planner)
    status = ss.solve(5.0)
    assert not ss.haveExactSolutionPath()
    assert status.asString() in ("Approximate solution", "Timeout")
    if ss.haveSolutionPath():  # the approximate path is valid and ends left of the wall
        path = solution_array(ss)
        assert world.dense_path_ok(path) and path[-1][0] < 0.45
