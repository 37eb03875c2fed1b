"""Best cost over time (Planner Arena's "progress" view): one series per run, summaries at chosen times,
and the cost-against-time plot.

Sources: tamp's planners report every improvement of their best cost with its time
(``SolveStats.best_cost_history``); OMPL's anytime planners (RRTstar, InformedRRTstar, BITstar, ...) are
sampled by ``ompl.tools.Benchmark``'s progress thread every ``timeBetweenUpdates`` (0.05 s here), which
records their ``best cost`` progress property. Times are seconds from the start of the run.

To compare problems of different scale, :func:`normalized` divides each run's costs by the best final cost
any planner reached on that problem.
"""

from __future__ import annotations

import csv
import io
import math
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "CHECKPOINTS_S",
    "CostSeries",
    "anytime_summary",
    "cost_at",
    "normalized",
    "ompl_cost_series",
    "series_to_csv",
    "solved_share",
    "write_anytime_plot",
]

#: Times [s] at which summary.json reports each planner's best cost.
CHECKPOINTS_S: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0, 5.0)


@dataclass(frozen=True)
class CostSeries:
    """The best cost of one run over time: ``points`` are ``(time [s], cost [rad])`` with rising times and
    falling costs, one per improvement (the first is the first solution)."""

    planner: str
    problem: str
    trial: int
    points: tuple[tuple[float, float], ...]


def _improvements(points: Iterable[tuple[float, float]]) -> tuple[tuple[float, float], ...]:
    out: list[tuple[float, float]] = []
    for t, c in sorted(points):
        if math.isfinite(c) and (not out or c < out[-1][1]):
            out.append((t, c))
    return tuple(out)


def ompl_cost_series(benchmark: Any, experiment: Any, labels: set[str]) -> list[CostSeries]:
    """Series of the OMPL planners ``labels`` from ``benchmark``'s recorded progress (after ``benchmark()``).
    Planners without a ``best cost`` progress property (RRTConnect) give none."""
    out = []
    for planner_exp in benchmark.getRecordedExperimentData().planners:
        label = str(planner_exp.name).removeprefix("geometric_")
        if label not in labels:
            continue
        runs = planner_exp.runs
        for k, samples in enumerate(planner_exp.runsProgressData):
            points = _final_solution(runs[k]) if k < len(runs) else []
            for sample in samples:
                cost_key = next((key for key in sample if str(key).startswith("best cost")), None)
                if cost_key is None or "time REAL" not in sample:
                    continue
                try:
                    points.append((float(sample["time REAL"]), float(sample[cost_key])))
                except ValueError:
                    continue
            query = experiment.queries[k]
            out.append(CostSeries(label, query.problem, query.trial, _improvements(points)))
    return out


def _final_solution(run: Any) -> list[tuple[float, float]]:
    """The run's exact solution as a point (time, length): a planner that finished between two progress
    samples would otherwise have no point at all."""
    try:
        exact = run["solved BOOLEAN"] == "1" and run["approximate solution BOOLEAN"] == "0"
        return [(float(run["time REAL"]), float(run["solution length REAL"]))] if exact else []
    except (KeyError, ValueError):
        return []


def cost_at(series: CostSeries, t: float) -> float:
    """The best cost reached by time ``t`` [s] (inf before the first solution)."""
    best = math.inf
    for time_s, cost in series.points:
        if time_s > t:
            break
        best = cost
    return best


def normalized(series: Sequence[CostSeries]) -> list[CostSeries]:
    """Each series divided by the best final cost any planner reached on its problem (1.0 = that best)."""
    best: dict[str, float] = {}
    for s in series:
        if s.points:
            best[s.problem] = min(best.get(s.problem, math.inf), s.points[-1][1])
    return [
        CostSeries(s.planner, s.problem, s.trial, tuple((t, c / best[s.problem]) for t, c in s.points)) for s in series
    ]


def solved_share(series: Sequence[CostSeries], planner: str, times: Sequence[float]) -> list[float]:
    """Per time in ``times`` [s]: the percentage of ``planner``'s runs with a solution by then. Every run
    counts, including those that never solved (a series without points)."""
    runs = [s for s in series if s.planner == planner]
    if not runs:
        return [math.nan for _ in times]
    return [100.0 * sum(math.isfinite(cost_at(s, t)) for s in runs) / len(runs) for t in times]


def anytime_summary(
    series: Sequence[CostSeries], planners: Sequence[str], times: Sequence[float] = CHECKPOINTS_S
) -> dict[str, Any]:
    """Per planner and checkpoint time: runs, solved runs, the median raw and normalized best cost of the
    solved runs, and the median cost ratio to every other planner over the runs both solved by then."""
    norm = {(s.planner, s.problem, s.trial): s for s in normalized(series)}
    raw = {(s.planner, s.problem, s.trial): s for s in series}
    out: dict[str, Any] = {}
    for planner in planners:
        keys = [k for k in raw if k[0] == planner]
        if not keys:
            continue
        cells = {}
        for t in times:
            costs = [cost_at(raw[k], t) for k in keys]
            solved = [c for c in costs if math.isfinite(c)]
            ncosts = [c for k in keys if math.isfinite(c := cost_at(norm[k], t))]
            ratios = {}
            for other in planners:
                if other == planner:
                    continue
                pair = [
                    cost_at(raw[k], t) / cost_at(raw[o], t)
                    for k in keys
                    if (o := (other, k[1], k[2])) in raw
                    and math.isfinite(cost_at(raw[k], t))
                    and math.isfinite(cost_at(raw[o], t))
                ]
                if pair:
                    ratios[other] = {"median_ratio": statistics.median(pair), "runs": len(pair)}
            cells[f"{t:g}"] = {
                "runs": len(keys),
                "solved": len(solved),
                "median_cost": statistics.median(solved) if solved else None,
                "median_normalized_cost": statistics.median(ncosts) if ncosts else None,
                "cost_ratio": ratios,
            }
        out[planner] = cells
    return out


def series_to_csv(series: Sequence[CostSeries]) -> str:
    """``planner, problem, trial, time_s, best_cost``: one row per improvement."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(("planner", "problem", "trial", "time_s", "best_cost"))
    for s in series:
        for t, c in s.points:
            writer.writerow((s.planner, s.problem, s.trial, repr(t), repr(c)))
    return buf.getvalue()


def write_anytime_plot(
    series: Sequence[CostSeries], planners: Sequence[str], time_limit_s: float, out: Path, note: str = ""
) -> Path:
    """Two panels against time (log scale): the share of runs solved (of all runs in ``series``, unsolved
    ones included), and the median normalized best cost of the runs solved by then, with its interquartile
    band. ``note`` (n, time limit, seed) goes in the title; planners keep the colours of the other plots
    (:func:`tamp_cli.bench.plots.planner_colors`)."""
    import numpy as np

    from tamp_cli.atomic import write_with
    from tamp_cli.bench.plots import MARKERS, planner_colors, pyplot

    plt = pyplot()
    grid = np.geomspace(0.01, time_limit_s, 120)
    norm = normalized(series)
    colors = planner_colors(len(planners))
    fig, (ax_s, ax_c) = plt.subplots(1, 2, figsize=(11, 4.5))
    for k, planner in enumerate(planners):
        runs = [s for s in norm if s.planner == planner]
        if not runs:
            continue
        values = np.array([[cost_at(s, t) for t in grid] for s in runs])
        style = {"color": colors[k], "marker": MARKERS[k % len(MARKERS)], "markevery": 12 + k, "markersize": 5}
        ax_s.plot(grid, solved_share(runs, planner, list(grid)), label=planner, **style)
        med, lo, hi = (np.full(len(grid), np.nan) for _ in range(3))
        for j in range(len(grid)):
            col = values[:, j][np.isfinite(values[:, j])]
            if len(col):
                lo[j], med[j], hi[j] = np.percentile(col, [25, 50, 75])
        ax_c.plot(grid, med, label=planner, **style)
        ax_c.fill_between(grid, lo, hi, color=colors[k], alpha=0.15, linewidth=0)
    ax_s.set(xscale="log", xlabel="time [s]", ylabel="runs solved [%]", title="Solved by time t", ylim=(-2, 102))
    ax_c.set(
        xscale="log",
        xlabel="time [s]",
        ylabel="best cost / best final cost on the problem",
        title="Best cost of the solved runs (median, IQR)",
    )
    for ax in (ax_s, ax_c):
        ax.grid(True, which="both", alpha=0.3)
    ax_c.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)
    if note:
        fig.suptitle(note, fontsize="medium")
    fig.tight_layout()
    try:
        return write_with(out, lambda tmp: fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight"))
    finally:
        plt.close(fig)
