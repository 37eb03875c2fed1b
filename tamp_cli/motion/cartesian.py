"""Straight-line tool motions in task space, followed through IK waypoint by waypoint.

Used for approach, lift, retreat and the wipe strokes: the tool centre moves along a polyline at a fixed
orientation, IK is solved every ``step_m`` seeded with the previous configuration, and the result is
accepted only if no joint jumps (a jump means IK switched branch) and every joint-space edge between
waypoints passes the collision checker, with the planning clearance between its two waypoints
(docs/safety.md, "The planning clearance").
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKStatus, solve_ik
from tamp_cli.world.world import World

FloatArray = NDArray[np.float64]

#: Distance between IK waypoints along the tool's path [m].
CARTESIAN_STEP_M = 0.01
#: Largest joint change between consecutive waypoints [rad]; more means IK jumped to another branch.
MAX_JOINT_JUMP_RAD = 0.25


@dataclass(frozen=True)
class CartesianResult:
    """A followed tool path: ``path`` (N, 7) [rad] when ``ok``, else the reason it failed."""

    ok: bool
    path: FloatArray | None
    reason: str = ""


def polyline_points(points: Sequence[Vec3], step_m: float = CARTESIAN_STEP_M) -> list[Vec3]:
    """Points along the polyline through ``points`` at most ``step_m`` apart, the corners included."""
    out: list[Vec3] = [points[0]]
    for a, b in itertools.pairwise(points):
        n = max(1, math.ceil(math.dist(a, b) / step_m))
        for k in range(1, n + 1):
            t = k / n
            out.append((a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])))
    return out


def follow_line(
    world: World,
    checker: CollisionChecker,
    q_start: FloatArray,
    points: Sequence[Vec3],
    quat_xyzw: Quat,
    *,
    rng: np.random.Generator,
    step_m: float = CARTESIAN_STEP_M,
) -> CartesianResult:
    """Follow the tool polyline ``points`` (the first is where ``q_start`` puts the tool) at ``quat_xyzw``.

    Collision allowances (e.g. fingers touching the object being grasped) are the caller's: entries of the
    world's allowed-collision matrix around this call (:meth:`MotionContext.allowing`).
    """
    waypoints = [np.asarray(q_start, dtype=float)]
    for k, target in enumerate(polyline_points(points, step_m)[1:], start=1):
        previous = waypoints[-1]
        ik = solve_ik(world, checker, target, quat_xyzw, seeds=1, rng=rng, q_hint=previous)
        if ik.status is not IKStatus.OK or ik.q is None:
            pair = f" ({ik.colliding_pair[0]} vs {ik.colliding_pair[1]})" if ik.colliding_pair else ""
            return CartesianResult(False, None, f"IK {ik.status.value} at waypoint {k}{pair}")
        jump = float(np.max(np.abs(ik.q - previous)))
        if jump > MAX_JOINT_JUMP_RAD:
            return CartesianResult(False, None, f"IK jumped {jump:.2f} rad at waypoint {k}")
        with checker.motion(previous, ik.q):  # the planning clearance between the two waypoints
            free = checker.check_motion(previous, ik.q)
        if not free:
            return CartesianResult(False, None, f"edge {k - 1}->{k} collides")
        waypoints.append(ik.q)
    return CartesianResult(True, np.array(waypoints))
