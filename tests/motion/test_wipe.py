"""The wipe: full coverage with a turned sponge, and strokes that can be followed whatever the arm did
before (classes 1 and 5 of issue 9)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pybullet
import pytest

from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.motion.coverage_path import boustrophedon, stroke_pattern
from tamp_cli.motion.trajectory import SegmentKind
from tests.motion.conftest import MakeRig, Rig

AREA_CENTER, AREA_SIZE = (0.5, -0.05), (0.24, 0.3)  # the paper scene's wipe area
SPONGE_HALF = (0.04, 0.025)


def swept_coverage(points: list[tuple[float, float]], yaw: float, half: tuple[float, float] = SPONGE_HALF) -> float:
    """Coverage of the paper's wipe area by the sponge's bottom face moved along ``points`` at ``yaw``."""
    grid = CoverageGrid(AREA_CENTER, AREA_SIZE, 0.6)
    quat = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    for a, b in itertools.pairwise(points):
        n = max(1, int(math.dist(a, b) / 0.002))
        for k in range(n + 1):
            t = k / n
            grid.update_box(
                (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0.614), quat, (2 * half[0], 2 * half[1], 0.03)
            )
    return grid.fraction()


@pytest.mark.parametrize("yaw", [0.0, 0.3, math.pi / 4, 1.1, math.pi / 2, 2.6])
@pytest.mark.parametrize("along", ["x", "y"])
def test_a_turned_sponge_covers_the_whole_area(yaw: float, along: str) -> None:
    pattern = stroke_pattern(AREA_CENTER, AREA_SIZE, SPONGE_HALF, yaw, (0.05, 0.05), along=along, start=(1, -1))
    assert swept_coverage(pattern.points, yaw) == 1.0


def test_the_bounding_box_as_footprint_misses_the_area_s_edges_at_45_degrees() -> None:
    # What the strokes did before: the turned sponge's bounding box taken as its footprint.
    c = math.cos(math.pi / 4)
    box = (2 * c * (SPONGE_HALF[0] + SPONGE_HALF[1]),) * 2
    assert swept_coverage(boustrophedon(AREA_CENTER, AREA_SIZE, box), math.pi / 4) < 0.95


def _kinematic_coverage(rig: Rig, strokes: np.ndarray) -> float:
    """Coverage by the sponge held along the planned stroke path (forward kinematics, no physics)."""
    w = rig.world
    grid = CoverageGrid.for_scenario(rig.scenario, tolerance_m=0.003)
    size = rig.scenario.tools.sponge.size_m
    for q_a, q_b in itertools.pairwise(strokes):
        for t in np.linspace(0.0, 1.0, 6):
            w.set_joints(q_a + t * (q_b - q_a))
            pos, quat = pybullet.getBasePositionAndOrientation(w.body_id("sponge"), physicsClientId=w.client)
            grid.update_box(pos, quat, size)
    return grid.fraction()


def _history(rig: Rig, k: int) -> np.ndarray:
    """Where earlier actions may have left the arm: beside the bin, twisted, turned away (seeded)."""
    rng = np.random.default_rng(k)
    lo, hi = rig.checker.lower, rig.checker.upper
    while True:
        q = rig.actions.scene.home_q + rng.normal(0.0, 0.9, size=7)
        q[6] = hi[6] - 0.05 if k % 2 == 0 else lo[6] + 0.05  # the wrist at a limit, as after some releases
        q = np.clip(q, lo, hi)
        if rig.checker.is_valid(q):
            return q


@pytest.mark.parametrize("history", [0, 1, 2])
def test_a_wipe_is_reachable_after_arbitrary_arm_histories(make_rig: MakeRig, history: int) -> None:
    rig = make_rig([], sponge_yaw=math.pi / 4)
    q = _history(rig, history)
    rig.world.set_joints(q)
    motion = rig.actions.wipe(0, "wipe(table1, sponge)", "table1", "sponge")
    assert motion.ok, motion.failure
    strokes = next(s for s in motion.segments if s.kind is SegmentKind.WIPE)
    sponge_pose = rig.world.object_pose("sponge")
    with rig.world.preserved():
        grasped_at = next(s for s in motion.segments if s.label == "take sponge: grasp").end
        rig.world.set_joints(grasped_at)  # the sponge is back where it was grasped from
        rig.world.attach("sponge")
        assert _kinematic_coverage(rig, strokes.path) >= 0.99
    assert rig.world.object_pose("sponge") == sponge_pose  # put back where it was
    assert rig.world.attached is None


def test_the_wipe_turns_the_sponge_when_the_hand_would_hit_a_bin_beside_the_area(make_rig: MakeRig) -> None:
    # bin2 stands 2 cm from the wipe area's +y edge. The sponge is taken across its narrow side, so the
    # 21 cm long hand lies along y over the area and would hit bin2's wall on the strokes along that edge.
    bins = [
        {"name": "bin1", "size_m": [0.3, 0.3, 0.14], "pose": {"position_m": [0.1, 0.5, 0.6]}},
        {"name": "bin2", "size_m": [0.2, 0.2, 0.15], "pose": {"position_m": [0.5, 0.22, 0.6]}},
    ]
    rig = make_rig([], sponge_yaw=0.0, bins=bins)
    motion = rig.actions.wipe(0, "wipe(table1, sponge)", "table1", "sponge")
    assert motion.ok, motion.failure
    strokes = next(s for s in motion.segments if s.kind is SegmentKind.WIPE)
    grasped_at = next(s for s in motion.segments if s.label == "take sponge: grasp").end
    with rig.world.preserved():
        rig.world.set_joints(grasped_at)
        rig.world.attach("sponge")
        held_yaw = _sponge_yaw(rig)
        rig.world.set_joints(strokes.path[0])
        wiping_yaw = _sponge_yaw(rig)
        assert _kinematic_coverage(rig, strokes.path) >= 0.99
    turn = abs(math.remainder(wiping_yaw - held_yaw, math.pi))
    assert abs(turn - math.pi / 2) < 0.05  # held a quarter turn round while wiping


def _sponge_yaw(rig: Rig) -> float:
    _, quat = rig.world.object_pose("sponge")
    return float(pybullet.getEulerFromQuaternion(quat)[2])
