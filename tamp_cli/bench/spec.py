"""Plain, picklable descriptions of a benchmark: what to run (experiments and their queries), with which
planners, under which budget, and the deterministic per-run seed.

Nothing here imports OMPL or PyBullet, so these values travel to worker processes and Dask workers as is.
Units: joint-space lengths and distances in radians (L2 over the 7 arm joints), times in seconds.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from tamp_cli.geometry import WorldSpec
from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M
from tamp_cli.world.checkers import DEFAULT_CHECKER

__all__ = [
    "AUTO_HELD",
    "DEFAULT_DISTANCES",
    "DEFAULT_HELD",
    "PAPER_DISTANCES",
    "PAPER_MAX_ITERATIONS",
    "PAPER_SETTINGS",
    "REFERENCE_PLANNER",
    "SUITE_MAX_ITERATIONS",
    "SUITE_TRIALS",
    "BenchConfig",
    "Budget",
    "Experiment",
    "HeldObject",
    "PlannerSpec",
    "Query",
    "Suite",
    "run_seed",
]

FloatArray = NDArray[np.float64]
Suite = Literal["table", "mbm"]

#: Start-goal distances of the source paper's Table I [rad].
PAPER_DISTANCES: tuple[float, ...] = (3.13, 3.16, 3.20, 3.23, 3.27, 3.31, 3.35)
#: The default sweep: the paper's distances plus longer ones that valid pairs in the table scene still
#: reach easily (see docs/benchmark.md, "Distances").
DEFAULT_DISTANCES: tuple[float, ...] = (*PAPER_DISTANCES, 4.0, 5.0, 6.0)
#: The paper's iteration budget per run.
PAPER_MAX_ITERATIONS = 1000
#: ``--paper-settings``: the source project's step (RAI's ``rrt/stepsize``) and joining rule (trees connected
#: within ``stepsize / 4``), given to each of tamp's planners (with the 1000-iteration budget).
PAPER_SETTINGS: tuple[tuple[str, str], ...] = (("range", "0.1"), ("connection_threshold", "0.025"))
#: ``--held`` default: hold :data:`DEFAULT_HELD` in the default scene, nothing in a ``--scenario`` scene.
AUTO_HELD = "auto"
#: The object the arm holds in the default table scene (the held-object phase of ``tamp plan``).
DEFAULT_HELD = "tray1"
#: Default ``trials`` of each suite: pairs per distance (table), runs per problem (mbm) or per scene (scenes).
SUITE_TRIALS: dict[str, int] = {"table": 100, "mbm": 1, "scenes": 1}
#: Default iteration budget of tamp planners in each suite (None: the time limit alone).
SUITE_MAX_ITERATIONS: dict[str, int | None] = {"table": PAPER_MAX_ITERATIONS, "mbm": None, "scenes": None}
#: OMPL's C++ RRTConnect: always benchmarked, the reference column of every ratio.
REFERENCE_PLANNER = "ompl.RRTConnect"


@dataclass(frozen=True)
class PlannerSpec:
    """One benchmarked planner configuration.

    Attributes:
        label: the name in every output (``psbirrt``, ``psbirrt-no_theta_cut``, ``ompl.RRTConnect``); also
            the OMPL planner name, so the Benchmark log calls it ``geometric_<label>``.
        registry_name: the name in :mod:`planners`' registry.
        params: planner parameters (``name -> value`` strings, as ``--param`` gives them).
        tamp: True for planners built from :class:`~planners.settings.PlannerSettings` (tamp's numpy planners
            and plugins): they take an iteration budget and may report statistics (``last_stats``).
    """

    label: str
    registry_name: str
    params: tuple[tuple[str, str], ...] = ()
    tamp: bool = True


@dataclass(frozen=True)
class Budget:
    """Per-run budget: a run stops at whichever limit comes first.

    Attributes:
        time_limit_s: wall-clock limit of one solve [s] (``ompl.tools.Benchmark``'s ``maxTime``).
        max_iterations: iteration budget of tamp planners; None = time only. OMPL's built-in planners take
            no iteration budget, so they are bounded by the time limit alone.
    """

    time_limit_s: float = 5.0
    max_iterations: int | None = PAPER_MAX_ITERATIONS


@dataclass(frozen=True, eq=False)
class Query:
    """One start-goal pair of an experiment.

    Attributes:
        problem: the problem's name (``d=3.13`` for the table suite, ``box_panda/0007`` for MBM).
        trial: the index of the run within the experiment (the pair index for the table suite).
        start / goal: (7,) joint configurations [rad].
        straight_free: the straight start-goal segment is collision-free (None: not known yet; the run
            then checks it).
    """

    problem: str
    trial: int
    start: FloatArray
    goal: FloatArray
    straight_free: bool | None = None

    @property
    def distance(self) -> float:
        """L2 joint-space distance between start and goal [rad]."""
        return float(np.linalg.norm(self.goal - self.start))


@dataclass(frozen=True)
class HeldObject:
    """An object the hand holds during an experiment: its name and the arm configuration at the grasp
    [rad] (the world attaches it there, from the pose the scene gives it)."""

    name: str
    grasp_q: tuple[float, ...]


@dataclass(frozen=True, eq=False)
class Experiment:
    """What one ``ompl.tools.Benchmark`` experiment runs: every planner on every query, in one world.

    Attributes:
        key: a unique, file-name-safe identifier (``table-d3.13``, ``mbm-box_panda-0007``).
        suite: ``table`` or ``mbm``.
        group: what results are grouped by: the distance label (``3.13``) or the MBM set name.
        name: the OMPL experiment name (no spaces: the statistics script keeps only the last word).
        world_spec: the picklable scene; each worker builds (and caches) its own PyBullet world from it.
        queries: the start-goal pairs, fed to successive runs of each planner.
        distance: the requested start-goal distance [rad] (table suite), else None.
        parameters: OMPL experiment parameters ``(name, sql_type, value)``.
        held: the object the hand holds, or None.
    """

    key: str
    suite: Suite
    group: str
    name: str
    world_spec: WorldSpec
    queries: tuple[Query, ...]
    distance: float | None = None
    parameters: tuple[tuple[str, str, str], ...] = ()
    held: HeldObject | None = None


@dataclass(frozen=True)
class BenchConfig:
    """Everything ``tamp bench`` was asked to do (validated by :func:`tamp_cli.bench.api.run_bench`).

    Attributes:
        suite: ``table`` or ``mbm``.
        planners: planner names (registry names, or ``all``); the reference is added automatically.
        params: ``planner:name=value`` strings (``--param``).
        ablate: also run each tamp planner with each of its mechanisms switched off.
        scenario: scene of the table suite (default ``scenarios/table_cleaning.yaml``).
        mbm_path: a MotionBenchMaker set folder, or a folder of sets.
        distances: start-goal distances of the table suite [rad].
        trials: pairs per distance (table) or runs per problem (MBM).
        max_problems: MBM problems per set (first N), None = all.
        seed: the benchmark seed: same seed, same pairs and same per-run seeds.
        budget: the per-run budget.
        workers: local worker processes (1 = in this process).
        scheduler: a Dask scheduler address; runs go to that cluster instead.
        out: output folder.
        check_simplified: also re-check simplified paths with the independent validator.
        simplify: ``light`` or ``max`` (see :class:`tamp_cli.bench.runner.RunOptions`).
        checker: the collision checker the planners use (``--checker``).
        clearance_m: the planning clearance of the planners' checker [m] (``--clearance``; table and mbm
            suites, docs/safety.md); the scenes suite uses each scenario's.
        pairs: ``nontrivial`` (pairs whose straight segment collides) or ``any`` (see
            :mod:`tamp_cli.bench.pairs`).
        endpoints: table suite: ``over-table`` (both ends carry the hand over the work area between the bins
            and the objects, see :func:`tamp_cli.bench.scenes.work_area`) or ``anywhere``.
        held: the object the arm holds in the table scene; :data:`AUTO_HELD` = :data:`DEFAULT_HELD` in the
            default scene and nothing in a ``scenario``; None = nothing.
        paper_settings: give tamp's planners :data:`PAPER_SETTINGS` (the source project's step and joining
            rule) unless ``params`` sets them.
        replace_outputs: ``out`` may hold an earlier benchmark's outputs: they are removed first (``--force``);
            otherwise such a folder is refused.
    """

    suite: Suite = "table"
    planners: tuple[str, ...] = ()
    params: tuple[str, ...] = ()
    ablate: bool = False
    scenario: Path | None = None
    mbm_path: Path | None = None
    distances: tuple[float, ...] = DEFAULT_DISTANCES
    trials: int = 100
    max_problems: int | None = None
    seed: int = 0
    budget: Budget = field(default_factory=Budget)
    workers: int = 1
    scheduler: str | None = None
    out: Path = Path("bench-out")
    check_simplified: bool = False
    simplify: str = "light"
    checker: str = DEFAULT_CHECKER
    clearance_m: float = DEFAULT_CLEARANCE_M
    pairs: str = "nontrivial"
    endpoints: str = "over-table"
    held: str | None = AUTO_HELD
    paper_settings: bool = False
    replace_outputs: bool = False


def run_seed(seed: int, planner: str, problem: str, trial: int) -> int:
    """The seed of one run, a pure function of ``(seed, planner, problem, trial)`` in [0, 2^31 - 2], so a
    run gets the same seed whichever worker runs it and whatever else is benchmarked."""
    digest = hashlib.blake2b(f"{seed}|{planner}|{problem}|{trial}".encode(), digest_size=8).digest()
    return int.from_bytes(digest, "little") % (2**31 - 1)
