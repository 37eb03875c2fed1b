"""The typed vocabulary of a run: statuses as enums, and the events the pipeline emits as dataclasses.

A front end (the terminal view of ``tamp plan``, a notebook) receives one :data:`RunEvent` at a time and
pattern-matches on its type; report.json stores the enums by their values.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tamp_cli.execution.verify import GoalCheck
    from tamp_cli.run.report import ActionReport
    from tamp_cli.task.solve import TaskPlan


class RunStatus(enum.Enum):
    """How a run ended (``RUNNING`` while it is going)."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILED = "failed"


class StepStatus(enum.Enum):
    """How one task-plan step went.

    * ``OK``: planned, executed, and the simulation shows what the plan expected;
    * ``SYMBOLIC``: an ordering action with no motion (``allow_next_pick``, ``allow_wiping``);
    * ``MOTION_FAILED``: no motion was found (the failure is explained to the task planner or ends the run);
    * ``EXECUTION_FAILED``: executed, but an object left the arm's reach;
    * ``DIVERGED``: executed, but the simulation differs from the plan in task-level facts (replan);
    * ``COLLIDED``: executed as planned, but the arm or the held object hit something the plan did not allow
      (the audit found a penetration deeper than the tolerance, or an unplanned contact pushed harder than
      :data:`tamp_cli.run.collided.HARD_CONTACT_N`); set after execution, the step counts as executed.
    """

    RUNNING = "running"
    OK = "ok"
    SYMBOLIC = "symbolic"
    MOTION_FAILED = "motion_failed"
    EXECUTION_FAILED = "execution_failed"
    COLLIDED = "collided"
    DIVERGED = "diverged"


class AttemptOutcome(enum.Enum):
    """What became of one task plan."""

    RUNNING = "running"
    COMPLETED = "completed"
    REPLANNED = "replanned"
    STOPPED = "stopped"
    NO_TASK_PLAN = "no_task_plan"


class FaultKind(enum.Enum):
    """An injected fault (the scenario's ``faults:``)."""

    SLIP = "slip"
    RELEASE_OFFSET = "release_offset"


@dataclass(frozen=True)
class PlanEvent:
    """A task plan was found (attempt 0 is the first plan)."""

    attempt: int
    reason: str
    plan: TaskPlan


@dataclass(frozen=True)
class ActionEvent:
    """A step finished (symbolic, executed, or failed); ``entry`` is its report.json record."""

    entry: ActionReport


@dataclass(frozen=True)
class ReplanEvent:
    """The run goes back to the task planner, for ``reason``, with the ``added`` facts."""

    attempt: int
    reason: str
    added: tuple[str, ...]


@dataclass(frozen=True)
class FaultEvent:
    """An injected fault fired during ``action``."""

    kind: FaultKind
    object: str
    action: str


@dataclass(frozen=True)
class GoalEvent:
    """A goal was checked in simulation at the end of the run."""

    check: GoalCheck


RunEvent = PlanEvent | ActionEvent | ReplanEvent | FaultEvent | GoalEvent
EventHandler = Callable[[RunEvent], None]

__all__ = [
    "ActionEvent",
    "AttemptOutcome",
    "EventHandler",
    "FaultEvent",
    "FaultKind",
    "GoalEvent",
    "PlanEvent",
    "ReplanEvent",
    "RunEvent",
    "RunStatus",
    "StepStatus",
]
