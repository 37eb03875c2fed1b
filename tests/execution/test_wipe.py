"""Wiping under physics: the held sponge's footprint on the table becomes coverage."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world.acm import Scope, gripper_touch, held_touch
from tamp_cli.world.world import World

from .conftest import PickPlan, solve_ik, straight_line, up


def test_one_stroke_covers_the_swept_strip(pick_plan: PickPlan, exec_world: World) -> None:
    scenario = pick_plan.scenario
    sponge = scenario.tools.sponge
    top = scenario.table.pose.position_m[2]
    down = pick_plan.down
    with World.from_scenario(scenario) as plan:
        grasp = np.array(plan.object_pose("sponge")[0])  # the sponge's centre, 1.5 cm above the table
        above = grasp + up(0.08)
        q_above = solve_ik(plan, above, down, pick_plan.home)
        approach = straight_line(plan, q_above, above, grasp, down)
        lift = straight_line(plan, approach[-1], grasp, above, down)
        # the stroke: sponge bottom exactly on the table top, along x through the wipe area's middle
        z = top + sponge.size_m[2] / 2
        a, b = np.array([0.44, -0.1, z]), np.array([0.56, -0.1, z])
        q_a_high = solve_ik(plan, a + up(0.05), down, lift[-1])
        lower = straight_line(plan, q_a_high, a + up(0.05), a, down)
        stroke = straight_line(plan, lower[-1], a, b, down)
        raise_ = straight_line(plan, stroke[-1], b, b + up(0.05), down)
    k, act = SegmentKind, "wipe(table1)"
    grip = (gripper_touch("sponge", "pick(sponge)/approach, grasp", "the fingers close around it", Scope.PRIMITIVE),)
    leave = (held_touch("sponge", "table1", "pick(sponge)/lift", "it is lifted off the table"),)
    table = (held_touch("sponge", "table1", f"{act}/lower, stroke, raise", "it wipes the table", Scope.PRIMITIVE),)
    segments = [
        Segment(0, "pick(sponge)", "transfer", k.FREE, np.array([pick_plan.home, q_above])),
        Segment(0, "pick(sponge)", "approach", k.CARTESIAN, approach, allowances=grip),
        Segment(0, "pick(sponge)", "grasp", k.CLOSE, approach[-1:], obj="sponge", allowances=grip),
        Segment(0, "pick(sponge)", "lift", k.CARTESIAN, lift, obj="sponge", allowances=leave),
        Segment(1, act, "transfer", k.FREE, np.array([lift[-1], q_a_high]), obj="sponge"),
        Segment(1, act, "lower", k.CARTESIAN, lower, obj="sponge", allowances=table),
        Segment(1, act, "stroke", k.WIPE, stroke, obj="sponge", allowances=table),
        Segment(1, act, "raise", k.CARTESIAN, raise_, obj="sponge", allowances=table),
    ]
    heights: list[float] = []
    ex = PhysicsExecutor(exec_world, scenario)

    def watch(step: int, t: float) -> None:
        if ex.outcomes and ex.outcomes[-1].segment.label == "lower":  # i.e. during the stroke
            pos = pybullet.getBasePositionAndOrientation(
                exec_world.body_id("sponge"), physicsClientId=exec_world.client
            )
            heights.append(pos[0][2] - sponge.size_m[2] / 2 - top)

    result = ex.execute(segments, on_frame=watch)
    assert result.ok and result.contacts == [], [e.describe() for e in result.contacts]
    assert ex.held == "sponge"
    assert result.outcomes[5].coverage_after == 0.0  # lowering does not count
    # 20 cm x 5 cm swept (0.44 - 0.04 .. 0.56 + 0.04 in x) of a 20 cm x 20 cm area
    assert result.coverage.fraction() == pytest.approx(0.25, abs=0.03)
    assert result.outcomes[7].coverage_after == result.outcomes[6].coverage_after
    assert len(heights) > 100
    assert max(abs(h) for h in heights) < 1e-3  # resting on the table, not hovering, not dug in
