"""A grasp behind a tall bin: the first IK answers put the forearm into the bin wall, another branch of the
arm's redundancy clears it. The pick must search postures before it calls the object unreachable (found in
scene 29 of ``tamp generate --seed 0``; this is that scene with only the bin and the object that matter)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from tamp_cli.motion.context import FailureKind
from tamp_cli.scenario import load_scenario
from tests.motion.conftest import Rig

BEHIND_A_TALL_BIN = """\
schema: 1
name: behind_a_tall_bin
description: a flat box 10 cm behind an 18 cm tall bin, seen from the robot
robot:
  model: franka_panda
  base_pose: {position_m: [0.486, -0.348, 0.68], quat_xyzw: [0.0, 0.0, 0.9751506, 0.2215428]}
table:
  name: table1
  size_m: [1.24, 1.03, 0.056]
  pose: {position_m: [0.0, 0.0, 0.68]}
bins:
- name: bin2
  size_m: [0.253, 0.241, 0.181]
  wall_thickness_m: 0.01
  pose: {position_m: [0.216, 0.024, 0.68]}
objects:
- name: flat
  shape: {kind: box, size_m: [0.04, 0.101, 0.036]}
  pose: {position_m: [0.216, 0.248, 0.68], quat_xyzw: [0.0, 0.0, -0.9640913, 0.2655712]}
  mass_kg: 0.087
tools:
  sponge:
    name: sponge
    size_m: [0.094, 0.046, 0.021]
    pose: {position_m: [0.503, 0.151, 0.68], quat_xyzw: [0.0, 0.0, -0.4938397, 0.8695529]}
goals:
  in_bin: {flat: bin2}
"""


@pytest.fixture()
def rig(tmp_path: Path):  # type: ignore[no-untyped-def]
    path = tmp_path / "behind_a_tall_bin.yaml"
    path.write_text(BEHIND_A_TALL_BIN, encoding="utf-8")
    made = Rig(load_scenario(path))
    yield made
    made.close()


def test_a_grasp_whose_forearm_hits_a_bin_wall_is_found_on_another_branch(rig: Rig) -> None:
    motion = rig.actions.pick(0, "pick(flat)", "flat", destination="bin2")
    assert motion.ok, motion.failure
    assert rig.world.attached is not None and rig.world.attached.name == "flat"


def test_without_the_posture_search_the_same_pick_calls_the_object_unreachable(rig: Rig) -> None:
    # The mechanism under test, switched off: the first seeds' answers all put panda_link5 into bin2.
    rig.ctx.settings = dataclasses.replace(rig.ctx.settings, ik_posture_seeds=0)
    motion = rig.actions.pick(0, "pick(flat)", "flat", destination="bin2")
    assert motion.failure is not None and motion.failure.kind is FailureKind.UNREACHABLE
    assert "panda_link5 vs bin2" in motion.failure.message


BEHIND_THE_BASE = """\
schema: 1
name: behind_the_base
description: a box 32 cm behind the robot's base, picked after a history of moves
robot:
  model: franka_panda
  base_pose: {position_m: [-0.431, -0.208, 0.659], quat_xyzw: [0.0, 0.0, 0.7817704, 0.6235663]}
table:
  name: table1
  size_m: [1.1, 1.31, 0.054]
  pose: {position_m: [0.0, 0.0, 0.659]}
bins:
- name: bin2
  size_m: [0.188, 0.164, 0.112]
  wall_thickness_m: 0.01
  pose: {position_m: [0.155, -0.305, 0.659], quat_xyzw: [0.0, 0.0, -0.3150411, 0.949078]}
objects:
- name: box
  shape: {kind: box, size_m: [0.104, 0.053, 0.049]}
  pose: {position_m: [-0.409, -0.532, 0.659], quat_xyzw: [0.0, 0.0, -0.7389429, 0.6737681]}
  mass_kg: 0.162
tools:
  sponge:
    size_m: [0.096, 0.048, 0.027]
    pose: {position_m: [-0.236, -0.473, 0.659], quat_xyzw: [0.0, 0.0, 0.0474821, 0.9988721]}
goals:
  in_bin: {box: bin2}
"""
#: Where the arm stood after releasing another object into bin2 (scene 103 of ``tamp generate --seed 0``).
AFTER_A_RELEASE_Q = [-0.7156, 0.2235, -1.2027, -2.053, 0.2451, 2.121, -0.0579]


def test_an_approach_that_meets_a_joint_limit_from_the_history_is_found_from_a_fresh_posture(
    tmp_path: Path,
) -> None:
    # Seeded from where the arm stood, both grasps' pre-grasp and grasp solutions lie on branches whose
    # straight line down meets joint 4's limit half-way (IK no_convergence at waypoint 5 or 6).
    path = tmp_path / "behind_the_base.yaml"
    path.write_text(BEHIND_THE_BASE, encoding="utf-8")
    rig = Rig(load_scenario(path))
    try:
        rig.world.set_joints(np.array(AFTER_A_RELEASE_Q))
        motion = rig.actions.pick(0, "pick(box)", "box", destination="bin2")
        assert motion.ok, motion.failure
        approach = next(s for s in motion.segments if s.label == "approach")
        move = next(s for s in motion.segments if s.label == "move to pre-grasp")
        assert np.allclose(move.end, approach.start)  # the free move ends where the line starts
        assert rig.ctx.verifier.verdict_of(approach.path) is not None  # the reversed line was verified
        assert any(r.label == "approach (followed up)" and r.status == "solved" for r in rig.ctx.records)
    finally:
        rig.close()


def test_a_sponge_whose_axis_grasps_put_the_hand_into_a_bin_wall_is_taken_turned(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The held-out scene's sponge stands 8 cm from right_bin's wall across its 5 cm side, the only side the
    # gripper takes along the sponge's axes: the 20 cm hand ends in the wall whichever way it closes. Turned
    # by 30 degrees, the closing line is 5.8 cm long and the hand clears the wall.
    from tamp_cli.motion import grasps

    heldout = Path(__file__).parents[1] / "data" / "heldout" / "rotated_two_bins.yaml"
    rig = Rig(load_scenario(heldout))
    try:
        result = rig.actions.picker.plan(0, "pick(sponge)", "sponge")
        assert result.motion.ok, result.motion.failure
        assert result.grasp is not None and result.grasp.family == "turned", result.grasp
        assert result.grasp.width_m < 0.068
    finally:
        rig.close()
    # Without the turned grasps: no grasp, and the message says it is the wall, not reach.
    monkeypatch.setattr(grasps, "TURNED_GRASP_RAD", ())
    rig = Rig(load_scenario(heldout))
    try:
        motion = rig.actions.pick(0, "pick(sponge)", "sponge")
        assert motion.failure is not None and motion.failure.kind is FailureKind.UNREACHABLE
        message = motion.failure.message
        assert "every grasp puts the arm into right_bin" in message, message
        assert "unreachable" not in message and "reaches about" not in message
    finally:
        rig.close()


MUG_BESIDE_A_TALL_CAN = """\
schema: 1
name: mug_beside_a_tall_can
description: a mug whose body grasps point the hand at a 12 cm can 10 cm away (scene 127 of seed 0)
robot:
  model: franka_panda
  base_pose: {position_m: [0.109, -0.432, 0.712], quat_xyzw: [0.0, 0.0, 0.9112875, 0.4117707]}
table:
  name: table1
  size_m: [1.4, 1.17, 0.051]
  pose: {position_m: [0.0, 0.0, 0.712]}
bins:
- name: bin1
  size_m: [0.233, 0.311, 0.46]
  wall_thickness_m: 0.01
  pose: {position_m: [-0.023, -0.931, 0.0]}
objects:
- name: mug
  shape: {kind: urdf, path: objects/mug.urdf, scale: 0.6, size_m: [0.056, 0.079, 0.067]}
  pose: {position_m: [-0.234, -0.058, 0.712], quat_xyzw: [0.0, 0.0, 0.5903561, 0.8071429]}
  mass_kg: 0.088
- name: can
  shape: {kind: cylinder, radius_m: 0.018, height_m: 0.123}
  pose: {position_m: [-0.272, -0.153, 0.712]}
  mass_kg: 0.075
tools:
  sponge:
    size_m: [0.069, 0.049, 0.035]
    pose: {position_m: [0.114, 0.023, 0.712], quat_xyzw: [0.0, 0.0, -0.4031899, 0.9151163]}
goals:
  in_bin: {mug: bin1, can: bin1}
"""


def test_a_mug_whose_body_grasps_point_the_hand_at_a_tall_can_is_taken_turned(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # The mug's handle side (7.9 cm) is too wide, so its only axis grasps close along the line to the can;
    # the hand then ends in the can. With the can ordered after the mug (the generated scene's `after:`),
    # that made the task unsolvable. A grasp turned by 30 degrees points the hand past the can.
    from tamp_cli.motion import grasps

    path = tmp_path / "mug_beside_a_tall_can.yaml"
    path.write_text(MUG_BESIDE_A_TALL_CAN, encoding="utf-8")
    rig = Rig(load_scenario(path))
    try:
        result = rig.actions.picker.plan(0, "pick(mug)", "mug")
        assert result.motion.ok, result.motion.failure
        assert result.grasp is not None and result.grasp.family == "turned", result.grasp
    finally:
        rig.close()
    monkeypatch.setattr(grasps, "TURNED_GRASP_RAD", ())
    rig = Rig(load_scenario(path))
    try:
        motion = rig.actions.pick(0, "pick(mug)", "mug")
        assert motion.failure is not None and motion.failure.kind is FailureKind.BLOCKED
        assert motion.failure.blockers == ["can"]
    finally:
        rig.close()
