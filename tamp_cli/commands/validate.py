"""``tamp validate``: load, check and summarize a scenario."""

from __future__ import annotations

from typing import Annotated

import typer

from tamp_cli.commands.args import ScenarioArg
from tamp_cli.console import cli_errors, print_json, stdout
from tamp_cli.errors import TampError

JsonOption = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of text.")]


def validate_command(
    scenario: ScenarioArg,
    as_json: JsonOption = False,
) -> None:
    """Check a scenario file (schema, names, `after:` cycles, geometry) and summarize it."""
    with cli_errors():
        from tamp_cli.scenario import load_scenario
        from tamp_cli.scenario.summary import summarize
        from tamp_cli.shipped import resolve_scenario

        try:
            summary = summarize(load_scenario(resolve_scenario(scenario)))
        except TampError as exc:
            if as_json:  # scripts get an answer on stdout too; the error line still goes to stderr
                print_json({"file": str(scenario), "valid": False, "error": exc.message, "exit_code": exc.exit_code})
            raise
        if as_json:
            print_json({"file": str(scenario), "valid": True, **summary})
            return
        out = stdout()
        out.print(f"{scenario}: valid scenario {summary['name']!r}")
        out.print(f"  bins:    {', '.join(summary['bins'])}")
        out.print(f"  objects: {', '.join(summary['objects']) or '(none)'}")
        for name, deps in summary["after"].items():
            out.print(f"  {name} after {', '.join(deps)}")
        goals = [f"{o} in {b}" for o, b in summary["goals"]["in_bin"].items()]
        if summary["goals"]["clean"]:
            goals.append(f"{summary['goals']['clean']} clean")
        out.print(f"  goals:   {'; '.join(goals)}")
