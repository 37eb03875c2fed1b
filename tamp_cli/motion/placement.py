"""Where a held object is released above a bin: the lowest landing spot, then an estimate of where it rests."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pybullet

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.grasps import yaw_of

if TYPE_CHECKING:
    from tamp_cli.motion.actions import ActionPlanner

#: The released object's bottom is this far above the bin's rim (or the pile in it) [m].
RELEASE_CLEARANCE_M = 0.03


def release_poses(
    ap: ActionPlanner, obj: str, bin_name: str, obj_quat: Quat, bottom_below_frame: float
) -> list[tuple[Vec3, Quat]]:
    """Release poses of ``obj``'s frame above ``bin_name``, lowest landing spot first.

    Candidate spots form a 3 x 3 grid over the part of the bin's floor the object fits on. For each,
    rays sample what already lies in the bin under the object's footprint; the object is dropped
    where the pile is lowest (corners before the centre on a tie, to leave room for the next ones),
    from just above the rim or the pile, whichever is higher.
    """
    w = ap.world
    spec = next(b for b in ap.scenario.bins if b.name == bin_name)
    bx, by, bz = spec.pose.position_m
    yaw = yaw_of(spec.pose.quat_xyzw)
    c, s = math.cos(yaw), math.sin(yaw)
    rim = bz + spec.size_m[2]
    floor = bz + spec.wall_thickness_m
    inner = (spec.size_m[0] / 2 - spec.wall_thickness_m, spec.size_m[1] / 2 - spec.wall_thickness_m)
    lo, hi = pybullet.getAABB(w.body_id(obj), physicsClientId=w.client)
    half = (0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]))  # footprint of the held object, world axes
    slack = (max(0.0, inner[0] - half[0] - 0.01), max(0.0, inner[1] - half[1] - 0.01))
    spots: list[tuple[float, float, float, float]] = []
    for fx in (-1.0, 0.0, 1.0):
        for fy in (-1.0, 0.0, 1.0):
            lx, ly = fx * slack[0], fy * slack[1]
            x, y = bx + c * lx - s * ly, by + s * lx + c * ly
            pile = pile_height(ap, obj, (x, y), half, rim, floor)
            spots.append((round(pile, 2), -math.hypot(lx, ly), x, y))
    spots.sort()
    # After a release that did not end in the bin, start from the next spot.
    shift = ap.missed_releases.get(obj, 0) % len(spots)
    spots = spots[shift:] + spots[:shift]
    poses: list[tuple[Vec3, Quat]] = []
    for pile, _, x, y in spots:
        z = max(rim, pile) + RELEASE_CLEARANCE_M + bottom_below_frame
        poses.append(((x, y, z), obj_quat))
    return poses[: ap.ctx.settings.max_candidates]


def pile_height(
    ap: ActionPlanner, obj: str, xy: tuple[float, float], half: tuple[float, float], rim: float, floor: float
) -> float:
    """Highest point of what lies in the bin under a footprint centred at ``xy`` [m] (the floor if empty)."""
    w = ap.world
    held = w.body_id(obj)
    starts, ends = [], []
    for u in (-0.9, -0.45, 0.0, 0.45, 0.9):
        for v in (-0.9, -0.45, 0.0, 0.45, 0.9):
            px, py = xy[0] + u * half[0], xy[1] + v * half[1]
            starts.append((px, py, rim + 0.3))
            ends.append((px, py, floor))
    top = floor
    for hit in pybullet.rayTestBatch(starts, ends, physicsClientId=w.client):
        if hit[0] not in (-1, held) and w.name_of(hit[0]) in w.movable:
            top = max(top, float(hit[3][2]))
    return top


def drop_into(ap: ActionPlanner, obj: str, bin_name: str, pos: Vec3, quat: Quat, bottom_below_frame: float) -> None:
    """Estimate where the released object comes to rest (synced from physics after execution)."""
    spec = next(b for b in ap.scenario.bins if b.name == bin_name)
    floor = spec.pose.position_m[2] + spec.wall_thickness_m
    ap.world.set_object_pose(obj, (pos[0], pos[1], floor + bottom_below_frame + 0.001), quat)
