"""report.html of a ``tamp plan`` run: status, goals, the task plans, a table of the steps, the pictures
and the unplanned contacts (docs/outputs.md, "report.html")."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_cli.report_html.page import data_uri, write_page

if TYPE_CHECKING:
    from tamp_cli.run.report import RunReport
    from tamp_cli.scenario.model import Scenario

__all__ = ["plan_context", "write_plan_html"]

#: report.outputs keys of the pictures embedded in the page, with their captions.
PICTURES = (
    ("final_png", "The execution world at the end of the run (final.png)"),
    ("coverage_png", "Wipe coverage of the table top (coverage.png)"),
)


def plan_context(report: RunReport, scenario: Scenario, folder: Path) -> dict[str, Any]:
    """The template's values: the report as JSON values, the scenario's goals with their outcome, the
    pictures as data URIs and the other outputs as links relative to ``folder``."""
    from tamp_cli.run.pictures import goal_names

    data = report.as_dict()
    checked = {g["goal"]: g for g in data["goals"]}
    goals = [
        checked.get(name, {"goal": name, "passed": None, "message": "the run stopped before the goals were checked"})
        for name in goal_names(scenario)
    ]
    pictures = []
    for key, caption in PICTURES:
        path = data["outputs"].get(key)
        if path and Path(path).is_file():
            pictures.append({"caption": caption, "src": data_uri(Path(path))})
    files = [
        {"key": key, "href": os.path.relpath(path, folder)}
        for key, path in data["outputs"].items()
        if key not in ("error", "report_html") and key not in dict(PICTURES)
    ]
    recording = data["outputs"].get("recording")
    return {
        "r": data,
        "goals": goals,
        "pictures": pictures,
        "recording": os.path.relpath(recording, folder) if recording else None,
        "files": files,
        "tamp_version": data["versions"]["tamp"],
    }


def write_plan_html(path: Path, report: RunReport, scenario: Scenario) -> Path:
    """Write report.html for ``report`` at ``path``, atomically; returns the path.

    Raises:
        OutputError: a picture cannot be read or the page cannot be written.
    """
    return write_page(path, "plan.html.j2", **plan_context(report, scenario, path.parent))
