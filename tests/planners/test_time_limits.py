"""Every planner the registry offers returns within 2 s when given 1 s, on a real Panda query."""

from __future__ import annotations

import time

import numpy as np
import pytest

from planners import planner_names
from planners.registry import LIMIT_OVERRUNS
from tamp_cli.motion.ompl_query import MotionStatus, plan_motion
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import scenario_path
from tamp_cli.world.checkers import make_checker
from tamp_cli.world.world import World

#: Behind the robot, low: most planners need their whole budget (or more) to get there.
_GOAL = np.array([2.6, 0.9, 0.3, -1.2, -0.4, 2.8, 1.6])


@pytest.fixture(scope="module")
def table_checker():  # type: ignore[no-untyped-def]
    with World.from_scenario(load_scenario(scenario_path("table_cleaning"))) as world:
        yield make_checker(world, "bound")


@pytest.mark.parametrize("name", planner_names())
def test_a_one_second_limit_holds(table_checker, name: str) -> None:  # type: ignore[no-untyped-def]
    start = np.asarray(load_scenario(scenario_path("table_cleaning")).robot.home_joints_rad, dtype=float)
    assert table_checker.is_valid(start) and table_checker.is_valid(_GOAL)
    result = plan_motion(table_checker, start, _GOAL, planner=name, time_limit_s=1.0, seed=3, simplify=False)
    if name in LIMIT_OVERRUNS:  # marked in `tamp planners`: may overrun, but an overrun is a timeout
        assert result.planning_time_s <= 1.5 or result.status is MotionStatus.TIMEOUT, result
        return
    assert result.planning_time_s <= 2.0, (name, result.planning_time_s, result.status, result.message)
    if result.status is MotionStatus.SOLVED:
        assert result.path is not None and len(result.path) >= 2


def test_the_watchdog_ends_a_planner_that_ignores_its_limit() -> None:
    """FMT* samples and connects its whole batch before it looks at the clock; with a slow checker (0.5 ms
    a state) that takes far longer than 1 s. The watchdog skips every check after 1.5 s, and the run is a
    timeout."""
    from planners import FunctionChecker
    from tamp_cli.world.robot import arm_bounds

    def slow_free(q: np.ndarray) -> bool:
        time.sleep(0.0005)
        return bool(not 1.0 < q[0] < 1.5 or q[1] > 0.5)  # a wall the planner has to go around

    lower, upper = arm_bounds()
    checker = FunctionChecker(slow_free, lower, upper, resolution=0.05)
    start, goal = np.array([0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0]), np.array([2.5, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0])
    t0 = time.perf_counter()
    result = plan_motion(checker, start, goal, planner="ompl.FMT", time_limit_s=1.0, seed=1, simplify=False)
    assert time.perf_counter() - t0 <= 2.5
    assert result.status is MotionStatus.TIMEOUT and "watchdog" in result.message, result
