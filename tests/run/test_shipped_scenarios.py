"""Every shipped scenario, end to end through `tamp plan`, checked against its own `expect:` block.

success  -> exit 0, the expected plan length and number of replans, every goal verified in report.json,
            no unplanned contact (but in an action spoiled by an injected fault), every output present
            and readable, trajectory.json continuous from the home configuration back to it and listing
            the segments report.json says were executed;
no_plan  -> exit 1, one line on stderr naming the reason, report.json still written with status "failed",
            the same trajectory checks;
bad_input -> exit 2, one line on stderr, nothing written.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from tamp_cli.scenario import load_scenario
from tests.run.conftest import SHIPPED, PlanRunner, assert_one_line_error, expect_of

EXIT = {"success": 0, "no_plan": 1, "bad_input": 2}
SUCCESS = [p for p in SHIPPED if expect_of(p)["outcome"] == "success"]
NO_PLAN = [p for p in SHIPPED if expect_of(p)["outcome"] == "no_plan"]
BAD_INPUT = [p for p in SHIPPED if expect_of(p)["outcome"] == "bad_input"]
PLANNED = SUCCESS + NO_PLAN  # the runs that get as far as writing outputs


def ids(paths: list[Path]) -> list[str]:
    return [p.stem for p in paths]


def injects_faults(path: Path) -> bool:
    """Whether the scenario has a ``faults:`` section (slips, missed releases)."""
    return bool(yaml.safe_load(path.read_text(encoding="utf-8")).get("faults"))


def test_the_catalogue_covers_every_outcome() -> None:
    assert {expect_of(p)["outcome"] for p in SHIPPED} == set(EXIT)


@pytest.mark.parametrize("path", SHIPPED, ids=ids(SHIPPED))
def test_exit_code_and_message_are_as_expected(plan_run: PlanRunner, path: Path) -> None:
    expect = expect_of(path)
    result = plan_run(path).result
    if expect["outcome"] == "success":
        assert result.exit_code == 0, result.stderr
        assert result.stderr == ""
        assert result.stdout.splitlines()[-2].startswith("success: ")
    else:
        assert_one_line_error(result, EXIT[expect["outcome"]], expect["message_contains"])


@pytest.mark.parametrize("path", BAD_INPUT, ids=ids(BAD_INPUT))
def test_bad_input_writes_nothing(plan_run: PlanRunner, path: Path) -> None:
    run = plan_run(path)
    assert run.result.stdout == ""
    assert not run.out.exists()


@pytest.mark.parametrize("path", SUCCESS, ids=ids(SUCCESS))
def test_success_verifies_every_goal_without_unplanned_contacts(plan_run: PlanRunner, path: Path) -> None:
    report = plan_run(path).json("report.json")
    scenario = load_scenario(path)
    assert report["report_schema"] == 1
    assert report["status"] == "success"
    goals = [g["goal"] for g in report["goals"]]
    expected = [f"in_bin({o}, {b})" for o, b in scenario.goals.in_bin.items()]
    if scenario.goals.clean is not None:
        expected.append(f"clean({scenario.goals.clean.table})")
    assert sorted(goals) == sorted(expected)
    assert all(g["passed"] for g in report["goals"]), report["goals"]
    assert report["message"] == f"all {len(expected)} goals verified in simulation"
    assert sum(a["unplanned_contacts"] for a in report["actions"]) == len(report["contacts"])
    if not injects_faults(path):
        assert report["contacts"] == [], report["contacts"]
    # An injected fault (an object slipping out of the fingers) may touch the robot, but only during the
    # action it spoils, which monitoring must then have flagged; every action that passed was contact-free.
    passed = [a for a in report["actions"] if a["status"] in ("ok", "symbolic")]
    assert [a["unplanned_contacts"] for a in passed] == [0] * len(passed)
    last = len(report["attempts"]) - 1
    assert {a["status"] for a in report["actions"] if a["attempt"] == last} <= {"ok", "symbolic"}
    # The audit replayed every physics step: nothing penetrated deeper than the tolerance unless allowed.
    audit = report["audit"]
    assert audit["n_states"] > 0 and audit["rate_hz"] == 240.0
    assert audit["unallowed"] == [], audit["unallowed"]
    assert audit["deepest_unallowed_m"] <= audit["tolerance_m"]
    assert any(p["part"] == "panda_leftfinger" for p in audit["allowed"])  # the fingers on what they hold


@pytest.mark.parametrize("path", PLANNED, ids=ids(PLANNED))
def test_plan_length_and_replans_are_as_expected(plan_run: PlanRunner, path: Path) -> None:
    expect = expect_of(path)
    report = plan_run(path).json("report.json")
    assert report["replans"] == len(report["attempts"]) - 1
    if expect.get("plan_length") is not None:
        assert len(report["attempts"][0]["plan"]) == expect["plan_length"]
    if expect.get("replans") is not None:
        assert report["replans"] == expect["replans"], [a["outcome"] for a in report["attempts"]]


@pytest.mark.parametrize("path", SUCCESS, ids=ids(SUCCESS))
def test_success_writes_every_output(plan_run: PlanRunner, path: Path) -> None:
    from unified_planning.io import PDDLReader

    run = plan_run(path)
    report = run.json("report.json")
    files = {
        "report": "report.json",
        "domain": "domain.pddl",
        "problem": "problem.pddl",
        "trajectory": "trajectory.json",
        "final_png": "final.png",
        "report_html": "report.html",
    }
    if load_scenario(path).goals.clean is not None:
        files["coverage_png"] = "coverage.png"
    assert report["outputs"] == {key: str(run.out / name) for key, name in files.items()}
    problem = PDDLReader().parse_problem(str(run.out / "domain.pddl"), str(run.out / "problem.pddl"))
    assert problem.actions
    with Image.open(run.out / "final.png") as image:
        # The 960x720 render with its caption band below (scenario, status, goals).
        assert (image.format, image.width) == ("PNG", 960) and image.height > 720
        image.load()  # decodes every pixel: a truncated file raises here
    assert (run.out / "final.png").stat().st_size > 10_000  # a rendered scene, not a blank frame
    if "coverage_png" in files:
        with Image.open(run.out / "coverage.png") as image:
            assert image.format == "PNG"


@pytest.mark.parametrize("path", PLANNED, ids=ids(PLANNED))
def test_trajectory_is_what_was_executed_from_home(plan_run: PlanRunner, path: Path) -> None:
    run = plan_run(path)
    trajectory, report = run.json("trajectory.json"), run.json("report.json")
    home = np.asarray(load_scenario(path).robot.home_joints_rad)
    assert trajectory["joint_names"] == [f"panda_joint{i}" for i in range(1, 8)]
    assert trajectory["units"] == "rad"
    segments = [s for a in trajectory["actions"] for s in a["segments"]]
    waypoints = [np.asarray(s["waypoints_rad"], dtype=float) for s in segments]
    for w in waypoints:
        assert w.ndim == 2 and w.shape[1] == 7 and len(w) >= 1
    np.testing.assert_allclose(waypoints[0][0], home, atol=1e-6)

    # The segments are the executed ones, in the order report.json lists them, then the return home.
    executed = [(a["attempt"], s) for a in report["actions"] for s in a["segments"]]
    assert [s["label"] for s in segments[: len(executed)]] == [s["label"] for _, s in executed]
    if report["status"] == "success":
        assert [s["label"] for s in segments[len(executed) :]] == ["return home"]
        np.testing.assert_allclose(waypoints[-1][-1], home, atol=1e-6)

    # Each segment starts where the previous one ended; after a replan, where the arm really stopped,
    # which is within the tracking error measured at the end of the previous segment.
    for k in range(1, len(waypoints)):
        jump = float(np.abs(waypoints[k][0] - waypoints[k - 1][-1]).max())
        new_attempt = k < len(executed) and executed[k][0] != executed[k - 1][0]
        allowed = executed[k - 1][1]["final_error_rad"] if new_attempt else 0.0
        assert jump <= allowed + 1e-6, (k, segments[k]["label"], jump, allowed)


@pytest.mark.parametrize("path", NO_PLAN, ids=ids(NO_PLAN))
def test_no_plan_still_writes_a_failed_report(plan_run: PlanRunner, path: Path) -> None:
    run = plan_run(path)
    report = run.json("report.json")
    assert report["status"] == "failed"
    assert expect_of(path)["message_contains"] in report["message"]
    assert run.result.stderr == f"error: {report['message']}\n"
    assert report["outputs"]["report"] == str(run.out / "report.json")
