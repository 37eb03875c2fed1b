"""``tamp pddl``: write the scenario's task as PDDL (UP's PDDLWriter)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tamp_cli.commands.args import ScenarioArg
from tamp_cli.console import cli_errors, print_json, stdout


def pddl_command(
    scenario: ScenarioArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for domain.pddl and problem.pddl.")] = Path("."),
    as_json: Annotated[bool, typer.Option("--json", help="Print the written paths as JSON.")] = False,
) -> None:
    """Write domain.pddl and problem.pddl for SCENARIO into --out."""
    with cli_errors():
        from tamp_cli.scenario import load_scenario
        from tamp_cli.shipped import resolve_scenario
        from tamp_cli.task import build_problem, write_pddl

        domain, problem = write_pddl(build_problem(load_scenario(resolve_scenario(scenario))), out)
        if as_json:
            print_json({"domain": str(domain), "problem": str(problem)})
        else:
            stdout().print(f"wrote {domain}\nwrote {problem}")
