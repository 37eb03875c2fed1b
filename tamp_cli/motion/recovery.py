"""Getting the arm out of a bad start: back into its joint limits, away from a body it touches.

After execution the planning world takes the arm's simulated configuration. That can lie a hair outside a
joint limit (the motors overshoot by micro-radians), or in contact with an object: after a grasp that did
not hold, the fingers still rest on the object. No joint-space query can start there. :func:`recover`
clamps the configuration into the limits and, if the arm still touches something, opens the fingers and
backs the tool off along the way it came, straight up, until the arm is free.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tamp_cli.motion.context import FailureKind, MotionContext, MotionFailure, Stage
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Scope, gripper_touch

FloatArray = NDArray[np.float64]

#: The tool backs off in steps of this height, up to :data:`BACK_OFF_MAX_M` [m].
BACK_OFF_STEP_M = 0.02
BACK_OFF_MAX_M = 0.14


def recover(ctx: MotionContext, index: int, action: str) -> tuple[list[Segment], MotionFailure | None]:
    """Segments that take the arm from where it is to a valid configuration (none when it already is).

    The planning world's arm is left at the end of those segments.
    """
    w, checker = ctx.world, ctx.checker
    q = np.clip(w.joints(), checker.lower, checker.upper)
    w.set_joints(q)
    if checker.is_valid(q):
        return [], None
    pairs = checker.colliding_pairs(q)
    held = w.attached.name if w.attached is not None else None
    touched = sorted({n for pair in pairs for n in pair if n in w.body_names and n not in ("floor", held)})
    if not touched:
        return [], MotionFailure(
            FailureKind.START_IN_COLLISION,
            f"{action}: the arm starts in collision ({ctx.describe(q)}) and touches nothing it could back off from",
            stage=Stage.RECOVER,
        )
    where = f"{action}/back off"
    entries = tuple(gripper_touch(b, where, f"the fingers still touch {b}", Scope.PRIMITIVE) for b in touched)
    segments: list[Segment] = []
    if w.attached is None:
        segments.append(Segment(index, action, "open the fingers", SegmentKind.OPEN, q[None, :], None, entries))
    tcp, quat = w.link_pose(w.ee_link)
    for k in range(1, round(BACK_OFF_MAX_M / BACK_OFF_STEP_M) + 1):
        up = (tcp[0], tcp[1], tcp[2] + k * BACK_OFF_STEP_M)
        with ctx.allowing(*entries):
            line = ctx.line(index, "back off", q, [tcp, up], quat)
        if not line.ok or line.path is None:
            break
        end = line.path[-1]
        if checker.is_valid(end):  # free without the allowances: the arm has left the contact
            segments.append(Segment(index, action, "back off", SegmentKind.CARTESIAN, line.path, None, entries))
            w.set_joints(end)
            return segments, None
    w.set_joints(q)
    return [], MotionFailure(
        FailureKind.START_IN_COLLISION,
        f"{action}: the arm touches {', '.join(touched)} and cannot back off from it straight up",
        touched,
        Stage.RECOVER,
    )
