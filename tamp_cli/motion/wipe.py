"""The wipe primitive: take the sponge, wipe the wipe area in boustrophedon strokes, put the sponge back.

The strokes are what can fail: a long straight line at a fixed orientation, pressed onto the table, that
the wrist must follow without reaching a joint limit. So the search is over the sponge grasp (each gives a
different hand yaw), the stroke pattern (strokes along x or y, starting from any of the four corners) and
the posture the strokes start from (the canonical home posture turned towards the area first, then one
seeded from where the arm is): the pick's look-ahead tries the patterns for each grasp, and the first grasp
whose strokes can be followed is taken. Lanes are laid out for the sponge's actual yaw
(:mod:`.coverage_path`), so a turned sponge covers the area fully.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, Stage, motion_failure_from
from tamp_cli.motion.coverage_path import StrokePattern, stroke_pattern
from tamp_cli.motion.grasps import Grasp, compose, inverse, relative_transform, yaw_of, yaw_rotated
from tamp_cli.motion.pick import PickPrimitive
from tamp_cli.motion.putdown import put_down
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.scene import SceneInfo
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Allowance, Scope, gripper_touch, held_touch
from tamp_cli.world.ik import IKStatus

FloatArray = NDArray[np.float64]

#: The sponge is pressed this far into the table while wiping [m], so physics registers contact.
WIPE_PRESS_M = 0.001
#: Height above the table from which the sponge is lowered and to which it is raised [m].
WIPE_HOVER_M = 0.05
#: The area is enlarged by this much on every side, where the table allows [m]: the real grasp may hold
#: the sponge a few millimetres off its planned place, and the edge cells must still be covered.
WIPE_MARGIN_M = 0.01
#: Stroke patterns whose lines are followed per wipe, over all grasps, before the wipe gives up.
MAX_STROKE_ATTEMPTS = 16
#: Turns of the held sponge about the vertical while wiping [rad], tried in this order.
TOOL_TURNS_RAD = (0.0, math.pi / 2, -math.pi / 2, math.pi)


@dataclass(frozen=True)
class StrokePlan:
    """Lines found for one sponge grasp: hover configuration and the three contact lines [rad]."""

    pattern: StrokePattern
    hover_q: FloatArray
    lower: FloatArray
    strokes: FloatArray
    raise_: FloatArray


class WipePrimitive:
    """Plans wipes in the planning world (see the module docstring)."""

    def __init__(self, ctx: MotionContext, scene: SceneInfo, pick: PickPrimitive) -> None:
        self.ctx = ctx
        self.scene = scene
        self.pick = pick

    def plan(self, index: int, action: str, table: str, sponge: str) -> ActionMotion:
        """Take the sponge, wipe, put it back; on failure the planning world is unchanged."""
        w, ctx = self.ctx.world, self.ctx
        with w.preserved() as tx:
            home_pos, home_quat = w.object_pose(sponge)
            press = held_touch(
                sponge,
                table,
                f"{action}/lower sponge, wipe strokes, raise sponge",
                f"{sponge} is pressed onto {table} to wipe it",
                Scope.PRIMITIVE,
            )
            found: dict[str, StrokePlan] = {}
            budget = [MAX_STROKE_ATTEMPTS]

            def strokes_ok(grasp: Grasp, q_lift: FloatArray) -> str | None:
                plan, why = self._find_strokes(index, action, sponge, press, q_lift, budget)
                if plan is None:
                    return why
                found[grasp.label] = plan
                return None

            taken = self.pick.plan(index, action, sponge, then=strokes_ok, then_stage=Stage.WIPE)
            if not taken.motion.ok or taken.grasp is None:
                return taken.motion
            plan = found[taken.grasp.label]
            segments = [_renamed(s, f"take sponge: {s.label}") for s in taken.motion.segments]
            q_lift = w.joints()
            move = ctx.free(index, "move sponge to the table", q_lift, plan.hover_q)
            if not move.ok or move.path is None:
                failure = motion_failure_from(move, f"{action}: moving the sponge")
                failure.stage = Stage.WIPE
                return ActionMotion(failure=failure)
            contact = (press,)
            segments += [
                Segment(
                    index, action, "move sponge to the table", SegmentKind.FREE, move.path, sponge, finger_opening_m=0.0
                ),
                Segment(index, action, "lower sponge", SegmentKind.CARTESIAN, plan.lower, sponge, contact, 0.0),
                Segment(index, action, "wipe strokes", SegmentKind.WIPE, plan.strokes, sponge, contact, 0.0),
                Segment(index, action, "raise sponge", SegmentKind.CARTESIAN, plan.raise_, sponge, contact, 0.0),
            ]
            w.set_joints(plan.raise_[-1])
            back = self._put_back(index, action, sponge, table, taken.motion.segments)
            if not back.ok:
                back = put_down(ctx, index, action, sponge, table, home_pos, home_quat)
            if not back.ok:
                return back
            tx.keep()
            return ActionMotion(segments + back.segments)

    def _put_back(self, index: int, action: str, sponge: str, table: str, taken: list[Segment]) -> ActionMotion:
        """Put the sponge back the way it was taken: a free move to where the lift ended, the lift reversed,
        open, the approach reversed. Those lines were planned for this grasp and this place, and nothing
        but the sponge has moved since."""
        w, ctx = self.ctx.world, self.ctx
        lift = next((s for s in taken if s.label == "lift"), None)
        approach = next((s for s in taken if s.label == "approach"), None)
        if lift is None or approach is None:
            return ActionMotion(
                failure=MotionFailure(FailureKind.NO_CANDIDATE, f"{action}: no pick to reverse", [], Stage.PUT_BACK)
            )
        q0 = w.joints()
        move = ctx.free(index, f"carry {sponge} back", q0, lift.end)
        if not move.ok or move.path is None:
            failure = motion_failure_from(move, f"{action}: carrying {sponge!r} back")
            failure.stage = Stage.PUT_BACK
            return ActionMotion(failure=failure)
        set_down = held_touch(
            sponge, table, f"{action}/put {sponge} down, release {sponge}", f"{sponge} is set down on {table}"
        )
        let_go = gripper_touch(sponge, f"{action}/release {sponge}, retreat", f"the fingers let go of {sponge}")
        lowering, retreat = lift.path[::-1].copy(), approach.path[::-1].copy()
        q_down = lift.start
        w.set_joints(lift.end)
        with ctx.allowing(set_down):
            ok, why = ctx.recheck(lowering)  # the reversed lines are verified like any other path
        w.set_joints(q_down)
        w.detach()
        if ok:
            with ctx.allowing(let_go):
                ok, why = ctx.recheck(retreat)
        if not ok:
            message = f"{action}: the pick reversed fails the independent check ({why})"
            return ActionMotion(failure=MotionFailure(FailureKind.FAILED_CHECK, message, [], Stage.PUT_BACK))
        w.set_joints(approach.start)
        carry = Segment(
            index, action, f"carry {sponge} back", SegmentKind.FREE, move.path, sponge, finger_opening_m=0.0
        )
        put = Segment(index, action, f"put {sponge} down", SegmentKind.CARTESIAN, lowering, sponge, (set_down,), 0.0)
        release = Segment(
            index, action, f"release {sponge}", SegmentKind.OPEN, q_down[None, :], sponge, (set_down, let_go)
        )
        leave = Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat, sponge, (let_go,))
        return ActionMotion([carry, put, release, leave])

    # ---------------------------------------------------------------------------------- strokes
    def _patterns(self, sponge: str) -> list[tuple[float, StrokePattern]]:
        """Every (turn, stroke pattern) for the sponge as it is held now, turned about the vertical by
        ``turn`` [rad] while wiping (the hand's long side then lies elsewhere): no turn first, nearest start
        corner first."""
        w = self.ctx.world
        _, sp_quat = w.object_pose(sponge)
        size = self.scene.sizes[sponge]
        half = (size[0] / 2, size[1] / 2)
        center, extent = self._area()
        tool, _ = w.link_pose(w.ee_link)
        ranked: list[tuple[float, float, StrokePattern]] = []
        for t_rank, turn in enumerate(TOOL_TURNS_RAD):
            yaw = yaw_of(sp_quat) + turn
            room = self._room(center, extent, half, yaw)
            margin = (min(WIPE_MARGIN_M, room[0]), min(WIPE_MARGIN_M, room[1]))
            grown = (extent[0] + 2 * margin[0], extent[1] + 2 * margin[1])
            room_after = (room[0] - margin[0], room[1] - margin[1])
            patterns = [
                stroke_pattern(center, grown, half, yaw, room_after, along=along, start=(sx, sy))
                for along in ("y", "x")
                for sx in (-1, 1)
                for sy in (-1, 1)
            ]
            patterns.sort(key=lambda p: math.dist(p.points[0], tool[:2]))
            ranked += [(p_rank + 2 * t_rank, turn, p) for p_rank, p in enumerate(patterns)]
        ranked.sort(key=lambda item: item[0])
        return [(turn, p) for _, turn, p in ranked]

    def _find_strokes(
        self,
        index: int,
        action: str,
        sponge: str,
        press: Allowance,
        q_lift: FloatArray,
        budget: list[int],
    ) -> tuple[StrokePlan | None, str]:
        """The first pattern whose hover, lowering, strokes and raising can all be followed from the
        planning world as it is (holding the sponge at ``q_lift``), or None and why not."""
        w, ctx = self.ctx.world, self.ctx
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        sp_pos, sp_quat = w.object_pose(sponge)
        sponge_in_ee = relative_transform(ee_pos, ee_quat, sp_pos, sp_quat)
        bottom = sp_pos[2] - pybullet.getAABB(w.body_id(sponge), physicsClientId=w.client)[0][2]
        contact_z = self.scene.top_z - WIPE_PRESS_M + bottom
        tried: Counter[str] = Counter()

        def tcp(xy: tuple[float, float], z: float, quat: Quat) -> tuple[Vec3, Quat]:
            return compose((xy[0], xy[1], z), quat, *inverse(sponge_in_ee))

        for turn, pattern in self._patterns(sponge):
            if budget[0] <= 0:
                break
            quat = yaw_rotated(sp_quat, turn)
            corners = pattern.points
            hover_pos, tool_quat = tcp(corners[0], contact_z + WIPE_HOVER_M, quat)
            ik = ctx.ik(hover_pos, tool_quat, q_lift, aimed_first=True)
            if ik.status is not IKStatus.OK or ik.q is None:
                tried[f"IK above the wipe area {ik.status.value}"] += 1
                continue
            budget[0] -= 1
            down_pos, _ = tcp(corners[0], contact_z, quat)
            with ctx.allowing(press):
                lower = ctx.line(index, "lower sponge", ik.q, [hover_pos, down_pos], tool_quat)
                if not lower.ok or lower.path is None:
                    tried[f"lowering the sponge ({_short(lower.reason)})"] += 1
                    continue
                points = [tcp(p, contact_z, quat)[0] for p in corners]
                strokes = ctx.line(index, "wipe strokes", lower.path[-1], points, tool_quat)
                if not strokes.ok or strokes.path is None:
                    tried[f"wipe strokes ({_short(strokes.reason)})"] += 1
                    continue
                end_pos, _ = tcp(corners[-1], contact_z, quat)
                up_pos, _ = tcp(corners[-1], contact_z + WIPE_HOVER_M, quat)
                raise_ = ctx.line(index, "raise sponge", strokes.path[-1], [end_pos, up_pos], tool_quat)
                if not raise_.ok or raise_.path is None:
                    tried[f"raising the sponge ({_short(raise_.reason)})"] += 1
                    continue
            return StrokePlan(pattern, ik.q, lower.path, strokes.path, raise_.path), ""
        return None, "wipe: " + (", ".join(f"{n}x {why}" for why, n in tried.most_common()) or "no stroke pattern")

    # ------------------------------------------------------------------------------------- area
    def _area(self) -> tuple[tuple[float, float], tuple[float, float]]:
        t = self.scene.table
        if t.wipe_area is not None:
            return t.wipe_area.center_xy_m, t.wipe_area.size_xy_m
        return (t.pose.position_m[0], t.pose.position_m[1]), (t.size_m[0], t.size_m[1])

    def _room(
        self, center: tuple[float, float], extent: tuple[float, float], half: tuple[float, float], yaw: float
    ) -> tuple[float, float]:
        """How far the sponge's centre may go beyond the area's x and y edges and keep the sponge on the
        table top [m] (the smaller side each)."""
        t = self.scene.table
        c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
        proj = (c * half[0] + s * half[1], s * half[0] + c * half[1])
        tx, ty = t.pose.position_m[0], t.pose.position_m[1]
        room_x = t.size_m[0] / 2 - abs(center[0] - tx) - extent[0] / 2 - proj[0]
        room_y = t.size_m[1] / 2 - abs(center[1] - ty) - extent[1] / 2 - proj[1]
        return max(0.0, room_x), max(0.0, room_y)


def _short(reason: str) -> str:
    """``IK joint_limits at waypoint 20 (...)`` -> ``IK joint_limits``: the kind of failure, for counting."""
    return " ".join(reason.split(" at ")[0].split()[:3])


def _renamed(seg: Segment, label: str) -> Segment:
    from dataclasses import replace

    return replace(seg, label=label)


__all__ = ["StrokePlan", "WipePrimitive"]
