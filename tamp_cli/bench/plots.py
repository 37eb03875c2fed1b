"""PNG plots of a benchmark (matplotlib, Agg backend): success and path length per group, and the
distribution of planning times per planner."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tamp_cli.atomic import write_with
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.summary import group_order

__all__ = ["PLOT_FILES", "write_plots"]

#: The files :func:`write_plots` writes.
PLOT_FILES = ("success.png", "path_length.png", "planning_time.png")


def _figure() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _axis(groups: list[str], numeric: bool) -> tuple[list[float], list[str]]:
    if numeric:
        return [float(g) for g in groups], groups
    return [float(i) for i in range(len(groups))], groups


def _is_numeric(groups: list[str]) -> bool:
    try:
        [float(g) for g in groups]
    except ValueError:
        return False
    return True


def write_plots(
    records: Sequence[RunRecord], summary: dict[str, Any], planners: Sequence[str], out: Path
) -> list[Path]:
    """Write the three plots into ``out`` (atomically); returns their paths. Nothing is written without runs."""
    if not records:
        return []
    plt = _figure()
    groups = [g for g in group_order(records)]
    numeric = _is_numeric(groups)
    xs, labels = _axis(groups, numeric)
    xlabel = "start-goal distance [rad]" if numeric else "problem set"
    results = summary["results"]
    written = []

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for planner in planners:
        rates = [100.0 * (results[g][planner]["success_rate"] or 0.0) for g in groups]
        ax.plot(xs, rates, marker="o", label=planner)
    ax.set(
        xlabel=xlabel, ylabel="successful paths [%]", title="Success (exact and independently valid)", ylim=(-2, 102)
    )
    _finish(ax, xs, labels, numeric)
    written.append(_save(fig, out / PLOT_FILES[0], plt))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, planner in enumerate(planners):
        raw = [results[g][planner]["mean_path_length"] for g in groups]
        simple = [results[g][planner]["mean_simplified_length"] for g in groups]
        color = f"C{k % 10}"
        ax.plot(
            xs, [v if v is not None else float("nan") for v in raw], marker="o", color=color, label=f"{planner} (raw)"
        )
        ax.plot(
            xs,
            [v if v is not None else float("nan") for v in simple],
            marker=".",
            linestyle="--",
            color=color,
            label=f"{planner} (simplified)",
        )
    ax.set(xlabel=xlabel, ylabel="mean path length [rad]", title="Path length of successful runs")
    _finish(ax, xs, labels, numeric)
    written.append(_save(fig, out / PLOT_FILES[1], plt))

    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(planners) + 2), 4.5))
    data = [[max(r.time_s, 1e-6) for r in records if r.planner == p] for p in planners]
    ax.boxplot(data, showfliers=True)
    ax.set_xticks(range(1, len(planners) + 1), list(planners), rotation=30, ha="right")
    ax.set_yscale("log")
    ax.set(ylabel="planning time [s]", title="Planning time, all runs")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    written.append(_save(fig, out / PLOT_FILES[2], plt))
    return written


def _finish(ax: Any, xs: list[float], labels: list[str], numeric: bool) -> None:
    if not numeric:
        ax.set_xticks(xs, labels, rotation=20, ha="right")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", ncol=2)
    ax.figure.tight_layout()


def _save(fig: Any, path: Path, plt: Any) -> Path:
    try:
        return write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    finally:
        plt.close(fig)
