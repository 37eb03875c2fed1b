"""``tamp scenarios``: list the scenarios shipped with tamp, and copy one to start from."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tamp_cli.console import cli_errors, print_json, stdout

app = typer.Typer(
    name="scenarios",
    help="List the shipped scenarios (`tamp plan NAME` runs one) or copy one to edit.",
    invoke_without_command=True,
    no_args_is_help=False,
    rich_markup_mode=None,
)

JsonOption = Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of text.")]


@app.callback()
def scenarios_callback(ctx: typer.Context, as_json: JsonOption = False) -> None:
    """List the shipped scenarios (`tamp scenarios list`), or copy one (`tamp scenarios copy NAME DEST`)."""
    if ctx.invoked_subcommand is None:
        list_command(as_json)


@app.command("list")
def list_command(as_json: JsonOption = False) -> None:
    """List the shipped scenarios with their descriptions."""
    with cli_errors():
        from tamp_cli.shipped import scenario_description, scenario_names, scenario_path

        rows = [(n, scenario_description(n), scenario_path(n)) for n in scenario_names()]
        if as_json:
            print_json([{"name": n, "description": d, "path": str(p)} for n, d, p in rows])
            return
        out = stdout()
        width = max(len(n) for n, _, _ in rows)
        for name, description, _ in rows:
            out.print(f"{name:<{width}}  {description}")


@app.command("copy")
def copy_command(
    name: Annotated[str, typer.Argument(help="A shipped scenario's name (see `tamp scenarios`).", show_default=False)],
    dest: Annotated[
        Path, typer.Argument(help="File to write, or a folder to put NAME.yaml in (default: the current folder).")
    ] = Path("."),
    force: Annotated[bool, typer.Option("--force", "-f", help="Overwrite an existing file.")] = False,
) -> None:
    """Copy a shipped scenario to DEST, to edit it (then `tamp plan DEST`)."""
    with cli_errors():
        from tamp_cli.shipped import copy_scenario

        written = copy_scenario(name, dest, force=force)
        stdout().print(f"wrote {written}")
