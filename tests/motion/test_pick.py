"""The pick as a ranked search that can go back, recovery from a grasp that did not hold, and the
transaction that leaves the planning world unchanged when a primitive fails (classes 3 and 6 of issue 9)."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from tamp_cli.motion.context import FailureKind, Stage
from tamp_cli.motion.grasps import Grasp, top_down_quat
from tamp_cli.motion.trajectory import SegmentKind
from tamp_cli.world.ik import IKStatus
from tests.motion.conftest import MakeRig, box, cylinder, snapshot


def test_a_failed_grasp_recovers_by_opening_and_backing_off(make_rig: MakeRig) -> None:
    rig = make_rig([cylinder("can", (0.5, 0.15), 0.03, 0.10)])
    w = rig.world
    # Where a grasp that did not hold leaves the hand: at grasp height, 2.5 cm off the can's axis along the
    # closing direction, so that one finger stands inside the can.
    ik = rig.ctx.ik((0.525, 0.15, 0.68), top_down_quat(0.0), None)
    assert ik.status is IKStatus.IN_COLLISION and ik.best_q is not None
    w.set_joints(ik.best_q)
    assert any("finger" in a and b == "can" for a, b in rig.checker.colliding_pairs(ik.best_q))
    motion = rig.actions.pick(0, "pick(can)", "can")
    assert motion.ok, motion.failure
    labels = [s.label for s in motion.segments]
    assert labels[:2] == ["open the fingers", "back off"]
    opened, back_off = motion.segments[:2]
    assert opened.kind is SegmentKind.OPEN and opened.obj is None
    assert back_off.kind is SegmentKind.CARTESIAN and rig.checker.is_valid(back_off.end)
    assert np.allclose(motion.segments[2].start, back_off.end)  # the pick goes on from where it backed off to
    assert w.attached is not None and w.attached.name == "can"


def test_outside_the_joint_limits_by_a_hair_is_clamped_not_refused(make_rig: MakeRig) -> None:
    rig = make_rig([cylinder("can", (0.5, 0.15), 0.03, 0.10)])
    q = rig.actions.scene.home_q.copy()
    q[6] = rig.checker.upper[6] + 2e-6  # the motors overshoot a limit by micro-radians
    rig.world.set_joints(q)
    motion = rig.actions.pick(0, "pick(can)", "can")
    assert motion.ok, motion.failure
    assert motion.segments[0].path[0][6] <= rig.checker.upper[6]


def test_a_failed_primitive_leaves_the_planning_world_unchanged(make_rig: MakeRig) -> None:
    rig = make_rig([box("far", (1.05, 0.6), (0.04, 0.04, 0.05)), cylinder("can", (0.5, 0.15), 0.03, 0.10)])
    before = snapshot(rig.world)
    far = rig.actions.pick(0, "pick(far)", "far")
    assert not far.ok and far.failure is not None and far.failure.kind is FailureKind.UNREACHABLE
    assert snapshot(rig.world) == before
    place = rig.actions.place(0, "place(can, bin1)", "can", "bin1")  # not held: fails
    assert not place.ok and snapshot(rig.world) == before
    picked = rig.actions.pick(0, "pick(can)", "can")
    assert picked.ok and snapshot(rig.world) != before  # a success keeps its changes


def test_the_grasp_search_goes_back_when_the_next_step_is_impossible_with_a_grasp(make_rig: MakeRig) -> None:
    rig = make_rig([cylinder("can", (0.5, 0.15), 0.03, 0.10)])
    seen: list[str] = []

    def all_but_the_third(grasp: Grasp, q_lift: np.ndarray) -> str | None:
        seen.append(grasp.label)
        assert rig.world.attached is not None and rig.world.attached.name == "can"  # checked with it in the hand
        return None if len(seen) == 3 else "release above bin1 out of reach"

    result = rig.actions.picker.plan(0, "pick(can)", "can", then=all_but_the_third)
    assert result.motion.ok and result.grasp is not None
    assert result.grasp.label == seen[2] and len(set(seen)) == 3
    assert rig.world.attached is not None and rig.world.attached.name == "can"


def test_when_no_grasp_allows_the_next_step_the_failure_is_the_next_steps(make_rig: MakeRig) -> None:
    rig = make_rig([cylinder("can", (0.5, 0.15), 0.03, 0.10)])
    before = snapshot(rig.world)
    result = rig.actions.picker.plan(0, "pick(can)", "can", then=lambda g, q: "release above bin1 out of reach")
    failure = result.motion.failure
    assert failure is not None and failure.stage is Stage.RELEASE and failure.kind is FailureKind.UNREACHABLE
    assert "release above bin1 out of reach" in failure.message
    assert snapshot(rig.world) == before


@pytest.mark.parametrize("yaw", [0.0, math.pi / 4])
def test_pick_then_place_with_a_destination_releases_into_the_bin(make_rig: MakeRig, yaw: float) -> None:
    rig = make_rig([box("stick", (0.45, -0.2), (0.04, 0.12, 0.05), yaw)])
    picked = rig.actions.pick(0, "pick(stick)", "stick", destination="bin1")
    assert picked.ok, picked.failure
    placed = rig.actions.place(1, "place(stick, bin1)", "stick", "bin1")
    assert placed.ok, placed.failure
    assert [s.label for s in placed.segments] == ["transfer", "release", "retreat"]


def test_a_box_that_fell_flat_is_refused_with_the_sides_it_lies_with(make_rig: MakeRig) -> None:
    # 4 x 10.4 x 10.3 cm standing, it is graspable across its 4 cm side; fallen onto that side it is
    # 10.3 x 10.4 cm across from above, wider than the open gripper in every direction.
    rig = make_rig([box("slab", (0.5, 0.15), (0.04, 0.104, 0.103))])
    w = rig.world
    pos, _ = w.object_pose("slab")
    w.set_object_pose(
        "slab",
        (pos[0], pos[1], rig.actions.scene.top_z + 0.02),
        tuple(pybullet.getQuaternionFromEuler((0, math.pi / 2, 0.3))),
    )
    motion = rig.actions.pick(0, "pick(slab)", "slab")
    failure = motion.failure
    assert failure is not None and failure.kind is FailureKind.NO_CANDIDATE
    assert "fallen over and lies 10.3 x 10.4 cm across" in failure.message, failure.message
