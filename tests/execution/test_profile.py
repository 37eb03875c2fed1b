"""Time parameterization: limits, end points, corners (pure numpy)."""

from __future__ import annotations

import numpy as np
import pytest

from tamp_cli.execution.profile import (
    PANDA_MAX_ACCELERATION_RAD_S2,
    PANDA_MAX_VELOCITY_RAD_S,
    time_parameterize,
)

VMAX = 0.5 * np.array(PANDA_MAX_VELOCITY_RAD_S)
AMAX = 0.5 * np.array(PANDA_MAX_ACCELERATION_RAD_S2)


def sampled(path: np.ndarray, dt: float = 1e-4) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    timed = time_parameterize(path, VMAX, AMAX)
    t = np.arange(0.0, timed.duration_s + dt, dt)
    q, qd = timed.sample(t)
    return timed.duration_s, t, q, qd


def test_single_edge_is_a_trapezoid_within_the_limits() -> None:
    path = np.array([np.zeros(7), [1.0, 0.2, 0, 0, 0, 0, -0.5]])
    duration, t, q, qd = sampled(path)
    np.testing.assert_allclose(q[0], path[0], atol=1e-12)
    np.testing.assert_allclose(q[-1], path[1], atol=1e-12)
    assert np.all(np.abs(qd) <= VMAX + 1e-12)
    assert np.abs(qd).max(axis=0)[0] == pytest.approx(VMAX[0])  # joint 1 limits this edge and cruises
    accel = np.diff(qd, axis=0) / np.diff(t)[:, None]
    assert np.all(np.abs(accel) <= AMAX * (1 + 1e-6))
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-9)
    # trapezoid: 1 rad at 1.0875 rad/s, accelerating at 7.5 rad/s² (joint 1's limit)
    v, a = VMAX[0], AMAX[0]
    assert duration == pytest.approx(1.0 / v + v / a)
    # the velocity is the derivative of the position
    np.testing.assert_allclose(np.diff(q, axis=0) / 1e-4, qd[1:], atol=a * 1e-4 * 2)


def test_collinear_waypoints_are_passed_at_full_speed() -> None:
    line = np.linspace(0.0, 1.0, 21)[:, None] * np.array([1.0, 0.2, 0, 0, 0, 0, -0.5])
    one_edge = time_parameterize(line[[0, -1]], VMAX, AMAX)
    many = time_parameterize(line, VMAX, AMAX)
    assert many.duration_s == pytest.approx(one_edge.duration_s)
    assert np.all(many.knot_speeds[5:-5] == pytest.approx(1.0))


def test_a_sharp_corner_is_passed_slowly_and_exactly() -> None:
    path = np.array([np.zeros(7), [1.0, 0, 0, 0, 0, 0, 0], [1.0, 1.0, 0, 0, 0, 0, 0]])
    timed = time_parameterize(path, VMAX, AMAX)
    # joint 2's velocity jumps by its full speed; it may change by a_max,2 x 0.02 s within the blend
    assert timed.knot_speeds[1] == pytest.approx(AMAX[1] * 0.02 / VMAX[1])
    assert timed.knot_speeds[1] < 0.1
    q, _ = timed.sample(np.array([timed.knot_times[1]]))
    np.testing.assert_allclose(q[0], path[1], atol=1e-12)
    _, _, q_all, _ = sampled(path)
    # never cuts the corner: every sample lies on one of the two edges
    on_first = np.abs(q_all[:, 1]) < 1e-12
    on_second = np.abs(q_all[:, 0] - 1.0) < 1e-12
    assert np.all(on_first | on_second)


def test_a_single_configuration_takes_no_time() -> None:
    timed = time_parameterize(np.ones((3, 7)), VMAX, AMAX)  # duplicates are merged
    assert timed.duration_s == 0.0
    q, qd = timed.sample(np.array([0.0, 1.0]))
    np.testing.assert_array_equal(q, np.ones((2, 7)))
    np.testing.assert_array_equal(qd, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"path": np.zeros((0, 7))}, "`path` must have shape"),
        ({"max_velocity": np.zeros(7)}, "must be > 0"),
        ({"max_acceleration": np.ones(6)}, "one entry per joint"),
        ({"corner_blend_s": 0.0}, "`corner_blend_s` must be > 0"),
    ],
)
def test_bad_arguments_raise(kwargs: dict[str, object], message: str) -> None:
    args: dict[str, object] = {"path": np.zeros((2, 7)), "max_velocity": VMAX, "max_acceleration": AMAX}
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        time_parameterize(**args)  # type: ignore[arg-type]
