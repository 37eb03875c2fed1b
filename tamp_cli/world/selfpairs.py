"""Proof that some robot link pairs can never collide, so the checker need not test them.

A link pair whose relative pose depends on only one or two joints (plus the finger opening) can be
swept exhaustively. On a grid of step ``h_k`` per joint ``k``, every configuration lies within
``h_k / 2`` of a grid vertex in each coordinate, and turning joint ``k`` by ``δ`` moves any point of
the distal link by at most ``R_k |δ|``, where ``R_k`` bounds the distal link's distance from joint
``k``'s axis. The distance between two rigid bodies changes by no more than the largest point
displacement, hence

    min over all configurations  >=  min over the grid  -  sum_k R_k h_k / 2.

:func:`separation_bound` returns that lower bound; a pair is exempt when it is clearly positive.
The bounds in :data:`tamp_cli.world.robot.PROVEN_SEPARATED` were computed with steps of 0.01 rad and
0.002 m over the widest supported ranges (joint 4 up to MotionBenchMaker's 0.0873 rad, fingers
0..0.08 m); ``tests/world`` re-proves them on a coarser grid.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pybullet

from tamp_cli.world import pb, robot
from tamp_cli.world.robot import SeparatedPair
from tamp_cli.world.world import World

#: Widest finger opening swept [m].
_FINGER_RANGE_M = (0.0, robot.FINGER_MAX_M)
#: Farthest distance measured [m]; farther grid points count as this far.
_MAX_DISTANCE_M = 0.2


def separation_bound(world: World, pair: SeparatedPair, step_rad: float = 0.01, finger_step_m: float = 0.002) -> float:
    """Proven lower bound [m] on the distance of ``pair`` over all joint values (see module docstring).

    The world's joints and fingers are restored afterwards.
    """
    lower, upper = robot.arm_bounds(robot.JOINT4_UPPER_MOTIONBENCHMAKER_RAD)
    c, r = world.client, world.robot
    a, b = world.link_index[pair.link_a], world.link_index[pair.link_b]
    previous_q, previous_fingers = world.joints(), world.finger_opening_m
    axes: list[np.ndarray] = []
    steps: list[float] = []
    for k in pair.joints:
        n = max(1, math.ceil((upper[k] - lower[k]) / step_rad))
        axes.append(np.linspace(lower[k], upper[k], n + 1))
        steps.append(float((upper[k] - lower[k]) / n))
    if pair.fingers:
        n = max(1, math.ceil((_FINGER_RANGE_M[1] - _FINGER_RANGE_M[0]) / finger_step_m))
        axes.append(np.linspace(*_FINGER_RANGE_M, n + 1))
        steps.append(float((_FINGER_RANGE_M[1] - _FINGER_RANGE_M[0]) / n))
    q = np.array(robot.HOME_Q)
    radii = _axis_radii(world, b, pair.joints)
    if pair.fingers:  # an open finger sits up to FINGER_MAX_M farther from the axes than at home
        radii = [R + robot.FINGER_MAX_M for R in radii]
    slack = sum(R * h / 2 for R, h in zip(radii, steps[: len(pair.joints)], strict=True))
    if pair.fingers:
        slack += steps[-1] / 2  # a finger translates: each point moves as far as the joint
    best = _MAX_DISTANCE_M
    try:
        for values in itertools.product(*axes):
            for k, v in zip(pair.joints, values, strict=False):
                q[k] = v
            world.set_joints(q)
            if pair.fingers:
                world.set_fingers(float(values[-1]))
            points = pybullet.getClosestPoints(r, r, _MAX_DISTANCE_M, a, b, physicsClientId=c)
            if points:
                best = min(best, min(float(p[pb.CONTACT_DISTANCE]) for p in points))
    finally:
        world.set_fingers(previous_fingers)
        world.set_joints(previous_q)
    return best - slack


def _axis_radii(world: World, link: int, joints: tuple[int, ...]) -> list[float]:
    """For each joint, an upper bound [m] on the distance of ``link``'s geometry from its axis.

    Uses the distance from the joint's origin (a point on its axis) to the link's frame origin plus
    the radius of the link's world AABB around that origin (AABBs contain the geometry). Both are
    fixed in the frame of the link the joint turns, so one evaluation at home is enough.
    """
    c, r = world.client, world.robot
    previous = world.joints()
    world.set_joints(np.array(robot.HOME_Q))
    try:
        origin, _ = world.link_pose(link)
        lo, hi = pybullet.getAABB(r, link, physicsClientId=c)
        corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
        rho = float(np.max(np.linalg.norm(corners - np.asarray(origin), axis=1)))
        radii = []
        for k in joints:
            joint_link = world.arm_joint_indices[k]  # a joint's frame is its child link's frame
            axis_point, _ = world.link_pose(joint_link)
            radii.append(float(np.linalg.norm(np.asarray(origin) - np.asarray(axis_point))) + rho)
        return radii
    finally:
        world.set_joints(previous)
