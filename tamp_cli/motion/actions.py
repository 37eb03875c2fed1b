"""Symbolic actions turned into motion segments: pick, place, wipe, and the final return home.

* ``pick(o)``: free move above a grasp, straight approach down, close, straight lift.
* ``place(o, b)``: free transfer to above the bin, open (the object drops in), straight retreat up.
* ``wipe(t, s)``: pick the sponge, free move above the wipe area, lower into contact, boustrophedon strokes
  in contact, lift, carry the sponge back, put it down, retreat.

Several grasps (and release points) are tried before an action is declared infeasible. Every piece is
collision-checked in the planning world, and every path is re-checked independently.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.geometry import Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, motion_failure_from
from tamp_cli.motion.grasps import Grasp, compose, grasp_candidates, inverse, relative_transform
from tamp_cli.motion.placement import drop_into, release_poses
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.model import Scenario, shape_size
from tamp_cli.world.acm import Scope, gripper_touch, held_touch
from tamp_cli.world.ik import IKStatus

FloatArray = NDArray[np.float64]

APPROACH_HEIGHT_M = 0.10
LIFT_HEIGHT_M = 0.15
OPEN_M = 0.04
#: Distance from the shoulder (joint 2) to the grasp point that the Panda can reach [m] (datasheet 0.855).
PANDA_REACH_M = 0.855


@dataclass
class ActionMotion:
    """Segments for one task-plan step, or why there are none."""

    segments: list[Segment] = field(default_factory=list)
    failure: MotionFailure | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None


class ActionPlanner:
    """Builds the motion of each action in the planning world, which it updates as it goes."""

    def __init__(self, ctx: MotionContext, scenario: Scenario) -> None:
        self.ctx = ctx
        self.world = ctx.world
        self.scenario = scenario
        self.sizes: dict[str, tuple[float, float, float]] = {o.name: shape_size(o.shape) for o in scenario.objects}
        self.kinds: dict[str, str] = {o.name: o.shape.kind for o in scenario.objects}
        #: Releases per object that did not end in the bin (set by the run loop), to vary the next one.
        self.missed_releases: dict[str, int] = {}
        #: Injected faults: the next release of these objects is displaced by the offset [m] (used once).
        self.release_offsets: dict[str, Vec3] = {}
        sponge = scenario.tools.sponge
        self.sizes[sponge.name] = sponge.size_m
        self.kinds[sponge.name] = "box"

    # ------------------------------------------------------------------------------------- pick
    def pick(self, index: int, action: str, obj: str) -> ActionMotion:
        """Grasp ``obj`` from where it rests and lift it; the planning world then holds it."""
        w, ctx = self.world, self.ctx
        body = w.body_id(obj)
        lo, _hi = pybullet.getAABB(body, physicsClientId=w.client)
        support = self._support_below(obj)
        on_top = self._resting_on(obj)
        if on_top:
            names = ", ".join(on_top)
            return ActionMotion(
                failure=MotionFailure(
                    FailureKind.BLOCKED, f"{action}: {names} rest{'s' if len(on_top) == 1 else ''} on {obj!r}", on_top
                )
            )
        lane_hits: Counter[int] = Counter()
        grasps = grasp_candidates(w.client, body, self.sizes[obj], self.kinds[obj], lo[2], lane_hits)
        if not grasps:
            in_the_way = [w.name_of(b) for b, _ in lane_hits.most_common() if w.name_of(b) in w.movable]
            why = (
                f"the fingers' way down is blocked by {', '.join(in_the_way)}"
                if in_the_way
                else ("rays found nothing to hold between the fingers, or the finger lanes are blocked")
            )
            return ActionMotion(
                failure=MotionFailure(
                    FailureKind.BLOCKED if in_the_way else FailureKind.NO_CANDIDATE,
                    f"{action}: no grasp fits {obj!r}: {why}",
                    in_the_way,
                )
            )
        q0 = w.joints()
        rest_pose = w.object_pose(obj)
        tried: Counter[str] = Counter()
        blockers: Counter[str] = Counter()

        def undo() -> None:
            w.detach()
            w.set_joints(q0)
            w.set_object_pose(obj, *rest_pose)

        # Solve every candidate's grasp IK first and try the ones furthest from the joint limits first:
        # a wrist at its limit cannot follow the straight lines that come next (approach, lift, strokes).
        grip = gripper_touch(obj, f"{action}/approach, grasp", f"the fingers close around {obj}", Scope.PRIMITIVE)
        solved: list[tuple[float, Grasp, FloatArray]] = []
        for grasp in grasps[: ctx.settings.max_candidates]:
            with ctx.allowing(grip):
                ik = ctx.ik(grasp.position_m, grasp.quat_xyzw, q0)
            if ik.status is not IKStatus.OK or ik.q is None:
                tried[f"grasp IK {ik.status.value}"] += 1
                self._count_blocker(blockers, ik.colliding_pair, obj)
                continue
            solved.append((-self._limit_margin(ik.q), grasp, ik.q))
        solved.sort(key=lambda item: item[0])
        for _, grasp, q_ik in solved:
            above = (grasp.position_m[0], grasp.position_m[1], grasp.position_m[2] + APPROACH_HEIGHT_M)
            pre = ctx.ik(above, grasp.quat_xyzw, q_ik)
            if pre.status is not IKStatus.OK or pre.q is None:
                tried[f"pre-grasp IK {pre.status.value}"] += 1
                self._count_blocker(blockers, pre.colliding_pair, obj)
                continue
            with ctx.allowing(grip):
                approach = ctx.line(index, "approach", pre.q, [above, grasp.position_m], grasp.quat_xyzw)
            if not approach.ok or approach.path is None:
                tried["approach line"] += 1
                continue
            q_grasp = approach.path[-1]
            w.set_joints(q_grasp)
            w.attach(obj)
            lifted = (grasp.position_m[0], grasp.position_m[1], grasp.position_m[2] + LIFT_HEIGHT_M)
            leave = held_touch(obj, support, f"{action}/lift", f"{obj} is lifted off {support}")
            with ctx.allowing(leave):
                lift = ctx.line(index, "lift", q_grasp, [grasp.position_m, lifted], grasp.quat_xyzw)
            undo()
            if not lift.ok or lift.path is None:
                tried["lift line"] += 1
                continue
            move = ctx.free(index, "move to pre-grasp", q0, pre.q)
            if not move.ok or move.path is None:
                return ActionMotion(failure=motion_failure_from(move, f"{action}: moving to {obj!r}"))
            w.set_joints(q_grasp)
            w.attach(obj)
            w.set_joints(lift.path[-1])
            return ActionMotion(
                [
                    Segment(index, action, "move to pre-grasp", SegmentKind.FREE, move.path),
                    Segment(index, action, "approach", SegmentKind.CARTESIAN, approach.path, obj, (grip,)),
                    Segment(index, action, "grasp", SegmentKind.CLOSE, q_grasp[None, :], obj, (grip,)),
                    Segment(index, action, "lift", SegmentKind.CARTESIAN, lift.path, obj, (leave,), 0.0),
                ]
            )
        summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common())
        n_tried = min(len(grasps), ctx.settings.max_candidates)
        in_the_way = [b for b, _ in blockers.most_common()]
        if in_the_way:
            message = (
                f"{action}: {obj!r} cannot be grasped: {', '.join(in_the_way)} in the way "
                f"({n_tried} grasps tried: {summary})"
            )
            kind = FailureKind.BLOCKED
        else:
            reach = math.dist(self._shoulder(), grasps[0].position_m)
            message = (
                f"{action}: {obj!r} is unreachable: no collision-free grasp among {n_tried} tried "
                f"({summary}); it is {reach:.2f} m from the shoulder, the Panda reaches about "
                f"{PANDA_REACH_M:.2f} m"
            )
            kind = FailureKind.UNREACHABLE
        return ActionMotion(failure=MotionFailure(kind, message, in_the_way))

    # ------------------------------------------------------------------------------------ place
    def place(self, index: int, action: str, obj: str, bin_name: str) -> ActionMotion:
        """Carry the held ``obj`` above ``bin_name`` and let it drop in."""
        w, ctx = self.world, self.ctx
        if w.attached is None or w.attached.name != obj:
            return ActionMotion(failure=MotionFailure(FailureKind.NO_CANDIDATE, f"{action}: {obj!r} is not held"))
        q0 = w.joints()
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        obj_pos, obj_quat = w.object_pose(obj)
        obj_in_ee = relative_transform(ee_pos, ee_quat, obj_pos, obj_quat)
        body = w.body_id(obj)
        lo, _hi = pybullet.getAABB(body, physicsClientId=w.client)
        bottom_below_frame = obj_pos[2] - lo[2]
        tried: Counter[str] = Counter()
        blockers: Counter[str] = Counter()
        poses = release_poses(self, obj, bin_name, obj_quat, bottom_below_frame)
        offset = self.release_offsets.pop(obj, None)
        if offset is not None:  # an injected fault: the placement goes wrong
            poses = [((p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]), q) for p, q in poses]
        for target_pos, target_quat in poses:
            tcp_pos, tcp_quat = compose(target_pos, target_quat, *inverse(obj_in_ee))
            ik = ctx.ik(tcp_pos, tcp_quat, q0)
            if ik.status is not IKStatus.OK or ik.q is None:
                tried[f"release IK {ik.status.value}"] += 1
                self._count_blocker(blockers, ik.colliding_pair, obj)
                continue
            move = ctx.free(index, "transfer", q0, ik.q)
            if not move.ok or move.path is None:
                if move.status.value in ("timeout", "approximate"):
                    tried["transfer timeout"] += 1
                    continue
                return ActionMotion(failure=motion_failure_from(move, f"{action}: carrying {obj!r}"))
            w.set_joints(ik.q)
            w.detach()
            retreat_to = (tcp_pos[0], tcp_pos[1], tcp_pos[2] + APPROACH_HEIGHT_M)
            let_go = gripper_touch(obj, f"{action}/release, retreat", f"the fingers let go of {obj}", Scope.PRIMITIVE)
            with ctx.allowing(let_go):
                retreat = ctx.line(index, "retreat", ik.q, [tcp_pos, retreat_to], tcp_quat)
            if not retreat.ok or retreat.path is None:
                w.set_joints(q0)
                w.attach(obj)
                tried["retreat line"] += 1
                continue
            drop_into(self, obj, bin_name, target_pos, target_quat, bottom_below_frame)
            w.set_joints(retreat.path[-1])
            return ActionMotion(
                [
                    Segment(index, action, "transfer", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
                    Segment(index, action, "release", SegmentKind.OPEN, ik.q[None, :], obj, (let_go,)),
                    Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, (let_go,)),
                ]
            )
        summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common()) or "no release pose"
        return ActionMotion(
            failure=MotionFailure(
                FailureKind.UNREACHABLE,
                f"{action}: cannot release {obj!r} above {bin_name!r} ({summary})",
                [b for b, _ in blockers.most_common()],
            )
        )

    # ------------------------------------------------------------------------------------- wipe
    def wipe(self, index: int, action: str, table: str, sponge: str) -> ActionMotion:
        """Take the sponge, wipe the wipe area in boustrophedon strokes, put the sponge back."""
        from tamp_cli.motion.wiping import wipe_table

        return wipe_table(self, index, action, table, sponge)

    # ------------------------------------------------------------------------------------- home
    def home(self, index: int) -> ActionMotion:
        """Return to the scenario's home configuration."""
        q0 = self.world.joints()
        goal = np.asarray(self.scenario.robot.home_joints_rad, dtype=float)
        if np.allclose(q0, goal):
            return ActionMotion()
        move = self.ctx.free(index, "return home", q0, goal)
        if not move.ok or move.path is None:
            return ActionMotion(failure=motion_failure_from(move, "returning home"))
        self.world.set_joints(goal)
        return ActionMotion([Segment(index, "home", "return home", SegmentKind.FREE, move.path)])

    # ---------------------------------------------------------------------------------- helpers
    def _limit_margin(self, q: FloatArray) -> float:
        """Smallest distance of any joint to its nearer bound, as a fraction of that joint's range."""
        lo, hi = self.ctx.checker.lower, self.ctx.checker.upper
        return float(np.min(np.minimum(q - lo, hi - q) / (hi - lo)))

    def _shoulder(self) -> Vec3:
        """World position of joint 2 (the shoulder), from which reach is measured [m]."""
        pos, _ = self.world.link_pose(self.world.link_index["panda_link2"])
        return pos

    def _support_below(self, obj: str) -> str:
        w = self.world
        body = w.body_id(obj)
        lo, hi = pybullet.getAABB(body, physicsClientId=w.client)
        cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
        hits = pybullet.rayTestBatch([(cx, cy, lo[2] + 0.002)], [(cx, cy, lo[2] - 0.02)], physicsClientId=w.client)
        hit = hits[0][0]
        if hit in (-1, body):
            return self.scenario.table.name
        return w.name_of(hit)

    def _resting_on(self, obj: str) -> list[str]:
        """Movable bodies whose bottom rests on ``obj``'s top (a mug standing on a tray)."""
        w = self.world
        lo, hi = pybullet.getAABB(w.body_id(obj), physicsClientId=w.client)
        found = []
        for name in sorted(w.movable - {obj}):
            if w.attached is not None and w.attached.name == name:
                continue
            olo, ohi = pybullet.getAABB(w.body_id(name), physicsClientId=w.client)
            overlap = all(olo[i] < hi[i] and lo[i] < ohi[i] for i in range(2))
            if overlap and lo[2] + 0.5 * (hi[2] - lo[2]) < olo[2] <= hi[2] + 0.01:
                found.append(name)
        return found

    def _count_blocker(self, blockers: Counter[str], pair: tuple[str, str] | None, obj: str) -> None:
        if pair is None:
            return
        for name in pair:
            if name in self.world.movable and name != obj:
                blockers[name] += 1


__all__ = ["ActionMotion", "ActionPlanner", "Grasp"]
