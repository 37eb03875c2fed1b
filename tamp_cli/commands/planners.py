"""``tamp planners``: list the motion planners of the registry."""

from __future__ import annotations

from typing import Annotated

import typer

from tamp_cli.console import cli_errors, print_json, stdout


def planners_command(
    as_json: Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of text.")] = False,
) -> None:
    """List the motion planners that --planner accepts."""
    with cli_errors():
        infos = _list()
        if as_json:
            print_json(infos)
            return
        out = stdout()
        if not infos:
            out.print("no motion planners are registered yet")
            return
        width = max(len(i["name"]) for i in infos)
        for info in infos:
            out.print(f"{info['name']:<{width}}  {info['kind']:<4}  {info['description']}")


def _list() -> list[dict[str, str]]:
    try:
        from planners import list_planners
    except ImportError:
        return []
    return [{"name": p.name, "kind": p.kind, "description": p.description} for p in list_planners()]
