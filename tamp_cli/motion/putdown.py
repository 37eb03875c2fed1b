"""Put a held object down on the table at a given pose: carry it above, lower it, open, retreat.

Used to put the sponge back after wiping. A box turned by half a turn covers the same place, so that pose
is offered too: it gives the wrist a second posture to reach the spot with.
"""

from __future__ import annotations

import math
from collections import Counter

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, Stage
from tamp_cli.motion.grasps import compose, inverse, relative_transform, yaw_rotated
from tamp_cli.motion.ompl_query import MotionStatus
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Scope, gripper_touch, held_touch
from tamp_cli.world.ik import IKStatus

#: The object is lowered from this high above its put-down pose [m].
LOWER_FROM_M = 0.10
#: It is let go this far above the table [m] (it drops the rest).
LET_GO_ABOVE_M = 0.003


def put_down(ctx: MotionContext, index: int, action: str, obj: str, table: str, pos: Vec3, quat: Quat) -> ActionMotion:
    """Put the held ``obj`` down with its frame at ``pos``/``quat`` on ``table`` and retreat straight up.

    On success the planning world has ``obj`` there and the arm above it; on failure it is unchanged.
    """
    w = ctx.world
    tried: Counter[str] = Counter()
    with w.preserved() as tx:
        q0 = w.joints()
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        obj_pos, obj_quat = w.object_pose(obj)
        inv = inverse(relative_transform(ee_pos, ee_quat, obj_pos, obj_quat))
        set_down = held_touch(
            obj, table, f"{action}/put {obj} down, release {obj}", f"{obj} is set down on {table}", Scope.PRIMITIVE
        )
        let_go = gripper_touch(obj, f"{action}/release {obj}, retreat", f"the fingers let go of {obj}", Scope.PRIMITIVE)
        for goal_quat in (quat, yaw_rotated(quat, math.pi)):
            w.set_joints(q0)
            down = (pos[0], pos[1], pos[2] + LET_GO_ABOVE_M)
            tcp_down, tcp_quat = compose(down, goal_quat, *inv)
            tcp_up = (tcp_down[0], tcp_down[1], tcp_down[2] + LOWER_FROM_M)
            ik = ctx.ik(tcp_up, tcp_quat, q0)
            if ik.status is not IKStatus.OK or ik.q is None:
                tried[f"IK above the spot {ik.status.value}"] += 1
                continue
            with ctx.allowing(set_down):
                lower = ctx.line(index, f"put {obj} down", ik.q, [tcp_up, tcp_down], tcp_quat)
            if not lower.ok or lower.path is None:
                tried[f"lowering ({lower.reason})"] += 1
                continue
            q_down = lower.path[-1]
            w.set_joints(q_down)
            w.detach()
            with ctx.allowing(let_go):
                retreat = ctx.line(index, "retreat", q_down, [tcp_down, tcp_up], tcp_quat)
            w.attach(obj)
            if not retreat.ok or retreat.path is None:
                tried[f"retreat ({retreat.reason})"] += 1
                continue
            w.set_joints(q0)
            move = ctx.free(index, f"carry {obj} back", q0, ik.q)
            if not move.ok or move.path is None:
                tried[f"carrying {move.status.value}"] += 1
                if move.status in (MotionStatus.TIMEOUT, MotionStatus.APPROXIMATE, MotionStatus.FAILED_CHECK):
                    continue
                break
            w.set_joints(q_down)
            w.detach()
            w.set_object_pose(obj, pos, goal_quat)
            w.set_joints(retreat.path[-1])
            tx.keep()
            return ActionMotion(
                [
                    Segment(index, action, f"carry {obj} back", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
                    Segment(index, action, f"put {obj} down", SegmentKind.CARTESIAN, lower.path, obj, (set_down,), 0.0),
                    Segment(
                        index, action, f"release {obj}", SegmentKind.OPEN, q_down[None, :], obj, (set_down, let_go)
                    ),
                    Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, (let_go,)),
                ]
            )
    summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common())
    return ActionMotion(
        failure=MotionFailure(
            FailureKind.UNREACHABLE, f"{action}: cannot put {obj!r} back where it was ({summary})", [], Stage.PUT_BACK
        )
    )
