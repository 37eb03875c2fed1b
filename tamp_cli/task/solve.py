"""Solve a task problem with Fast Downward through Unified Planning, and write it as PDDL."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from tamp_cli.atomic import write_text
from tamp_cli.errors import NoPlanError
from tamp_cli.scenario.model import Scenario
from tamp_cli.task.domain import TaskFacts, TaskModel, build_problem

#: Fast Downward through up-fast-downward; its default configuration is LAMA-first (satisficing).
PLANNER_NAME = "fast-downward"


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
    return solve_model(build_problem(scenario, facts))


def solve_model(model: TaskModel) -> TaskPlan:
    """Solve an already built :class:`TaskModel`."""
    from unified_planning.engines import PlanGenerationResultStatus as Status
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    get_environment().credits_stream = None
    start = time.perf_counter()
    with OneshotPlanner(name=PLANNER_NAME) as planner:
        result = planner.solve(model.problem)
    elapsed = time.perf_counter() - start
    solved = (Status.SOLVED_SATISFICING, Status.SOLVED_OPTIMALLY)
    if result.status not in solved or result.plan is None:
        reason = result.status.name.lower().replace("_", " ")
        blocked = ", ".join(f"{above} must leave {below} first" for below, above in sorted(model.facts.blocked))
        raise NoPlanError(
            f"task {model.problem.name!r}: Fast Downward found no plan ({reason}); "
            f"check the goals and the `after:` constraints" + (f" against the geometry ({blocked})" if blocked else "")
        )
    actions = tuple(
        TaskAction(ai.action.name, tuple(str(p) for p in ai.actual_parameters)) for ai in result.plan.actions
    )
    return TaskPlan(actions=actions, planner=result.engine_name, time_s=elapsed)


def write_pddl(model: TaskModel, out_dir: Path) -> tuple[Path, Path]:
    """Write ``domain.pddl`` and ``problem.pddl`` (UP's PDDLWriter) atomically into ``out_dir``."""
    from unified_planning.io import PDDLWriter

    writer = PDDLWriter(model.problem)
    domain = write_text(out_dir / "domain.pddl", writer.get_domain())
    problem = write_text(out_dir / "problem.pddl", writer.get_problem())
    return domain, problem
