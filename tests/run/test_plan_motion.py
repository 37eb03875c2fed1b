"""`plan_motion` refuses what it must not return: a path the independent check rejects, a start in collision.

(That the independent check itself rejects a path through an obstacle is tested in tests/world.)
"""

from __future__ import annotations

import numpy as np
import pytest

from tamp_cli.motion.context import MotionContext, MotionSettings
from tamp_cli.motion.ompl_query import MotionResult, MotionStatus, plan_motion
from tamp_cli.scenario import Scenario
from tamp_cli.world.collision import CollisionChecker

#: Arm pitched forward and down: links 5-7 go into the table top.
INTO_TABLE_Q = np.array([-1.2, 1.4, 0.0, -1.2, 0.0, 1.571, 0.785])
#: The same direction, higher: free, and reachable from home.
ABOVE_TABLE_Q = np.array([-1.2, 1.0, 0.0, -0.9, 0.0, 1.571, 0.785])


@pytest.fixture()
def home(paper_scenario: Scenario) -> np.ndarray:
    return np.asarray(paper_scenario.robot.home_joints_rad, dtype=float)


@pytest.mark.parametrize("planner", ["psbirrt", "ompl.RRTConnect"])
def test_a_path_the_independent_check_rejects_is_never_returned(
    paper_checker: CollisionChecker, home: np.ndarray, planner: str
) -> None:
    checked: list[np.ndarray] = []

    def reject(path: np.ndarray) -> tuple[bool, str]:
        checked.append(path.copy())
        return False, "rejected by the test"

    result = plan_motion(
        paper_checker, home, ABOVE_TABLE_Q, planner=planner, time_limit_s=5.0, seed=3, independent_check=reject
    )
    assert result.status is MotionStatus.FAILED_CHECK
    assert result.path is None and not result.ok
    assert result.message == "path failed the independent check: rejected by the test"
    assert result.planner == planner and result.collision_checks > 0
    # The check saw the finished path, endpoints included, exactly once.
    assert len(checked) == 1
    np.testing.assert_array_equal(checked[0][0], home)
    np.testing.assert_array_equal(checked[0][-1], ABOVE_TABLE_Q)


def test_the_same_query_succeeds_when_the_check_accepts(paper_checker: CollisionChecker, home: np.ndarray) -> None:
    result = plan_motion(
        paper_checker, home, ABOVE_TABLE_Q, planner="psbirrt", time_limit_s=5.0, seed=3,
        independent_check=lambda _path: (True, ""),
    )  # fmt: skip
    assert result.status is MotionStatus.SOLVED and result.path is not None


def test_a_solved_result_without_a_path_cannot_be_built() -> None:
    with pytest.raises(ValueError, match="exactly when it is SOLVED"):
        MotionResult(MotionStatus.SOLVED, "psbirrt")
    with pytest.raises(ValueError, match="exactly when it is SOLVED"):
        MotionResult(MotionStatus.FAILED_CHECK, "psbirrt", path=np.zeros((2, 7)))


def test_a_start_in_the_table_is_an_invalid_start_naming_the_pair(
    paper_checker: CollisionChecker, paper_scenario: Scenario, home: np.ndarray
) -> None:
    ctx = MotionContext(paper_checker.world, paper_checker, MotionSettings(seed=0))
    assert paper_checker.colliding_pairs(INTO_TABLE_Q)[0] == ("panda_link5", "table1")

    def never(_path: np.ndarray) -> tuple[bool, str]:
        raise AssertionError("no path may reach the independent check")

    result = plan_motion(
        paper_checker, INTO_TABLE_Q, home, planner="psbirrt", time_limit_s=5.0, seed=0,
        independent_check=never, describe_collision=ctx.describe,
    )  # fmt: skip
    assert result.status is MotionStatus.INVALID_START
    assert result.path is None
    assert result.message == "start configuration is invalid: panda_link5 vs table1"


def test_a_goal_in_the_table_is_an_invalid_goal(paper_checker: CollisionChecker, home: np.ndarray) -> None:
    result = plan_motion(paper_checker, home, INTO_TABLE_Q, planner="psbirrt", time_limit_s=5.0, seed=0)
    assert result.status is MotionStatus.INVALID_GOAL
    assert result.path is None
    assert result.message == "goal configuration is invalid: in collision or out of joint limits"
