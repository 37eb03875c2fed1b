"""The interface between geometry and the task planner: effects, divergences, explanations, faults."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamp_cli.errors import ScenarioError, UnknownNameError
from tamp_cli.motion.context import FailureKind, MotionFailure
from tamp_cli.motion.trajectory import split_path
from tamp_cli.run.feedback import apply_effects, diverges, explain_failure
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.model import ReleaseOffsetFault, SlipFault
from tamp_cli.task import TaskAction, TaskFacts, solve_task
from tests.conftest import PAPER_SCENARIO, SCENARIOS


def test_effects_follow_the_plan() -> None:
    facts = TaskFacts()
    for step in solve_task(load_scenario(PAPER_SCENARIO)).actions:
        facts = apply_effects(facts, step)
    assert facts.in_bin == {"tray1": "bin1", "tray2": "bin1", "mug": "bin1"}
    assert facts.holding is None and facts.clean and facts.wiping_allowed
    assert facts.ready == {"tray2", "mug"}


def test_a_missed_bin_is_a_divergence() -> None:
    expected = TaskFacts(in_bin={"tray1": "bin1", "tray2": "bin1"})
    observed = TaskFacts(in_bin={"tray1": "bin1"})
    assert diverges(expected, observed) == ["tray2 expected in bin1, observed not in a bin"]
    assert diverges(expected, expected) == []


def test_an_empty_hand_is_a_divergence() -> None:
    assert diverges(TaskFacts(holding="mug"), TaskFacts()) == ["expected the hand to hold mug, it holds None"]


def test_a_blocker_on_the_table_becomes_a_blocked_fact() -> None:
    scenario = load_scenario(SCENARIOS / "blocked_grasp.yaml")
    failure = MotionFailure(FailureKind.BLOCKED, "no grasp", ["white_mug"])
    step = TaskAction("pick", ("tray2", "table1", "l_gripper"))
    explanation = explain_failure(failure, step, TaskFacts(), scenario)
    assert explanation is not None
    assert explanation.added == ("blocked(tray2, white_mug)",)
    assert ("tray2", "white_mug") in explanation.facts.blocked
    # The same explanation twice would loop: the second time there is none.
    assert explain_failure(failure, step, explanation.facts, scenario) is None
    # A blocker that is already in a bin explains nothing.
    assert explain_failure(failure, step, TaskFacts(in_bin={"white_mug": "bin1"}), scenario) is None


def test_replanning_with_the_blocked_fact_takes_the_blocker_first() -> None:
    scenario = load_scenario(SCENARIOS / "blocked_grasp.yaml")
    first = solve_task(scenario).as_strings()
    assert first.index("pick(tray2, table1, l_gripper)") < first.index("pick(white_mug, table1, l_gripper)")
    second = solve_task(scenario, TaskFacts(blocked=frozenset({("tray2", "white_mug")}))).as_strings()
    assert second.index("pick(white_mug, table1, l_gripper)") < second.index("pick(tray2, table1, l_gripper)")


def test_unreachability_without_blockers_is_not_explained() -> None:
    scenario = load_scenario(SCENARIOS / "unreachable_object.yaml")
    failure = MotionFailure(FailureKind.UNREACHABLE, "too far", [])
    assert (
        explain_failure(failure, TaskAction("pick", ("far_block", "table1", "l_gripper")), TaskFacts(), scenario)
        is None
    )


def test_faults_parse_and_name_known_objects(tmp_path: Path) -> None:
    assert load_scenario(SCENARIOS / "slip_fault.yaml").faults == (
        SlipFault(kind="slip", object="mug", at_fraction=0.05),
    )
    missed = load_scenario(SCENARIOS / "missed_bin.yaml").faults[0]
    assert isinstance(missed, ReleaseOffsetFault) and missed.offset_m == (0.3, 0.05, 0.0)
    text = (SCENARIOS / "slip_fault.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("object: mug, at_fraction", "object: cup, at_fraction"))
    with pytest.raises(UnknownNameError, match="faults -> 0 -> object: unknown object 'cup'; valid: mug, tray1, tray2"):
        load_scenario(bad)
    bad.write_text(text.replace("at_fraction: 0.05", "at_fraction: 1.5"))
    with pytest.raises(ScenarioError, match="faults -> 0 -> at_fraction: Input should be less than 1"):
        load_scenario(bad)
    bad.write_text(text.replace("kind: slip", "kind: explode"))
    with pytest.raises(ScenarioError, match="faults -> 0"):
        load_scenario(bad)


def test_rests_on_must_name_another_object_and_hold(tmp_path: Path) -> None:
    text = (SCENARIOS / "stacked_mug.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("rests_on: tray1", "rests_on: tray9"))
    with pytest.raises(UnknownNameError, match="rests_on: 'tray9' is not another object"):
        load_scenario(bad)
    bad.write_text(text.replace("rests_on: tray1", "rests_on: tray2"))
    with pytest.raises(ScenarioError, match="is declared `rests_on: tray2` but does not stand on or in it"):
        load_scenario(bad)


@pytest.mark.parametrize("fraction", [0.0, 0.05, 0.5, 0.99, 1.0])
def test_split_path_keeps_the_path(fraction: float) -> None:
    path = np.array([[0.0] * 7, [1.0] + [0.0] * 6, [1.0, 1.0] + [0.0] * 5])
    first, second = split_path(path, fraction)
    np.testing.assert_array_equal(first[0], path[0])
    np.testing.assert_array_equal(second[-1], path[-1])
    np.testing.assert_array_equal(first[-1], second[0])
    total = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    done = np.linalg.norm(np.diff(first, axis=0), axis=1).sum()
    assert done == pytest.approx(fraction * total)
