"""Titles of a benchmark's result table, shared by the terminal and report.html."""

from __future__ import annotations

from typing import Any

__all__ = ["SUITE_NAMES", "table_title"]

#: What each suite is called in titles.
SUITE_NAMES = {
    "table": "Table suite (the source paper's Table I)",
    "mbm": "MotionBenchMaker suite",
    "scenes": "Scene suite",
}


def table_title(summary: dict[str, Any]) -> str:
    """The main table's title, named after the suite of ``summary`` (its ``suite`` and ``seed`` keys)."""
    suite = str(summary.get("suite", ""))
    name = SUITE_NAMES.get(suite, f"{suite} suite")
    return f"{name}: mean raw path length [rad] and successful paths (seed {summary.get('seed')})"
