"""Solve a task problem with Fast Downward (PDDL written by Unified Planning), and write it as PDDL."""

from __future__ import annotations

import logging
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tamp_cli.atomic import write_text
from tamp_cli.errors import NoPlanError, OutputError
from tamp_cli.scenario.model import Scenario
from tamp_cli.task.domain import TaskFacts, TaskModel, build_problem
from tamp_cli.task.fast_downward import Outcome, run_fast_downward

if TYPE_CHECKING:
    from unified_planning.io.pddl_writer import PDDLWriter

log = logging.getLogger(__name__)

#: The task planner's name in plans and reports: the Fast Downward build of ``up-fast-downward``.
PLANNER_NAME = "Fast Downward"
#: Wall time a task plan may take [s]. The largest scene within the format's limits (1,000 objects,
#: 100 bins) takes about 35 s of CPU; past this limit the run reports "no plan (timeout)".
TASK_TIME_LIMIT_S = 600.0


@dataclass(frozen=True)
class TaskAction:
    """One step of a task plan: ``name(args...)``."""

    name: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})"


@dataclass(frozen=True)
class TaskPlan:
    """A sequential task plan and how long it took to find [s]."""

    actions: tuple[TaskAction, ...]
    planner: str
    time_s: float

    def __len__(self) -> int:
        return len(self.actions)

    def as_strings(self) -> list[str]:
        return [str(a) for a in self.actions]


def solve_task(scenario: Scenario, facts: TaskFacts | None = None) -> TaskPlan:
    """Plan the scenario's task (from ``facts``) with Fast Downward.

    Raises:
        NoPlanError: Fast Downward proves or reports that no plan exists.
    """
    log.info("encoding the task of %r and running Fast Downward", scenario.name)
    return solve_model(build_problem(scenario, facts))


def solve_model(model: TaskModel, *, time_limit_s: float | None = TASK_TIME_LIMIT_S) -> TaskPlan:
    """Solve an already built :class:`TaskModel` with Fast Downward in a private temporary folder.

    Raises:
        NoPlanError: Fast Downward proves or reports that no plan exists, or runs out of time or memory.
        OutputError: no temporary folder can be created for it.
    """
    from unified_planning.io.pddl_writer import PDDLWriter

    start = time.perf_counter()
    writer = PDDLWriter(model.problem)
    try:
        run = run_fast_downward(writer.get_domain(), writer.get_problem(), time_limit_s=time_limit_s)
    except OSError as exc:
        raise OutputError(
            f"{tempfile.gettempdir()}: cannot run Fast Downward in a temporary folder there "
            f"({exc.strerror or exc}); set TMPDIR to a writable folder"
        ) from exc
    elapsed = time.perf_counter() - start
    if run.outcome is not Outcome.SOLVED or run.steps is None:
        blocked = ", ".join(f"{above} must leave {below} first" for below, above in sorted(model.facts.blocked))
        raise NoPlanError(
            f"task {model.problem.name!r}: Fast Downward found no plan ({run.outcome.value}); "
            f"check the goals and the `after:` constraints" + (f" against the geometry ({blocked})" if blocked else "")
        )
    actions = tuple(_task_action(writer, step) for step in run.steps)
    return TaskPlan(actions=actions, planner=PLANNER_NAME, time_s=elapsed)


def _task_action(writer: PDDLWriter, step: tuple[str, ...]) -> TaskAction:
    """A plan line's PDDL names -> the problem's own action and object names (the writer may rename)."""
    action, *args = step
    return TaskAction(writer.get_item_named(action).name, tuple(writer.get_item_named(a).name for a in args))


def write_pddl(model: TaskModel, out_dir: Path) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` (UP's PDDLWriter) atomically into ``out_dir``."""
    from unified_planning.io.pddl_writer import PDDLWriter

    writer = PDDLWriter(model.problem)
    domain = write_text(out_dir / "domain.pddl", writer.get_domain())
    problem = write_text(out_dir / "problem.pddl", writer.get_problem())
    return domain, problem
