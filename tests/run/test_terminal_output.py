"""The text `tamp plan` prints for the paper scene: its exact shape, line by line.

Timings vary between runs, so the lines that hold them are matched by regular expressions; everything
else is compared exactly. The numbers an action line shows must be the ones report.json records.
"""

from __future__ import annotations

import re

import pytest

from tests.conftest import PAPER_PLAN, PAPER_SCENARIO
from tests.run.conftest import PlanRun, PlanRunner

PLAN = PAPER_PLAN
GOAL_LINES = [
    "  goal in_bin(tray1, bin1)      verified: tray1 is in bin1",
    "  goal in_bin(tray2, bin1)      verified: tray2 is in bin1",
    "  goal in_bin(mug, bin1)        verified: mug is in bin1",
    "  goal clean(table1)            verified: table1 is clean: 100.0% of the wipe area wiped; no object left on it",
]
PLAN_HEADER = re.compile(r"task plan: 10 steps, Fast Downward, \d+\.\d\d s")
#: ``  [ 1] pick(tray1, table1, l_gripper)     psbirrt          0.01 s   3.18 rad    2809 checks  ok``
MOTION_LINE = re.compile(
    r"  \[(?P<n>[ \d]\d)\] (?P<action>.{34}) (?P<planner>psbirrt {7}) (?P<time>[ \d]{2}\d\.\d\d) s "
    r"(?P<length>[ \d]{2}\d\.\d\d) rad (?P<checks>[ \d]{6}\d) checks  ok"
)
SYMBOLIC_LINE = re.compile(r"  \[(?P<n>[ \d]\d)\] (?P<action>.{34}) symbolic")
SUMMARY = re.compile(
    r"success: all 4 goals verified in simulation \(task \d+\.\d s, motion \d+\.\d s, execution \d+\.\d s; "
    r"0 unplanned contacts; 0 replans; audit: 0 penetrations > 0\.1 mm, \d+ shallower, deepest \d\.\d{3} mm\)"
)


@pytest.fixture(scope="module")
def paper_run(plan_run: PlanRunner) -> PlanRun:
    run = plan_run(PAPER_SCENARIO)
    assert run.result.exit_code == 0, run.result.stderr
    return run


def test_the_output_has_one_line_per_step_goal_and_summary(paper_run: PlanRun) -> None:
    lines = paper_run.result.stdout.splitlines()
    assert len(lines) == 1 + len(PLAN) + len(PLAN) + len(GOAL_LINES) + 2, paper_run.result.stdout


def test_the_task_plan_comes_first(paper_run: PlanRun) -> None:
    lines = paper_run.result.stdout.splitlines()
    assert PLAN_HEADER.fullmatch(lines[0]), lines[0]
    assert lines[1 : 1 + len(PLAN)] == [f"  {i:>2}. {step}" for i, step in enumerate(PLAN, start=1)]


def test_one_line_per_action_agrees_with_the_report(paper_run: PlanRun) -> None:
    lines = paper_run.result.stdout.splitlines()[1 + len(PLAN) : 1 + 2 * len(PLAN)]
    actions = paper_run.json("report.json")["actions"]
    assert len(lines) == len(actions) == len(PLAN)
    for i, (line, step, action) in enumerate(zip(lines, PLAN, actions, strict=True), start=1):
        symbolic = step.startswith("allow_")
        match = (SYMBOLIC_LINE if symbolic else MOTION_LINE).fullmatch(line)
        assert match, line
        assert int(match["n"]) == i
        assert match["action"] == f"{step:<34}"
        assert action["action"] == step
        assert action["status"] == ("symbolic" if symbolic else "ok")
        if not symbolic:
            assert float(match["length"]) == pytest.approx(action["path_length_rad"], abs=0.005)
            assert int(match["checks"]) == action["collision_checks"] > 0
            assert float(match["time"]) == pytest.approx(action["planning_time_s"], abs=0.005)


def test_the_goals_and_the_summary_come_last(paper_run: PlanRun) -> None:
    lines = paper_run.result.stdout.splitlines()
    assert lines[-2 - len(GOAL_LINES) : -2] == GOAL_LINES
    assert SUMMARY.fullmatch(lines[-2]), lines[-2]
    assert lines[-1] == f"outputs: {paper_run.out}"
