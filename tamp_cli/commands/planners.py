"""``tamp planners``: list the motion planners of the registry."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from tamp_cli.console import cli_errors, print_json, stdout


def planners_command(
    settings: Annotated[bool, typer.Option("--settings", "-s", help="Also list each planner's settings.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print machine-readable JSON instead of text.")] = False,
) -> None:
    """List the motion planners that --planner accepts (tamp's own, OMPL's built-ins and plugins)."""
    with cli_errors():
        infos = _list()
        if as_json:
            print_json(infos)
            return
        out = stdout()
        width = max(len(i["name"]) for i in infos)
        kind_width = max(len(i["kind"]) for i in infos)
        for info in infos:
            out.print(f"{info['name']:<{width}}  {info['kind']:<{kind_width}}  {info['description']}")
            if settings:
                for p in info["params"]:
                    within = f", within {p['range']}" if p["range"] is not None else ""
                    out.print(f"    --param {p['name']}=<{p['type']}>  default {p['default']}{within}: {p['doc']}")


def _list() -> list[dict[str, Any]]:
    """Every planner with its settings; OMPL built-ins' defaults read from OMPL on the Panda's joint box."""
    from planners import list_planners
    from planners.ompl_defaults import ompl_defaults
    from tamp_cli.world.robot import arm_bounds

    lower, upper = arm_bounds()
    builtin = ompl_defaults([float(v) for v in lower], [float(v) for v in upper])
    return [
        {
            "name": p.name,
            "kind": p.kind,
            "description": p.description,
            "params": [
                {
                    "name": q.name,
                    "type": q.type,
                    "default": builtin.get(p.name, {}).get(q.name, q.default) if p.kind == "ompl" else q.default,
                    "range": None if q.range is None else str(q.range),
                    "doc": q.doc,
                }
                for q in p.params
            ],
        }
        for p in list_planners()
    ]
