"""The planners inside OMPL: SimpleSetup, PathSimplifier, goal types, PlannerData and tools.Benchmark
(whose log must parse with the ompl_benchmark_statistics console script)."""

from __future__ import annotations

import shutil
import sqlite3
import subprocess
from pathlib import Path

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot
from planner_toyworlds import solution_array, wall_2d

from planners import BenchmarkRecorder, UnsupportedProblemError, make_planner
from planners.base import NumpyPlanner

OURS = ["birrt", "rrtstar", "birrtstar", "psbirrt"]
QUICK = {"birrt": {}, "psbirrt": {}, "rrtstar": {"max_iterations": 600}, "birrtstar": {"max_iterations": 600}}


@pytest.mark.parametrize("name", OURS)
def test_simple_setup_with_si_checker_and_simplifier(name: str) -> None:
    """No explicit checker: the planner wraps the SpaceInformation; PathSimplifier works on its path."""
    world = wall_2d()
    ss, si = world.simple_setup()
    planner = make_planner(name, si, {"range": "0.2", **QUICK[name]}, seed=5)
    ss.setPlanner(planner)
    status = ss.solve(5.0)
    assert status.asString() == "Exact solution"
    assert ss.getSolutionPath().check()
    before = ss.getSolutionPath().length()
    ss.simplifySolution()
    path = solution_array(ss)
    assert ss.getSolutionPath().length() <= before + 1e-9
    assert world.dense_path_ok(path)
    assert ss.getSolutionPlannerName() == name


def test_ompl_getplannerdata_does_not_crash_and_planner_data_exports_trees() -> None:
    world = wall_2d()
    ss, si = world.simple_setup()
    planner = make_planner("birrt", si, {"range": "0.2"}, checker=world.checker(), seed=1)
    ss.setPlanner(planner)
    ss.solve(5.0)
    pd = ob.PlannerData(si)
    ss.getPlannerData(pd)  # must not abort: getPlannerData is deliberately not overridden
    data = planner.planner_data()
    n_nodes = sum(len(t) for t in planner.trees)
    assert data.numVertices() == n_nodes
    assert data.numEdges() == n_nodes - 2  # two roots
    assert data.numStartVertices() == 1 and data.numGoalVertices() == 1


def test_goal_states_and_goal_space() -> None:
    world = wall_2d()
    ss, si = world.simple_setup()
    space = si.getStateSpace()
    goals = ob.GoalStates(si)
    for x, y in ((0.9, 0.1), (0.9, 0.95)):
        s = space.allocState()
        s[0], s[1] = x, y
        goals.addState(s)
    ss.setGoal(goals)
    for name in ("birrt", "rrtstar"):
        ss.setPlanner(make_planner(name, si, {"range": "0.2", **QUICK[name]}, checker=world.checker(), seed=2))
        ss.solve(5.0)
        assert ss.haveExactSolutionPath()
        end = solution_array(ss)[-1]
        assert min(np.linalg.norm(end - g) for g in ([0.9, 0.1], [0.9, 0.95])) < 1e-12

    region = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.85)
    bounds.setHigh(0.95)
    region.setBounds(bounds)
    goal_space = ob.GoalSpace(si)
    goal_space.setSpace(region)
    ss.setGoal(goal_space)
    ss.setPlanner(make_planner("psbirrt", si, {"range": "0.2"}, checker=world.checker(), seed=3))
    ss.solve(5.0)
    assert ss.haveExactSolutionPath()
    end = solution_array(ss)[-1]
    assert np.all((end >= 0.85) & (end <= 0.95))


def test_non_sampleable_goal_is_rejected_clearly() -> None:
    world = wall_2d()
    ss, si = world.simple_setup()

    class RightSide(ob.GoalRegion):  # type: ignore[misc]
        def distanceGoal(self, state: object) -> float:
            return max(0.0, 0.9 - state[0])  # type: ignore[index]

    ss.setGoal(RightSide(si))
    ss.setPlanner(make_planner("birrt", si, checker=world.checker(), seed=0))
    with pytest.raises(UnsupportedProblemError, match="GoalSampleableRegion"):
        ss.solve(1.0)


def test_benchmark_log_parses_with_ompl_benchmark_statistics(tmp_path: Path) -> None:
    world = wall_2d()
    ss, si = world.simple_setup()
    bench = ot.Benchmark(ss, "toy_wall")
    for name in OURS:
        bench.addPlanner(make_planner(name, si, {"range": "0.2", **QUICK[name]}, checker=world.checker(), seed=7))
    bench.addPlanner(make_planner("ompl.RRTConnect", si, {"range": "0.2"}, seed=7))
    req = ot.Request(2.0, 512.0, 2, 0.05, False, False, True)
    recorder = BenchmarkRecorder(bench, interval=0.05)
    bench.benchmark(req)
    assert recorder.inject() == 2 * len(OURS)
    log = tmp_path / "toy.log"
    assert bench.saveResultsToFile(str(log))
    script = shutil.which("ompl_benchmark_statistics")
    assert script is not None, "ompl_benchmark_statistics console script not installed"
    db = tmp_path / "toy.db"
    subprocess.run([script, str(log), "-d", str(db)], check=True, capture_output=True, timeout=60)
    con = sqlite3.connect(db)
    try:
        rows = con.execute(
            "SELECT p.name, r.solved, r.iterations, r.collision_checks, r.best_cost, r.solution_length "
            "FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id"
        ).fetchall()
        progress = con.execute(
            "SELECT r.id, g.time, g.best_cost FROM progress g JOIN runs r ON g.runid = r.id "
            "JOIN plannerConfigs p ON r.plannerid = p.id WHERE p.name = 'geometric_rrtstar' "
            "ORDER BY r.id, g.time"
        ).fetchall()
    finally:
        con.close()
    assert len(rows) == 2 * (len(OURS) + 1)
    by_planner: dict[str, list[tuple[object, ...]]] = {}
    for row in rows:
        by_planner.setdefault(str(row[0]), []).append(row)
    assert set(by_planner) == {f"geometric_{n}" for n in OURS} | {"geometric_RRTConnect"}
    for name in OURS:
        for _, solved, iterations, checks, best, length in by_planner[f"geometric_{name}"]:
            assert solved == 1 and iterations > 0 and checks > 0
            assert best == pytest.approx(length, rel=1e-5)  # the log keeps 6 significant digits
    assert progress, "no progress rows for rrtstar"
    for run_id in {p[0] for p in progress}:
        costs = [c for r, _, c in progress if r == run_id and c is not None]
        assert costs == sorted(costs, reverse=True)  # best cost never increases


def test_planner_is_a_python_ompl_planner() -> None:
    world = wall_2d()
    _, si = world.simple_setup()
    for name in OURS:
        planner = make_planner(name, si)
        assert isinstance(planner, ob.Planner) and isinstance(planner, NumpyPlanner)
        assert planner.getName() == name
    assert isinstance(make_planner("ompl.RRTConnect", si), og.RRTConnect)


@pytest.mark.parametrize("name", OURS)
def test_solve_again_and_after_clear(name: str) -> None:
    """Each solve() starts a fresh search from the problem's start/goal; the random stream continues, so
    a second solve differs, and clear() resets the trees (a Benchmark calls it before every run)."""
    world = wall_2d()
    ss, si = world.simple_setup()
    planner = make_planner(name, si, {"range": 0.2, **QUICK[name]}, checker=world.checker(), seed=9)
    ss.setPlanner(planner)
    ss.solve(5.0)
    first = solution_array(ss)
    ss.getProblemDefinition().clearSolutionPaths()
    ss.solve(5.0)
    second = solution_array(ss)
    assert world.dense_path_ok(first) and world.dense_path_ok(second)
    assert first.shape != second.shape or not np.array_equal(first, second)
    planner.clear()
    assert planner.trees == [] and planner.last_stats is None
    planner.reseed(9)
    ss.getProblemDefinition().clearSolutionPaths()
    ss.solve(5.0)
    np.testing.assert_array_equal(solution_array(ss), first)
