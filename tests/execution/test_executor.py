"""Physics execution of hand-made segments on the one-box scenario (real PyBullet, DIRECT)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet
import pytest

from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.execution.results import SegmentStatus
from tamp_cli.execution.settings import ExecutionSettings
from tamp_cli.execution.verify import GoalKind, Relation, locate, verify_goals
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.model import Scenario
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.world import World

from .conftest import PickPlan, solve_ik, straight_line, up


def final_state(world: World) -> np.ndarray:
    """Every movable pose and the arm joints, flattened."""
    values: list[float] = []
    for name in sorted(world.movable):
        pos, quat = world.object_pose(name)
        values += [*pos, *quat]
    states = pybullet.getJointStates(world.robot, world.arm_joint_indices, physicsClientId=world.client)
    return np.array(values + [s[0] for s in states])


def test_pick_and_place_puts_the_box_in_the_bin(pick_plan: PickPlan, exec_world: World) -> None:
    held_constraints: dict[str, int] = {}
    with PhysicsExecutor(exec_world, pick_plan.scenario) as ex:
        outcomes = []
        for seg in pick_plan.segments:
            outcomes.append(ex.execute_segment(seg))
            held_constraints[seg.label + str(seg.action_index)] = pybullet.getNumConstraints(
                physicsClientId=exec_world.client
            )
            if seg.kind is SegmentKind.CLOSE:
                assert ex.held == "box" and ex.constraint_id is not None
                info = pybullet.getConstraintInfo(ex.constraint_id, physicsClientId=exec_world.client)
                assert info[0] == exec_world.robot and info[1] == exec_world.hand_link
                assert info[2] == exec_world.body_id("box") and info[4] == pybullet.JOINT_FIXED
                assert locate(exec_world, pick_plan.scenario, "box").relation is Relation.IN_HAND
            if seg.label == "lift":
                z = exec_world.object_pose("box")[0][2]
                assert z > 0.6 + 0.02 + 0.1  # lifted with the hand, 12 cm up
    assert [o.status for o in outcomes] == [SegmentStatus.OK] * len(outcomes)
    # held from the grasp to the release, and never otherwise
    assert held_constraints == {
        "transfer0": 0, "grasp0": 1, "lift0": 1, "transfer1": 1, "release1": 0, "approach0": 0, "retreat1": 0,
    }  # fmt: skip
    assert ex.held is None and exec_world.attached is None
    # the planned motions touch nothing they were not allowed to
    assert ex.monitor.events == []
    assert all(o.max_tracking_error_rad < 0.01 and o.final_error_rad < 1e-3 for o in outcomes)
    assert all(o.start_gap_rad < 1e-3 for o in outcomes)
    checks = verify_goals(exec_world, pick_plan.scenario, ex.coverage)
    in_bin = [c for c in checks if c.kind is GoalKind.IN_BIN]
    assert len(in_bin) == 1 and in_bin[0].passed, in_bin[0].message
    assert in_bin[0].message == "box is in bin1"
    clean = next(c for c in checks if c.kind is GoalKind.CLEAN)
    assert not clean.passed and clean.coverage == 0.0
    assert clean.message == "table1 is not clean: 0.0% of the wipe area wiped (needs 95%); no object left on it"


def test_execution_is_deterministic(pick_plan: PickPlan, small_scenario: Scenario) -> None:
    results = []
    for _ in range(2):
        with World.from_scenario(small_scenario) as world:
            result = PhysicsExecutor(world, small_scenario).execute(pick_plan.segments)
            assert result.ok
            results.append((final_state(world), result.steps))
    assert results[0][1] == results[1][1]
    np.testing.assert_allclose(results[0][0], results[1][0], rtol=0, atol=1e-9)


def test_driving_into_the_table_is_an_unplanned_contact(pick_plan: PickPlan, exec_world: World) -> None:
    with World.from_scenario(pick_plan.scenario) as plan:
        start = np.array([0.55, -0.1, 0.72])
        q0 = solve_ik(plan, start, pick_plan.down, pick_plan.home)
        dive = straight_line(plan, q0, start, start - up(0.03 + 0.105 + 0.02), pick_plan.down)
    k = SegmentKind
    segments = [
        Segment(0, "wipe(table1)", "transfer", k.FREE, np.array([pick_plan.home, q0])),
        Segment(0, "wipe(table1)", "dive", k.CARTESIAN, dive),
    ]
    result = PhysicsExecutor(exec_world, pick_plan.scenario).execute(segments, stop_on_failure=False)
    assert result.outcomes[0].contacts == []
    events = result.outcomes[1].contacts
    assert events, "the fingers hit the table: that must be recorded"
    assert {e.other for e in events} == {"table1"}
    assert {e.robot_part for e in events} <= {"panda_leftfinger", "panda_rightfinger", "panda_hand"}
    assert all(e.segment_index == 1 and e.label == "dive" and e.action == "wipe(table1)" for e in events)
    assert max(e.max_penetration_m for e in events) > 0.0
    assert all(e.first_time_s <= e.last_time_s <= result.sim_time_s for e in events)
    assert result.contacts_per_action() == {"wipe(table1)": len(events)}
    # the same dive with the gripper allowed on the table records nothing
    entry = gripper_touch("table1", "wipe(table1)/dive", "the test allows it")
    with World.from_scenario(pick_plan.scenario) as world:
        allowed = [dataclasses.replace(s, allowances=(entry,)) for s in segments]
        assert PhysicsExecutor(world, pick_plan.scenario).execute(allowed, stop_on_failure=False).contacts == []


def test_closing_on_nothing_fails_the_grasp(pick_plan: PickPlan, exec_world: World) -> None:
    seg = Segment(0, "pick(box, table1)", "grasp", SegmentKind.CLOSE, pick_plan.home[None], obj="box")
    ex = PhysicsExecutor(exec_world, pick_plan.scenario)
    outcome = ex.execute_segment(seg)
    ex.close()
    assert outcome.status is SegmentStatus.GRASP_FAILED
    assert "without holding box" in outcome.message
    assert ex.held is None and ex.constraint_id is None
    assert pybullet.getNumConstraints(physicsClientId=exec_world.client) == 0


def test_a_segment_that_starts_elsewhere_is_joined_smoothly(pick_plan: PickPlan, exec_world: World) -> None:
    seg = pick_plan.segments[1]  # the approach: starts above the box, not at home
    ex = PhysicsExecutor(exec_world, pick_plan.scenario)
    outcome = ex.execute_segment(seg)
    ex.close()
    assert outcome.start_gap_rad > 0.1 and outcome.ok
    np.testing.assert_allclose(ex.arm_positions(), seg.end, atol=1e-3)


@pytest.mark.parametrize(
    ("field", "value"),
    [("time_step_s", 0.0), ("free_speed_scale", 1.5), ("settle_max_steps", 0), ("grip_squeeze_m", -0.001)],
)
def test_settings_reject_bad_values(field: str, value: float) -> None:
    with pytest.raises(ValueError, match=f"`{field}` must be"):
        ExecutionSettings(**{field: value})


def test_a_release_lets_go_only_once_the_fingers_have_left_the_object(
    pick_plan: PickPlan, exec_world: World, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Let go while the pads still press on it, and an object can stay hung on one finger by friction (a
    # 6.9 x 5.9 cm box did, in a generated scene). The fingers must open first, the grasp go after.
    from tamp_cli.execution import gripper

    at_detach: list[tuple[np.ndarray, tuple[bool, bool]]] = []
    real_detach = gripper.detach

    def watched(ex: PhysicsExecutor) -> str | None:
        at_detach.append((ex.finger_positions(), gripper.fingers_touching(ex, exec_world.body_id("box"))))
        return real_detach(ex)

    monkeypatch.setattr(gripper, "detach", watched)
    with PhysicsExecutor(exec_world, pick_plan.scenario) as ex:
        outcomes = [ex.execute_segment(seg) for seg in pick_plan.segments]
    assert all(o.ok for o in outcomes)
    assert len(at_detach) == 1
    fingers, touching = at_detach[0]
    assert np.all(fingers > gripper.FINGER_URDF_MAX_M - 1e-3), fingers
    assert touching == (False, False)
    assert locate(exec_world, pick_plan.scenario, "box").relation is Relation.IN_BIN


def _box_against_left_finger(ex: PhysicsExecutor, world: World, below_m: float) -> int:
    """Put the box beside the open left finger, 0.5 mm into it, its bottom ``below_m`` under the fingertip."""
    box = world.body_id("box")
    left = world.finger_joint_indices[0]
    lo, hi = pybullet.getAABB(world.robot, left, physicsClientId=world.client)
    centre = 0.5 * (np.array(lo) + np.array(hi))
    tip, _ = world.link_pose(world.ee_link)
    inward = np.array(tip[:2]) - centre[:2]
    inward /= np.linalg.norm(inward)
    half = 0.02  # the 4 cm box
    axis = int(np.argmax(np.abs(inward)))  # the fingers of the home posture close along a world axis
    face = (lo if inward[axis] > 0 else hi)[axis]
    pos = [float(centre[0]), float(centre[1]), float(lo[2]) - below_m + half]
    pos[axis] = float(face + np.sign(inward[axis]) * (half - 0.0005))
    pybullet.resetBasePositionAndOrientation(box, pos, (0, 0, 0, 1), physicsClientId=world.client)
    pybullet.resetBaseVelocity(box, (0, 0, 0), (0, 0, 0), physicsClientId=world.client)
    return box


def test_an_object_hung_on_the_open_fingers_is_let_fall(pick_plan: PickPlan, exec_world: World) -> None:
    # Bullet's soft finger contacts can hold a released box or mug on one pad by friction (three generated
    # scenes: a 6.9 x 5.9 cm box, a 4.4 x 6.7 cm box, a mug, each hung 10-13 cm above its floor bin). Touching
    # the fingers and nothing else a moment after its release, the object has the finger contacts switched
    # off until its release ends, and falls.
    from tamp_cli.execution import gripper

    with PhysicsExecutor(exec_world, pick_plan.scenario) as ex:
        pybullet.setGravity(0, 0, 0, physicsClientId=exec_world.client)  # it stays where it is put
        box = _box_against_left_finger(ex, exec_world, below_m=0.01)
        ex.step()
        assert gripper._touching_only_fingers(ex, box)
        assert gripper._unhook(ex, box)
        ex.step()
        assert pybullet.getContactPoints(exec_world.robot, box, physicsClientId=exec_world.client) == ()
        gripper._finger_contacts(ex, box, enable=True)
        ex.step()
        assert gripper._touching_only_fingers(ex, box)  # switched on again, the pad meets it again


def test_an_object_that_rests_on_something_else_keeps_its_finger_contacts(
    pick_plan: PickPlan, exec_world: World
) -> None:
    from tamp_cli.execution import gripper

    with PhysicsExecutor(exec_world, pick_plan.scenario) as ex:
        pybullet.setGravity(0, 0, 0, physicsClientId=exec_world.client)
        box = _box_against_left_finger(ex, exec_world, below_m=0.01)
        # a second body under it: the table's top is far below the home hand, so use the sponge as a floor
        sponge = exec_world.body_id("sponge")
        bpos, _ = exec_world.object_pose("box")
        pybullet.resetBasePositionAndOrientation(
            sponge, (bpos[0], bpos[1], bpos[2] - 0.02 - 0.015 + 0.0005), (0, 0, 0, 1), physicsClientId=exec_world.client
        )
        ex.step()
        assert not gripper._touching_only_fingers(ex, box)
        assert not gripper._unhook(ex, box)
