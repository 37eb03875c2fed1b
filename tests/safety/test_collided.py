"""A step whose segments hit something the plan did not allow is marked ``collided`` after execution.

The cases of tests/safety/test_audit.py: under physics the wrist presses on the table with hundreds of
newtons (an unplanned contact, shallow); replayed kinematically it goes 5 mm deep (an unallowed
penetration the audit reports).
"""

from __future__ import annotations

import numpy as np
import pytest

from tamp_cli.execution.audit import StateLog, audit_execution
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.run.collided import HARD_CONTACT_N, mark_collided
from tamp_cli.run.events import StepStatus
from tamp_cli.run.report import ActionReport
from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO
from tests.safety.test_acm import Q_FREE, Q_GRASP
from tests.safety.test_audit import TIME_STEP_S, _segments, _stroke_entry


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario(PAPER_SCENARIO)


def _steps() -> tuple[ActionReport, ActionReport, dict[int, ActionReport]]:
    move = ActionReport(0, 0, "pick(mug, table1, l_gripper)", StepStatus.OK)
    stroke = ActionReport(0, 1, "wipe(table1, sponge)", StepStatus.OK)
    return move, stroke, {0: move, 1: stroke}


def test_a_hard_unplanned_contact_marks_its_step(scenario: Scenario) -> None:
    segments = _segments(_stroke_entry())
    with World.from_scenario(scenario) as execution:
        execution.attach("sponge", at_q=Q_GRASP)
        execution.set_joints(Q_FREE)
        with PhysicsExecutor(execution, scenario) as executor:
            for seg in segments:
                executor.execute_segment(seg)
            events = list(executor.monitor.events)
    assert max(e.max_normal_force_n for e in events if e.segment_index == 1) > HARD_CONTACT_N
    move, stroke, steps = _steps()
    assert mark_collided(steps, [], events) == [stroke]
    assert (
        stroke.status is StepStatus.COLLIDED
        and "table1" in stroke.message
        and " N during wipe strokes" in stroke.message
    )
    assert move.status is StepStatus.OK and move.message == ""
    # a step that already failed keeps its status
    diverged = ActionReport(0, 1, "wipe(table1, sponge)", StepStatus.DIVERGED, "the sponge fell")
    assert mark_collided({1: diverged}, [], events) == [] and diverged.status is StepStatus.DIVERGED


def test_an_unallowed_penetration_marks_its_step(scenario: Scenario) -> None:
    segments = _segments(_stroke_entry())
    with World.from_scenario(scenario) as world:
        world.attach("sponge", at_q=Q_GRASP)
        states = StateLog(world)
        step = 0
        for index, seg in enumerate(segments):
            for q in np.linspace(seg.path[0], seg.path[-1], 25):
                world.set_joints(q)
                step += 1
                states.record(step, step * TIME_STEP_S, index, "sponge")
    audit = audit_execution(scenario, states, segments, time_step_s=TIME_STEP_S)
    assert audit.unallowed
    move, stroke, steps = _steps()
    assert mark_collided(steps, audit.unallowed, []) == [stroke]
    assert stroke.status is StepStatus.COLLIDED and "mm into table1 during wipe strokes" in stroke.message
    assert move.status is StepStatus.OK
