"""``tamp plan``: plan a scenario (task plan now; the motion layer extends this command)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tamp_cli.console import cli_errors, print_json, stdout


def plan_command(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.", show_default=False)],
    task_only: Annotated[
        bool, typer.Option("--task-only", help="Stop after the task plan (no motion).")
    ] = False,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print machine-readable JSON instead of text.")
    ] = False,
) -> None:
    """Plan SCENARIO: build its PDDL task with Unified Planning and solve it with Fast Downward."""
    with cli_errors():
        from tamp_cli.scenario import load_scenario
        from tamp_cli.task import solve_task

        loaded = load_scenario(scenario)
        plan = solve_task(loaded)
        if as_json:
            print_json(
                {
                    "scenario": loaded.name,
                    "planner": plan.planner,
                    "plan": plan.as_strings(),
                    "task_time_s": plan.time_s,
                }
            )
            return
        out = stdout()
        out.print(f"task plan for {loaded.name!r} ({len(plan)} steps, {plan.planner}):")
        for i, action in enumerate(plan.actions, start=1):
            out.print(f"  {i:>2}. {action}")
