"""Run one experiment with ``ompl.tools.Benchmark``: every planner on every query of one scene.

This is the function workers execute (in this process, in local worker processes, or on Dask workers).
For each run the pre-run event puts the next query's start and goal into the problem definition and seeds
the planner from :func:`~tamp_cli.bench.spec.run_seed` (a tamp planner's own generator and OMPL's RNG,
whose samplers are rebuilt at every run because ``Benchmark`` clears the planner first). The post-run event
simplifies the path with a freshly seeded ``PathSimplifier``, validates it independently, and records a
:class:`~tamp_cli.bench.records.RunRecord`. After ``benchmark()`` the records' extra properties are
written into the recorded experiment and the log is saved.

OMPL's global RNG makes a run's result depend on the process-wide seed, so experiments in one process
run one at a time (a lock), which keeps threaded Dask workers deterministic too.
"""

from __future__ import annotations

import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp_cli.bench.anytime import CostSeries, ompl_cost_series
from tamp_cli.bench.benchlog import benchmark_check_count, inject, path_array, run_extras
from tamp_cli.bench.measure import SIMPLIFY_MODES, PlannerFacts, RunContext, RunOptions, measure_run
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.spec import Experiment, PlannerSpec, run_seed
from tamp_cli.bench.worlds import TimedValidity, cached_world
from tamp_cli.motion.ompl_query import watchdog_of

__all__ = ["SIMPLIFY_MODES", "BenchInterrupted", "ExperimentOutcome", "RunOptions", "run_experiment"]

_LOCK = threading.Lock()


class BenchInterrupted(Exception):
    """Raised from the pre-run event to leave ``Benchmark.benchmark()`` early (Ctrl-C)."""


@dataclass
class ExperimentOutcome:
    """What one experiment produced.

    Attributes:
        key: the experiment's key.
        records: one record per finished run, in run order (planner-major, as ``Benchmark`` runs them).
        log_text: the OMPL Benchmark log, or None when the experiment was interrupted.
        cost_series: the best cost over time of every run that reports it (anytime curves).
    """

    key: str
    records: list[RunRecord]
    log_text: str | None
    cost_series: list[CostSeries] = field(default_factory=list)

    @property
    def interrupted(self) -> bool:
        return self.log_text is None


def run_experiment(
    experiment: Experiment,
    planners: list[PlannerSpec],
    options: RunOptions,
    on_run: Callable[[RunRecord], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> ExperimentOutcome:
    """Benchmark ``planners`` on ``experiment`` and return its records and log.

    Args:
        on_run: called with each record as soon as its run is finished.
        should_stop: polled before each run; when it returns True the experiment stops (no log).
    """
    with _LOCK:
        return _Session(experiment, planners, options, on_run, should_stop).run()


class _Session:
    """One ``ot.Benchmark`` over one experiment (the state the two events share)."""

    def __init__(
        self,
        experiment: Experiment,
        planners: list[PlannerSpec],
        options: RunOptions,
        on_run: Callable[[RunRecord], None] | None,
        should_stop: Callable[[], bool] | None,
    ) -> None:
        self.exp = experiment
        self.specs = {spec.label: spec for spec in planners}
        self.order = [spec.label for spec in planners]
        self.options = options
        self.on_run = on_run
        self.should_stop = should_stop
        self.counts: dict[str, int] = dict.fromkeys(self.order, 0)
        self.records: list[RunRecord] = []
        self.extras: dict[str, list[dict[str, str]]] = {label: [] for label in self.order}
        self.progress: dict[str, list[list[dict[str, str]]]] = {}
        self.cost_series: list[CostSeries] = []

    # ------------------------------------------------------------------------------ the experiment
    def run(self) -> ExperimentOutcome:
        from ompl import tools as ot

        from planners import make_planner
        from tamp_cli.motion.ompl_log import apply_ompl_log_level
        from tamp_cli.motion.ompl_query import build_setup

        apply_ompl_log_level()
        self.world, self.checker = cached_world(
            self.exp.world_spec, self.options.checker, self.exp.held, self.options.clearance_m
        )
        self.timed = TimedValidity(self.checker)
        self.ss = build_setup(self.timed)
        self.si = self.ss.getSpaceInformation()
        self.space = self.ss.getStateSpace()
        self._set_query(self.exp.queries[0])
        budget = self.options.budget
        bench = ot.Benchmark(self.ss, self.exp.name)
        try:
            for name, sql_type, value in self.exp.parameters:
                bench.addExperimentParameter(name, sql_type, value)
            bench.addExperimentParameter("bench_seed", "INTEGER", str(self.options.seed))
            bench.addExperimentParameter("max_iterations", "INTEGER", str(budget.max_iterations or 0))
            self.planners = []
            for label in self.order:
                spec = self.specs[label]
                params = dict(spec.params)
                if spec.tamp and budget.max_iterations is not None:
                    params.setdefault("max_iterations", str(budget.max_iterations))
                planner = make_planner(spec.registry_name, self.si, params, checker=self.checker)
                planner.setName(label)
                self.planners.append(planner)  # keep the Python objects alive
                bench.addPlanner(planner)
            bench.setPreRunEvent(self._pre_run)
            bench.setPostRunEvent(self._post_run)
            request = ot.Request(float(budget.time_limit_s), 4096.0, len(self.exp.queries), 0.05, False, False, False)
            try:
                bench.benchmark(request)
            except BenchInterrupted:
                return ExperimentOutcome(self.exp.key, self.records, None)
            self.cost_series += ompl_cost_series(bench, self.exp, {s.label for s in self.specs.values() if not s.tamp})
            inject(bench, self.extras, self.progress)
            return ExperimentOutcome(self.exp.key, self.records, _save_log(bench), self.cost_series)
        finally:
            del bench  # free the C++ Benchmark (and its Python callbacks) before the setup it refers to
            self._release()

    def _release(self) -> None:
        """Free the planners and the setup now: a planner's internal graph (BIT*'s) holds the setup's
        SpaceInformation, which nanobind would otherwise report as leaked at exit."""
        for planner in getattr(self, "planners", []):
            planner.clear()
        self.planners = []
        self.ss.clear()
        del self.ss, self.si, self.space

    def _set_query(self, query: Any) -> None:
        a, b = self.space.allocState(), self.space.allocState()
        for i in range(len(query.start)):
            a[i] = float(query.start[i])
            b[i] = float(query.goal[i])
        self.ss.setStartAndGoalStates(a, b)

    # ------------------------------------------------------------------------------ events
    def _pre_run(self, planner: Any) -> None:
        from planners.registry import set_ompl_seed

        if self.should_stop is not None and self.should_stop():
            raise BenchInterrupted(self.exp.key)
        label = str(planner.getName())
        j = self.counts[label]
        self.counts[label] = j + 1
        query = self.exp.queries[j]
        self._set_query(query)
        seed = run_seed(self.options.seed, label, query.problem, query.trial)
        if hasattr(planner, "reseed"):
            planner.reseed(seed)
        set_ompl_seed(seed)
        self.timed.reset()
        self._seed = seed
        self.checker.begin_motion(query.start, query.goal)  # the planning clearance, as in tamp plan
        watchdog_of(self.ss).arm(self.options.budget.time_limit_s)

    def _post_run(self, planner: Any, run: Any) -> None:
        label = str(planner.getName())
        spec = self.specs[label]
        query = self.exp.queries[self.counts[label] - 1]
        watchdog = watchdog_of(self.ss)
        watchdog.disarm()
        solved = run["solved BOOLEAN"] == "1" and not watchdog.fired  # an overrun run is a timeout
        path = self.ss.getSolutionPath() if self.ss.haveSolutionPath() else None
        raw = path_array(path, 7) if path is not None else None
        stats = getattr(planner, "last_stats", None) if spec.tamp else None
        if stats is not None:
            facts = PlannerFacts.from_stats(stats, getattr(planner, "unsmoothed_path", None))
        else:
            total = len(self.timed.durations)
            own = (
                0
                if path is None
                else benchmark_check_count(
                    path,
                    self.space,
                    run["correct solution BOOLEAN"] == "1",
                    run["correct solution strict BOOLEAN"] == "1",
                    lambda f: self._recount(path, f),
                )
            )
            checks = max(0, total - own)
            facts = PlannerFacts.unreported(checks, float(sum(self.timed.durations[:checks])))
        context = RunContext(self.world, self.checker, self.si, self.options, self.exp, self._seed)
        try:
            record = measure_run(context, label, spec, query, run, solved, path, raw, facts)
        finally:
            self.checker.end_motion()
        self.records.append(record)
        self.extras[label].append(run_extras(record))
        if stats is not None:
            from planners.ompl_bench import progress_samples, run_properties

            for key, value in run_properties(stats).items():
                self.extras[label][-1].setdefault(key, value)
            self.progress.setdefault(label, []).append(progress_samples(stats, 0.05))
            self.cost_series.append(CostSeries(label, query.problem, query.trial, tuple(stats.best_cost_history)))
        if self.on_run is not None:
            self.on_run(record)

    def _recount(self, path: Any, factor: int) -> int:
        before = len(self.timed.durations)
        old = self.space.getValidSegmentCountFactor()
        self.space.setValidSegmentCountFactor(factor)
        try:
            path.check()
        finally:
            self.space.setValidSegmentCountFactor(old)
        return len(self.timed.durations) - before


def _save_log(bench: Any) -> str:
    """The experiment's log, written by ``Benchmark.saveResultsToFile`` into a temporary file and read back."""
    with tempfile.TemporaryDirectory(prefix="tamp-bench-") as tmp:
        target = Path(tmp) / "experiment.log"
        if not bench.saveResultsToFile(str(target)):
            raise RuntimeError("ompl.tools.Benchmark could not save its results")
        return target.read_text(encoding="utf-8")
