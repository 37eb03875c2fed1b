"""`tamp plan` options end to end: bad planner names and settings, an unwritable --out, --json, --record."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from planners import planner_names
from tests.conftest import PAPER_SCENARIO, SCENARIOS
from tests.run.conftest import PlanRun, PlanRunner, assert_one_line_error

#: The cheapest shipped scenario that plans, executes and fails (exit 1) after two actions.
CHEAP = SCENARIOS / "unreachable_object.yaml"


def test_an_unknown_planner_lists_the_valid_names(plan_run: PlanRunner) -> None:
    run = plan_run(PAPER_SCENARIO, "--planner", "nope")
    assert_one_line_error(run.result, 2, f"unknown planner 'nope'; valid: {', '.join(planner_names())}")
    assert run.result.stdout == ""
    assert not run.out.exists()


@pytest.mark.parametrize(
    ("planner", "fragment"),
    [
        ("psbirrt", "`range` must be within (0, inf), got -1"),
        ("ompl.RRTConnect", "`range` must be within [0, 10000], got '-1'"),
    ],
    ids=["psbirrt", "ompl.RRTConnect"],
)
def test_a_setting_out_of_its_range_is_bad_input(plan_run: PlanRunner, planner: str, fragment: str) -> None:
    run = plan_run(CHEAP, "--planner", planner, "--param", "range=-1")
    assert_one_line_error(run.result, 2, fragment)


def test_an_unknown_setting_is_bad_input_listing_the_valid_ones(plan_run: PlanRunner) -> None:
    run = plan_run(CHEAP, "--param", "nonsense=1")
    assert_one_line_error(run.result, 2, "unknown parameter 'nonsense'", "valid: ", "range")


def test_a_param_without_a_value_is_bad_input(plan_run: PlanRunner) -> None:
    run = plan_run(PAPER_SCENARIO, "--param", "nonsense")
    assert_one_line_error(run.result, 2, "--param 'nonsense': expected NAME=VALUE, e.g. --param range=0.3")
    assert not run.out.exists()


@pytest.fixture(scope="module")
def unwritable_run(plan_run: PlanRunner, tmp_path_factory: pytest.TempPathFactory) -> tuple[PlanRun, Path]:
    blocker = tmp_path_factory.mktemp("unwritable") / "a-file"
    blocker.write_text("not a folder", encoding="utf-8")
    out = blocker / "out"
    return plan_run(CHEAP, out=out), out


def test_an_unwritable_output_folder_exits_3(unwritable_run: tuple[PlanRun, Path]) -> None:
    run, out = unwritable_run
    assert_one_line_error(run.result, 3, f"{out}: cannot create output folder")


def test_an_unwritable_output_folder_is_refused_before_planning(unwritable_run: tuple[PlanRun, Path]) -> None:
    run, _ = unwritable_run
    assert run.result.stdout == ""


def test_json_prints_the_report(plan_run: PlanRunner) -> None:
    run = plan_run(PAPER_SCENARIO, "--json")
    assert run.result.exit_code == 0, run.result.stderr
    printed = json.loads(run.result.stdout)
    assert printed["status"] == "success"
    assert printed["report_schema"] == 1
    assert printed == run.json("report.json")  # stdout is report.json, nothing else


def test_record_writes_an_animation(plan_run: PlanRunner) -> None:
    run = plan_run(CHEAP, "--record", "gif")
    assert run.result.exit_code == 1  # the scenario fails on purpose, after executing two actions
    report = run.json("report.json")
    assert report["outputs"]["recording"] == str(run.out / "execution.gif")
    with Image.open(run.out / "execution.gif") as gif:
        assert gif.format == "GIF"
        assert gif.n_frames > 10
        assert gif.size == (640, 480)
    assert report["options"]["record"] == "gif"
