"""Same seed, same run: the task plan, the executed waypoints and the report (apart from wall-clock times).

Two levels. A whole `tamp plan` of the paper scene with the default planner (psbirrt), twice in the same
process. In the shipped scenes every free motion turns out to be a straight joint-space line, so that
comparison cannot see a planner's randomness; hence also single OMPL queries whose straight line is
blocked, repeated in one process, where it can.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from tamp_cli.motion.ompl_query import MotionStatus, plan_motion
from tamp_cli.scenario import Scenario
from tamp_cli.world.collision import CollisionChecker
from tests.conftest import PAPER_SCENARIO
from tests.run.conftest import PlanRunner

#: Fields that hold wall-clock times, or that name the process, the machine or the output folder.
UNSTABLE = {"times_s", "versions", "command", "outputs"}
#: Fields ending in ``_s`` that are simulated or configured times, hence reproducible; every other ``*_s``
#: field is a wall-clock measurement.
REPRODUCIBLE_S = {"sim_time_s", "planned_duration_s", "time_limit_s"}

#: From the paper scene's home configuration the straight line to this one hits the scene, so a planner
#: has to search (found by seeded sampling; the test asserts it is still blocked).
DETOUR_GOAL = np.array([0.226, -0.202, 2.498, -2.95, 1.344, 2.299, -2.733])


def normalized(value: Any) -> Any:
    """``value`` without its unstable and wall-clock fields; ``options.out_dir`` blanked."""
    if isinstance(value, dict):
        out = {
            k: normalized(v)
            for k, v in value.items()
            if k not in UNSTABLE and not (k.endswith("_s") and k not in REPRODUCIBLE_S)
        }
        if "out_dir" in out:
            out["out_dir"] = None
        return out
    if isinstance(value, list):
        return [normalized(v) for v in value]
    return value


def test_normalized_strips_only_what_varies() -> None:
    report = {
        "times_s": {"task": 1.0},
        "command": "tamp plan x",
        "options": {"out_dir": "/tmp/a", "time_limit_s": 5.0, "seed": 0},
        "actions": [{"planning_time_s": 0.1, "segments": [{"sim_time_s": 1.5}], "collision_checks": 3}],
    }
    assert normalized(report) == {
        "options": {"out_dir": None, "time_limit_s": 5.0, "seed": 0},
        "actions": [{"segments": [{"sim_time_s": 1.5}], "collision_checks": 3}],
    }


def test_same_seed_twice_gives_the_same_run(plan_run: PlanRunner) -> None:
    # Both runs in this process, with the scenario's seed (0) and default planner (psbirrt); the second
    # one is also the --json run of test_cli_options.
    first, second = plan_run(PAPER_SCENARIO), plan_run(PAPER_SCENARIO, "--json")
    assert first.result.exit_code == second.result.exit_code == 0, (first.result.stderr, second.result.stderr)
    a, b = first.json("report.json"), second.json("report.json")
    assert (a["options"]["planner"], a["seed"]) == ("psbirrt", 0)
    assert [x["plan"] for x in a["attempts"]] == [x["plan"] for x in b["attempts"]]
    assert (first.out / "trajectory.json").read_bytes() == (second.out / "trajectory.json").read_bytes()
    assert normalized(a) == normalized(b)


@pytest.mark.parametrize(
    ("planner", "simplify"),
    [("psbirrt", False), ("psbirrt", True), ("ompl.RRTConnect", True)],
    ids=["psbirrt-raw", "psbirrt-simplified", "RRTConnect-simplified"],
)
def test_a_blocked_query_is_reproducible_in_one_process(
    paper_checker: CollisionChecker, paper_scenario: Scenario, planner: str, simplify: bool
) -> None:
    home = np.asarray(paper_scenario.robot.home_joints_rad, dtype=float)
    assert paper_checker.is_valid(DETOUR_GOAL) and not paper_checker.check_motion(home, DETOUR_GOAL)
    results = [
        plan_motion(paper_checker, home, DETOUR_GOAL, planner=planner, time_limit_s=5.0, seed=7, simplify=simplify)
        for _ in range(4)
    ]
    assert [r.status for r in results] == [MotionStatus.SOLVED] * 4
    paths = [r.path for r in results]
    assert all(p is not None and len(p) > 2 for p in paths)  # a detour, not the blocked straight line
    for path in paths[1:]:
        np.testing.assert_array_equal(path, paths[0])
    assert len({r.collision_checks for r in results}) == 1
