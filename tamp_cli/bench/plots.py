"""PNG plots of a benchmark (matplotlib, Agg backend): success and path length per group, and the
distribution of planning times per planner.

* Distances (table suite) are drawn evenly spaced in sweep order, as the rows of the paper's table: each
  planner's points are offset sideways within the distance's slot and carry their own marker, so equal
  values never hide one another. MotionBenchMaker sets are categories: grouped bars.
* Success carries its Wilson 95 % interval (:func:`~tamp_cli.bench.intervals.wilson_interval`), path
  length a seeded bootstrap 95 % interval of the mean (:func:`~tamp_cli.bench.intervals.bootstrap_mean_interval`).
* Every figure names the number of runs, the time limit and the seed; the legend sits outside the axes.
* Planner colours come from :func:`planner_colors`: distinct for up to 20 planners.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tamp_cli.atomic import write_with
from tamp_cli.bench.intervals import bootstrap_mean_interval, wilson_interval
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.summary import group_order

__all__ = ["MARKERS", "PLOT_FILES", "figure_note", "planner_colors", "write_plots"]

#: The files :func:`write_plots` writes.
PLOT_FILES = ("success.png", "path_length.png", "planning_time.png")
#: Markers cycled over the planners (with the colours, a planner is told apart by both).
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")
_DPI = 110


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def planner_colors(n: int) -> list[tuple[float, float, float, float]]:
    """``n`` RGBA colours, all different for ``n`` <= 20: tab10 up to 10, tab20 (dark shades first) up to
    20, evenly spaced hues of the HSV map beyond."""
    from matplotlib import colormaps

    if n <= 10:
        return [colormaps["tab10"](i) for i in range(n)]
    if n <= 20:
        order = list(range(0, 20, 2)) + list(range(1, 20, 2))
        return [colormaps["tab20"](order[i]) for i in range(n)]
    return [colormaps["hsv"](i / n) for i in range(n)]


def figure_note(summary: dict[str, Any], records: Sequence[RunRecord]) -> str:
    """``n = 20 runs per planner and distance; time limit 10 s; seed 3`` for the figures' subtitle."""
    counts: dict[tuple[str, str], int] = {}
    for r in records:
        counts[(r.group, r.planner)] = counts.get((r.group, r.planner), 0) + 1
    lo, hi = min(counts.values(), default=0), max(counts.values(), default=0)
    n = f"{lo}" if lo == hi else f"{lo}-{hi}"
    per = "distance" if summary.get("suite") == "table" else "set"
    limit = summary.get("time_limit_s")
    parts = [f"n = {n} runs per planner and {per}"]
    if limit is not None:
        parts.append(f"time limit {float(limit):g} s")
    if summary.get("max_iterations") is not None:
        parts.append(f"at most {summary['max_iterations']} iterations")
    parts.append(f"seed {summary.get('seed')}")
    if summary.get("interrupted"):
        parts.append("interrupted")
    return "; ".join(parts)


def _is_numeric(groups: list[str]) -> bool:
    try:
        [float(g) for g in groups]
    except ValueError:
        return False
    return True


def _cells(records: Sequence[RunRecord]) -> dict[tuple[str, str], list[RunRecord]]:
    cells: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        cells.setdefault((r.group, r.planner), []).append(r)
    return cells


class _Layout:
    """Where each planner's value for each group is drawn: the groups evenly spaced in sweep order (the
    table suite's distances are unevenly spaced, 3.13 ... 3.75 then 4, 5, 6), each planner shifted
    sideways within its group; points joined by lines for distances, bars for sets."""

    def __init__(self, groups: list[str], planners: Sequence[str]) -> None:
        self.groups, self.planners = groups, list(planners)
        self.numeric = _is_numeric(groups)
        k = max(1, len(self.planners))
        self.centers = [float(i) for i in range(len(groups))]
        # The points of one distance span half the slot; the bars of one set fill 80 % of it.
        self.step = (0.5 if self.numeric else 0.8) / k
        self.width = self.step

    def xs(self, planner_index: int) -> list[float]:
        offset = (planner_index - (len(self.planners) - 1) / 2) * self.step
        return [c + offset for c in self.centers]

    def finish(self, ax: Any, xlabel: str) -> None:
        if not self.numeric:
            ax.set_xticks(self.centers, self.groups, rotation=20, ha="right")
        else:
            ax.set_xticks(self.centers, self.groups)
            ax.set_xlim(-0.5, len(self.groups) - 0.5)
        ax.set_xlabel(xlabel)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


def _draw(
    ax: Any,
    layout: _Layout,
    k: int,
    label: str,
    values: list[float],
    lows: list[float],
    highs: list[float],
    color: Any,
    *,
    hollow: bool = False,
) -> None:
    xs = layout.xs(k)
    v = np.asarray(values, dtype=float)
    err = np.vstack([v - np.asarray(lows, dtype=float), np.asarray(highs, dtype=float) - v])
    err = np.where(np.isfinite(err), np.maximum(err, 0.0), 0.0)
    marker = MARKERS[k % len(MARKERS)]
    if layout.numeric:
        ax.errorbar(
            xs, v, yerr=err, marker=marker, color=color, label=label, capsize=3, linewidth=1.2,
            linestyle="--" if hollow else "-", markerfacecolor="white" if hollow else color, markersize=6,
        )  # fmt: skip
    else:
        ax.bar(
            xs, np.nan_to_num(v), width=layout.width * (0.9 if not hollow else 0.45), color=color,
            alpha=0.45 if hollow else 0.9, label=label, yerr=err, capsize=2, edgecolor="black", linewidth=0.4,
            hatch="//" if hollow else None,
        )  # fmt: skip


def write_plots(
    records: Sequence[RunRecord], summary: dict[str, Any], planners: Sequence[str], out: Path
) -> list[Path]:
    """Write the three plots into ``out`` (atomically); returns their paths. Nothing is written without runs."""
    if not records:
        return []
    plt = pyplot()
    groups = list(group_order(records))
    layout = _Layout(groups, planners)
    xlabel = "start-goal distance [rad] (evenly spaced)" if layout.numeric else "problem set"
    colors = planner_colors(len(planners))
    cells = _cells(records)
    note = figure_note(summary, records)
    width = max(8.0, (0.12 if layout.numeric else 0.35) * len(groups) * len(planners) + 3.0)
    written = []

    fig, ax = plt.subplots(figsize=(width, 4.8))
    for k, planner in enumerate(planners):
        rates, lows, highs = [], [], []
        for g in groups:
            runs = cells.get((g, planner), [])
            good = sum(r.success for r in runs)
            ci = wilson_interval(good, len(runs))
            rates.append(100.0 * good / len(runs) if runs else float("nan"))
            lows.append(100.0 * ci[0] if ci else float("nan"))
            highs.append(100.0 * ci[1] if ci else float("nan"))
        _draw(ax, layout, k, planner, rates, lows, highs, colors[k])
    ax.set(ylabel="successful paths [%] (Wilson 95 % interval)", ylim=(-2, 104))
    ax.set_title(f"Success (exact and independently valid)\n{note}", fontsize="medium")
    layout.finish(ax, xlabel)
    written.append(_save(fig, out / PLOT_FILES[0], plt))

    fig, ax = plt.subplots(figsize=(width, 4.8))
    for k, planner in enumerate(planners):
        for simplified in (False, True):
            means, lows, highs = [], [], []
            for g in groups:
                lengths = [
                    r.simplified_length if simplified else r.raw_length
                    for r in cells.get((g, planner), [])
                    if r.success
                ]
                ci = bootstrap_mean_interval(lengths)
                means.append(float(np.mean(lengths)) if lengths else float("nan"))
                lows.append(ci[0] if ci else float("nan"))
                highs.append(ci[1] if ci else float("nan"))
            label = f"{planner} ({'simplified' if simplified else 'raw'})"
            _draw(ax, layout, k, label, means, lows, highs, colors[k], hollow=simplified)
    ax.set(ylabel="mean path length [rad] (bootstrap 95 % interval)")
    ax.set_title(f"Path length of successful runs\n{note}", fontsize="medium")
    layout.finish(ax, xlabel)
    written.append(_save(fig, out / PLOT_FILES[1], plt))

    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(planners) + 2), 4.8))
    data = [[max(r.time_s, 1e-6) for r in records if r.planner == p] or [float("nan")] for p in planners]
    boxes = ax.boxplot(data, showfliers=True, patch_artist=True)
    for patch, color in zip(boxes["boxes"], colors, strict=True):
        patch.set_facecolor(color)
        patch.set_alpha(0.6)
    ax.set_xticks(range(1, len(planners) + 1), list(planners), rotation=30, ha="right")
    ax.set_yscale("log")
    ax.set(ylabel="planning time [s] (wall time)")
    ax.set_title(f"Planning time, all runs\n{note}", fontsize="medium")
    ax.grid(True, axis="y", alpha=0.3)
    written.append(_save(fig, out / PLOT_FILES[2], plt))
    return written


def _save(fig: Any, path: Path, plt: Any) -> Path:
    try:
        fig.tight_layout()
        return write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=_DPI, bbox_inches="tight"))
    finally:
        plt.close(fig)
