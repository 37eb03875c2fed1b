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

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, motion_failure_from
from tamp_cli.motion.coverage_path import boustrophedon
from tamp_cli.motion.grasps import Grasp, compose, grasp_candidates, relative_transform
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.model import Scenario, shape_size
from tamp_cli.world.ik import IKStatus

FloatArray = NDArray[np.float64]

APPROACH_HEIGHT_M = 0.10
LIFT_HEIGHT_M = 0.15
#: The released object's bottom is this far above the bin's rim [m].
RELEASE_CLEARANCE_M = 0.03
#: The sponge is pressed this far into the table while wiping [m], so physics registers contact.
WIPE_PRESS_M = 0.001
WIPE_HOVER_M = 0.05
#: The strokes overshoot the wipe area by this much on every side, where the table allows [m].
WIPE_MARGIN_M = 0.01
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
            why = f"the fingers' way down is blocked by {', '.join(in_the_way)}" if in_the_way else (
                "rays found nothing to hold between the fingers, or the finger lanes are blocked"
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
        solved: list[tuple[float, Grasp, FloatArray]] = []
        for grasp in grasps[: ctx.settings.max_candidates]:
            with ctx.checker.allow_contacts_with(obj):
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
            with ctx.checker.allow_contacts_with(obj):
                approach = ctx.line(index, "approach", pre.q, [above, grasp.position_m], grasp.quat_xyzw)
            if not approach.ok or approach.path is None:
                tried["approach line"] += 1
                continue
            q_grasp = approach.path[-1]
            w.set_joints(q_grasp)
            w.attach(obj)
            lifted = (grasp.position_m[0], grasp.position_m[1], grasp.position_m[2] + LIFT_HEIGHT_M)
            with ctx.touching(support):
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
                    Segment(index, action, "approach", SegmentKind.CARTESIAN, approach.path, obj, frozenset({obj})),
                    Segment(index, action, "grasp", SegmentKind.CLOSE, q_grasp[None, :], obj, frozenset({obj})),
                    Segment(
                        index,
                        action,
                        "lift",
                        SegmentKind.CARTESIAN,
                        lift.path,
                        obj,
                        frozenset(n for n in (obj, support) if n is not None),
                        finger_opening_m=0.0,
                    ),
                ]
            )
        summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common())
        n_tried = min(len(grasps), ctx.settings.max_candidates)
        in_the_way = [b for b, _ in blockers.most_common()]
        if in_the_way:
            message = (f"{action}: {obj!r} cannot be grasped: {', '.join(in_the_way)} in the way "
                       f"({n_tried} grasps tried: {summary})")
            kind = FailureKind.BLOCKED
        else:
            reach = math.dist(self._shoulder(), grasps[0].position_m)
            message = (f"{action}: {obj!r} is unreachable: no collision-free grasp among {n_tried} tried "
                       f"({summary}); it is {reach:.2f} m from the shoulder, the Panda reaches about "
                       f"{PANDA_REACH_M:.2f} m")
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
        poses = self._release_poses(obj, bin_name, obj_quat, bottom_below_frame)
        offset = self.release_offsets.pop(obj, None)
        if offset is not None:  # an injected fault: the placement goes wrong
            poses = [((p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]), q) for p, q in poses]
        for target_pos, target_quat in poses:
            tcp_pos, tcp_quat = compose(target_pos, target_quat, *_inverse(obj_in_ee))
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
            with ctx.checker.allow_contacts_with(obj):
                retreat = ctx.line(index, "retreat", ik.q, [tcp_pos, retreat_to], tcp_quat)
            if not retreat.ok or retreat.path is None:
                w.set_joints(q0)
                w.attach(obj)
                tried["retreat line"] += 1
                continue
            self._drop_into(obj, bin_name, target_pos, target_quat, bottom_below_frame)
            w.set_joints(retreat.path[-1])
            return ActionMotion(
                [
                    Segment(index, action, "transfer", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
                    Segment(index, action, "release", SegmentKind.OPEN, ik.q[None, :], obj, frozenset({obj})),
                    Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, frozenset({obj})),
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
        w, ctx = self.world, self.ctx
        home_pos, home_quat = w.object_pose(sponge)
        taken = self.pick(index, action, sponge)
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
                s.allowed_contacts,
                s.finger_opening_m,
            )
            for s in taken.segments
        ]
        q_lift = w.joints()
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        sp_pos, sp_quat = w.object_pose(sponge)
        sponge_in_ee = relative_transform(ee_pos, ee_quat, sp_pos, sp_quat)
        size = self.sizes[sponge]
        top_z = self.scenario.table.pose.position_m[2]
        area = self.scenario.table.wipe_area
        center = area.center_xy_m if area else self.scenario.table.pose.position_m[:2]
        extent = area.size_xy_m if area else self.scenario.table.size_m[:2]
        yaw = _yaw(sp_quat)
        c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
        footprint = (c * size[0] + s * size[1], s * size[0] + c * size[1])
        # Overshoot the area's edges a little: the sponge may sit a few millimetres off its planned place in
        # the real grasp, and the edge cells must still be covered. The overshoot stays on the table top.
        margin = min(WIPE_MARGIN_M, *self._room_around(center, extent))
        corners = boustrophedon((center[0], center[1]), (extent[0] + 2 * margin, extent[1] + 2 * margin), footprint)
        frame_above_bottom = sp_pos[2] - pybullet.getAABB(w.body_id(sponge), physicsClientId=w.client)[0][2]
        contact_z = top_z - WIPE_PRESS_M + frame_above_bottom

        def tcp(xy: tuple[float, float], z: float) -> tuple[Vec3, Quat]:
            return compose((xy[0], xy[1], z), sp_quat, *_inverse(sponge_in_ee))

        hover_pos, tool_quat = tcp(corners[0], contact_z + WIPE_HOVER_M)
        ik = ctx.ik(hover_pos, tool_quat, q_lift)
        if ik.status is not IKStatus.OK or ik.q is None:
            return ActionMotion(
                failure=MotionFailure(
                    FailureKind.UNREACHABLE,
                    f"{action}: cannot reach above the wipe area with the sponge (IK {ik.status.value})",
                )
            )
        move = ctx.free(index, "move sponge to the table", q_lift, ik.q)
        if not move.ok or move.path is None:
            return ActionMotion(failure=motion_failure_from(move, f"{action}: moving the sponge"))
        w.set_joints(ik.q)
        down_pos, _ = tcp(corners[0], contact_z)
        with ctx.touching(table):
            lower = ctx.line(index, "lower sponge", ik.q, [hover_pos, down_pos], tool_quat)
            if not lower.ok or lower.path is None:
                return ActionMotion(
                    failure=MotionFailure(
                        FailureKind.UNREACHABLE, f"{action}: lowering the sponge failed ({lower.reason})"
                    )
                )
            strokes = ctx.line(
                index, "wipe strokes", lower.path[-1], [tcp(p, contact_z)[0] for p in corners], tool_quat
            )
            if not strokes.ok or strokes.path is None:
                return ActionMotion(
                    failure=MotionFailure(
                        FailureKind.UNREACHABLE, f"{action}: the wipe strokes cannot be followed ({strokes.reason})"
                    )
                )
            end_pos, _ = tcp(corners[-1], contact_z)
            up_pos, _ = tcp(corners[-1], contact_z + WIPE_HOVER_M)
            raise_ = ctx.line(index, "raise sponge", strokes.path[-1], [end_pos, up_pos], tool_quat)
        if not raise_.ok or raise_.path is None:
            return ActionMotion(
                failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: raising the sponge failed ({raise_.reason})")
            )
        contact = frozenset({sponge, table})
        segments += [
            Segment(
                index, action, "move sponge to the table", SegmentKind.FREE, move.path, sponge, finger_opening_m=0.0
            ),
            Segment(index, action, "lower sponge", SegmentKind.CARTESIAN, lower.path, sponge, contact, 0.0),
            Segment(index, action, "wipe strokes", SegmentKind.WIPE, strokes.path, sponge, contact, 0.0),
            Segment(index, action, "raise sponge", SegmentKind.CARTESIAN, raise_.path, sponge, contact, 0.0),
        ]
        w.set_joints(raise_.path[-1])
        back = self.place_on_table(index, action, sponge, home_pos, home_quat)
        if not back.ok:
            return back
        return ActionMotion(segments + back.segments)

    def place_on_table(self, index: int, action: str, obj: str, pos: Vec3, quat: Quat) -> ActionMotion:
        """Put the held ``obj`` down at ``pos``/``quat`` (its frame) on the table, then retreat."""
        w, ctx = self.world, self.ctx
        q0 = w.joints()
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        obj_pos, obj_quat = w.object_pose(obj)
        inv = _inverse(relative_transform(ee_pos, ee_quat, obj_pos, obj_quat))
        down = (pos[0], pos[1], pos[2] + 0.003)
        tcp_down, tcp_quat = compose(down, quat, *inv)
        tcp_up = (tcp_down[0], tcp_down[1], tcp_down[2] + APPROACH_HEIGHT_M)
        ik = ctx.ik(tcp_up, tcp_quat, q0)
        if ik.status is not IKStatus.OK or ik.q is None:
            return ActionMotion(
                failure=MotionFailure(FailureKind.UNREACHABLE, f"{action}: cannot reach above where {obj!r} goes back")
            )
        move = ctx.free(index, f"carry {obj} back", q0, ik.q)
        if not move.ok or move.path is None:
            return ActionMotion(failure=motion_failure_from(move, f"{action}: carrying {obj!r} back"))
        w.set_joints(ik.q)
        table = self.scenario.table.name
        with ctx.touching(table):
            lower = ctx.line(index, f"put {obj} down", ik.q, [tcp_up, tcp_down], tcp_quat)
        if not lower.ok or lower.path is None:
            return ActionMotion(
                failure=MotionFailure(
                    FailureKind.UNREACHABLE, f"{action}: putting {obj!r} down failed ({lower.reason})"
                )
            )
        q_down = lower.path[-1]
        w.set_joints(q_down)
        w.detach()
        with ctx.checker.allow_contacts_with(obj):
            retreat = ctx.line(index, "retreat", q_down, [tcp_down, tcp_up], tcp_quat)
        if not retreat.ok or retreat.path is None:
            return ActionMotion(
                failure=MotionFailure(
                    FailureKind.UNREACHABLE, f"{action}: retreat from {obj!r} failed ({retreat.reason})"
                )
            )
        w.set_joints(retreat.path[-1])
        return ActionMotion(
            [
                Segment(index, action, f"carry {obj} back", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
                Segment(
                    index,
                    action,
                    f"put {obj} down",
                    SegmentKind.CARTESIAN,
                    lower.path,
                    obj,
                    frozenset({obj, table}),
                    0.0,
                ),
                Segment(
                    index, action, f"release {obj}", SegmentKind.OPEN, q_down[None, :], obj, frozenset({obj, table})
                ),
                Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, frozenset({obj})),
            ]
        )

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
    def _release_poses(
        self, obj: str, bin_name: str, obj_quat: Quat, bottom_below_frame: float
    ) -> list[tuple[Vec3, Quat]]:
        """Release poses of ``obj``'s frame above ``bin_name``, lowest landing spot first.

        Candidate spots form a 3 x 3 grid over the part of the bin's floor the object fits on. For each,
        rays sample what already lies in the bin under the object's footprint; the object is dropped
        where the pile is lowest (corners before the centre on a tie, to leave room for the next ones),
        from just above the rim or the pile, whichever is higher.
        """
        w = self.world
        spec = next(b for b in self.scenario.bins if b.name == bin_name)
        bx, by, bz = spec.pose.position_m
        yaw = _yaw(spec.pose.quat_xyzw)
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
                pile = self._pile_height(obj, (x, y), half, rim, floor)
                spots.append((round(pile, 2), -math.hypot(lx, ly), x, y))
        spots.sort()
        # After a release that did not end in the bin, start from the next spot.
        shift = self.missed_releases.get(obj, 0) % len(spots)
        spots = spots[shift:] + spots[:shift]
        poses: list[tuple[Vec3, Quat]] = []
        for pile, _, x, y in spots:
            z = max(rim, pile) + RELEASE_CLEARANCE_M + bottom_below_frame
            poses.append(((x, y, z), obj_quat))
        return poses[: self.ctx.settings.max_candidates]

    def _pile_height(
        self, obj: str, xy: tuple[float, float], half: tuple[float, float], rim: float, floor: float
    ) -> float:
        """Highest point of what lies in the bin under a footprint centred at ``xy`` [m] (the floor if empty)."""
        w = self.world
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

    def _drop_into(self, obj: str, bin_name: str, pos: Vec3, quat: Quat, bottom_below_frame: float) -> None:
        """Estimate where the released object comes to rest (synced from physics after execution)."""
        spec = next(b for b in self.scenario.bins if b.name == bin_name)
        floor = spec.pose.position_m[2] + spec.wall_thickness_m
        self.world.set_object_pose(obj, (pos[0], pos[1], floor + bottom_below_frame + 0.001), quat)

    def _limit_margin(self, q: FloatArray) -> float:
        """Smallest distance of any joint to its nearer bound, as a fraction of that joint's range."""
        lo, hi = self.ctx.checker.lower, self.ctx.checker.upper
        return float(np.min(np.minimum(q - lo, hi - q) / (hi - lo)))

    def _shoulder(self) -> Vec3:
        """World position of joint 2 (the shoulder), from which reach is measured [m]."""
        pos, _ = self.world.link_pose(self.world.link_index["panda_link2"])
        return pos

    def _room_around(self, center: tuple[float, float], extent: tuple[float, float]) -> tuple[float, float]:
        """Free table top beyond the wipe area's x and y edges [m] (the smaller side each)."""
        t = self.scenario.table
        tx, ty = t.pose.position_m[0], t.pose.position_m[1]
        room_x = t.size_m[0] / 2 - abs(center[0] - tx) - extent[0] / 2
        room_y = t.size_m[1] / 2 - abs(center[1] - ty) - extent[1] / 2
        return max(0.0, room_x), max(0.0, room_y)

    def _support_below(self, obj: str) -> str | None:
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


def _inverse(t: tuple[Vec3, Quat]) -> tuple[Vec3, Quat]:
    pos, quat = pybullet.invertTransform(t[0], t[1])
    return (pos[0], pos[1], pos[2]), (quat[0], quat[1], quat[2], quat[3])


def _yaw(quat: Quat) -> float:
    return float(pybullet.getEulerFromQuaternion(quat)[2])


__all__ = ["ActionMotion", "ActionPlanner", "Grasp"]
