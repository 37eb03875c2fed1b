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

import math
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tamp_cli.bench.benchlog import benchmark_check_count, inject, path_array, run_extras, status_name
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.spec import Budget, Experiment, PlannerSpec, run_seed
from tamp_cli.bench.worlds import TimedValidity, cached_world
from tamp_cli.motion.ompl_query import watchdog_of
from tamp_cli.world.checkers import DEFAULT_CHECKER

__all__ = ["SIMPLIFY_MODES", "BenchInterrupted", "ExperimentOutcome", "RunOptions", "run_experiment"]

#: Values of :attr:`RunOptions.simplify`.
SIMPLIFY_MODES = ("light", "max")

_LOCK = threading.Lock()
_START_TOLERANCE = 1e-6  # [rad] a raw path must start and end at its query


class BenchInterrupted(Exception):
    """Raised from the pre-run event to leave ``Benchmark.benchmark()`` early (Ctrl-C)."""


@dataclass
class ExperimentOutcome:
    """What one experiment produced.

    Attributes:
        key: the experiment's key.
        records: one record per finished run, in run order (planner-major, as ``Benchmark`` runs them).
        log_text: the OMPL Benchmark log, or None when the experiment was interrupted.
    """

    key: str
    records: list[RunRecord]
    log_text: str | None

    @property
    def interrupted(self) -> bool:
        return self.log_text is None


@dataclass(frozen=True)
class RunOptions:
    """How runs are measured.

    Attributes:
        seed: the benchmark seed.
        budget: the per-run budget.
        check_simplified: also re-check simplified paths with the independent validator.
        simplify: ``light`` (OMPL ``PathSimplifier``: reduceVertices, partialShortcutPath, reduceVertices) or
            ``max`` (``simplifyMax``: also B-spline smoothing; about 10x the state checks).
        checker: the collision checker the planners use (:data:`tamp_cli.world.checkers.CHECKER_NAMES`).
    """

    seed: int
    budget: Budget
    check_simplified: bool = False
    simplify: str = "light"
    checker: str = DEFAULT_CHECKER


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

    # ------------------------------------------------------------------------------ the experiment
    def run(self) -> ExperimentOutcome:
        from ompl import tools as ot
        from ompl import util as ou

        from planners import make_planner
        from tamp_cli.motion.ompl_query import build_setup

        ou.setLogLevel(ou.LOG_WARN)
        self.world, self.checker = cached_world(self.exp.world_spec, self.options.checker)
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
            inject(bench, self.extras, self.progress)
            return ExperimentOutcome(self.exp.key, self.records, _save_log(bench))
        finally:
            del bench  # free the C++ Benchmark (and its Python callbacks) before the setup it refers to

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
        stats = getattr(planner, "last_stats", None)
        if spec.tamp and stats is not None:
            checks, iterations, in_checks = int(stats.n_checks), int(stats.iterations), float(stats.time_in_checks_s)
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
            checks, iterations = max(0, total - own), -1
            in_checks = float(sum(self.timed.durations[:checks]))
        record = self._measure(label, spec, query, run, solved, path, raw, checks, iterations, in_checks)
        self.records.append(record)
        self.extras[label].append(run_extras(record))
        if spec.tamp and stats is not None:
            from planners.ompl_bench import progress_samples, run_properties

            for key, value in run_properties(stats).items():
                self.extras[label][-1].setdefault(key, value)
            self.progress.setdefault(label, []).append(progress_samples(stats, 0.05))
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

    # ------------------------------------------------------------------------------ measurements
    def _measure(
        self,
        label: str,
        spec: PlannerSpec,
        query: Any,
        run: Any,
        solved: bool,
        path: Any,
        raw: Any,
        checks: int,
        iterations: int,
        in_checks: float,
    ) -> RunRecord:
        from ompl import geometric as og

        from planners.registry import set_ompl_seed
        from tamp_cli.world.recheck.certify import certify_path
        from tamp_cli.world.recheck.validate import validate_path

        nan = math.nan
        raw_length = simplified_length = nan
        simplified_waypoints = 0
        simplify_time = validate_time = 0.0
        valid = certified = False
        simplified_valid: bool | None = None
        reason = ""
        if solved and raw is not None:
            raw_length = float(np.linalg.norm(np.diff(raw, axis=0), axis=1).sum())
            t0 = time.perf_counter()
            if (
                np.abs(raw[0] - query.start).max() > _START_TOLERANCE
                or np.abs(raw[-1] - query.goal).max() > _START_TOLERANCE
            ):
                reason = "the path does not join the query's start and goal"
            else:
                check = validate_path(self.world, raw)
                valid, reason = bool(check.ok), str(check.reason)
                if valid:
                    certificate = certify_path(self.world, raw)
                    valid, certified = certificate.ok, certificate.certified
                    reason = "" if valid else certificate.summary()
            validate_time = time.perf_counter() - t0
            set_ompl_seed((self._seed + 1) % (2**31 - 1))  # a fresh, reproducible simplifier stream
            simplified = og.PathGeometric(path)
            t0 = time.perf_counter()
            _simplify(og.PathSimplifier(self.si), simplified, self.options.simplify)
            simplify_time = time.perf_counter() - t0
            simple = path_array(simplified, 7)
            simplified_length = float(np.linalg.norm(np.diff(simple, axis=0), axis=1).sum())
            simplified_waypoints = len(simple)
            if self.options.check_simplified:
                simplified_valid = bool(validate_path(self.world, simple).ok)
        return RunRecord(
            planner=label,
            planner_base=spec.registry_name,
            suite=self.exp.suite,
            group=self.exp.group,
            experiment=self.exp.key,
            problem=query.problem,
            trial=query.trial,
            seed=self.options.seed,
            run_seed=self._seed,
            solved=solved,
            approximate=run["status ENUM"] == "5",
            valid_independent=valid,
            success=solved and valid,
            status=status_name(int(run["status ENUM"])),
            time_s=float(run["time REAL"]),
            raw_length=raw_length,
            simplified_length=simplified_length,
            simplified_valid_independent=simplified_valid,
            raw_waypoints=0 if raw is None else len(raw),
            simplified_waypoints=simplified_waypoints,
            collision_checks=checks,
            iterations=iterations,
            time_in_checks_s=in_checks,
            simplify_time_s=simplify_time,
            validate_time_s=validate_time,
            graph_states=int(run["graph states INTEGER"]),
            requested_distance=self.exp.distance if self.exp.distance is not None else nan,
            start_goal_distance=query.distance,
            invalid_reason=reason,
            certified=certified,
        )


def _simplify(simplifier: Any, path: Any, mode: str) -> None:
    """Shorten ``path`` in place with OMPL's ``PathSimplifier`` (see :class:`RunOptions`)."""
    if mode == "max":
        simplifier.simplifyMax(path)
        return
    simplifier.reduceVertices(path)
    simplifier.partialShortcutPath(path)
    simplifier.reduceVertices(path)


def _save_log(bench: Any) -> str:
    """The experiment's log, written by ``Benchmark.saveResultsToFile`` into a temporary file and read back."""
    with tempfile.TemporaryDirectory(prefix="tamp-bench-") as tmp:
        target = Path(tmp) / "experiment.log"
        if not bench.saveResultsToFile(str(target)):
            raise RuntimeError("ompl.tools.Benchmark could not save its results")
        return target.read_text(encoding="utf-8")
