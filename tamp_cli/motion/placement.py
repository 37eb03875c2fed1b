"""Where a held object is released above a bin: spots over the bin's floor, turned to fit, lowest pile first.

Candidate spots form a 3 x 3 grid over the part of the bin's floor the object fits on. For each, rays
sample what already lies in the bin under the object's footprint; the object is dropped where the pile is
lowest (corners before the centre on a tie, to leave room for the next ones), from just above the rim or
the pile, whichever is higher. Each spot is offered with the object turned about the vertical: as it is
held, and by the turn that lines its sides up with the bin's walls (and that turn plus a quarter or half
turn), least rotation first. The turns give the wrist other postures to reach a spot with, and let a long
object fit a bin it only fits lengthwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pybullet

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.grasps import yaw_of, yaw_rotated
from tamp_cli.motion.rays import cast
from tamp_cli.scenario.model import BinSpec
from tamp_cli.world.world import World

#: The released object's bottom is this far above the bin's rim (or the pile in it) [m].
RELEASE_CLEARANCE_M = 0.03
#: Room kept between the object's footprint and the bin's inner walls at a spot [m].
WALL_ROOM_M = 0.01


@dataclass(frozen=True)
class ReleaseTarget:
    """A pose of the held object's frame to release it from, and a label (``spot 2, turned 90 deg``)."""

    position_m: Vec3
    quat_xyzw: Quat
    label: str


def release_targets(
    world: World,
    spec: BinSpec,
    obj: str,
    size_m: tuple[float, float, float],
    bottom_below_frame: float,
    *,
    shift: int = 0,
    limit: int = 16,
) -> list[ReleaseTarget]:
    """Release poses of the held ``obj`` (its box ``size_m``) above ``spec``, best first.

    ``bottom_below_frame`` is how far the object's bottom lies below its frame [m]. ``shift`` starts from a
    later spot (after releases that missed the bin). At most ``limit`` targets.
    """
    _, obj_quat = world.object_pose(obj)
    psi = yaw_of(obj_quat)
    bin_yaw = yaw_of(spec.pose.quat_xyzw)
    bx, by, bz = spec.pose.position_m
    c, s = math.cos(bin_yaw), math.sin(bin_yaw)
    rim = bz + spec.size_m[2]
    floor = bz + spec.wall_thickness_m
    inner = (spec.size_m[0] / 2 - spec.wall_thickness_m, spec.size_m[1] / 2 - spec.wall_thickness_m)
    aligned = math.remainder(bin_yaw - psi, math.pi / 2)
    turns: list[float] = []
    for turn in (0.0, aligned, aligned + math.pi / 2, aligned - math.pi / 2, aligned + math.pi):
        turn = math.remainder(turn, 2 * math.pi)
        if all(abs(math.remainder(turn - t, 2 * math.pi)) > 1e-3 for t in turns):
            turns.append(turn)
    turns.sort(key=abs)
    ranked: list[tuple[int, ReleaseTarget]] = []
    for t_rank, turn in enumerate(turns):
        rel = psi + turn - bin_yaw  # the object's yaw in the bin's frame
        ca, sa = abs(math.cos(rel)), abs(math.sin(rel))
        half = (0.5 * (ca * size_m[0] + sa * size_m[1]), 0.5 * (sa * size_m[0] + ca * size_m[1]))
        slack = (inner[0] - half[0] - WALL_ROOM_M, inner[1] - half[1] - WALL_ROOM_M)
        if min(slack) < -WALL_ROOM_M:
            continue  # does not fit the bin turned this way
        slack = (max(0.0, slack[0]), max(0.0, slack[1]))
        world_half = _world_half(size_m, psi + turn)
        spots: list[tuple[float, float, float, float]] = []
        for fx in (-1.0, 0.0, 1.0):
            for fy in (-1.0, 0.0, 1.0):
                lx, ly = fx * slack[0], fy * slack[1]
                x, y = bx + c * lx - s * ly, by + s * lx + c * ly
                pile = pile_height(world, obj, (x, y), world_half, rim, floor)
                spots.append((round(pile, 2), -math.hypot(lx, ly), x, y))
        spots.sort()
        k = shift % len(spots)
        spots = spots[k:] + spots[:k]
        quat = yaw_rotated(obj_quat, turn)
        for s_rank, (pile, _, x, y) in enumerate(spots):
            z = max(rim, pile) + RELEASE_CLEARANCE_M + bottom_below_frame
            label = f"spot {s_rank + 1}" + (f", turned {math.degrees(turn):.0f} deg" if abs(turn) > 1e-3 else "")
            ranked.append((s_rank + 2 * t_rank, ReleaseTarget((x, y, z), quat, label)))
    ranked.sort(key=lambda item: item[0])
    return [t for _, t in ranked[:limit]]


def offset_targets(targets: list[ReleaseTarget], offset_m: Vec3) -> list[ReleaseTarget]:
    """The same targets displaced by ``offset_m`` (an injected fault: the release goes wrong)."""
    return [
        ReleaseTarget(
            (t.position_m[0] + offset_m[0], t.position_m[1] + offset_m[1], t.position_m[2] + offset_m[2]),
            t.quat_xyzw,
            f"{t.label}, displaced by the fault",
        )
        for t in targets
    ]


def _world_half(size_m: tuple[float, float, float], yaw: float) -> tuple[float, float]:
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    return 0.5 * (c * size_m[0] + s * size_m[1]), 0.5 * (s * size_m[0] + c * size_m[1])


def pile_height(
    world: World, obj: str, xy: tuple[float, float], half: tuple[float, float], rim: float, floor: float
) -> float:
    """Highest point of what lies in the bin under a footprint centred at ``xy`` [m] (the floor if empty).

    The rays see through the robot and the held object.
    """
    ignore = {world.robot, world.body_id(obj)}
    starts, ends = [], []
    for u in (-0.9, -0.45, 0.0, 0.45, 0.9):
        for v in (-0.9, -0.45, 0.0, 0.45, 0.9):
            px, py = xy[0] + u * half[0], xy[1] + v * half[1]
            starts.append((px, py, rim + 0.3))
            ends.append((px, py, floor))
    top = floor
    for hit in cast(world.client, starts, ends, ignore):
        if hit.body != -1 and world.name_of(hit.body) in world.movable:
            top = max(top, hit.point[2])
    return top


def drop_into(world: World, spec: BinSpec, obj: str, target: ReleaseTarget, bottom_below_frame: float) -> None:
    """Estimate where the released object comes to rest (synced from physics after execution)."""
    floor = spec.pose.position_m[2] + spec.wall_thickness_m
    pos = target.position_m
    world.set_object_pose(obj, (pos[0], pos[1], floor + bottom_below_frame + 0.001), target.quat_xyzw)


def bottom_below_frame_m(world: World, obj: str) -> float:
    """How far ``obj``'s lowest point lies below its frame [m] (its bounding box's bottom)."""
    pos, _ = world.object_pose(obj)
    lo, _hi = pybullet.getAABB(world.body_id(obj), physicsClientId=world.client)
    return float(pos[2] - lo[2])
