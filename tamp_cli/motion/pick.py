"""The pick primitive: back off if needed, free move above a grasp, straight approach down, close, lift.

Grasp choice is a ranked search that can go back. Candidates (:mod:`.grasps`) are ranked by family
(across before rim) and then by how far their grasp configuration keeps from the joint limits; each is
followed through pre-grasp, approach and lift, and then through the caller's ``then`` check of what comes
next with the object in the hand (a release over the destination bin, the wipe strokes): a grasp that
admits no next step is dropped and the search goes on with the next one.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.geometry import Vec3
from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, Stage, motion_failure_from
from tamp_cli.motion.grasps import (
    FINGER_CLEARANCE_M,
    MAX_OPENING_M,
    Grasp,
    footprint_m,
    grasp_candidates,
    tilt_rad,
)
from tamp_cli.motion.ompl_query import MotionStatus
from tamp_cli.motion.recovery import recover
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.scene import PANDA_REACH_M, SceneInfo, limit_margin, resting_on, shoulder, support_below
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Allowance, Scope, gripper_touch, held_touch
from tamp_cli.world.ik import IKStatus
from tamp_cli.world.world import World

FloatArray = NDArray[np.float64]

APPROACH_HEIGHT_M = 0.10
LIFT_HEIGHT_M = 0.15
#: A body tilted more than this from upright has fallen over (the messages say so) [rad].
TOPPLED_RAD = math.radians(30.0)
#: Widest side the open gripper takes with clearance on both sides [m].
GRASPABLE_WIDTH_M = 2 * (MAX_OPENING_M - FINGER_CLEARANCE_M)
#: Free moves to a pre-grasp that may time out before the pick gives up (each costs the time limit).
MAX_MOVE_TIMEOUTS = 2

#: ``then(grasp, q_lift)``: called with the planning world holding the object lifted at ``q_lift``;
#: returns None when what comes next is possible with this grasp, else why not (a few words).
GraspCheck = Callable[[Grasp, FloatArray], str | None]


@dataclass(frozen=True)
class PickResult:
    """A planned pick: the motion and the grasp it uses (None when it failed)."""

    motion: ActionMotion
    grasp: Grasp | None = None


class PickPrimitive:
    """Plans picks in the planning world (see the module docstring)."""

    def __init__(self, ctx: MotionContext, scene: SceneInfo) -> None:
        self.ctx = ctx
        self.scene = scene

    def plan(
        self, index: int, action: str, obj: str, *, then: GraspCheck | None = None, then_stage: Stage = Stage.RELEASE
    ) -> PickResult:
        """Grasp ``obj`` where it rests and lift it; on success the planning world holds it, lifted.

        ``then`` checks each grasp against what comes next (see :data:`GraspCheck`); when every grasp that
        got that far fails it, the failure is reported as ``then_stage``'s. On failure the planning world is
        as it was (a transaction).
        """
        w = self.ctx.world
        with w.preserved() as tx:
            result = self._plan(index, action, obj, then, then_stage)
            if result.motion.ok:
                tx.keep()
            return result

    # ----------------------------------------------------------------------------------- search
    def _plan(self, index: int, action: str, obj: str, then: GraspCheck | None, then_stage: Stage) -> PickResult:
        w, ctx = self.ctx.world, self.ctx
        prefix, failure = recover(ctx, index, action)
        if failure is not None:
            return PickResult(ActionMotion(failure=failure))
        on_top = resting_on(w, obj)
        if on_top:
            names = ", ".join(on_top)
            verb = "rests" if len(on_top) == 1 else "rest"
            return PickResult(
                ActionMotion(
                    failure=MotionFailure(
                        FailureKind.BLOCKED, f"{action}: {names} {verb} on {obj!r}", on_top, Stage.GRASP
                    )
                )
            )
        body = w.body_id(obj)
        lo, _hi = pybullet.getAABB(body, physicsClientId=w.client)
        support = support_below(w, self.scene, obj)
        lane_hits: Counter[int] = Counter()
        ignore = {w.robot} | ({w.attached.body} if w.attached is not None else set())
        grasps = grasp_candidates(
            w.client, body, self.scene.sizes[obj], self.scene.kinds[obj], lo[2], lane_hits, ignore=ignore
        )
        if not grasps:
            return PickResult(ActionMotion(failure=self._no_candidate(action, obj, lane_hits)))
        q0 = w.joints()
        tried: Counter[str] = Counter()
        blockers: Counter[str] = Counter()
        static: Counter[str] = Counter()  # fixed bodies (bins, the table) the arm ran into
        grip = gripper_touch(obj, f"{action}/approach, grasp", f"the fingers close around {obj}", Scope.PRIMITIVE)
        leave = held_touch(obj, support, f"{action}/lift", f"{obj} is lifted off {support}")
        timeouts = rejected_by_then = 0
        # Turned grasps (boxes) are solved only when no grasp along the axes works: they cost IK time.
        for tier in _tiers(grasps[: ctx.settings.max_candidates]):
            solved: list[tuple[tuple[int, float], Grasp, FloatArray]] = []
            for grasp in tier:
                with ctx.allowing(grip):
                    ik = ctx.ik(grasp.position_m, grasp.quat_xyzw, q0)
                if ik.status is not IKStatus.OK or ik.q is None:
                    tried[f"grasp IK {ik.status.value}" + _pair(ik.colliding_pair)] += 1
                    _count_blocker(w, blockers, ik.colliding_pair, obj, static)
                    continue
                # Across grasps first; then the configuration furthest from the joint limits: a wrist at its
                # limit cannot follow the straight lines that come next (approach, lift, strokes).
                rank = (0 if grasp.family == "across" else 1, -limit_margin(ik.q, ctx.checker.lower, ctx.checker.upper))
                solved.append((rank, grasp, ik.q))
            solved.sort(key=lambda item: item[0])
            for _, grasp, q_ik in solved:
                w.set_joints(q0)
                above = (grasp.position_m[0], grasp.position_m[1], grasp.position_m[2] + APPROACH_HEIGHT_M)
                pre = ctx.ik(above, grasp.quat_xyzw, q_ik)
                if pre.status is not IKStatus.OK or pre.q is None:
                    tried[f"pre-grasp IK {pre.status.value}" + _pair(pre.colliding_pair)] += 1
                    _count_blocker(w, blockers, pre.colliding_pair, obj, static)
                    continue
                approach_path = self._approach(index, pre.q, q_ik, above, grasp, grip)
                if approach_path is None:
                    tried["approach line"] += 1
                    continue
                pre_q, q_grasp = approach_path[0], approach_path[-1]
                with w.preserved():
                    w.set_joints(q_grasp)
                    w.attach(obj)
                    lifted = (grasp.position_m[0], grasp.position_m[1], grasp.position_m[2] + LIFT_HEIGHT_M)
                    with ctx.allowing(leave):
                        lift = ctx.line(index, "lift", q_grasp, [grasp.position_m, lifted], grasp.quat_xyzw)
                    if not lift.ok or lift.path is None:
                        tried["lift line"] += 1
                        continue
                    w.set_joints(lift.path[-1])
                    why_not = then(grasp, lift.path[-1]) if then is not None else None
                if why_not is not None:
                    tried[why_not] += 1
                    rejected_by_then += 1
                    continue
                w.set_joints(q0)
                move = ctx.free(index, "move to pre-grasp", q0, pre_q)
                if not move.ok or move.path is None:
                    if move.status in (MotionStatus.TIMEOUT, MotionStatus.APPROXIMATE, MotionStatus.FAILED_CHECK):
                        tried[f"move {move.status.value}"] += 1
                        timeouts += 1
                        if timeouts < MAX_MOVE_TIMEOUTS:
                            continue
                    failure = motion_failure_from(move, f"{action}: moving to {obj!r}")
                    failure.stage = Stage.APPROACH
                    return PickResult(ActionMotion(failure=failure))
                w.set_joints(q_grasp)
                w.attach(obj)
                w.set_joints(lift.path[-1])
                segments = [
                    *prefix,
                    Segment(index, action, "move to pre-grasp", SegmentKind.FREE, move.path),
                    Segment(index, action, "approach", SegmentKind.CARTESIAN, approach_path, obj, (grip,)),
                    Segment(index, action, "grasp", SegmentKind.CLOSE, q_grasp[None, :], obj, (grip,)),
                    Segment(index, action, "lift", SegmentKind.CARTESIAN, lift.path, obj, (leave,), 0.0),
                ]
                return PickResult(ActionMotion(segments), grasp)
        failure = self._exhausted(action, obj, grasps, tried, blockers, static)
        if rejected_by_then:  # grasps could be taken, but none lets the next step happen: that step fails
            summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common())
            failure = MotionFailure(
                FailureKind.UNREACHABLE,
                f"{action}: no grasp of {obj!r} allows the next step ({summary})",
                [],
                then_stage,
            )
        return PickResult(ActionMotion(failure=failure))

    def _approach(
        self, index: int, q_pre: FloatArray, q_grasp: FloatArray, above: Vec3, grasp: Grasp, grip: Allowance
    ) -> FloatArray | None:
        """The straight approach from above the grasp down to it [rad], or None.

        Followed down from the pre-grasp solution first. Both key poses' IK is seeded from where the arm
        happens to be, and after a history of moves that can be a branch on which the line meets a joint
        limit half-way (an object behind the base, the elbow folded). Then the line is followed up from a
        grasp solution and reversed (and verified again, as a path is verified with its waypoints in order):
        from the grasp's own solution, then from one seeded at the home posture turned towards the object,
        which does not depend on the history."""
        ctx = self.ctx
        with ctx.allowing(grip):
            down = ctx.line(index, "approach", q_pre, [above, grasp.position_m], grasp.quat_xyzw)
            if down.ok and down.path is not None:
                return down.path
            starts = [q_grasp]
            aimed = ctx.ik(grasp.position_m, grasp.quat_xyzw, ctx.world.joints(), aimed_first=True)
            if aimed.q is not None and not np.allclose(aimed.q, q_grasp, atol=1e-3):
                starts.append(aimed.q)
            for q_start in starts:
                up = ctx.line(index, "approach (followed up)", q_start, [grasp.position_m, above], grasp.quat_xyzw)
                if not up.ok or up.path is None:
                    continue
                path = up.path[::-1].copy()
                ok, _ = ctx.recheck(path)
                if ok and ctx.checker.is_valid(path[0]):
                    return path
        return None

    # --------------------------------------------------------------------------------- messages
    def _no_candidate(self, action: str, obj: str, lane_hits: Counter[int]) -> MotionFailure:
        w = self.ctx.world
        named = [w.name_of(b) for b, _ in lane_hits.most_common()]
        movable = [n for n in named if n in w.movable]
        if movable:
            why = f"the finger pads' way down is blocked by {', '.join(movable)}"
            return MotionFailure(FailureKind.BLOCKED, f"{action}: no grasp fits {obj!r}: {why}", movable, Stage.GRASP)
        if named:
            why = f"the finger pads' way down is blocked by {', '.join(named)}"
        else:
            _, quat = w.object_pose(obj)
            narrow, wide = footprint_m(quat, self.scene.sizes[obj])
            lies = (
                f"it has fallen over and lies {narrow * 100:.1f} x {wide * 100:.1f} cm across"
                if tilt_rad(quat) > TOPPLED_RAD
                else f"{narrow * 100:.1f} x {wide * 100:.1f} cm across"
            )
            why = (
                f"no side of it fits between the open fingers from above ({lies}; the gripper takes "
                f"{GRASPABLE_WIDTH_M * 100:.1f} cm with clearance), and it has no wall to hold"
            )
        return MotionFailure(FailureKind.NO_CANDIDATE, f"{action}: no grasp fits {obj!r}: {why}", [], Stage.GRASP)

    def _exhausted(
        self,
        action: str,
        obj: str,
        grasps: list[Grasp],
        tried: Counter[str],
        blockers: Counter[str],
        static: Counter[str],
    ) -> MotionFailure:
        summary = ", ".join(f"{n}x {why}" for why, n in tried.most_common())
        n_tried = min(len(grasps), self.ctx.settings.max_candidates)
        in_the_way = [b for b, _ in blockers.most_common()]
        if in_the_way:
            message = (
                f"{action}: {obj!r} cannot be grasped: {', '.join(in_the_way)} in the way "
                f"({n_tried} grasps tried: {summary})"
            )
            return MotionFailure(FailureKind.BLOCKED, message, in_the_way, Stage.GRASP)
        if static and sum(static.values()) >= sum(tried.values()):
            # Every grasp reached, but put the arm into a fixed body: not reach, and no object to move away.
            names = ", ".join(b for b, _ in static.most_common())
            message = (
                f"{action}: {obj!r} cannot be grasped from above where it stands: every grasp puts the arm into "
                f"{names} ({n_tried} grasps tried: {summary})"
            )
            return MotionFailure(FailureKind.UNREACHABLE, message, [], Stage.GRASP)
        reach = float(np.linalg.norm(np.subtract(shoulder(self.ctx.world), grasps[0].position_m)))
        message = (
            f"{action}: {obj!r} is unreachable: no grasp among {n_tried} tried works ({summary}); "
            f"it is {reach:.2f} m from the shoulder, the Panda reaches about {PANDA_REACH_M:.2f} m"
        )
        return MotionFailure(FailureKind.UNREACHABLE, message, [], Stage.GRASP)


def _tiers(grasps: list[Grasp]) -> list[list[Grasp]]:
    """The candidates in the order they are solved: every family but the turned grasps, then those."""
    tiers = [[g for g in grasps if g.family != "turned"], [g for g in grasps if g.family == "turned"]]
    return [t for t in tiers if t]


def _pair(pair: tuple[str, str] | None) -> str:
    return f" ({pair[0]} vs {pair[1]})" if pair else ""


def _count_blocker(
    w: World, blockers: Counter[str], pair: tuple[str, str] | None, obj: str, static: Counter[str]
) -> None:
    """Count the movable bodies of a colliding pair into ``blockers``, the fixed ones (not the robot, the
    object or the floor) into ``static``."""
    if pair is None:
        return
    movable = [n for n in pair if n in w.movable and n != obj]
    blockers.update(movable)
    if not movable:
        static.update(n for n in pair if n in w.body_names and n not in w.movable and n != "floor")
