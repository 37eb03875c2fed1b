"""The Python planners check goal states with their own checker, as they check starts (and as OMPL does)."""

from __future__ import annotations

import numpy as np
import pytest
from ompl import base as ob
from planner_toyworlds import free, solution_array

from planners import FunctionChecker, make_planner

TAMP_PLANNERS = ["birrt", "birrtstar", "psbirrt", "rrtstar"]
PARAMS = {"rrtstar": {"max_iterations": "300"}, "birrtstar": {"max_iterations": "300"}}


def _checker_rejecting(point: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> FunctionChecker:
    """A planner checker that rejects a small ball around ``point``; the SI's validity checker does not."""
    return FunctionChecker(lambda q: bool(np.linalg.norm(q - point) > 0.05), lower, upper)


@pytest.mark.parametrize("name", TAMP_PLANNERS)
def test_a_goal_invalid_for_the_planners_checker_is_refused(name: str) -> None:
    world = free(2)
    ss, si = world.simple_setup()
    checker = _checker_rejecting(world.goal, world.lower, world.upper)
    ss.setPlanner(make_planner(name, si, PARAMS.get(name), checker=checker, seed=1))
    status = ss.solve(0.5)
    assert status.getStatus() == ob.PlannerStatus.INVALID_GOAL
    assert not ss.haveExactSolutionPath()


@pytest.mark.parametrize("name", TAMP_PLANNERS)
def test_an_invalid_goal_among_several_is_skipped(name: str) -> None:
    world = free(2)
    ss, si = world.simple_setup()
    space = ss.getStateSpace()
    goals = ob.GoalStates(si)
    for q in (world.goal, np.array([0.8, 0.3])):
        state = space.allocState()
        state[0], state[1] = float(q[0]), float(q[1])
        goals.addState(state)
    ss.setGoal(goals)
    checker = _checker_rejecting(world.goal, world.lower, world.upper)
    ss.setPlanner(make_planner(name, si, PARAMS.get(name), checker=checker, seed=1))
    ss.solve(0.5)
    assert ss.haveExactSolutionPath()
    path = solution_array(ss)
    assert np.allclose(path[-1], [0.8, 0.3]) and all(checker.is_valid(q) for q in path)
