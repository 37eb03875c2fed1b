"""The library entry point of ``tamp bench --suite scenes``: build the jobs, run them, write the outputs.

Outputs (docs/scenes.md)::

    results.csv      one row per run (the paper scene's reference runs flagged ``is_paper``)
    summary.json     success rate, failures by class, replans, time against the paper scene
    report.html      the summary, the failures and one row per scene, linked to each run's report.html
    scenes/          the generated scenario files (with --generate)
    runs/<key>/      each run's report.json, trajectory.json, PDDL and coverage.png
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tamp_cli.atomic import write_json, write_text
from tamp_cli.bench.execute import StopFlag, ignore_sigint, stop_on_sigint
from tamp_cli.bench.outputs import check_writable
from tamp_cli.bench.scene_suite.execute import run_jobs
from tamp_cli.bench.scene_suite.spec import SceneBenchConfig, SceneJob, SceneRecord
from tamp_cli.bench.scene_suite.summary import records_to_csv, summarize_scenes
from tamp_cli.errors import InputError

__all__ = ["SceneBenchResult", "run_scene_bench", "scene_jobs"]


@dataclass
class SceneBenchResult:
    """A finished (or interrupted) scene benchmark: its records, summary and output folder."""

    records: list[SceneRecord]
    summary: dict[str, Any]
    out: Path
    total: int
    interrupted: bool = False


def _scene_files(config: SceneBenchConfig, out: Path) -> list[Path]:
    if config.generate is not None:
        if config.scenes is not None:
            raise InputError("--suite scenes: give a folder of scenes or --generate N, not both")
        from tamp_cli.generate import generate_scenes, write_scenes

        return write_scenes(generate_scenes(config.seed, config.generate, config.objects), out / "scenes")
    if config.scenes is None:
        raise InputError("--suite scenes needs a folder of scenario files or --generate N")
    if not config.scenes.is_dir():
        raise InputError(f"{config.scenes}: no such folder (expected a folder of scenario .yaml files)")
    files = sorted(config.scenes.glob("*.yaml"))
    if not files:
        raise InputError(f"{config.scenes}: no scenario files (*.yaml) in it")
    return files


def scene_jobs(config: SceneBenchConfig, out: Path) -> list[SceneJob]:
    """The runs of the benchmark: every scene, with the paper's scene at the start, middle and end."""
    from tamp_cli.bench.suites import default_scenario

    files = _scene_files(config, out)

    def job(key: str, path: Path, paper: bool) -> SceneJob:
        return SceneJob(key, path, out / "runs" / key, paper, config.planner, config.time_limit_s, config.max_replans)

    jobs = [job(p.stem, p, False) for p in files]
    if len({j.key for j in jobs}) != len(jobs):
        raise InputError("--suite scenes: two scenario files have the same name")
    n = max(config.paper_runs, 0)
    # Paper run k goes before scene round(k * L / (n - 1)): the first at the start, the last at the end.
    before = [round(k * len(jobs) / (n - 1)) if n > 1 else 0 for k in range(n)]
    ordered: list[SceneJob] = []
    for i in range(len(jobs) + 1):
        ordered += [job(f"paper-{k + 1}", default_scenario(), True) for k in range(n) if before[k] == i]
        if i < len(jobs):
            ordered.append(jobs[i])
    return ordered


def run_scene_bench(
    config: SceneBenchConfig,
    on_start: Callable[[int], None] | None = None,
    on_record: Callable[[SceneRecord], None] | None = None,
) -> SceneBenchResult:
    """Run the scene benchmark of ``config`` and write results.csv and summary.json into ``config.out``.

    Raises:
        InputError: bad options or a missing folder (exit 2); OutputError: the output folder (exit 3).
    """
    if config.workers < 1:
        raise InputError(f"--workers must be >= 1, got {config.workers}")
    if config.generate is not None and config.generate < 1:
        raise InputError(f"--generate must be >= 1, got {config.generate}")
    out = check_writable(config.out)
    jobs = scene_jobs(config, out)
    if on_start is not None:
        on_start(len(jobs))
    t0 = time.perf_counter()
    flag = StopFlag()
    finished: list[SceneRecord] = []

    def record(r: SceneRecord) -> None:
        finished.append(r)
        if on_record is not None:
            on_record(r)

    with stop_on_sigint(flag):
        try:
            records = run_jobs(jobs, workers=config.workers, scheduler=config.scheduler, stop=flag, on_record=record)
        except KeyboardInterrupt:  # a second Ctrl-C (GNU timeout -s INT sends two): keep what finished
            order = {job.key: i for i, job in enumerate(jobs)}
            records = sorted(finished, key=lambda r: order[r.key])
    meta = {
        "seed": config.seed,
        "generated": config.generate,
        "objects": list(config.objects) if config.generate is not None else None,
        "scene_folder": str(config.scenes) if config.scenes is not None else str(out / "scenes"),
        "planner": config.planner,
        "time_limit_s": config.time_limit_s,
        "max_replans": config.max_replans,
        "workers": config.workers,
        "interrupted": flag.is_set(),
        "requested_runs": len(jobs),
        "command": " ".join(sys.argv),
        "wall_time_s": round(time.perf_counter() - t0, 2),
        "versions": _versions(),
    }
    summary = summarize_scenes(records, meta)
    with ignore_sigint():  # the finished rows get written, whatever Ctrl-Cs follow
        write_text(out / "results.csv", records_to_csv(records))
        write_json(out / "summary.json", summary)
        from tamp_cli.report_html import write_scenes_html

        write_scenes_html(out / "report.html", summary, records)
    return SceneBenchResult(records, summary, out, len(jobs), flag.is_set())


def _versions() -> dict[str, str]:
    from tamp_cli.run.report import versions

    return versions()
