"""``ompl.tools.Benchmark`` plumbing: the extra run properties tamp adds to the log, the count of
``Benchmark``'s own post-solve state checks, and the SQLite database made by ``ompl_benchmark_statistics``.

Facts of the ompl 2.0.1 nanobind wheel this relies on (checked in tests/bench):

* pre-run and post-run events are Python callables; the planner they receive is the very object that was
  added (a tamp planner keeps its ``last_stats``);
* the ``RunProperties`` a post-run event receives is a *copy*: writing to it is lost. The experiment data
  returned by ``getRecordedExperimentData()`` is a reference, so properties written there after
  ``benchmark()`` and before ``saveResultsToFile()`` end up in the log (:func:`inject`);
* an exception raised in the pre-run event leaves ``benchmark()`` cleanly (used for Ctrl-C); one raised
  inside a planner's ``solve`` would not (OMPL's progress thread would terminate the process).
"""

from __future__ import annotations

import math
import shutil
import sqlite3
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["STATS_SCRIPT", "benchmark_check_count", "build_database", "inject", "path_array", "status_name"]

FloatArray = NDArray[np.float64]
#: The console script of the OMPL wheel that turns logs into a Planner Arena database.
STATS_SCRIPT = "ompl_benchmark_statistics"
_STATUS: dict[int, str] = {}


def status_name(code: int) -> str:
    """OMPL's name of a ``status ENUM`` value (``Exact solution``, ``Timeout``, ...)."""
    if not _STATUS:
        from ompl import base as ob

        for member in ob.PlannerStatus.PlannerStatusType:
            _STATUS[int(member.value)] = str(ob.PlannerStatus(member).asString())
    return _STATUS.get(code, f"status {code}")


def path_array(path: Any, dof: int) -> FloatArray:
    """The states of an ``og.PathGeometric`` as an (N, dof) array [rad]."""
    n = int(path.getStateCount())
    out = np.empty((n, dof), dtype=np.float64)
    for k in range(n):
        state = path.getState(k)
        for i in range(dof):
            out[k, i] = state[i]
    return out


def benchmark_check_count(path: Any, space: Any, correct: bool, strict: bool, recount: Callable[[int], int]) -> int:
    """State checks ``Benchmark`` made after ``solve`` on a solution ``path``: ``path.check()`` at the
    space's segment-count factor, then again at 4x (``correct solution`` and ``... strict``).

    A check of a valid path costs ``1 + sum(validSegmentCount)`` (OMPL's ``DiscreteMotionValidator``
    tests every segment state once). When a check failed it stopped early; then ``recount(factor)``
    re-runs ``path.check()`` at that factor and returns the number of states it tested.
    """
    factor = int(space.getValidSegmentCountFactor())
    total = 0
    for ok, f in ((correct, factor), (strict, 4 * factor)):
        if not ok:
            total += recount(f)
            continue
        space.setValidSegmentCountFactor(f)
        try:
            total += 1 + sum(
                int(space.validSegmentCount(path.getState(k), path.getState(k + 1)))
                for k in range(int(path.getStateCount()) - 1)
            )
        finally:
            space.setValidSegmentCountFactor(factor)
    return total


def _fmt(value: float) -> str:
    return "inf" if not math.isfinite(value) else repr(float(value))


def run_extras(record: Any) -> dict[str, str]:
    """The properties tamp adds to one run of the log (OMPL log names with their SQL types)."""
    extras = {
        "valid independent BOOLEAN": str(int(record.valid_independent)),
        "success BOOLEAN": str(int(record.success)),
        "certified BOOLEAN": str(int(record.certified)),
        "collision checks INTEGER": str(record.collision_checks),
        "time in checks REAL": _fmt(record.time_in_checks_s),
        "run seed INTEGER": str(record.run_seed),
        "trial INTEGER": str(record.trial),
        "start goal distance REAL": _fmt(record.start_goal_distance),
        "validation time REAL": _fmt(record.validate_time_s),
    }
    if record.iterations >= 0:
        extras["iterations INTEGER"] = str(record.iterations)
    if record.solved:
        extras["simplified solution length REAL"] = _fmt(record.simplified_length)
        extras["simplified solution segments INTEGER"] = str(max(0, record.simplified_waypoints - 1))
        extras["simplification time REAL"] = _fmt(record.simplify_time_s)
    if record.simplified_valid_independent is not None:
        extras["simplified valid independent BOOLEAN"] = str(int(record.simplified_valid_independent))
    return extras


def inject(
    benchmark: Any,
    extras: Mapping[str, Sequence[Mapping[str, str]]],
    progress: Mapping[str, Sequence[Sequence[Mapping[str, str]]]],
) -> int:
    """Write per-run properties (and progress samples) into the benchmark's recorded experiment.

    Args:
        benchmark: the ``ot.Benchmark`` after ``benchmark()``.
        extras: planner label -> one property dict per run, in run order.
        progress: planner label -> one list of progress samples per run (tamp planners only); each sample's
            keys must be the sorted progress property names, ``time REAL`` included.

    Returns the number of runs updated. Raises RuntimeError when a planner's run count does not match.
    """
    updated = 0
    for planner_exp in benchmark.getRecordedExperimentData().planners:
        label = str(planner_exp.name).removeprefix("geometric_")
        runs = planner_exp.runs
        rows = extras.get(label, ())
        if len(rows) != len(runs):
            raise RuntimeError(f"{label}: {len(runs)} recorded runs but {len(rows)} collected records")
        for run, row in zip(runs, rows, strict=True):
            for key, value in row.items():
                run[key] = value
            updated += 1
        samples = progress.get(label)
        if samples:
            names = sorted({key for run_samples in samples for sample in run_samples for key in sample})
            planner_exp.progressPropertyNames = names
            planner_exp.runsProgressData = [list(run_samples) for run_samples in samples]
    return updated


def stats_command() -> list[str] | None:
    """How to run ``ompl_benchmark_statistics``: the console script, or None if it is not installed."""
    script = shutil.which(STATS_SCRIPT)
    if script is None:
        candidate = Path(sys.executable).with_name(STATS_SCRIPT)
        script = str(candidate) if candidate.exists() else None
    return [script] if script else None


def build_database(logs: Sequence[Path], db_path: Path) -> int:
    """Run ``ompl_benchmark_statistics`` on ``logs`` into the new SQLite file ``db_path`` (which Planner
    Arena opens) and return the number of rows of its ``runs`` table.

    Raises:
        RuntimeError: the script is missing or fails (its output is in the message).
    """
    command = stats_command()
    if command is None:
        raise RuntimeError(f"{STATS_SCRIPT} is not installed (it ships with the ompl wheel)")
    db_path.unlink(missing_ok=True)
    done = subprocess.run([*command, *map(str, logs), "-d", str(db_path)], capture_output=True, text=True, check=False)
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"{STATS_SCRIPT} failed ({done.returncode}): {tail[0]}")
    with sqlite3.connect(db_path) as conn:
        (count,) = conn.execute("SELECT COUNT(*) FROM runs").fetchone()
    return int(count)
