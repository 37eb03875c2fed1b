"""``tamp schema``: print the scenario format as JSON Schema."""

from __future__ import annotations

from tamp_cli.console import cli_errors, print_json


def schema_command() -> None:
    """Print the scenario format (version 1) as JSON Schema, for editors to validate and complete files."""
    with cli_errors():
        from tamp_cli.scenario.schema import scenario_json_schema

        print_json(scenario_json_schema())
