"""Benchmark plumbing on a toy 2-D world: the post-solve check count, and run properties in the log."""

from __future__ import annotations

import math
from typing import Any

from tamp_cli.bench.benchlog import benchmark_check_count, inject


def toy_setup(calls: list[int]) -> Any:
    from ompl import base as ob
    from ompl import geometric as og

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(-1.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(state: Any) -> bool:
        calls.append(1)
        return math.hypot(state[0], state[1]) > 0.3

    ss.setStateValidityChecker(valid)
    start, goal = space.allocState(), space.allocState()
    start[0], start[1], goal[0], goal[1] = -0.9, -0.9, 0.9, 0.9
    ss.setStartAndGoalStates(start, goal)
    return ss


def test_check_count_formula_matches_the_checks_benchmark_makes() -> None:
    calls: list[int] = []
    ss = toy_setup(calls)
    ss.solve(1.0)
    path, space = ss.getSolutionPath(), ss.getStateSpace()
    before = len(calls)
    assert path.check()
    space.setValidSegmentCountFactor(4)
    assert path.check()
    space.setValidSegmentCountFactor(1)
    measured = len(calls) - before
    assert benchmark_check_count(path, space, True, True, lambda f: -1) == measured
    assert space.getValidSegmentCountFactor() == 1


def test_extra_properties_reach_the_saved_log(tmp_path: Any) -> None:
    from ompl import geometric as og
    from ompl import tools as ot

    ss = toy_setup([])
    bench = ot.Benchmark(ss, "toy")
    bench.addPlanner(og.RRTConnect(ss.getSpaceInformation()))
    copies: list[bool] = []

    def post(planner: Any, run: Any) -> None:
        run["lost INTEGER"] = "1"  # the event's properties are a copy
        copies.append("lost INTEGER" in run)

    bench.setPostRunEvent(post)
    bench.benchmark(ot.Request(1.0, 512.0, 2, 0.05, False, False, False))
    assert copies == [True, True]
    assert inject(bench, {"RRTConnect": [{"kept INTEGER": "7"}, {"kept INTEGER": "8"}]}, {}) == 2
    log = tmp_path / "toy.log"
    assert bench.saveResultsToFile(str(log))
    text = log.read_text()
    del bench
    assert "kept INTEGER" in text and "lost INTEGER" not in text
