"""The task layer: scenario -> Unified Planning problem -> Fast Downward plan."""

from tamp_cli.task.domain import TaskFacts, TaskModel, build_problem, initial_facts
from tamp_cli.task.solve import TaskAction, TaskPlan, solve_model, solve_task, write_pddl

__all__ = [
    "TaskAction",
    "TaskFacts",
    "TaskModel",
    "TaskPlan",
    "build_problem",
    "initial_facts",
    "solve_model",
    "solve_task",
    "write_pddl",
]
