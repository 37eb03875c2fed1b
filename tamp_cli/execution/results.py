"""Typed results of physics execution: per-segment outcomes and the whole run."""

from __future__ import annotations

import enum
from collections import Counter
from dataclasses import dataclass, field

from tamp_cli.execution.contacts import ContactEvent
from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.motion.trajectory import Segment


class SegmentStatus(enum.Enum):
    """How a segment ended (unplanned contacts are reported separately).

    ``STILL_MOVING`` is not a failure: a released object was still moving when the bounded wait ended (a
    can rolling in its bin). Whether that matters is judged on the task-level facts (is it in its bin?).
    """

    OK = "ok"
    STILL_MOVING = "still_moving"
    NOT_SETTLED = "not_settled"
    GRASP_FAILED = "grasp_failed"
    NOT_HELD = "not_held"


@dataclass
class SegmentOutcome:
    """What happened while executing one segment.

    Attributes:
        index: position in the executed sequence.
        segment: the segment.
        status: see :class:`SegmentStatus`.
        message: one line for non-OK statuses.
        start_time_s / end_time_s: simulated time at start and end [s].
        planned_duration_s: duration of the time-parameterized path [s] (0 for gripper-only segments).
        steps: physics steps taken.
        start_gap_rad: max joint distance between the arm and the segment's first waypoint at start [rad].
        max_tracking_error_rad: largest max-joint deviation from the reference while tracking [rad].
        final_error_rad: max-joint distance from the last waypoint after settling [rad].
        held_after: the object held at the end (None if nothing).
        contacts: unplanned contacts recorded during this segment.
        coverage_after: wipe coverage fraction after the segment.
    """

    index: int
    segment: Segment
    status: SegmentStatus = SegmentStatus.OK
    message: str = ""
    start_time_s: float = 0.0
    end_time_s: float = 0.0
    planned_duration_s: float = 0.0
    steps: int = 0
    start_gap_rad: float = 0.0
    max_tracking_error_rad: float = 0.0
    final_error_rad: float = 0.0
    held_after: str | None = None
    contacts: list[ContactEvent] = field(default_factory=list)
    coverage_after: float = 0.0

    @property
    def ok(self) -> bool:
        """True when the segment ended as planned (contacts aside; a released object may still move)."""
        return self.status in (SegmentStatus.OK, SegmentStatus.STILL_MOVING)


@dataclass
class ExecutionResult:
    """The outcome of :meth:`PhysicsExecutor.execute`.

    Attributes:
        outcomes: one per executed segment (execution stops after a failed one when asked to).
        contacts: every unplanned contact event.
        coverage: wipe coverage of the table's wipe area.
        sim_time_s: simulated time [s]; steps: physics steps; wall_time_s: wall-clock time [s].
    """

    outcomes: list[SegmentOutcome]
    contacts: list[ContactEvent]
    coverage: CoverageGrid
    sim_time_s: float
    steps: int
    wall_time_s: float

    @property
    def ok(self) -> bool:
        """Every segment ended OK (unplanned contacts aside: see :attr:`contacts`)."""
        return all(o.ok for o in self.outcomes)

    def contacts_per_action(self) -> dict[str, int]:
        """Number of unplanned-contact events per task step, in first-seen order."""
        return dict(Counter(e.action for e in self.contacts))
