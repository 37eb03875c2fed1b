"""What one benchmark run measures after the planner returned: the independent check of its path, OMPL's
simplification, and the planner's own statistics, gathered into a :class:`~tamp_cli.bench.records.RunRecord`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tamp_cli.bench.benchlog import path_array, status_name
from tamp_cli.bench.records import COUNTER_COLUMNS, RunRecord
from tamp_cli.bench.spec import Budget, Experiment, PlannerSpec
from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M
from tamp_cli.world.checkers import DEFAULT_CHECKER

__all__ = ["SIMPLIFY_MODES", "PlannerFacts", "RunContext", "RunOptions", "measure_run", "simplify"]

FloatArray = NDArray[np.float64]
#: Values of :attr:`RunOptions.simplify`.
SIMPLIFY_MODES = ("light", "max")
_START_TOLERANCE = 1e-6  # [rad] a raw path must start and end at its query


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
        clearance_m: its planning clearance [m], in force from a run's start to the end of its measurement.
    """

    seed: int
    budget: Budget
    check_simplified: bool = False
    simplify: str = "light"
    checker: str = DEFAULT_CHECKER
    clearance_m: float = DEFAULT_CLEARANCE_M


@dataclass(frozen=True)
class PlannerFacts:
    """What the planner itself reported about a run (tamp planners), or what was counted around it.

    Attributes:
        checks / time_in_checks_s: the planner's state checks and their wall time [s].
        iterations: -1 when not reported (OMPL's planners).
        first_solution_time_s: NaN when unsolved or not reported.
        unsmoothed: the path before the planner's own smoothing (PSBi-RRT's θ-cut), or None.
        counters: mechanism counters by :data:`~tamp_cli.bench.records.COUNTER_COLUMNS` name (-1: not reported).
    """

    checks: int
    time_in_checks_s: float
    iterations: int
    first_solution_time_s: float
    unsmoothed: FloatArray | None
    counters: dict[str, int]

    @classmethod
    def from_stats(cls, stats: Any, unsmoothed: FloatArray | None) -> PlannerFacts:
        """From a tamp planner's ``SolveStats`` (and its ``unsmoothed_path``)."""
        first = stats.first_solution_time_s
        counts = stats.counters
        return cls(
            checks=int(stats.n_checks),
            time_in_checks_s=float(stats.time_in_checks_s),
            iterations=int(stats.iterations),
            first_solution_time_s=math.nan if first is None else float(first),
            unsmoothed=unsmoothed,
            counters={name: int(getattr(counts, name)) for name in COUNTER_COLUMNS},
        )

    @classmethod
    def unreported(cls, checks: int, time_in_checks_s: float) -> PlannerFacts:
        """For OMPL's planners: only the checks counted around the run."""
        return cls(checks, time_in_checks_s, -1, math.nan, None, dict.fromkeys(COUNTER_COLUMNS, -1))


@dataclass(frozen=True)
class RunContext:
    """The experiment-wide objects a measurement needs."""

    world: Any
    checker: Any
    si: Any
    options: RunOptions
    experiment: Experiment
    run_seed: int


def _length(path: FloatArray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()) if len(path) > 1 else 0.0


def measure_run(
    ctx: RunContext,
    label: str,
    spec: PlannerSpec,
    query: Any,
    run: Any,
    solved: bool,
    path: Any,
    raw: FloatArray | None,
    facts: PlannerFacts,
) -> RunRecord:
    """Validate, simplify and record one run. ``path`` is the returned ``og.PathGeometric`` and ``raw`` its
    states; a path that does not join the query's start and goal is invalid."""
    from ompl import geometric as og

    from planners.registry import set_ompl_seed
    from tamp_cli.world.recheck.certify import certify_path
    from tamp_cli.world.recheck.validate import validate_path, validate_path_with_bounds

    nan = math.nan
    raw_length = postprocessed_length = simplified_length = nan
    simplified_waypoints = 0
    simplify_time = validate_time = 0.0
    valid = certified = False
    simplified_valid: bool | None = None
    reason = ""
    if solved and raw is not None:
        raw_length = _length(raw)
        if facts.unsmoothed is not None:
            postprocessed_length, raw_length = raw_length, _length(facts.unsmoothed)
        t0 = time.perf_counter()
        if (
            np.abs(raw[0] - query.start).max() > _START_TOLERANCE
            or np.abs(raw[-1] - query.goal).max() > _START_TOLERANCE
        ):
            reason = "the path does not join the query's start and goal"
        else:
            check, samples = validate_path_with_bounds(ctx.world, raw)
            valid, reason = bool(check.ok), str(check.reason)
            if valid:  # from the re-check's samples and their prefilter bounds, as `tamp plan` does
                certificate = certify_path(ctx.world, raw, samples=samples)
                valid, certified = certificate.ok, certificate.certified
                reason = "" if valid else certificate.summary()
        validate_time = time.perf_counter() - t0
        set_ompl_seed((ctx.run_seed + 1) % (2**31 - 1))  # a fresh, reproducible simplifier stream
        simplified = og.PathGeometric(path)
        t0 = time.perf_counter()
        simplify(og.PathSimplifier(ctx.si), simplified, ctx.options.simplify)
        simplify_time = time.perf_counter() - t0
        simple = path_array(simplified, 7)
        simplified_length = _length(simple)
        simplified_waypoints = len(simple)
        if ctx.options.check_simplified:
            simplified_valid = bool(validate_path(ctx.world, simple).ok)
    straight_free = query.straight_free
    if straight_free is None:
        straight_free = bool(ctx.checker.check_motion(query.start, query.goal))
    exp = ctx.experiment
    return RunRecord(
        planner=label,
        planner_base=spec.registry_name,
        suite=exp.suite,
        group=exp.group,
        experiment=exp.key,
        problem=query.problem,
        trial=query.trial,
        seed=ctx.options.seed,
        run_seed=ctx.run_seed,
        solved=solved,
        approximate=run["status ENUM"] == "5",
        valid_independent=valid,
        success=solved and valid,
        status=status_name(int(run["status ENUM"])),
        time_s=float(run["time REAL"]),
        raw_length=raw_length,
        postprocessed_length=postprocessed_length,
        simplified_length=simplified_length,
        simplified_valid_independent=simplified_valid,
        raw_waypoints=0 if raw is None else len(raw),
        simplified_waypoints=simplified_waypoints,
        collision_checks=facts.checks,
        iterations=facts.iterations,
        first_solution_time_s=facts.first_solution_time_s if solved else nan,
        straight_line_free=straight_free,
        time_in_checks_s=facts.time_in_checks_s,
        simplify_time_s=simplify_time,
        validate_time_s=validate_time,
        graph_states=int(run["graph states INTEGER"]),
        requested_distance=exp.distance if exp.distance is not None else nan,
        start_goal_distance=query.distance,
        invalid_reason=reason,
        certified=certified,
        **facts.counters,
    )


def simplify(simplifier: Any, path: Any, mode: str) -> None:
    """Shorten ``path`` in place with OMPL's ``PathSimplifier`` (see :class:`RunOptions`)."""
    if mode == "max":
        simplifier.simplifyMax(path)
        return
    simplifier.reduceVertices(path)
    simplifier.partialShortcutPath(path)
    simplifier.reduceVertices(path)
