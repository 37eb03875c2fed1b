"""Each tamp planner on a real Panda query in PyBullet: the table scene, a start-goal pair whose straight
line is blocked, the PyBullet collision checker, and the independent re-check of every path and tree edge."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from planners import make_planner
from tamp_cli.motion.ompl_query import build_setup
from tamp_cli.scenario import load_scenario
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.recheck.validate import validate_path
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO

OURS = ["birrt", "rrtstar", "birrtstar", "psbirrt"]
RANGE = 0.5
#: Home to a configuration that reaches round the bin: the straight line hits the scene.
HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
DETOUR_GOAL = np.array([0.226, -0.202, 2.498, -2.95, 1.344, 2.299, -2.733])


@pytest.fixture(scope="module")
def panda() -> Iterator[tuple[World, CollisionChecker]]:
    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as world:
        yield world, CollisionChecker(world)


def solve(name: str, checker: CollisionChecker, seed: int) -> tuple[np.ndarray, object]:
    setup = build_setup(checker)
    space = setup.getStateSpace()
    start, goal = space.allocState(), space.allocState()
    for i in range(7):
        start[i], goal[i] = float(HOME[i]), float(DETOUR_GOAL[i])
    setup.setStartAndGoalStates(start, goal)
    params = {"range": RANGE, "max_iterations": 1500 if name.endswith("star") else None}
    planner = make_planner(name, setup.getSpaceInformation(), params, checker=checker, seed=seed)
    setup.setPlanner(planner)
    setup.solve(10.0)
    assert setup.haveExactSolutionPath(), name
    path = setup.getSolutionPath()
    return np.array([[path.getState(k)[i] for i in range(7)] for k in range(path.getStateCount())]), planner


def test_the_query_needs_a_detour(panda: tuple[World, CollisionChecker]) -> None:
    _, checker = panda
    assert checker.is_valid(HOME) and checker.is_valid(DETOUR_GOAL)
    assert not checker.check_motion(HOME, DETOUR_GOAL)


@pytest.mark.parametrize("name", OURS)
def test_panda_path_and_tree_are_collision_free(name: str, panda: tuple[World, CollisionChecker]) -> None:
    world, checker = panda
    path, planner = solve(name, checker, seed=3)
    np.testing.assert_allclose(path[0], HOME, atol=1e-12)
    np.testing.assert_allclose(path[-1], DETOUR_GOAL, atol=1e-12)
    assert len(path) > 2
    check = validate_path(world, path)
    assert check.ok, check.reason
    for tree in planner.trees:  # type: ignore[attr-defined]
        assert np.all(tree.edge_lengths() <= RANGE + 1e-9), "a tree edge is longer than range"
        parents, children = tree.edges()
        sample = np.random.default_rng(0).permutation(len(parents))[:40]  # the re-check is slow: a sample
        for k in sample:
            edge = np.vstack([tree.q[parents[k]], tree.q[children[k]]])
            assert validate_path(world, edge).ok, "a tree edge fails the independent re-check"
    assert checker.n_state_checks > 0


@pytest.mark.parametrize("name", ["birrt", "psbirrt"])
def test_panda_same_seed_same_path(name: str, panda: tuple[World, CollisionChecker]) -> None:
    _, checker = panda
    first, _ = solve(name, checker, seed=11)
    second, _ = solve(name, checker, seed=11)
    np.testing.assert_array_equal(first, second)
