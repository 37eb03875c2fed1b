"""Record tamp planners' statistics in ``ompl.tools.Benchmark`` logs.

Python planners cannot declare OMPL progress properties (no ``addPlannerProgressProperty`` in the
bindings), and the ``RunProperties`` a post-run event receives is a copy, so values written there are lost.
What does work is editing the benchmark's recorded data *after* ``benchmark()`` and before
``saveResultsToFile()``: :class:`BenchmarkRecorder` collects each run's :class:`~planners.base.SolveStats`
in a post-run event and then adds, to every run of a tamp planner,

* run properties ``iterations INTEGER``, ``collision checks INTEGER``, ``time in checks REAL``,
  ``first solution time REAL`` and ``best cost REAL``;
* progress samples ``best cost REAL`` over ``time REAL`` (one per ``interval`` seconds, like OMPL's
  progress thread), which ``ompl_benchmark_statistics`` stores in its ``progress`` table.

Usage::

    bench = ot.Benchmark(ss, "experiment")
    bench.addPlanner(make_planner("rrtstar", si))
    recorder = BenchmarkRecorder(bench, interval=req.timeBetweenUpdates)
    bench.benchmark(req)
    recorder.inject()
    bench.saveResultsToFile("run.log")
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from typing import Any

from planners.base import NumpyPlanner, SolveStats

__all__ = ["BenchmarkRecorder", "progress_samples", "run_properties"]

_log = logging.getLogger(__name__)


def _fmt(value: float | None) -> str:
    return "inf" if value is None or not math.isfinite(value) else repr(float(value))


def run_properties(stats: SolveStats) -> dict[str, str]:
    """The extra per-run properties (OMPL log names with their types)."""
    return {
        "iterations INTEGER": str(stats.iterations),
        "collision checks INTEGER": str(stats.n_checks),
        "time in checks REAL": _fmt(stats.time_in_checks_s),
        "first solution time REAL": _fmt(stats.first_solution_time_s),
        "best cost REAL": _fmt(stats.best_cost),
    }


def progress_samples(stats: SolveStats, interval: float) -> list[dict[str, str]]:
    """Best cost sampled every ``interval`` seconds over the solve time (``inf`` before the first
    solution). Keys are sorted alphabetically, matching the order OMPL writes a sample's values."""
    samples = []
    history = stats.best_cost_history
    k = 0
    best: float | None = None
    steps = max(1, math.ceil(stats.solve_time_s / interval))
    for step in range(1, steps + 1):
        t = min(step * interval, stats.solve_time_s)
        while k < len(history) and history[k][0] <= t:
            best = history[k][1]
            k += 1
        samples.append({"best cost REAL": _fmt(best), "time REAL": repr(t)})
    return samples


class BenchmarkRecorder:
    """Collect tamp planners' per-run statistics and write them into the benchmark's recorded data.

    It installs a post-run event; pass an existing one as ``post_run`` to keep it (called first).
    """

    def __init__(
        self, benchmark: Any, interval: float = 0.05, post_run: Callable[[Any, Any], None] | None = None
    ) -> None:
        if not interval > 0:
            raise ValueError(f"`interval` must be > 0, got {interval!r}")
        self.benchmark = benchmark
        self.interval = interval
        self.runs: dict[str, list[SolveStats | None]] = {}
        self._post_run = post_run
        benchmark.setPostRunEvent(self._on_post_run)

    def _on_post_run(self, planner: Any, run: Any) -> None:
        if self._post_run is not None:
            self._post_run(planner, run)
        if isinstance(planner, NumpyPlanner):
            self.runs.setdefault("geometric_" + planner.getName(), []).append(planner.last_stats)

    def inject(self) -> int:
        """Add the collected statistics to the recorded experiment; returns the number of runs updated.
        Call after ``benchmark()`` and before ``saveResultsToFile()``."""
        updated = 0
        experiment = self.benchmark.getRecordedExperimentData()
        for planner_exp in experiment.planners:
            stats_list = self.runs.get(planner_exp.name)
            if not stats_list:
                continue
            runs = planner_exp.runs
            if len(runs) != len(stats_list):
                _log.warning(
                    "%s: %d recorded runs but %d collected statistics; skipping",
                    planner_exp.name,
                    len(runs),
                    len(stats_list),
                )
                continue
            progress: list[list[dict[str, str]]] = []
            for run, stats in zip(runs, stats_list, strict=True):
                if stats is None:
                    progress.append([])
                    continue
                for key, value in run_properties(stats).items():
                    run[key] = value
                progress.append(progress_samples(stats, self.interval))
                updated += 1
            planner_exp.progressPropertyNames = ["best cost REAL", "time REAL"]  # sorted, see progress_samples
            planner_exp.runsProgressData = progress
        return updated
