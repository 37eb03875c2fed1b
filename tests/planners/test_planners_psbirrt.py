"""PSBi-RRT mechanisms: each can be switched off, all off is Bi-RRT, long 7-D queries succeed, and the
bias schedule, ellipse and node correction behave as documented."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from planner_toyworlds import World, long_queries, solution_array, spheres_7d, wall_2d

from planners import make_planner
from planners.psbirrt import smoothed_bias

FLAGS = ["dual_target", "bias_smoothing", "elliptical_sampling", "node_correction", "theta_cut", "alternate"]


def _solve(
    world: World,
    name: str,
    params: dict[str, object],
    seed: int,
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
) -> tuple[bool, np.ndarray | None, object]:
    ss, si = world.simple_setup(start, goal)
    planner = make_planner(name, si, params, checker=world.checker(), seed=seed)  # type: ignore[arg-type]
    ss.setPlanner(planner)
    ss.solve(5.0)
    return ss.haveExactSolutionPath(), solution_array(ss) if ss.haveSolutionPath() else None, planner


def test_all_mechanisms_off_is_birrt() -> None:
    world = wall_2d()
    off = {
        "dual_target": False,
        "elliptical_sampling": False,
        "node_correction": False,
        "theta_cut": False,
        "range": 0.2,
    }
    for seed in range(3):
        _, a, _ = _solve(world, "psbirrt", off, seed)
        _, b, _ = _solve(world, "birrt", {"range": 0.2}, seed)
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("flag", FLAGS)
def test_each_mechanism_can_be_switched_off(flag: str) -> None:
    world = wall_2d()
    for seed in range(3):
        ok, path, _ = _solve(world, "psbirrt", {flag: False, "range": 0.2}, seed)
        assert ok and path is not None and world.dense_path_ok(path)


def test_long_queries_succeed() -> None:
    """The source paper's PSBi failed beyond joint distance 3.3; ours must succeed >= 99% there."""
    world = spheres_7d(radius=2.6)  # 28% of the joint box is free
    queries = long_queries(world, 100, min_distance=3.3)
    assert min(np.linalg.norm(a - b) for a, b in queries) > 3.3
    solved = 0
    for k, (start, goal) in enumerate(queries):
        ok, path, _ = _solve(world, "psbirrt", {"max_iterations": 20000}, k, start, goal)
        if ok:
            assert path is not None and world.dense_path_ok(path)
            solved += 1
    assert solved >= 99, f"{solved}/100"


def test_bias_schedule_is_smooth_and_decreasing() -> None:
    values = [smoothed_bias(f, 0.05, 0.5, 20.0, 5.0) for f in range(200)]
    assert values[0] == pytest.approx(0.5, abs=0.01) and values[-1] == pytest.approx(0.05)
    assert all(b <= a for a, b in itertools.pairwise(values))
    assert smoothed_bias(20, 0.05, 0.5, 20.0, 5.0) == pytest.approx(0.275)
    assert max(a - b for a, b in itertools.pairwise(values)) < 0.03  # no jump


def test_bias_probability_follows_settings() -> None:
    _, si = wall_2d().simple_setup()
    assert make_planner("psbirrt", si, {"dual_target": False}).bias_probability == 0.0
    assert make_planner("psbirrt", si, {"bias_smoothing": False, "bias_max": 0.3}).bias_probability == 0.3
    planner = make_planner("psbirrt", si)
    planner._failures = 1000
    assert planner.bias_probability == pytest.approx(planner.settings.bias_min)


def test_ellipse_uses_start_goal_foci_and_factor() -> None:
    world = wall_2d()
    _, _, planner = _solve(world, "psbirrt", {"range": 0.2, "ellipse_factor": 1.5}, seed=1)
    informed = planner._informed  # type: ignore[attr-defined]
    np.testing.assert_array_equal(informed.x_s, world.start)
    np.testing.assert_array_equal(informed.x_g, world.goal)
    assert informed.c_best == pytest.approx(1.5 * np.linalg.norm(world.goal - world.start))


@pytest.mark.parametrize(
    ("depth", "q_near", "q_new", "expected"),
    [
        (1, [0.1, 0.5], [0.5, 0.5], [0.3, 0.5]),  # end state in the wall: retreat to the midpoint
        (1, [0.3, 0.5], [0.7, 0.5], None),  # the midpoint is in the wall too: trapped
        (2, [0.3, 0.5], [0.7, 0.5], [0.4, 0.5]),  # a second bisection round finds a free quarter
        (3, [0.1, 0.5], [0.5, 0.5], [0.4, 0.5]),  # deeper search gets closer to the wall
    ],
)
def test_node_correction(depth: int, q_near: list[float], q_new: list[float], expected: list[float] | None) -> None:
    world = wall_2d()
    _, si = world.simple_setup()
    planner = make_planner("psbirrt", si, {"correction_depth": depth, "range": 0.4}, checker=world.checker())
    planner.setup()
    a, b = np.array(q_near), np.array(q_new)
    got = planner._advance(a, b, True)
    if expected is None:
        assert got is None
    else:
        np.testing.assert_allclose(got, expected, atol=1e-12)
        assert world.dense_edge_ok(a, got)
    assert planner._advance(a, b, False) is None  # CONNECT steps are never corrected
    off = make_planner("psbirrt", si, {"node_correction": False}, checker=world.checker())
    off.setup()
    assert off._advance(a, b, True) is None


def test_theta_cut_shortens_without_breaking_validity() -> None:
    world = spheres_7d()
    start, goal = long_queries(world, 1, min_distance=4.0, seed=5)[0]
    lengths = {}
    for cut in (False, True):
        ok, path, _ = _solve(world, "psbirrt", {"theta_cut": cut}, 3, start, goal)
        assert ok and path is not None and world.dense_path_ok(path)
        lengths[cut] = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    assert lengths[True] <= lengths[False] + 1e-9
    assert math.isfinite(lengths[True])
