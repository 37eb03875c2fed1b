"""A plain summary of a scenario, for ``tamp validate`` and reports."""

from __future__ import annotations

from typing import Any

from tamp_cli.scenario.model import Scenario


def summarize(scenario: Scenario) -> dict[str, Any]:
    """Counts, names and ordering constraints of a loaded scenario (JSON-ready)."""
    return {
        "name": scenario.name,
        "description": scenario.description,
        "robot": scenario.robot.model,
        "table": scenario.table.name,
        "bins": scenario.bin_names(),
        "objects": scenario.object_names(),
        "tools": [scenario.tools.gripper, scenario.tools.sponge.name],
        "goals": {
            "in_bin": dict(scenario.goals.in_bin),
            "clean": scenario.goals.clean.table if scenario.goals.clean else None,
        },
        "after": {o.name: list(o.after) for o in scenario.objects if o.after},
        "wipe_after": list(scenario.wipe_after()),
        "planning": scenario.planning.model_dump(),
    }
