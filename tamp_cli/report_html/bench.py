"""report.html of a ``tamp bench`` run: the settings, the results table, the effort table and the plots
(docs/benchmark.md, "Outputs")."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tamp_cli import __version__
from tamp_cli.report_html.page import data_uri, write_page

__all__ = ["bench_context", "write_bench_html"]

#: The plots embedded in the page, in order, with their captions.
PLOTS = (
    ("success.png", "Successful paths per group, with Wilson 95 % intervals"),
    ("path_length.png", "Mean path length of successful runs, with bootstrap 95 % intervals"),
    ("planning_time.png", "Planning time of every run"),
    ("anytime.png", "Best cost over time of the anytime planners"),
)


def bench_context(
    summary: dict[str, Any], planners: Sequence[str], files: Sequence[Path], folder: Path
) -> dict[str, Any]:
    """The template's values: the summary, its rows per group and planner, the plots among ``files`` as
    data URIs, and the other files as links relative to ``folder``."""
    from tamp_cli.bench.summary import ALL_GROUPS
    from tamp_cli.bench.titles import table_title

    by_name = {p.name: p for p in files}
    plots = [
        {"name": name, "caption": caption, "src": data_uri(by_name[name])}
        for name, caption in PLOTS
        if name in by_name and by_name[name].is_file()
    ]
    groups = list(summary["groups"])
    results = summary["results"]
    rows = [{"group": g, "cells": [results[g][p] for p in planners]} for g in groups]
    effort = [
        {"group": g, "planner": p, "c": results[g][p]} for g in [*groups, ALL_GROUPS] if g in results for p in planners
    ]
    links = [{"href": os.path.relpath(p, folder)} for p in files if p.name not in dict(PLOTS) and p.parent == folder]
    return {
        "s": summary,
        "planners": list(planners),
        "title": table_title(summary),
        "first": "distance [rad]" if summary.get("suite") == "table" else "set",
        "rows": rows,
        "effort": effort,
        "plots": plots,
        "files": links,
        "tamp_version": __version__,
    }


def write_bench_html(path: Path, summary: dict[str, Any], planners: Sequence[str], files: Sequence[Path]) -> Path:
    """Write the benchmark's report.html at ``path``, atomically; returns the path.

    Raises:
        OutputError: a plot cannot be read or the page cannot be written.
    """
    return write_page(path, "bench.html.j2", **bench_context(summary, planners, files, path.parent))
