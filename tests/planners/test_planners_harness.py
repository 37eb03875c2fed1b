"""One harness over every registered planner (tamp's and OMPL's built-ins) on the shared 2-D wall world,
with success-rate thresholds, in the spirit of OMPL's all-planner tests."""

from __future__ import annotations

import pytest
from ompl import base as ob
from planner_toyworlds import solution_array, wall_2d

from planners import list_planners, make_planner, planner_names

RUNS = 5
TIME_LIMIT = 1.0
TIME_LIMITS = {"ompl.AORRTC": 0.25}  # AORRTC keeps optimizing until the time limit
# minimum successes out of RUNS; the narrow gap (0.076 wide after inflation) is hard for some built-ins
THRESHOLD = {
    "ompl.KPIECE1": 3,
    "ompl.BKPIECE1": 3,
    "ompl.LBKPIECE1": 3,
    "ompl.FMT": 3,
    "ompl.BFMT": 3,
    "ompl.PRM": 4,
    "ompl.PRMstar": 4,
}
DEFAULT_THRESHOLD = 5
PARAMS = {"rrtstar": {"max_iterations": "800"}, "birrtstar": {"max_iterations": "800"}}


def test_registry_lists_every_name() -> None:
    infos = list_planners()
    assert [i.name for i in infos if i.kind == "tamp"] == ["birrt", "birrtstar", "psbirrt", "rrtstar"]
    assert sorted(i.name for i in infos) == planner_names()
    assert len([i for i in infos if i.kind == "ompl"]) == 14


@pytest.mark.parametrize("name", planner_names())
def test_success_rate_on_wall_world(name: str) -> None:
    world = wall_2d()
    successes = 0
    for seed in range(RUNS):
        ss, si = world.simple_setup()
        # a generous cost threshold makes anytime planners return their first solution
        objective = ob.PathLengthOptimizationObjective(si)
        objective.setCostThreshold(ob.Cost(10.0))
        ss.setOptimizationObjective(objective)
        planner = make_planner(name, si, PARAMS.get(name), checker=world.checker(), seed=seed + 1)
        ss.setPlanner(planner)
        ss.solve(TIME_LIMITS.get(name, TIME_LIMIT))
        if ss.haveExactSolutionPath():
            path = solution_array(ss)
            assert world.dense_path_ok(path), f"{name} seed {seed}: invalid path"
            successes += 1
    assert successes >= THRESHOLD.get(name, DEFAULT_THRESHOLD), f"{name}: {successes}/{RUNS}"
