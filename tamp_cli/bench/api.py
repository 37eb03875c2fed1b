"""The one library entry point of ``tamp bench``: validate a :class:`BenchConfig`, build the suite's
experiments, run them, and write the outputs."""

from __future__ import annotations

import datetime
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp_cli.bench.anytime import anytime_summary
from tamp_cli.bench.execute import Execution, StopFlag, execute, ignore_sigint, stop_on_sigint
from tamp_cli.bench.outputs import Written, check_writable, write_outputs
from tamp_cli.bench.pairs import PAIR_MODES
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.runner import SIMPLIFY_MODES, ExperimentOutcome, RunOptions
from tamp_cli.bench.scenes import ENDPOINT_MODES
from tamp_cli.bench.selection import resolve_planners
from tamp_cli.bench.spec import PAPER_SETTINGS, BenchConfig, Experiment, PlannerSpec
from tamp_cli.bench.suites import default_scenario, mbm_experiments, table_experiments
from tamp_cli.bench.summary import summarize
from tamp_cli.errors import InputError
from tamp_cli.outdir import BENCH_OUTPUTS, claim_output_dir
from tamp_cli.scenario.limits import MAX_TIME_LIMIT_S
from tamp_cli.shipped import MBM_ENV, resolve_scenario

__all__ = ["BenchHooks", "BenchResult", "default_out_dir", "plan_bench", "run_bench"]


@dataclass
class BenchHooks:
    """Callbacks for progress display (all optional; called in this process).

    Attributes:
        on_start: ``(total_runs, experiments)`` once the suite is built.
        on_record: each finished run.
        on_experiment: each finished experiment.
    """

    on_start: Callable[[int, int], None] | None = None
    on_record: Callable[[RunRecord], None] | None = None
    on_experiment: Callable[[ExperimentOutcome], None] | None = None


@dataclass
class BenchResult:
    """A finished (or interrupted) benchmark.

    Attributes:
        records: every finished run, sorted by experiment, planner and trial.
        summary: the ``summary.json`` document.
        planners: planner labels in display order (the reference first).
        out: the output folder; ``written`` what is in it.
        total_runs: runs the benchmark was asked for; ``interrupted``: it stopped early (Ctrl-C).
    """

    records: list[RunRecord]
    summary: dict[str, Any]
    planners: list[str]
    out: Path
    written: Written
    total_runs: int
    interrupted: bool = False
    experiments: list[str] = field(default_factory=list)


def default_out_dir(suite: str, now: datetime.datetime | None = None) -> Path:
    """``bench-out/<suite>-<YYYYmmdd-HHMMSS>`` in the current folder."""
    stamp = (now or datetime.datetime.now()).strftime("%Y%m%d-%H%M%S")
    return Path("bench-out") / f"{suite}-{stamp}"


#: Upper bounds of the options, so that no value asks for more than a machine can give.
MAX_TRIALS = 100_000
MAX_WORKERS = 256
MAX_ITERATIONS = 1_000_000_000


def _validate(config: BenchConfig, simplify: str) -> None:
    if not 1 <= config.trials <= MAX_TRIALS:
        raise InputError(f"--trials must be within 1..{MAX_TRIALS}, got {config.trials}")
    if not 1 <= config.workers <= MAX_WORKERS:
        raise InputError(f"--workers must be within 1..{MAX_WORKERS}, got {config.workers}")
    budget = config.budget
    if not (math.isfinite(budget.time_limit_s) and 0 < budget.time_limit_s <= MAX_TIME_LIMIT_S):
        raise InputError(f"--time-limit must be > 0 and <= {MAX_TIME_LIMIT_S:g} s, got {budget.time_limit_s:g}")
    if budget.max_iterations is not None and not 1 <= budget.max_iterations <= MAX_ITERATIONS:
        raise InputError(f"--max-iter must be within 1..{MAX_ITERATIONS}, got {budget.max_iterations}")
    if config.suite not in ("table", "mbm"):
        raise InputError(f"--suite {config.suite!r}: valid: mbm, table")
    if config.suite == "table" and not config.distances:
        raise InputError("--distances: give at least one distance")
    if len(config.distances) > MAX_TRIALS:
        raise InputError(f"--distances: at most {MAX_TRIALS} distances")
    if config.max_problems is not None and config.max_problems < 1:
        raise InputError(f"--problems must be >= 1, got {config.max_problems}")
    if simplify not in SIMPLIFY_MODES:
        raise InputError(f"--simplify {simplify!r}: valid: {', '.join(SIMPLIFY_MODES)}")
    if config.endpoints not in ENDPOINT_MODES:
        raise InputError(f"--endpoints {config.endpoints!r}: valid: {', '.join(ENDPOINT_MODES)}")
    if config.pairs not in PAIR_MODES:
        raise InputError(f"--pairs {config.pairs!r}: valid: {', '.join(PAIR_MODES)}")


def plan_bench(config: BenchConfig) -> tuple[list[PlannerSpec], list[Experiment]]:
    """The planner configurations and the experiments of ``config``, without running anything.

    Raises:
        InputError: (and subclasses) an unknown planner, a bad parameter, an unreachable distance, a missing
            or unsupported input file.
    """
    planners = resolve_planners(
        config.planners,
        params=config.params,
        ablate=config.ablate,
        defaults=PAPER_SETTINGS if config.paper_settings else (),
    )
    experiments = table_experiments(config) if config.suite == "table" else mbm_experiments(config)
    return planners, experiments


def run_bench(config: BenchConfig, hooks: BenchHooks | None = None) -> BenchResult:
    """Run the benchmark described by ``config`` and write its outputs into ``config.out``.

    Ctrl-C (SIGINT, main thread) stops it early: finished runs are kept and written, and the result says
    ``interrupted``. A second Ctrl-C (GNU ``timeout -s INT`` sends two: to tamp and to its process group)
    stops the run in progress at once; the finished runs are still written, with further interrupts
    ignored until they are.

    Raises:
        InputError: bad input (exit code 2); OutputError: the output folder cannot be written (exit code 3).
    """
    started = (time.perf_counter(), datetime.datetime.now(datetime.timezone.utc))
    simplify = config.simplify
    _validate(config, simplify)
    hooks = hooks or BenchHooks()
    if not config.replace_outputs:
        claim_output_dir(config.out, BENCH_OUTPUTS, force=False)  # refused before the pairs are drawn
    out = check_writable(config.out)
    planners, experiments = plan_bench(config)
    claim_output_dir(out, BENCH_OUTPUTS, force=True)  # --force: the input is valid, clear the earlier run
    total = sum(len(e.queries) for e in experiments) * len(planners)
    if hooks.on_start is not None:
        hooks.on_start(total, len(experiments))
    options = RunOptions(
        config.seed, config.budget, config.check_simplified, simplify, checker=config.checker,
        clearance_m=config.clearance_m,
    )  # fmt: skip
    flag = StopFlag()
    finished = _Finished(hooks)
    with stop_on_sigint(flag):
        try:
            execution = execute(
                experiments,
                planners,
                options,
                workers=config.workers,
                scheduler=config.scheduler,
                stop=flag,
                on_record=finished.on_record,
                on_experiment=finished.on_experiment,
            )
        except KeyboardInterrupt:  # the second Ctrl-C: keep what finished
            execution = finished.execution()
    with ignore_sigint():
        return _collect(config, simplify, out, planners, experiments, total, execution, started)


class _Finished:
    """The runs and experiments finished so far, as the hooks report them (passed on to ``hooks``)."""

    def __init__(self, hooks: BenchHooks) -> None:
        self.hooks = hooks
        self.records: list[RunRecord] = []
        self.outcomes: dict[str, ExperimentOutcome] = {}

    def on_record(self, record: RunRecord) -> None:
        self.records.append(record)
        if self.hooks.on_record is not None:
            self.hooks.on_record(record)

    def on_experiment(self, outcome: ExperimentOutcome) -> None:
        self.outcomes[outcome.key] = outcome
        if self.hooks.on_experiment is not None:
            self.hooks.on_experiment(outcome)

    def execution(self) -> Execution:
        """An interrupted execution: the finished experiments, and the finished runs of the others."""
        outcomes = dict(self.outcomes)
        for record in self.records:
            if record.experiment not in self.outcomes:
                outcomes.setdefault(record.experiment, ExperimentOutcome(record.experiment, [], None))
                outcomes[record.experiment].records.append(record)
        return Execution(outcomes, interrupted=True)


def _collect(
    config: BenchConfig,
    simplify: str,
    out: Path,
    planners: list[PlannerSpec],
    experiments: list[Experiment],
    total: int,
    execution: Execution,
    started: tuple[float, datetime.datetime],
) -> BenchResult:
    """Order the records, summarize them and write the outputs."""
    labels = [p.label for p in planners]
    rank = {label: i for i, label in enumerate(labels)}
    order = {e.key: i for i, e in enumerate(experiments)}
    records = sorted(
        (r for o in execution.outcomes.values() for r in o.records),
        key=lambda r: (order[r.experiment], rank[r.planner], r.trial),
    )
    logs = {
        e.key: o.log_text
        for e in experiments
        if (o := execution.outcomes.get(e.key)) is not None and o.log_text is not None
    }
    series = [s for e in experiments if (o := execution.outcomes.get(e.key)) is not None for s in o.cost_series]
    meta = _meta(config, simplify, total, execution.interrupted, planners)
    meta["scene"] = _scene(experiments)
    meta.update(_provenance(config, started))
    summary = summarize(records, labels, meta)
    if any(s.points for s in series):
        summary["anytime"] = anytime_summary(series, labels)
    written = write_outputs(out, records, summary, labels, logs, series)
    return BenchResult(
        records, summary, labels, out, written, total, execution.interrupted, [e.key for e in experiments]
    )


def _meta(
    config: BenchConfig, simplify: str, total: int, interrupted: bool, planners: list[PlannerSpec]
) -> dict[str, Any]:
    return {
        "suite": config.suite,
        "seed": config.seed,
        "trials": config.trials,
        "time_limit_s": config.budget.time_limit_s,
        "max_iterations": config.budget.max_iterations,
        "distances": list(config.distances) if config.suite == "table" else None,
        "simplify": simplify,
        "requested_runs": total,
        "interrupted": interrupted,
        "planner_params": {p.label: dict(p.params) for p in planners},
        "length_reported_in_table": "raw",
        "raw_length": "before any smoothing (PSBi-RRT: before its θ-cut)",
        "pairs": config.pairs if config.suite == "table" else None,
        "paper_settings": config.paper_settings,
        "checker": config.checker,
        "clearance_m": config.clearance_m,
    }


def _provenance(config: BenchConfig, started: tuple[float, datetime.datetime]) -> dict[str, Any]:
    """What report.json records too: the versions, the command line, the input paths and the wall time."""
    from tamp_cli.run.report import command_line, versions

    if config.suite == "table":
        inputs = {"scenario": str(resolve_scenario(config.scenario) if config.scenario else default_scenario())}
    else:
        given = config.mbm_path or os.environ.get(MBM_ENV)
        inputs = {"mbm": str(given) if given else "the shipped MotionBenchMaker sample (tamp_cli/data)"}
    return {
        "versions": versions(),
        "command": command_line(),
        "inputs": inputs,
        "started_utc": started[1].isoformat(timespec="seconds"),
        "wall_time_s": round(time.perf_counter() - started[0], 2),
    }


def _scene(experiments: list[Experiment]) -> dict[str, Any]:
    """What the experiments' parameters say about the scene: the held object, the valid-state fraction and,
    per group, the share of the valid pairs drawn whose straight segment was free."""
    out: dict[str, Any] = {"straight_free_fraction": {}, "candidate_pairs": {}}
    for e in experiments:
        params = {name: value for name, _, value in e.parameters}
        if "valid_state_fraction" in params:
            out["valid_state_fraction"] = float(params["valid_state_fraction"])
            out["valid_state_fraction_endpoints"] = float(params["valid_state_fraction_endpoints"])
            out["held_object"] = params.get("held_object")
            out["endpoints"] = params.get("endpoints")
        if "straight_free_fraction" in params:
            out["straight_free_fraction"][e.group] = float(params["straight_free_fraction"])
            out["candidate_pairs"][e.group] = int(params["candidate_pairs"])
    return out
