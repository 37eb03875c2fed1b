"""Aggregate run records into ``summary.json``: per planner and group (distance or MBM set), and overall.

Conventions (docs/benchmark.md, "summary.json"):

* ``solved`` counts *successful* paths: exact solutions that also passed the independent check; a path that
  fails the check is counted in ``invalid_paths`` and not in ``solved``.
* Times, collision checks and iterations are over all runs (a failed run counts with the time and checks
  it spent); path lengths are over successful runs only (null when there is none).
* ``success_rate_ci95`` is the Wilson 95 % interval, ``median_time_ci95`` a seeded bootstrap 95 %
  interval of the median time; ``mean_<counter>`` averages a mechanism counter over the runs reporting it.
* ``*_ratio`` fields divide by the reference planner's value in the same group (null if it is 0 or absent).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from typing import Any

from tamp_cli.bench.intervals import bootstrap_median_interval, wilson_interval
from tamp_cli.bench.records import COUNTER_COLUMNS, RunRecord
from tamp_cli.bench.spec import REFERENCE_PLANNER

__all__ = ["ALL_GROUPS", "SCHEMA_VERSION", "group_order", "summarize", "summary_cell"]

SCHEMA_VERSION = 1
#: Group name of the aggregate over every group.
ALL_GROUPS = "all"
_RATIO_FIELDS = (
    "median_time_s",
    "mean_time_s",
    "median_collision_checks",
    "mean_path_length",
    "mean_simplified_length",
)


def _median(values: Sequence[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def _mean(values: Sequence[float]) -> float | None:
    return float(statistics.fmean(values)) if values else None


def _interval(bounds: tuple[float, float] | None) -> list[float] | None:
    return None if bounds is None else [bounds[0], bounds[1]]


def summary_cell(records: Sequence[RunRecord]) -> dict[str, Any]:
    """The statistics of one planner in one group."""
    runs = len(records)
    good = [r for r in records if r.success]
    times = [r.time_s for r in records]
    iterations = [float(r.iterations) for r in records if r.iterations >= 0]
    counters = {
        f"mean_{name}": _mean([float(v) for r in records if (v := getattr(r, name)) >= 0]) for name in COUNTER_COLUMNS
    }
    return {
        "runs": runs,
        "solved": len(good),
        "success_rate": len(good) / runs if runs else None,
        "success_rate_ci95": _interval(wilson_interval(len(good), runs)),
        "straight_free_fraction": _mean([float(r.straight_line_free) for r in records]),
        "exact_solutions": sum(r.solved for r in records),
        "invalid_paths": sum(r.invalid for r in records),
        "certified_paths": sum(r.certified for r in records),
        "approximate": sum(r.approximate for r in records),
        "median_time_s": _median(times),
        "median_time_ci95": _interval(bootstrap_median_interval(times)),
        "median_first_solution_time_s": _median([r.first_solution_time_s for r in good]),
        "mean_time_s": _mean(times),
        "max_time_s": max(times) if times else None,
        "mean_path_length": _mean([r.raw_length for r in good]),
        "median_path_length": _median([r.raw_length for r in good]),
        "mean_postprocessed_length": _mean(
            [r.postprocessed_length for r in good if not math.isnan(r.postprocessed_length)]
        ),
        "mean_simplified_length": _mean([r.simplified_length for r in good]),
        "median_collision_checks": _median([float(r.collision_checks) for r in records]),
        "mean_collision_checks": _mean([float(r.collision_checks) for r in records]),
        "median_iterations": _median(iterations),
        "mean_time_in_checks_s": _mean([r.time_in_checks_s for r in records]),
        "simplified_invalid_paths": sum(r.simplified_valid_independent is False for r in records),
        **counters,
    }


def _ratio(value: Any, reference: Any) -> float | None:
    if value is None or reference is None or reference == 0 or not math.isfinite(reference):
        return None
    return float(value) / float(reference)


def group_order(records: Iterable[RunRecord]) -> list[str]:
    """Groups in the order they first appear (the order of the sweep)."""
    return list(dict.fromkeys(r.group for r in records))


def summarize(records: Sequence[RunRecord], planners: Sequence[str], meta: dict[str, Any]) -> dict[str, Any]:
    """The ``summary.json`` document.

    Args:
        records: every finished run.
        planners: planner labels in display order (the reference first).
        meta: run metadata copied to the document (suite, seed, budget, ...).
    """
    groups = group_order(records)
    by_key: dict[tuple[str, str], list[RunRecord]] = {}
    for r in records:
        by_key.setdefault((r.group, r.planner), []).append(r)
        by_key.setdefault((ALL_GROUPS, r.planner), []).append(r)
    table: dict[str, dict[str, Any]] = {}
    for group in [*groups, ALL_GROUPS]:
        cells = {p: summary_cell(by_key.get((group, p), [])) for p in planners}
        reference = cells.get(REFERENCE_PLANNER)
        for cell in cells.values():
            for name in _RATIO_FIELDS:
                cell[name.removesuffix("_s") + "_ratio"] = (
                    _ratio(cell[name], reference[name]) if reference is not None else None
                )
        table[group] = cells
    return {
        "schema": SCHEMA_VERSION,
        **meta,
        "reference_planner": REFERENCE_PLANNER,
        "planners": list(planners),
        "groups": groups,
        "total_runs": len(records),
        "results": table,
    }
