"""θ-cut: every shortcut is collision-checked, so no edge of its output fails check_motion, even where an
unchecked θ-cut would cut through an obstacle."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from planner_toyworlds import World

from planners.smoothing import theta_cut, turning_angle


def _disc_world() -> World:
    return World(lower=np.zeros(2), upper=np.ones(2), centers=np.array([[0.5, 0.5]]), radii=np.array([0.3]))


def _arc(n: int = 40, radius: float = 0.32) -> np.ndarray:
    angles = np.linspace(math.pi, 0.0, n)
    return np.column_stack([0.5 + radius * np.cos(angles), 0.5 + radius * np.sin(angles)])


def _unchecked_theta_cut(path: np.ndarray, threshold: float) -> np.ndarray:
    """The source project's defect: shortcuts are never collision-checked."""
    return theta_cut(path, threshold, lambda a, b: True)


def test_checked_theta_cut_keeps_clear_of_the_obstacle() -> None:
    world = _disc_world()
    checker = world.checker()
    path = _arc()
    assert world.dense_path_ok(path) and all(checker.check_motion(path[i], path[i + 1]) for i in range(39))
    unchecked = _unchecked_theta_cut(path, math.pi / 4)
    assert not world.dense_path_ok(unchecked), "the test obstacle must catch an unchecked shortcut"
    cut = theta_cut(path, math.pi / 4, checker.check_motion)
    assert len(cut) < len(path)  # it did shorten the path
    np.testing.assert_array_equal(cut[0], path[0])
    np.testing.assert_array_equal(cut[-1], path[-1])
    for a, b in itertools.pairwise(cut):
        assert checker.check_motion(a, b)
    assert world.dense_path_ok(cut)


def test_straight_path_collapses_and_sharp_turn_is_kept() -> None:
    line = np.linspace([0.0, 0.0], [1.0, 0.0], 7)
    np.testing.assert_array_equal(theta_cut(line, math.pi / 4, lambda a, b: True), line[[0, -1]])
    corner = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])  # 90° turn > 45°
    np.testing.assert_array_equal(theta_cut(corner, math.pi / 4, lambda a, b: True), corner)


def test_duplicates_are_removed_without_nan() -> None:
    path = np.array([[0.0, 0.0], [0.5, 0.0], [0.5, 0.0], [1.0, 1.0], [1.0, 1.0]])
    out = theta_cut(path, 0.0, lambda a, b: False)  # no shortcut allowed: only duplicates go
    assert np.all(np.isfinite(out))
    np.testing.assert_array_equal(out, [[0.0, 0.0], [0.5, 0.0], [1.0, 1.0]])
    assert turning_angle(np.zeros(2), np.ones(2)) == 0.0


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.floats(0.0, math.pi))
def test_theta_cut_output_edges_always_pass_check_motion(seed: int, threshold: float) -> None:
    """Random free polylines among random discs: every output edge passes check_motion."""
    rng = np.random.default_rng(seed)
    world = World(lower=np.zeros(2), upper=np.ones(2), centers=rng.random((6, 2)), radii=np.full(6, 0.08))
    checker = world.checker()
    pts = [rng.random(2)]
    while not world.valid(pts[0]):
        pts = [rng.random(2)]
    for _ in range(200):
        if len(pts) == 12:
            break
        q = np.clip(pts[-1] + rng.normal(scale=0.15, size=2), 0.0, 1.0)
        if world.valid(q) and checker.check_motion(pts[-1], q):
            pts.append(q)
    path = np.array(pts)
    cut = theta_cut(path, threshold, checker.check_motion)
    np.testing.assert_array_equal(cut[[0, -1]], path[[0, -1]])
    for a, b in itertools.pairwise(cut):
        assert checker.check_motion(a, b)
    assert world.dense_path_ok(cut)


def test_angles_are_measured_from_the_kept_anchor() -> None:
    """On a half circle with 20° turns every *local* turn is below 45°, so a θ-cut that measured angles
    against the original neighbours would cut it down to its chord; measured from the last kept waypoint
    the accumulated turn soon exceeds 45° and waypoints must be kept."""
    angles = np.linspace(math.pi, 0.0, 10)
    arc = np.column_stack([np.cos(angles), np.sin(angles)])
    cut = theta_cut(arc, math.pi / 4, lambda a, b: True)
    assert 2 < len(cut) < len(arc)
    for p, a, b in zip(cut[1:-1], cut[:-2], cut[2:], strict=True):
        assert turning_angle(p - a, b - p) > 0.0
