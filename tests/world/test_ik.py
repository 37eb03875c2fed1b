"""IK: accuracy, joint limits, collision verdicts, seeding and world consistency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKResult, IKStatus, forward_kinematics, rotation_angle, solve_ik
from tamp_cli.world.world import World

from .conftest import DOWN_ACROSS_X


def test_forward_kinematics_at_home(world: World, home: np.ndarray) -> None:
    pos, quat = forward_kinematics(world, home)
    assert pos.shape == (3,) and quat.shape == (4,)
    assert pos == pytest.approx((0.307, 0.0, 0.6 + 0.4853), abs=2e-3)  # the grasp target, pointing down
    assert rotation_angle(quat, np.array([1.0, 0.0, 0.0, 0.0])) < 1e-3


def test_reaches_a_reachable_pose(world: World, checker: CollisionChecker, home: np.ndarray) -> None:
    q_true = home + np.array([0.4, 0.3, -0.2, 0.4, 0.1, -0.3, 0.2])
    target_pos, target_quat = forward_kinematics(world, q_true)
    result = solve_ik(world, checker, target_pos, target_quat, seeds=5, rng=np.random.default_rng(0))
    np.testing.assert_allclose(world.joints(), home)  # the world is restored
    assert result.status is IKStatus.OK and result.q is not None
    assert result.position_error_m < 1e-3 and result.rotation_error_rad < 1e-2
    pos, quat = forward_kinematics(world, result.q)
    assert np.linalg.norm(pos - target_pos) < 1e-5  # converged far below the tolerance
    assert rotation_angle(quat, target_quat) < 1e-4
    assert np.all(result.q >= checker.lower) and np.all(result.q <= checker.upper)
    assert checker.is_valid(result.q)


def test_a_table_top_target(world: World, checker: CollisionChecker) -> None:
    result = solve_ik(world, checker, (0.4, -0.2, 0.72), DOWN_ACROSS_X, seeds=4, rng=np.random.default_rng(1))
    assert result.status is IKStatus.OK and result.attempts >= 1


def test_unreachable_far_target(world: World, checker: CollisionChecker, home: np.ndarray) -> None:
    result = solve_ik(world, checker, (2.0, 0.0, 0.9), (1.0, 0.0, 0.0, 0.0), seeds=3, rng=np.random.default_rng(2))
    assert result.status is IKStatus.NO_CONVERGENCE
    assert result.q is None and result.best_q is not None
    assert result.attempts == 3 and result.position_error_m > 0.5
    np.testing.assert_allclose(world.joints(), home)


def test_target_inside_the_table_is_in_collision(world: World, checker: CollisionChecker) -> None:
    result = solve_ik(world, checker, (0.5, -0.45, 0.58), DOWN_ACROSS_X, seeds=3, rng=np.random.default_rng(3))
    assert result.status is IKStatus.IN_COLLISION and result.q is None
    assert result.colliding_pair is not None and "table1" in result.colliding_pair


def test_joint_limits_are_respected(world: World, checker: CollisionChecker, home: np.ndarray) -> None:
    # A pose that needs joint 4 above the datasheet's -0.0698 rad: the arm nearly straight.
    q_straight = home.copy()
    q_straight[1], q_straight[3], q_straight[5] = 0.3, 0.05, 1.0
    target_pos, target_quat = forward_kinematics(world, q_straight)
    result = solve_ik(world, checker, target_pos, target_quat, seeds=4, rng=np.random.default_rng(4))
    assert result.status is not IKStatus.OK or (result.q is not None and result.q[3] <= checker.upper[3])
    if result.best_q is not None:
        assert np.all(result.best_q >= checker.lower) or result.status is IKStatus.NO_CONVERGENCE


def test_seeded_and_repeatable(world: World, checker: CollisionChecker) -> None:
    target = ((0.45, 0.1, 0.8), DOWN_ACROSS_X)
    a = solve_ik(world, checker, *target, seeds=6, rng=np.random.default_rng(7), q_hint=np.zeros(7))
    b = solve_ik(world, checker, *target, seeds=6, rng=np.random.default_rng(7), q_hint=np.zeros(7))
    assert a.status is b.status is IKStatus.OK and a.q is not None and b.q is not None
    np.testing.assert_array_equal(a.q, b.q)


def test_result_invariant_and_arguments(world: World, checker: CollisionChecker) -> None:
    with pytest.raises(ValueError, match="exactly when"):
        IKResult(IKStatus.OK, None, 0.0, 0.0, 1)
    with pytest.raises(ValueError, match="seeds"):
        solve_ik(world, checker, (0.4, 0.0, 0.8), (1, 0, 0, 0), seeds=0, rng=np.random.default_rng(0))


def test_reachable_only_outside_the_bounds_is_joint_limits(
    world: World, checker: CollisionChecker, home: np.ndarray
) -> None:
    q = home.copy()
    q[0] = 0.5
    pos, quat = forward_kinematics(world, q)
    # Narrow the checker's bounds so that no redundant joint can make up for joint 1.
    checker.upper = checker.upper.copy()
    checker.lower = checker.lower.copy()
    checker.upper[[0, 2, 4, 6]] = [0.2, 0.02, 0.02, 0.9]
    checker.lower[[2, 4, 6]] = [-0.02, -0.02, 0.6]
    result = solve_ik(world, checker, pos, quat, seeds=2, rng=np.random.default_rng(0))
    assert result.status is IKStatus.JOINT_LIMITS and result.q is None
    assert result.best_q is not None
    assert np.all(result.best_q >= checker.lower) and np.all(result.best_q <= checker.upper)  # clipped


def test_rotation_angle_rounds_as_the_numpy_formula() -> None:
    """The float version gives the numpy formula's results bit for bit (IK's convergence checks compare it
    with thresholds, so a rounding change would move answers), tiny and large angles alike."""

    def reference(q1: np.ndarray, q2: np.ndarray) -> float:
        a, b = q1 / np.linalg.norm(q1), q2 / np.linalg.norm(q2)
        w = a[3] * b[3] + float(np.dot(a[:3], b[:3]))
        v = a[3] * b[:3] - b[3] * a[:3] - np.cross(a[:3], b[:3])
        return 2.0 * math.atan2(float(np.linalg.norm(v)), abs(w))

    rng = np.random.default_rng(0)
    q1 = rng.normal(size=(5000, 4))
    q2 = q1 + rng.normal(size=(5000, 4)) * rng.choice([1e-9, 1e-6, 1e-3, 1.0], size=(5000, 1))
    assert [rotation_angle(a, b) for a, b in zip(q1, q2, strict=True)] == [
        reference(a, b) for a, b in zip(q1, q2, strict=True)
    ]


def test_a_tool_line_step_stops_its_branch_call_early_and_still_converges(
    world: World, checker: CollisionChecker, home: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A 1 cm step from a solved waypoint: the seed's first PyBullet call (the pull towards the seed) stops
    at 0.1 mm instead of running all its iterations for a residual it cannot reach, and the answer is
    still polished to 1 µm by the calls after it."""
    import pybullet

    from tamp_cli.world import ik

    thresholds: list[float] = []
    real = pybullet.calculateInverseKinematics

    def recorded(*args: object, **kwargs: object) -> object:
        thresholds.append(float(kwargs["residualThreshold"]))  # type: ignore[arg-type]
        return real(*args, **kwargs)

    start_pos, quat = forward_kinematics(world, home)
    target = start_pos + np.array([0.0, 0.01, -0.005])
    monkeypatch.setattr(ik.pybullet, "calculateInverseKinematics", recorded)
    result = solve_ik(world, checker, target, quat, seeds=1, rng=np.random.default_rng(0), q_hint=home)
    assert result.status is IKStatus.OK and result.q is not None
    assert thresholds[0] == ik._BRANCH_RESIDUAL_M and set(thresholds[1:]) == {1e-6}
    pos, _ = forward_kinematics(world, result.q)
    assert np.linalg.norm(pos - target) <= ik._POLISHED_M
    assert np.max(np.abs(result.q - home)) < 0.05
