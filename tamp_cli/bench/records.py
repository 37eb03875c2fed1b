"""One row of ``results.csv``: the outcome of one planner on one query."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import astuple, dataclass, fields

__all__ = ["COUNTER_COLUMNS", "CSV_COLUMNS", "TIMING_COLUMNS", "RunRecord", "records_to_csv"]


@dataclass(frozen=True)
class RunRecord:
    """The outcome of one run.

    Attributes:
        planner: the planner configuration's label; ``planner_base`` its registry name.
        suite / group / experiment / problem / trial: where the run belongs (``group`` is the distance
            label or the MBM set).
        seed: the benchmark seed; ``run_seed`` the run's own seed (see :func:`~tamp_cli.bench.spec.run_seed`).
        solved: the planner returned an exact solution (OMPL ``solved``); ``approximate``: only an
            approximate one.
        valid_independent: the raw path passed :func:`tamp_cli.world.recheck.validate.validate_path`; False when
            unsolved.
        success: ``solved and valid_independent`` (what "successful paths" counts).
        status: OMPL's planner status name.
        time_s: planning time measured by ``ompl.tools.Benchmark`` [s].
        raw_length: L2 joint-space length of the planner's own path before any smoothing [rad] (NaN when
            unsolved). For PSBi-RRT this is the joined path *before* its θ-cut, so that every planner's raw
            length is unsmoothed.
        postprocessed_length: length of the path the planner returned after its own smoothing (PSBi-RRT's
            θ-cut) [rad]; NaN for planners that return their raw path.
        simplified_length: length after OMPL's ``PathSimplifier`` (``--simplify``) of the path the planner
            returned [rad] (NaN when unsolved).
        simplified_valid_independent: the simplified path passed the independent check (empty unless
            ``--check-simplified``).
        raw_waypoints / simplified_waypoints: number of states of each path.
        collision_checks: state validity checks made by the planner inside ``solve`` (edge states
            included); Benchmark's own post-solve checks are excluded.
        iterations: the planner's iterations (tamp planners; -1 where OMPL does not report them).
        first_solution_time_s: when the first solution was found, from the start of ``solve`` [s] (tamp
            planners; NaN when unsolved or not reported).
        straight_line_free: the straight start-goal segment is collision-free (the query is trivial).
        rewires ... connections: the planner's mechanism counters
            (:class:`planners.base.Counters`; -1 for OMPL's planners, which do not report them).
        time_in_checks_s: wall time of those checks [s].
        simplify_time_s / validate_time_s: wall time of simplification / independent validation [s].
        graph_states: states in the planner's graph (as reported to Benchmark; 0 for tamp planners).
        requested_distance: the suite's requested start-goal distance [rad] (NaN for MBM).
        start_goal_distance: the query's actual L2 distance [rad].
        invalid_reason: why validation failed (empty otherwise).
        certified: the raw path passed and its edge certificate (:mod:`tamp_cli.world.recheck.certify`)
            shows every edge free everywhere, not only at the re-check's samples. A path whose certificate
            finds a collision between samples fails the independent check.
    """

    planner: str
    planner_base: str
    suite: str
    group: str
    experiment: str
    problem: str
    trial: int
    seed: int
    run_seed: int
    solved: bool
    approximate: bool
    valid_independent: bool
    success: bool
    status: str
    time_s: float
    raw_length: float
    postprocessed_length: float
    simplified_length: float
    simplified_valid_independent: bool | None
    raw_waypoints: int
    simplified_waypoints: int
    collision_checks: int
    iterations: int
    first_solution_time_s: float
    straight_line_free: bool
    rewires: int
    cost_improvements: int
    parent_changes: int
    biased_targets: int
    biased_repeats: int
    elliptical_samples: int
    corrections: int
    waypoints_cut: int
    informed_samples: int
    informed_rejections: int
    connections: int
    time_in_checks_s: float
    simplify_time_s: float
    validate_time_s: float
    graph_states: int
    requested_distance: float
    start_goal_distance: float
    invalid_reason: str = ""
    certified: bool = False

    @property
    def invalid(self) -> bool:
        """Solved, but the path failed the independent check."""
        return self.solved and not self.valid_independent


CSV_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(RunRecord))
#: Columns that measure wall time (they differ between otherwise identical runs).
TIMING_COLUMNS: frozenset[str] = frozenset(
    {"time_s", "time_in_checks_s", "simplify_time_s", "validate_time_s", "first_solution_time_s"}
)
#: The mechanism counters a run record carries (names of :class:`planners.base.Counters` fields).
COUNTER_COLUMNS: tuple[str, ...] = (
    "rewires",
    "cost_improvements",
    "parent_changes",
    "biased_targets",
    "biased_repeats",
    "elliptical_samples",
    "corrections",
    "waypoints_cut",
    "informed_samples",
    "informed_rejections",
    "connections",
)


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def records_to_csv(records: list[RunRecord]) -> str:
    """The CSV text (header + one row per record); booleans as true/false, NaN and None as empty cells."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for record in records:
        writer.writerow([_cell(v) for v in astuple(record)])
    return buf.getvalue()
