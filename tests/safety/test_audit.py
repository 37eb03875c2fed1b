"""The audit replays what physics did and reports every penetration the ACM does not allow.

The case of tests/safety/test_acm.py: holding the sponge, with the entry a wipe stroke carries (the sponge
may touch the table), the arm is driven until its wrist (``panda_link6``, not the hand) is in the table.

* Under physics the table stops the wrist (it presses with hundreds of newtons, a few hundredths of a
  millimetre deep): the audit, in its own PyBullet client, lists it among the shallow unallowed contacts.
* Replaying the states of the kinematic path (the wrist 5 mm deep), it reports the penetration with its
  segment, time and depth.
"""

from __future__ import annotations

import numpy as np
import pytest

from tamp_cli.execution.audit import AuditResult, StateLog, audit_execution
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.acm import GRIPPER_LINKS, Allowance, Scope, held_touch
from tamp_cli.world.collision import DEFAULT_TOLERANCE_M
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO
from tests.safety.test_acm import ARM_LINKS, Q_FREE, Q_GRASP, Q_WRIST_IN_TABLE

TIME_STEP_S = 1.0 / 240.0


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario(PAPER_SCENARIO)


def _stroke_entry() -> Allowance:
    return held_touch("sponge", "table1", "wipe(table1, sponge)/wipe strokes", "pressed onto it", Scope.PRIMITIVE)


def _segments(entry: Allowance) -> list[Segment]:
    free = Segment(0, "wipe(table1, sponge)", "move", SegmentKind.FREE, Q_FREE[None, :], "sponge", (), 0.0)
    path = np.stack([Q_FREE, Q_WRIST_IN_TABLE])
    stroke = Segment(0, "wipe(table1, sponge)", "wipe strokes", SegmentKind.WIPE, path, "sponge", (entry,), 0.0)
    return [free, stroke]


def test_under_physics_the_wrist_pressing_on_the_table_is_an_unallowed_contact(scenario: Scenario) -> None:
    segments = _segments(_stroke_entry())
    with World.from_scenario(scenario) as execution:
        execution.attach("sponge", at_q=Q_GRASP)
        execution.set_joints(Q_FREE)
        with PhysicsExecutor(execution, scenario) as executor:
            states = executor.log_states()
            for seg in segments:
                executor.execute_segment(seg)
            steps = executor.steps
    assert len(states) == steps > 0  # every physics step
    audit = audit_execution(scenario, states, segments, time_step_s=TIME_STEP_S)
    assert audit.n_states == len(states) and audit.rate_hz == pytest.approx(240.0)
    wrist = [p for p in audit.unallowed + audit.shallow if p.part in ARM_LINKS and p.other == "table1"]
    assert wrist and all(p.segment_index == 1 and p.label == "wipe strokes" for p in wrist), audit
    assert audit.deepest_unallowed_m > 0.0 and "table1" in audit.deepest_unallowed
    assert all(p.part != "sponge" for p in audit.unallowed + audit.shallow)  # the entry allows it
    assert all(p.part in {"sponge"} | GRIPPER_LINKS for p in audit.allowed)
    _same_without_prefilter(
        audit, audit_execution(scenario, states, segments, time_step_s=TIME_STEP_S, prefilter=False)
    )


def test_a_penetration_deeper_than_the_tolerance_is_reported_with_segment_time_and_depth(scenario: Scenario) -> None:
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
    wrist = [p for p in audit.unallowed if p.part in ARM_LINKS and p.other == "table1"]
    assert wrist, audit.unallowed
    hit = max(wrist, key=lambda p: p.deepest_m)
    assert (hit.segment_index, hit.action, hit.label) == (1, "wipe(table1, sponge)", "wipe strokes")
    assert hit.deepest_m > 20 * DEFAULT_TOLERANCE_M
    assert hit.at_time_s == pytest.approx(50 * TIME_STEP_S)  # the last state: the deepest
    assert 26 * TIME_STEP_S <= hit.first_time_s <= hit.at_time_s == hit.last_time_s
    assert audit.deepest_unallowed_m == pytest.approx(max(p.deepest_m for p in audit.unallowed))
    assert not audit.ok and audit.summary().startswith(f"audit: {len(audit.unallowed)} penetrations > 0.1 mm")
    # with the entry for the wrist itself, the wrist would be allowed: the audit reads the ACM
    wrist_ok = Allowance("table1", frozenset({hit.part}), "sponge", Scope.PRIMITIVE, "test", "the test allows it")
    allowed = audit_execution(scenario, states, _segments(wrist_ok), time_step_s=TIME_STEP_S)
    assert all(p.part != hit.part for p in allowed.unallowed) and any(p.part == hit.part for p in allowed.allowed)
    _same_without_prefilter(
        audit, audit_execution(scenario, states, segments, time_step_s=TIME_STEP_S, prefilter=False)
    )


def _same_without_prefilter(fast: AuditResult, full: AuditResult) -> None:
    """The AABB prefilter only skips queries that could not return a point: every finding is the same."""
    strip = {"n_queries", "wall_time_s"}
    assert {k: v for k, v in fast.as_dict().items() if k not in strip} == {
        k: v for k, v in full.as_dict().items() if k not in strip
    }
    assert fast.n_queries < full.n_queries
