"""Inverse kinematics of the end effector (``panda_grasptarget``) with PyBullet's damped least squares.

:func:`solve_ik` tries several seeds (the hint, the home configuration, then seeded random
perturbations of home). Each seed runs PyBullet's null-space IK (``lowerLimits``/``upperLimits``/
``jointRanges``/``restPoses``, iterated internally up to ``max_iterations``), first resting at the seed
and then re-started from its own answer, resting there, until the error is below 1 µm. A candidate is
accepted only after it is clipped into the joint bounds and re-verified by forward kinematics and by
the collision checker. PyBullet's IK starts from, and may
change, the body's joint state, so the world's configuration is restored before returning.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pybullet

from tamp_cli.world import robot
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.world import World

#: Calls of PyBullet's IK per seed: the first pulls towards the seed (null space ``restPoses``), which
#: picks the branch but biases the answer by ~2 mm; the next ones rest at their own start and converge.
_ROUNDS_PER_SEED = 6
#: PyBullet stops a call once the tool position is this close to the target [m]. The first call of a seed
#: stops at 0.1 mm: its pull towards the seed keeps it from getting much closer (from a tool line's previous
#: waypoint its error levels off at 0.05-0.1 mm), so asking it for 1 µm ran all of its ``max_iterations``
#: for nothing (about 1.2 ms a call, half the IK time of a run); the next calls converge to
#: ``residual_threshold`` as before. Answers move by up to 4e-5 rad (table_cleaning's 326 seeds).
_BRANCH_RESIDUAL_M = 1e-4
#: Plain (limit-unaware) IK calls tried when the limit-aware ones do not converge.
_PLAIN_ROUNDS = 3
#: Stop refining once both errors are this small [m], [rad].
_POLISHED_M = 1e-6
_POLISHED_RAD = 1e-5
#: Standard deviation [rad] of the seed perturbations around home, growing with the attempt index.
_SEED_SIGMA_RAD = (0.3, 0.6, 1.0)


class IKStatus(enum.Enum):
    """Outcome of :func:`solve_ik`; ``OK`` is the only success."""

    OK = "ok"
    NO_CONVERGENCE = "no_convergence"
    JOINT_LIMITS = "joint_limits"
    IN_COLLISION = "in_collision"


@dataclass(frozen=True)
class IKResult:
    """Result of :func:`solve_ik`.

    Attributes:
        status: see :class:`IKStatus`.
        q: the solution [rad] (7,) when ``status`` is OK, else None.
        position_error_m: end-effector position error of the best candidate [m].
        rotation_error_rad: its orientation error [rad].
        attempts: seeds tried.
        colliding_pair: for IN_COLLISION, the first colliding pair of the best candidate.
        best_q: the best candidate even when it failed (for diagnostics), or None.
    """

    status: IKStatus
    q: np.ndarray | None
    position_error_m: float
    rotation_error_rad: float
    attempts: int
    colliding_pair: tuple[str, str] | None = None
    best_q: np.ndarray | None = None

    def __post_init__(self) -> None:
        if (self.status is IKStatus.OK) != (self.q is not None):
            raise ValueError("an IKResult has a `q` exactly when its status is OK")


def forward_kinematics(world: World, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End-effector position [m] (3,) and quaternion x y z w (4,) at ``q``; the world is restored."""
    previous = world.joints()
    world.set_joints(q)
    pos, quat = world.link_pose(world.ee_link)
    world.set_joints(previous)
    return np.array(pos), np.array(quat)


def rotation_angle(q1_xyzw: Sequence[float] | np.ndarray, q2_xyzw: Sequence[float] | np.ndarray) -> float:
    """Angle [rad] of the rotation between two quaternions (normalized here).

    Computed as ``2 atan2(|v|, |w|)`` of the relative rotation, which stays accurate for tiny angles
    (``acos`` of the dot product turns PyBullet's float32 rounding into a 3e-4 rad "error"). Written on
    Python floats (5 µs instead of 60 µs with numpy's small-array calls, with the same roundings: IK checks
    every candidate with it).
    """
    ax, ay, az, aw = (float(c) for c in q1_xyzw)
    bx, by, bz, bw = (float(c) for c in q2_xyzw)
    na = math.sqrt(ax * ax + ay * ay + az * az + aw * aw)
    nb = math.sqrt(bx * bx + by * by + bz * bz + bw * bw)
    ax, ay, az, aw = ax / na, ay / na, az / na, aw / na
    bx, by, bz, bw = bx / nb, by / nb, bz / nb, bw / nb
    # Relative rotation conj(a) * b; only |w| and |v| are needed.
    w = aw * bw + (ax * bx + ay * by + az * bz)
    vx = aw * bx - bw * ax - (ay * bz - az * by)
    vy = aw * by - bw * ay - (az * bx - ax * bz)
    vz = aw * bz - bw * az - (ax * by - ay * bx)
    return 2.0 * math.atan2(math.sqrt(vx * vx + vy * vy + vz * vz), abs(w))


_RANK = {IKStatus.OK: 0, IKStatus.IN_COLLISION: 1, IKStatus.JOINT_LIMITS: 2, IKStatus.NO_CONVERGENCE: 3}


def solve_ik(
    world: World,
    checker: CollisionChecker,
    target_pos: np.ndarray | tuple[float, float, float],
    target_quat_xyzw: np.ndarray | tuple[float, float, float, float],
    *,
    seeds: int,
    rng: np.random.Generator,
    q_hint: np.ndarray | None = None,
    pos_tol_m: float = 1e-3,
    rot_tol_rad: float = 1e-2,
    max_iterations: int = 200,
    residual_threshold: float = 1e-6,
) -> IKResult:
    """A collision-free configuration within bounds that puts the end effector at the target pose.

    Args:
        world / checker: the world and its checker (used for the collision verdict).
        target_pos: end-effector position [m], world frame.
        target_quat_xyzw: end-effector orientation, x y z w.
        seeds: number of seeds to try (>= 1).
        rng: seeded generator for the seed perturbations.
        q_hint: a configuration to try first (e.g. the previous waypoint) [rad].
        pos_tol_m / rot_tol_rad: accepted errors of the verified solution [m], [rad].
        max_iterations / residual_threshold: PyBullet's own iteration settings per call.
    """
    if seeds < 1:
        raise ValueError(f"`seeds` must be >= 1; got {seeds}")
    pos = np.asarray(target_pos, dtype=float)
    quat = np.asarray(target_quat_xyzw, dtype=float)
    norm = float(np.linalg.norm(quat))
    if not (np.isfinite(pos).all() and math.isfinite(norm) and norm > 1e-9):
        raise ValueError(f"IK target must be finite with a non-zero quaternion; got {pos}, {quat}")
    quat = quat / norm
    previous_q, previous_fingers = world.joints(), world.finger_opening_m
    home = np.array(robot.HOME_Q)
    lower, upper = checker.lower, checker.upper
    best: tuple[int, float, IKStatus, np.ndarray, float, float] | None = None
    attempts = 0
    try:
        for k in range(seeds):
            if k == 0:
                seed = np.clip(q_hint if q_hint is not None else home, lower, upper)
            elif k == 1 and q_hint is not None:
                seed = home
            else:
                sigma = _SEED_SIGMA_RAD[min(k // 4, len(_SEED_SIGMA_RAD) - 1)]
                seed = np.clip(home + rng.normal(0.0, sigma, size=7), lower, upper)
            attempts += 1
            q, status, p_err, r_err = _solve_from(
                world, checker, pos, quat, seed, pos_tol_m, rot_tol_rad, max_iterations, residual_threshold
            )
            score = (_RANK[status], p_err + r_err * 0.1)
            if best is None or score < (best[0], best[1]):
                best = (score[0], score[1], status, q, p_err, r_err)
            if status is IKStatus.OK:
                break
        assert best is not None
        _, _, status, q, p_err, r_err = best
        pair = None
        if status is IKStatus.IN_COLLISION:
            pairs = checker.colliding_pairs(q)
            pair = pairs[0] if pairs else None
        return IKResult(
            status=status,
            q=q.copy() if status is IKStatus.OK else None,
            position_error_m=p_err,
            rotation_error_rad=r_err,
            attempts=attempts,
            colliding_pair=pair,
            best_q=q.copy(),
        )
    finally:
        world.set_fingers(previous_fingers)
        world.set_joints(previous_q)


def _solve_from(
    world: World,
    checker: CollisionChecker,
    pos: np.ndarray,
    quat: np.ndarray,
    seed: np.ndarray,
    pos_tol_m: float,
    rot_tol_rad: float,
    max_iterations: int,
    residual_threshold: float,
) -> tuple[np.ndarray, IKStatus, float, float]:
    """One seed: iterate PyBullet's IK, clip into bounds, verify by FK and collision check."""
    lower, upper = checker.lower, checker.upper
    fingers = world.finger_opening_m
    # Null-space lists cover every movable joint: 7 arm joints, then the 2 fingers (held still).
    limits: dict[str, object] = {
        "lowerLimits": [*lower.tolist(), fingers, fingers],
        "upperLimits": [*upper.tolist(), fingers, fingers],
        "jointRanges": [*(upper - lower).tolist(), 1e-3, 1e-3],
    }
    settings: dict[str, object] = {"maxNumIterations": max_iterations, "residualThreshold": residual_threshold}
    branch = {**settings, "residualThreshold": max(residual_threshold, _BRANCH_RESIDUAL_M)}
    q = seed.copy()
    p_err = r_err = math.inf
    for k in range(_ROUNDS_PER_SEED):
        rest = {"restPoses": [*q.tolist(), fingers, fingers]}
        q = _ik_call(world, pos, quat, q, {**limits, **(branch if k == 0 else settings), **rest})
        p_err, r_err = _errors(world, q, pos, quat)
        if p_err <= _POLISHED_M and r_err <= _POLISHED_RAD:
            break
    if not (p_err <= pos_tol_m and r_err <= rot_tol_rad):
        # The limit-aware variant can stall against a bound: plain damped least squares tells
        # "reachable only outside the bounds" (JOINT_LIMITS) from "not reachable" (NO_CONVERGENCE).
        for _ in range(_PLAIN_ROUNDS):
            q = _ik_call(world, pos, quat, q, settings)
        p_err, r_err = _errors(world, q, pos, quat)
        if not (p_err <= pos_tol_m and r_err <= rot_tol_rad):
            return q, IKStatus.NO_CONVERGENCE, p_err, r_err
    clipped = np.clip(q, lower, upper)
    if not np.array_equal(clipped, q):
        p_err, r_err = _errors(world, clipped, pos, quat)
        if not (p_err <= pos_tol_m and r_err <= rot_tol_rad):
            return clipped, IKStatus.JOINT_LIMITS, p_err, r_err
    if not checker.is_valid(clipped):
        return clipped, IKStatus.IN_COLLISION, p_err, r_err
    return clipped, IKStatus.OK, p_err, r_err


def _ik_call(
    world: World, pos: np.ndarray, quat: np.ndarray, start: np.ndarray, options: Mapping[str, object]
) -> np.ndarray:
    """One ``calculateInverseKinematics`` call from ``start``; returns the 7 arm joints [rad].

    PyBullet's solver never returns on a NaN (its Givens rotations loop), and no signal interrupts a
    native call, so every input is checked to be finite first.
    """
    if not (np.isfinite(pos).all() and np.isfinite(quat).all() and np.isfinite(start).all()):
        raise ValueError(f"inverse kinematics needs finite inputs; got target {pos}, {quat} from {start}")
    fingers = world.finger_opening_m
    world.set_joints(start)
    solution = pybullet.calculateInverseKinematics(
        world.robot, world.ee_link, pos.tolist(), quat.tolist(), physicsClientId=world.client, **options
    )
    world.set_fingers(fingers)  # PyBullet's IK may move them
    return np.array(solution[:7], dtype=float)


def _errors(world: World, q: np.ndarray, pos: np.ndarray, quat: np.ndarray) -> tuple[float, float]:
    """Position [m] and orientation [rad] errors of the tool at ``q`` (left posed there)."""
    world.set_joints(q)
    p, r = world.link_pose(world.ee_link)
    dx, dy, dz = p[0] - float(pos[0]), p[1] - float(pos[1]), p[2] - float(pos[2])
    return math.sqrt(dx * dx + dy * dy + dz * dz), rotation_angle(r, quat)
