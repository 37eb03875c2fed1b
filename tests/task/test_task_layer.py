"""The task layer with the real Unified Planning and Fast Downward."""

from __future__ import annotations

import subprocess
import sys
from importlib.resources import files
from pathlib import Path

import pytest
import yaml

from tamp_cli.errors import NoPlanError
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.task import TaskFacts, build_problem, solve_task, write_pddl
from tests.conftest import DATA, PAPER_PLAN, PAPER_SCENARIO


def test_paper_scene_gives_the_papers_ten_steps_in_order() -> None:
    plan = solve_task(load_scenario(PAPER_SCENARIO))
    assert plan.as_strings() == PAPER_PLAN
    assert plan.planner == "Fast Downward"


def test_pddl_round_trip_reads_back_and_plans_the_same(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from unified_planning.io import PDDLReader
    from unified_planning.shortcuts import OneshotPlanner, get_environment

    # UP's own engine, an independent path: it prints credits and runs Fast Downward in the current folder.
    monkeypatch.setattr(get_environment(), "credits_stream", None)
    monkeypatch.chdir(tmp_path)

    model = build_problem(load_scenario(PAPER_SCENARIO))
    domain, problem = write_pddl(model, tmp_path)
    read_back = PDDLReader().parse_problem(str(domain), str(problem))
    assert {a.name for a in read_back.actions} == {a.name for a in model.problem.actions}
    assert len(read_back.all_objects) == len(model.problem.all_objects)
    assert _goal_atoms(read_back.goals) == _goal_atoms(model.problem.goals)
    true_facts = {str(k) for k, v in model.problem.initial_values.items() if v.is_true()}
    assert {str(k) for k, v in read_back.initial_values.items() if v.is_true()} == true_facts
    with OneshotPlanner(name="fast-downward") as planner:
        result = planner.solve(read_back)
    steps = [f"{a.action.name}({', '.join(map(str, a.actual_parameters))})" for a in result.plan.actions]
    assert steps == PAPER_PLAN


def _goal_atoms(goals: list) -> set[str]:  # type: ignore[type-arg]
    atoms: set[str] = set()
    for goal in goals:
        atoms |= {str(g) for g in goal.args} if goal.is_and() else {str(goal)}
    return atoms


def test_fast_downward_on_the_written_files_alone_finds_the_same_plan(tmp_path: Path) -> None:
    write_pddl(build_problem(load_scenario(PAPER_SCENARIO)), tmp_path)
    driver = files("up_fast_downward").joinpath("downward/fast-downward.py")
    plan_file = tmp_path / "plan.txt"
    subprocess.run(
        [
            sys.executable,
            str(driver),
            "--plan-file",
            str(plan_file),
            "--alias",
            "lama-first",
            str(tmp_path / "domain.pddl"),
            str(tmp_path / "problem.pddl"),
        ],
        check=True,
        capture_output=True,
        cwd=tmp_path,
        timeout=120,
    )
    lines = [ln.strip() for ln in plan_file.read_text().splitlines() if ln.startswith("(")]
    expected = ["(" + s.replace("(", " ").replace(", ", " ").rstrip(")") + ")" for s in PAPER_PLAN]
    assert lines == expected


def test_replanning_from_a_later_state_starts_there() -> None:
    scenario = load_scenario(PAPER_SCENARIO)
    facts = TaskFacts(in_bin={"tray1": "bin1"}, ready=frozenset({"tray2"}))
    plan = solve_task(scenario, facts)
    assert plan.as_strings()[0] == "pick(tray2, table1, l_gripper)"
    assert "pick(tray1, table1, l_gripper)" not in plan.as_strings()


def test_a_blocker_is_cleared_first() -> None:
    scenario = load_scenario(PAPER_SCENARIO)
    # tray1 cannot be picked while the mug stands in the way; the mug has to go first... but the mug
    # comes after tray2, which comes after tray1: the task has no solution.
    with pytest.raises(NoPlanError, match="mug must leave tray1 first"):
        solve_task(scenario, TaskFacts(blocked=frozenset({("tray1", "mug")})))


def test_fast_downward_proves_a_stacking_deadlock_unsolvable() -> None:
    # load_scenario refuses this file; built without the load checks, the task planner must agree.
    scenario = Scenario.model_validate(yaml.safe_load((DATA / "unsolvable_stack.yaml").read_text()))
    with pytest.raises(NoPlanError, match=r"found no plan \(unsolvable proven\).*mug must leave tray2 first"):
        solve_task(scenario)


def test_generated_thirty_object_chain_plans() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
    from task_scaling import generated_scenario

    plan = solve_task(generated_scenario(30, 3))
    assert len(plan) == 30 * 3 + 1  # pick, place and allow_next_pick per object but the first; wipe pair
    picks = [a.args[0] for a in plan.actions if a.name == "pick"]
    assert picks == [f"block{i:02d}" for i in range(30)]


def test_the_sparse_initial_state_is_the_full_one_without_its_false_defaults() -> None:
    from unified_planning.model import Problem

    problem = build_problem(load_scenario(PAPER_SCENARIO)).problem
    full = Problem.initial_values.fget(problem)  # type: ignore[attr-defined]
    assert {k for k, v in problem.initial_values.items() if v.is_true()} == {k for k, v in full.items() if v.is_true()}
    assert all(v.is_true() or v.is_false() for v in full.values())
