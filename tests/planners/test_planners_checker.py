"""MotionChecker implementations: FunctionChecker (bisection order, counters, resolution) and the
SpaceInformation fallback."""

from __future__ import annotations

import numpy as np
import pytest
from planner_toyworlds import wall_2d

from planners import FunctionChecker, MotionChecker, SpaceInformationChecker
from planners.checker import bisection_order, segment_count


@pytest.mark.parametrize("n", [1, 2, 3, 7, 64, 261])
def test_bisection_order_is_a_permutation_with_end_first(n: int) -> None:
    order = np.rint(bisection_order(n) * n).astype(int)
    assert order[0] == n
    assert sorted(order.tolist()) == list(range(1, n + 1))
    if n >= 4:
        assert order[1] == n // 2  # the midpoint right after the end state


def test_check_motion_checks_every_resolution_step_and_fails_early() -> None:
    seen: list[np.ndarray] = []

    def record(q: np.ndarray) -> bool:
        seen.append(q.copy())
        return True

    chk = FunctionChecker(record, [0, 0], [1, 1], resolution=0.01)
    a, b = np.array([0.0, 0.0]), np.array([0.3, 0.4])  # length 0.5 -> 50 segments
    assert chk.check_motion(a, b)
    assert segment_count(0.5, 0.01) == 50
    assert len(seen) == 50 and chk.n_state_checks == 50
    np.testing.assert_array_equal(seen[0], b)  # exact end state first
    pts = np.array(sorted(seen, key=lambda q: q[0]))
    gaps = np.linalg.norm(np.diff(np.vstack([a, pts]), axis=0), axis=1)
    assert gaps.max() <= 0.01 + 1e-12

    wall = FunctionChecker(lambda q: not 0.49 <= q[0] <= 0.51, [0, 0], [1, 1], resolution=0.01)
    assert not wall.check_motion(np.array([0.0, 0.5]), np.array([1.0, 0.5]))
    assert wall.n_state_checks <= 3  # end state, then the midpoint hits the wall
    assert wall.time_in_checks_s > 0.0


def test_is_valid_counts_and_bounds() -> None:
    chk = FunctionChecker(lambda q: True, [0, 0], [1, 1], check_bounds=True)
    assert chk.is_valid(np.array([0.5, 0.5])) and not chk.is_valid(np.array([1.5, 0.5]))
    assert chk.n_state_checks == 2
    with pytest.raises(ValueError, match="`resolution` must be > 0"):
        FunctionChecker(lambda q: True, [0], [1], resolution=0.0)
    with pytest.raises(ValueError, match="`upper` must be greater"):
        FunctionChecker(lambda q: True, [0, 1], [1, 1])


def test_space_information_checker_matches_the_world() -> None:
    world = wall_2d()
    _, si = world.simple_setup()
    chk = SpaceInformationChecker(si)
    assert isinstance(chk, MotionChecker) and isinstance(world.checker(), MotionChecker)
    np.testing.assert_array_equal(chk.lower, [0, 0])
    np.testing.assert_array_equal(chk.upper, [1, 1])
    assert chk.resolution == pytest.approx(0.01)
    assert chk.is_valid(np.array([0.1, 0.1])) and not chk.is_valid(np.array([0.5, 0.5]))
    assert chk.check_motion(np.array([0.1, 0.1]), np.array([0.3, 0.6]))
    assert not chk.check_motion(np.array([0.1, 0.1]), np.array([0.9, 0.1]))
    assert chk.n_state_checks > 2 and chk.time_in_checks_s > 0.0
