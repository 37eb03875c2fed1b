"""Grasp candidates: through a cylinder's axis, finger pads checked whole, and rays that see through the arm
(failure classes 2 and 4 of issue 9)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pybullet

from tamp_cli.motion.grasps import PAD_SPAN_M, _Probe, grasp_candidates, top_down_quat
from tamp_cli.world.ik import IKStatus
from tests.motion.conftest import MakeRig, box, cylinder


def _candidates(rig, name: str, ignore: set[int] | None = None, blockers: Counter[int] | None = None):  # type: ignore[no-untyped-def]
    w = rig.world
    body = w.body_id(name)
    lo, _ = pybullet.getAABB(body, physicsClientId=w.client)
    return grasp_candidates(
        w.client, body, rig.actions.scene.sizes[name], rig.actions.scene.kinds[name], lo[2], blockers,
        ignore=ignore if ignore is not None else {w.robot},
    )  # fmt: skip


def test_cylinder_grasps_pass_through_its_axis(make_rig: MakeRig) -> None:
    rig = make_rig([cylinder("can", (0.5, 0.2), 0.03, 0.10)])
    grasps = _candidates(rig, "can")
    assert len(grasps) == 8  # four axes, each from both sides
    for g in grasps:
        assert g.family == "across"
        assert math.dist(g.position_m[:2], (0.5, 0.2)) < 1e-3
        assert abs(g.width_m - 0.06) < 2e-3


def test_a_finger_pad_over_the_can_rejects_the_grasp_even_when_its_centre_line_is_clear(make_rig: MakeRig) -> None:
    # A grasp 14 mm off the axis of a 3 cm can, closing along the offset: the inner finger's centre line lies
    # just outside the can, but its pad (4.0-5.7 cm from the tool centre) reaches 4 mm into it.
    rig = make_rig([cylinder("can", (0.5, 0.2), 0.03, 0.10)])
    w = rig.world
    body = w.body_id("can")
    probe = _Probe(w.client, body, {w.robot}, Counter())
    tcp = (0.5 + 0.014, 0.2, 0.68)
    assert 0.014 - 0.5 * (PAD_SPAN_M[0] + PAD_SPAN_M[1]) < -0.03 + 0.005  # the pad's middle is near the wall
    assert probe.width(tcp, (-1.0, 0.0)) is None
    assert probe.width((0.5, 0.2, 0.68), (-1.0, 0.0)) is not None  # through the axis it holds


def test_a_post_under_the_outer_edge_of_a_pad_blocks_that_direction(make_rig: MakeRig) -> None:
    # A 5 mm post 5.5 cm from the block's centre: under the outer part of a finger pad along x only.
    rig = make_rig([box("block", (0.5, 0.0), (0.04, 0.04, 0.05)), box("post", (0.555, 0.0), (0.005, 0.005, 0.08))])
    blockers: Counter[int] = Counter()
    grasps = _candidates(rig, "block", blockers=blockers)
    closing_x = [g for g in grasps if abs(g.closing_dir[0]) > 0.9]
    closing_y = [g for g in grasps if abs(g.closing_dir[1]) > 0.9]
    assert closing_x == [] and len(closing_y) == 2
    assert blockers[rig.world.body_id("post")] >= 1


def test_the_arm_waiting_above_an_object_does_not_block_its_grasp_rays(make_rig: MakeRig) -> None:
    rig = make_rig([], sponge_yaw=0.0)
    w = rig.world
    sponge_pos, _ = w.object_pose("sponge")
    hover = (sponge_pos[0], sponge_pos[1], sponge_pos[2] + 0.10)
    ik = rig.ctx.ik(hover, top_down_quat(math.pi / 2), None)
    assert ik.status is IKStatus.OK and ik.q is not None
    w.set_joints(ik.q)  # the hand waits right above the sponge, as after putting it down
    assert _candidates(rig, "sponge", ignore=set()) == []  # rays that stop at the arm find nothing to hold
    assert len([g for g in _candidates(rig, "sponge") if g.family == "across"]) == 2
    motion = rig.actions.pick(0, "pick(sponge)", "sponge")
    assert motion.ok, motion.failure
    assert rig.world.attached is not None and rig.world.attached.name == "sponge"
    assert np.allclose(motion.segments[0].path[0], ik.q)
