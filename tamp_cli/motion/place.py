"""The place primitive: free transfer above the bin, open (the object drops in), straight retreat up.

Release targets come from :mod:`.placement` (spots x turns). An injected ``release_offset`` fault and the
history of releases that missed the bin are arguments, not state: the caller owns them.
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
from numpy.typing import NDArray

from tamp_cli.geometry import Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, Stage, motion_failure_from
from tamp_cli.motion.grasps import compose, inverse, relative_transform
from tamp_cli.motion.ompl_query import MotionStatus
from tamp_cli.motion.placement import (
    ReleaseTarget,
    bottom_below_frame_m,
    drop_into,
    offset_targets,
    release_targets,
)
from tamp_cli.motion.recovery import recover
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.scene import PANDA_REACH_M, SceneInfo, shoulder
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Scope, gripper_touch
from tamp_cli.world.ik import IKStatus

FloatArray = NDArray[np.float64]

#: Height of the straight retreat after the release [m].
RETREAT_HEIGHT_M = 0.10
#: Transfers that may time out before the place gives up (each costs the time limit).
MAX_TRANSFER_TIMEOUTS = 3
#: Release targets whose IK the look-ahead of a pick tries (:meth:`PlacePrimitive.reachable`).
LOOKAHEAD_TARGETS = 10


class PlacePrimitive:
    """Plans releases into bins in the planning world (see the module docstring)."""

    def __init__(self, ctx: MotionContext, scene: SceneInfo) -> None:
        self.ctx = ctx
        self.scene = scene

    def plan(
        self, index: int, action: str, obj: str, bin_name: str, *, offset_m: Vec3 | None = None, missed: int = 0
    ) -> ActionMotion:
        """Carry the held ``obj`` above ``bin_name`` and let it drop in.

        Args:
            offset_m: an injected fault: release this far from the planned spot [m] (when reachable).
            missed: releases of ``obj`` that did not end in the bin so far (the next starts elsewhere).

        On success the planning world has ``obj`` on the bin's floor (an estimate, synced after execution)
        and the arm above it; on failure it is unchanged.
        """
        w = self.ctx.world
        with w.preserved() as tx:
            motion = self._plan(index, action, obj, bin_name, offset_m, missed)
            if motion.ok:
                tx.keep()
            return motion

    def reachable(self, obj: str, bin_name: str) -> str | None:
        """With the planning world holding ``obj`` as now: None if some release pose above ``bin_name`` has
        a collision-free IK solution, else why not (a few words). The world is left as it was."""
        w, ctx = self.ctx.world, self.ctx
        q0 = w.joints()
        targets = self._targets(obj, bin_name, None, 0)[:LOOKAHEAD_TARGETS]
        obj_in_ee = self._held_in_tool(obj)
        statuses: Counter[str] = Counter()
        for t in targets:
            tcp_pos, tcp_quat = compose(t.position_m, t.quat_xyzw, *inverse(obj_in_ee))
            ik = ctx.ik(tcp_pos, tcp_quat, q0)
            w.set_joints(q0)
            if ik.status is IKStatus.OK:
                return None
            statuses[ik.status.value] += 1
        return f"release above {bin_name} out of reach ({', '.join(f'{n}x IK {s}' for s, n in statuses.items())})"

    # ------------------------------------------------------------------------------------ search
    def _targets(self, obj: str, bin_name: str, offset_m: Vec3 | None, missed: int) -> list[ReleaseTarget]:
        w = self.ctx.world
        spec = self.scene.bins[bin_name]
        targets = release_targets(w, spec, obj, self.scene.sizes[obj], bottom_below_frame_m(w, obj), shift=missed)
        if offset_m is not None:
            return offset_targets(targets, offset_m)[:4] + targets
        return targets

    def _held_in_tool(self, obj: str) -> tuple[Vec3, tuple[float, float, float, float]]:
        w = self.ctx.world
        ee_pos, ee_quat = w.link_pose(w.ee_link)
        obj_pos, obj_quat = w.object_pose(obj)
        return relative_transform(ee_pos, ee_quat, obj_pos, obj_quat)

    def _plan(
        self, index: int, action: str, obj: str, bin_name: str, offset_m: Vec3 | None, missed: int
    ) -> ActionMotion:
        w, ctx = self.ctx.world, self.ctx
        if w.attached is None or w.attached.name != obj:
            held = w.attached.name if w.attached is not None else "nothing"
            message = f"{action}: {obj!r} is not held (the hand holds {held})"
            return ActionMotion(failure=MotionFailure(FailureKind.NO_CANDIDATE, message, [], Stage.RELEASE))
        prefix, failure = recover(ctx, index, action)
        if failure is not None:
            return ActionMotion(failure=failure)
        q0 = w.joints()
        obj_in_ee = self._held_in_tool(obj)
        spec = self.scene.bins[bin_name]
        bottom = bottom_below_frame_m(w, obj)
        targets = self._targets(obj, bin_name, offset_m, missed)
        tried: Counter[str] = Counter()
        blockers: Counter[str] = Counter()
        nearest = math.inf
        timeouts = 0
        let_go = gripper_touch(obj, f"{action}/release, retreat", f"the fingers let go of {obj}", Scope.PRIMITIVE)
        for target in targets:
            w.set_joints(q0)
            tcp_pos, tcp_quat = compose(target.position_m, target.quat_xyzw, *inverse(obj_in_ee))
            nearest = min(nearest, float(np.linalg.norm(np.subtract(shoulder(w), tcp_pos))))
            ik = ctx.ik(tcp_pos, tcp_quat, q0)
            if ik.status is not IKStatus.OK or ik.q is None:
                pair = f" ({ik.colliding_pair[0]} vs {ik.colliding_pair[1]})" if ik.colliding_pair else ""
                tried[f"release IK {ik.status.value}{pair}"] += 1
                if ik.colliding_pair:
                    blockers.update(n for n in ik.colliding_pair if n in w.movable and n != obj)
                continue
            move = ctx.free(index, "transfer", q0, ik.q)
            if not move.ok or move.path is None:
                if move.status in (MotionStatus.TIMEOUT, MotionStatus.APPROXIMATE, MotionStatus.FAILED_CHECK):
                    tried[f"transfer {move.status.value}"] += 1
                    timeouts += 1
                    if timeouts < MAX_TRANSFER_TIMEOUTS:
                        continue
                failure = motion_failure_from(move, f"{action}: carrying {obj!r}")
                failure.stage = Stage.RELEASE
                return ActionMotion(failure=failure)
            w.set_joints(ik.q)
            w.detach()
            retreat_to = (tcp_pos[0], tcp_pos[1], tcp_pos[2] + RETREAT_HEIGHT_M)
            with ctx.allowing(let_go):
                retreat = ctx.line(index, "retreat", ik.q, [tcp_pos, retreat_to], tcp_quat)
            w.attach(obj)
            if not retreat.ok or retreat.path is None:
                tried["retreat line"] += 1
                continue
            w.detach()
            drop_into(w, spec, obj, target, bottom)
            w.set_joints(retreat.path[-1])
            return ActionMotion(
                [
                    *prefix,
                    Segment(index, action, "transfer", SegmentKind.FREE, move.path, obj, finger_opening_m=0.0),
                    Segment(index, action, "release", SegmentKind.OPEN, ik.q[None, :], obj, (let_go,)),
                    Segment(index, action, "retreat", SegmentKind.CARTESIAN, retreat.path, obj, (let_go,)),
                ]
            )
        return ActionMotion(failure=self._exhausted(action, obj, bin_name, len(targets), tried, blockers, nearest))

    def _exhausted(
        self,
        action: str,
        obj: str,
        bin_name: str,
        n_targets: int,
        tried: Counter[str],
        blockers: Counter[str],
        nearest: float,
    ) -> MotionFailure:
        summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common()) or "no release pose fits the bin"
        if blockers:
            names = [b for b, _ in blockers.most_common()]
            message = f"{action}: cannot release {obj!r} above {bin_name!r}: {', '.join(names)} in the way ({summary})"
            return MotionFailure(FailureKind.BLOCKED, message, names, Stage.RELEASE)
        reach = (
            f"; out of reach: the nearest release point is {nearest:.2f} m from the shoulder, "
            f"the Panda reaches about {PANDA_REACH_M:.2f} m"
            if nearest > PANDA_REACH_M - 0.05
            else ""
        )
        message = (
            f"{action}: cannot release {obj!r} above {bin_name!r} with this grasp "
            f"({n_targets} release poses tried: {summary}){reach}"
        )
        return MotionFailure(FailureKind.UNREACHABLE, message, [], Stage.RELEASE)
