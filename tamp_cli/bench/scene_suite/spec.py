"""What the scene benchmark runs: plain, picklable descriptions of its jobs and their results."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

__all__ = ["SceneBenchConfig", "SceneJob", "SceneRecord"]


@dataclass(frozen=True)
class SceneBenchConfig:
    """A ``tamp bench --suite scenes`` run.

    Attributes:
        scenes: a folder of scenario files (every ``*.yaml`` in it, sorted), or None to generate.
        generate: generate this many scenes (seed ``seed``, ``objects`` per scene) instead.
        seed: the generator's seed.
        objects: objects per generated scene (min, max).
        out: the output folder.
        planner / time_limit_s: override the scenarios' motion planner and time per query (None: theirs).
        max_replans: as ``tamp plan --max-replans``.
        paper_runs: how many times the paper's scene runs among the scenes, as the time reference.
        workers: local worker processes; scheduler: a Dask scheduler address (takes precedence).
    """

    out: Path
    scenes: Path | None = None
    generate: int | None = None
    seed: int = 0
    objects: tuple[int, int] = (1, 8)
    planner: str | None = None
    time_limit_s: float | None = None
    max_replans: int = 5
    paper_runs: int = 3
    workers: int = 1
    scheduler: str | None = None


@dataclass(frozen=True)
class SceneJob:
    """One ``tamp plan`` run of the benchmark: the scenario file and where its outputs go."""

    key: str
    path: Path
    out_dir: Path
    is_paper: bool
    planner: str | None
    time_limit_s: float | None
    max_replans: int


@dataclass(frozen=True)
class SceneRecord:
    """The outcome of one scene (one row of results.csv).

    Attributes:
        key: the job's key (the scene name, or ``paper-<k>`` for the reference runs).
        scene / file: the scenario's name and file.
        is_paper: a run of the paper's scene (the time reference), not a benchmark scene.
        objects / bins / floor_bins / faults / stacked / wipe: what the scene holds.
        status: ``success``, ``failed`` (``tamp plan`` exit 1), ``bad_input`` (exit 2) or ``error`` (a bug).
        goals_total / goals_verified: the scenario's goals and how many were verified in simulation.
        failed_goals: the goals not verified (all of them when the run stopped before the check).
        failure_class: see :func:`~tamp_cli.bench.scene_suite.classify.failure_class` (empty on success).
        failed_step: the task-plan step that failed last (empty on success).
        message: the run's final message.
        replans: how many times the run went back to the task planner.
        plan_length: steps of the first task plan.
        task_s / motion_s / execution_s: the run's time in each phase [s]; wall_s: the whole run [s].
    """

    key: str
    scene: str
    file: str
    is_paper: bool
    objects: int
    bins: int
    floor_bins: int
    faults: int
    stacked: bool
    wipe: bool
    status: str
    goals_total: int
    goals_verified: int
    failed_goals: tuple[str, ...]
    failure_class: str
    failed_step: str
    message: str
    replans: int
    plan_length: int
    task_s: float
    motion_s: float
    execution_s: float
    wall_s: float

    @property
    def success(self) -> bool:
        return self.status == "success"
