"""``tamp bench``: benchmark motion planners on the table scene or MotionBenchMaker problems.

Every run goes through ``ompl.tools.Benchmark`` (one experiment per distance or MBM problem, with OMPL's
C++ RRTConnect always as the reference), is validated independently, and is written to ``results.csv``,
``summary.json``, OMPL logs, a Planner Arena database and plots. See docs/benchmark.md.

Importing this package is cheap; OMPL and PyBullet load when a benchmark runs.
"""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
from tamp_cli.bench.api import BenchHooks, BenchResult, default_out_dir, plan_bench, run_bench
from tamp_cli.bench.records import CSV_COLUMNS, TIMING_COLUMNS, RunRecord
from tamp_cli.bench.spec import (
    DEFAULT_DISTANCES,
    PAPER_DISTANCES,
    PAPER_MAX_ITERATIONS,
    REFERENCE_PLANNER,
    BenchConfig,
    Budget,
    run_seed,
)

__all__ = [
    "CSV_COLUMNS",
    "DEFAULT_DISTANCES",
    "PAPER_DISTANCES",
    "PAPER_MAX_ITERATIONS",
    "REFERENCE_PLANNER",
    "TIMING_COLUMNS",
    "BenchConfig",
    "BenchHooks",
    "BenchResult",
    "Budget",
    "RunRecord",
    "default_out_dir",
    "plan_bench",
    "run_bench",
    "run_seed",
]
