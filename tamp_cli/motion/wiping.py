"""The wipe action: take the sponge, wipe the wipe area in boustrophedon strokes, put the sponge back."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pybullet

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.context import FailureKind, MotionFailure, motion_failure_from
from tamp_cli.motion.coverage_path import boustrophedon
from tamp_cli.motion.grasps import compose, inverse, relative_transform, yaw_of
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Scope, gripper_touch, held_touch
from tamp_cli.world.ik import IKStatus

if TYPE_CHECKING:
    from tamp_cli.motion.actions import ActionMotion, ActionPlanner

#: Height above the put-down pose from which the sponge is lowered [m] (as for a grasp approach).
APPROACH_HEIGHT_M = 0.10

#: The sponge is pressed this far into the table while wiping [m], so physics registers contact.
WIPE_PRESS_M = 0.001
#: Height above the table from which the sponge is lowered and to which it is raised [m].
WIPE_HOVER_M = 0.05
#: The strokes overshoot the wipe area by this much on every side, where the table allows [m].
WIPE_MARGIN_M = 0.01


def wipe_table(ap: ActionPlanner, index: int, action: str, table: str, sponge: str) -> ActionMotion:
    """Take the sponge, wipe the wipe area in boustrophedon strokes, put the sponge back."""
    w, ctx = ap.world, ap.ctx
    home_pos, home_quat = w.object_pose(sponge)
    taken = ap.pick(index, action, sponge)
    if not taken.ok:
        return taken
    segments = [
        Segment(
            s.action_index,
            s.action,
            f"take sponge: {s.label}",
            s.kind,
            s.path,
            s.obj,
            s.allowances,
            s.finger_opening_m,
        )
        for s in taken.segments
    ]
    q_lift = w.joints()
    ee_pos, ee_quat = w.link_pose(w.ee_link)
    sp_pos, sp_quat = w.object_pose(sponge)
    sponge_in_ee = relative_transform(ee_pos, ee_quat, sp_pos, sp_quat)
    size = ap.sizes[sponge]
    top_z = ap.scenario.table.pose.position_m[2]
    area = ap.scenario.table.wipe_area
    center = area.center_xy_m if area else ap.scenario.table.pose.position_m[:2]
    extent = area.size_xy_m if area else ap.scenario.table.size_m[:2]
    yaw = yaw_of(sp_quat)
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    footprint = (c * size[0] + s * size[1], s * size[0] + c * size[1])
    # Overshoot the area's edges a little: the sponge may sit a few millimetres off its planned place in
    # the real grasp, and the edge cells must still be covered. The overshoot stays on the table top.
    margin = min(WIPE_MARGIN_M, *room_around(ap, center, extent))
    corners = boustrophedon((center[0], center[1]), (extent[0] + 2 * margin, extent[1] + 2 * margin), footprint)
    frame_above_bottom = sp_pos[2] - pybullet.getAABB(w.body_id(sponge), physicsClientId=w.client)[0][2]
    contact_z = top_z - WIPE_PRESS_M + frame_above_bottom

    def tcp(xy: tuple[float, float], z: float) -> tuple[Vec3, Quat]:
        return compose((xy[0], xy[1], z), sp_quat, *inverse(sponge_in_ee))

    hover_pos, tool_quat = tcp(corners[0], contact_z + WIPE_HOVER_M)
    ik = ctx.ik(hover_pos, tool_quat, q_lift)
    if ik.status is not IKStatus.OK or ik.q is None:
        return _motion(
            failure=MotionFailure(
                FailureKind.UNREACHABLE,
                f"{action}: cannot reach above the wipe area with the sponge (IK {ik.status.value})",
            )
        )
    move = ctx.free(index, "move sponge to the table", q_lift, ik.q)
    if not move.ok or move.path is None:
        return _motion(failure=motion_failure_from(move, f"{action}: moving the sponge"))
    w.set_joints(ik.q)
    down_pos, _ = tcp(corners[0], contact_z)
    press = held_touch(
        sponge,
        table,
        f"{action}/lower sponge, wipe strokes, raise sponge",
        f"{sponge} is pressed onto {table} to wipe it",
        Scope.PRIMITIVE,
    )
    with ctx.allowing(press):
        lower = ctx.line(index, "lower sponge", ik.q, [hover_pos, down_pos], tool_quat)
        if not lower.ok or lower.path is None:
            return _motion(
                failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: lowering the sponge failed ({lower.reason})")
            )
        strokes = ctx.line(index, "wipe strokes", lower.path[-1], [tcp(p, contact_z)[0] for p in corners], tool_quat)
        if not strokes.ok or strokes.path is None:
            return _motion(
                failure=MotionFailure(
                    FailureKind.UNREACHABLE, f"{action}: the wipe strokes cannot be followed ({strokes.reason})"
                )
            )
        end_pos, _ = tcp(corners[-1], contact_z)
        up_pos, _ = tcp(corners[-1], contact_z + WIPE_HOVER_M)
        raise_ = ctx.line(index, "raise sponge", strokes.path[-1], [end_pos, up_pos], tool_quat)
    if not raise_.ok or raise_.path is None:
        return _motion(
            failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: raising the sponge failed ({raise_.reason})")
        )
    contact = (press,)
    segments += [
        Segment(index, action, "move sponge to the table", SegmentKind.FREE, move.path, sponge, finger_opening_m=0.0),
        Segment(index, action, "lower sponge", SegmentKind.CARTESIAN, lower.path, sponge, contact, 0.0),
        Segment(index, action, "wipe strokes", SegmentKind.WIPE, strokes.path, sponge, contact, 0.0),
        Segment(index, action, "raise sponge", SegmentKind.CARTESIAN, raise_.path, sponge, contact, 0.0),
    ]
    w.set_joints(raise_.path[-1])
    back = place_on_table(ap, index, action, sponge, home_pos, home_quat)
    if not back.ok:
        return back
    return _motion(segments + back.segments)


def place_on_table(ap: ActionPlanner, index: int, action: str, obj: str, pos: Vec3, quat: Quat) -> ActionMotion:
    """Put the held ``obj`` down at ``pos``/``quat`` (its frame) on the table, then retreat."""
    w, ctx = ap.world, ap.ctx
    q0 = w.joints()
    ee_pos, ee_quat = w.link_pose(w.ee_link)
    obj_pos, obj_quat = w.object_pose(obj)
    inv = inverse(relative_transform(ee_pos, ee_quat, obj_pos, obj_quat))
    down = (pos[0], pos[1], pos[2] + 0.003)
    tcp_down, tcp_quat = compose(down, quat, *inv)
    tcp_up = (tcp_down[0], tcp_down[1], tcp_down[2] + APPROACH_HEIGHT_M)
    ik = ctx.ik(tcp_up, tcp_quat, q0)
    if ik.status is not IKStatus.OK or ik.q is None:
        return _motion(
            failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: cannot reach above where {obj!r} goes back")
        )
    move = ctx.free(index, f"carry {obj} back", q0, ik.q)
    if not move.ok or move.path is None:
        return _motion(failure=motion_failure_from(move, f"{action}: carrying {obj!r} back"))
    w.set_joints(ik.q)
    table = ap.scenario.table.name
    set_down = held_touch(
        obj, table, f"{action}/put {obj} down, release {obj}", f"{obj} is set down on {table}", Scope.PRIMITIVE
    )
    with ctx.allowing(set_down):
        lower = ctx.line(index, f"put {obj} down", ik.q, [tcp_up, tcp_down], tcp_quat)
    if not lower.ok or lower.path is None:
        return _motion(
            failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: putting {obj!r} down failed ({lower.reason})")
        )
    q_down = lower.path[-1]
    w.set_joints(q_down)
    w.detach()
    let_go = gripper_touch(obj, f"{action}/release {obj}, retreat", f"the fingers let go of {obj}", Scope.PRIMITIVE)
    with ctx.allowing(let_go):
        retreat = ctx.line(index, "retreat", q_down, [tcp_down, tcp_up], tcp_quat)
    if not retreat.ok or retreat.path is None:
        return _motion(
            failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: retreat from {obj!r} failed ({retreat.reason})")
        )
    w.set_joints(retreat.path[-1])
    return _motion(
        [
            Segment(index, action, f"carry {obj} back", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
            Segment(
                index,
                action,
                f"put {obj} down",
                SegmentKind.CARTESIAN,
                lower.path,
                obj,
                (set_down,),
                0.0,
            ),
            Segment(index, action, f"release {obj}", SegmentKind.OPEN, q_down[None, :], obj, (set_down, let_go)),
            Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, (let_go,)),
        ]
    )


def room_around(ap: ActionPlanner, center: tuple[float, float], extent: tuple[float, float]) -> tuple[float, float]:
    """Free table top beyond the wipe area's x and y edges [m] (the smaller side each)."""
    t = ap.scenario.table
    tx, ty = t.pose.position_m[0], t.pose.position_m[1]
    room_x = t.size_m[0] / 2 - abs(center[0] - tx) - extent[0] / 2
    room_y = t.size_m[1] / 2 - abs(center[1] - ty) - extent[1] / 2
    return max(0.0, room_x), max(0.0, room_y)


def _motion(segments: list[Segment] | None = None, failure: MotionFailure | None = None) -> ActionMotion:
    from tamp_cli.motion.actions import ActionMotion

    return ActionMotion(segments or [], failure)
