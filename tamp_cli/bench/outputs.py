"""Write a benchmark's output folder; every file goes through :mod:`tamp_cli.atomic`.

Layout (docs/benchmark.md, "Outputs")::

    results.csv          one row per run
    summary.json         per planner and group, plus "all"
    logs/<key>.log       the ompl.tools.Benchmark log of each complete experiment
    benchmark.db         ompl_benchmark_statistics' SQLite database of those logs (Planner Arena)
    success.png, path_length.png, planning_time.png
    report.html          the tables and plots in one self-contained page
    progress.csv, anytime.png   best cost over time of the runs that report it (anytime planners)
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp_cli.atomic import ensure_dir, write_json, write_text, write_with
from tamp_cli.bench.anytime import CostSeries, series_to_csv, write_anytime_plot
from tamp_cli.bench.benchlog import build_database
from tamp_cli.bench.plots import figure_note, write_plots
from tamp_cli.bench.records import RunRecord, records_to_csv
from tamp_cli.errors import OutputError

__all__ = ["Written", "check_writable", "write_outputs"]


@dataclass
class Written:
    """What :func:`write_outputs` wrote.

    Attributes:
        files: every file written.
        logs: the Benchmark logs.
        database: the SQLite database, or None when it could not be built (see ``warnings``).
        database_runs: rows of its ``runs`` table.
        warnings: one-line problems that did not stop the outputs (e.g. the stats script is missing).
    """

    files: list[Path] = field(default_factory=list)
    logs: list[Path] = field(default_factory=list)
    database: Path | None = None
    database_runs: int = 0
    warnings: list[str] = field(default_factory=list)


def check_writable(out: Path) -> Path:
    """Create ``out`` and prove a file can be written in it, before any run starts.

    Raises:
        OutputError: the folder cannot be created or written (exit code 3).
    """
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: exists and is not a folder")
    ensure_dir(out)
    try:
        fd, probe = tempfile.mkstemp(prefix=".write-test-", dir=out)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(f"{out}: output folder is not writable ({exc.strerror or exc})") from exc
    return out


def write_outputs(
    out: Path,
    records: list[RunRecord],
    summary: dict[str, Any],
    planners: list[str],
    logs: dict[str, str],
    cost_series: list[CostSeries] | None = None,
) -> Written:
    """Write every output for ``records`` and the complete experiments' ``logs`` (key -> log text).

    Raises:
        OutputError: a file cannot be written.
    """
    written = Written()
    written.files.append(write_text(out / "results.csv", records_to_csv(records)))
    written.files.append(write_json(out / "summary.json", summary))
    for key, text in logs.items():
        written.logs.append(write_text(out / "logs" / f"{key}.log", text))
    written.files += written.logs
    if written.logs:
        db = out / "benchmark.db"
        try:
            counts: list[int] = []
            write_with(db, lambda tmp: counts.append(build_database(written.logs, tmp)))
            written.database, written.database_runs = db, counts[0]
            written.files.append(db)
        except RuntimeError as exc:
            written.warnings.append(f"{db}: not built: {exc}")
    # Unsolved runs have no points: progress.csv has no row for them, but the plot must count them, or its
    # "solved by time t" would be a share of the runs that were solved in the end.
    series = list(cost_series or [])
    solved = [s for s in series if s.points]
    if solved:
        written.files.append(write_text(out / "progress.csv", series_to_csv(solved)))
    try:
        written.files += write_plots(records, summary, planners, out)
        if solved:
            limit = float(summary.get("time_limit_s") or max(t for s in solved for t, _ in s.points))
            note = figure_note(summary, records)
            written.files.append(write_anytime_plot(series, planners, limit, out / "anytime.png", note))
    except ImportError as exc:  # matplotlib is a core dependency; keep the data if it is broken
        written.warnings.append(f"plots not written: {exc}")
    from tamp_cli.report_html import write_bench_html

    written.files.append(write_bench_html(out / "report.html", summary, planners, written.files))
    return written
