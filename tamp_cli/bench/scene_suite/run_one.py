"""One scene of the benchmark: ``tamp plan`` through the library, timed, and summarized as a record.

This is what workers execute (in this process, in local worker processes, or on Dask workers).
"""

from __future__ import annotations

import json
import logging
import time
import traceback
from typing import Any

from tamp_cli.bench.scene_suite.classify import failed_goals, failure_class
from tamp_cli.bench.scene_suite.spec import SceneJob, SceneRecord
from tamp_cli.errors import TampError

__all__ = ["run_scene_job", "warm_up"]

log = logging.getLogger(__name__)


def warm_up() -> None:
    """Import what every run needs, so the first timed run does not pay for it."""
    import ompl.geometric  # noqa: F401
    import unified_planning.shortcuts  # noqa: F401

    import tamp_cli.run.pipeline  # noqa: F401


def _goal_names(scenario: Any) -> list[str]:
    goals = [f"in_bin({o}, {b})" for o, b in scenario.goals.in_bin.items()]
    if scenario.goals.clean is not None:
        goals.append(f"clean({scenario.goals.clean.table})")
    return goals


def run_scene_job(job: SceneJob) -> SceneRecord:
    """Run ``job`` and return its record; never raises for a failed or invalid scene."""
    from tamp_cli.run.options import RunOptions
    from tamp_cli.run.pipeline import run_scenario
    from tamp_cli.scenario import load_scenario

    t0 = time.perf_counter()
    try:
        scenario = load_scenario(job.path)
    except TampError as exc:
        return _bare(job, "bad_input", exc.message, time.perf_counter() - t0)
    options = RunOptions.resolve(
        scenario,
        planner=job.planner,
        time_limit_s=job.time_limit_s,
        max_replans=job.max_replans,
        out_dir=job.out_dir,
        render=False,
    )
    try:
        report = run_scenario(scenario, options, scenario_file=str(job.path)).as_dict()
    except TampError as exc:
        return _bare(job, "bad_input", exc.message, time.perf_counter() - t0, scenario)
    except Exception as exc:  # a bug: keep the benchmark going and show it in the results
        log.error("%s: %s", job.path, traceback.format_exc())
        return _bare(job, "error", f"{type(exc).__name__}: {exc}", time.perf_counter() - t0, scenario)
    wall = time.perf_counter() - t0
    cls, step = failure_class(report)
    goals = report.get("goals") or []
    plans = report.get("attempts") or []
    times = report.get("times_s", {})
    return SceneRecord(
        key=job.key,
        scene=scenario.name,
        file=str(job.path),
        is_paper=job.is_paper,
        **_composition(scenario),
        status="success" if report["status"] == "success" else "failed",
        goals_total=len(_goal_names(scenario)),
        goals_verified=sum(1 for g in goals if g.get("passed")),
        failed_goals=failed_goals(report, _goal_names(scenario)),
        failure_class=cls,
        failed_step=step,
        message=str(report.get("message", "")),
        replans=int(report.get("replans", 0)),
        plan_length=len(plans[0]["plan"]) if plans else 0,
        task_s=float(times.get("task", 0.0)),
        motion_s=float(times.get("motion", 0.0)),
        execution_s=float(times.get("execution", 0.0)),
        wall_s=wall,
    )


def _composition(scenario: Any) -> dict[str, Any]:
    return {
        "objects": len(scenario.objects),
        "bins": len(scenario.bins),
        "floor_bins": sum(1 for b in scenario.bins if abs(b.pose.position_m[2]) < 1e-6),
        "faults": len(scenario.faults),
        "stacked": bool(_stacked(scenario)),
        "wipe": scenario.goals.clean is not None,
    }


def _stacked(scenario: Any) -> bool:
    from tamp_cli.scenario.relations import stacked_pairs

    return bool(stacked_pairs(scenario))


def _bare(job: SceneJob, status: str, message: str, wall: float, scenario: Any = None) -> SceneRecord:
    composition = (
        _composition(scenario)
        if scenario is not None
        else {"objects": 0, "bins": 0, "floor_bins": 0, "faults": 0, "stacked": False, "wipe": False}
    )
    goals = _goal_names(scenario) if scenario is not None else []
    return SceneRecord(
        key=job.key,
        scene=scenario.name if scenario is not None else job.path.stem,
        file=str(job.path),
        is_paper=job.is_paper,
        **composition,
        status=status,
        goals_total=len(goals),
        goals_verified=0,
        failed_goals=tuple(goals),
        failure_class=f"{status}:{'scenario' if status == 'bad_input' else 'exception'}",
        failed_step="",
        message=message,
        replans=0,
        plan_length=0,
        task_s=0.0,
        motion_s=0.0,
        execution_s=0.0,
        wall_s=wall,
    )


def read_report(path: str) -> dict[str, Any]:
    """A run's report.json (for tools that re-classify finished runs)."""
    with open(path, encoding="utf-8") as fh:
        data: dict[str, Any] = json.load(fh)
    return data
