"""Fixtures for the execution tests: a one-box scenario and hand-made pick-and-place segments.

Segments are built with PyBullet's own IK on a separate *planning* world, as the motion layer would;
execution always runs on a fresh world built from the same scenario.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet
import pytest

from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.load import load_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.world.acm import Scope, gripper_touch, held_touch
from tamp_cli.world.world import World

SMALL_YAML = """\
schema: 1
name: small_pick
description: One 4 cm box on the table and one bin, for execution tests.
robot:
  model: franka_panda
  base_pose: {position_m: [0.0, 0.0, 0.6]}
table:
  name: table1
  size_m: [1.3, 1.4, 0.05]
  pose: {position_m: [0.45, 0.0, 0.6]}
  wipe_area: {center_xy_m: [0.5, -0.1], size_xy_m: [0.2, 0.2]}
bins:
  - name: bin1
    size_m: [0.25, 0.25, 0.1]
    pose: {position_m: [0.35, 0.4, 0.6]}
objects:
  - name: box
    shape: {kind: box, size_m: [0.04, 0.04, 0.04]}
    pose: {position_m: [0.45, 0.15, 0.6]}
    mass_kg: 0.1
tools:
  sponge:
    pose: {position_m: [0.3, -0.4, 0.6]}
goals:
  in_bin: {box: bin1}
  clean: {table: table1}
"""

#: Grasp-target height above the bin's floor at release [m] (the box's bottom is 2 cm lower).
RELEASE_HEIGHT_M = 0.1


def up(dz: float) -> np.ndarray:
    """The vertical offset ``(0, 0, dz)`` [m]."""
    return np.array([0.0, 0.0, dz])


def solve_ik(world: World, position: np.ndarray, quat: tuple[float, ...], seed: np.ndarray) -> np.ndarray:
    """Arm joints [rad] near ``seed`` that put ``panda_grasptarget`` at ``position`` with ``quat`` (to 0.01 mm).

    PyBullet's damped-least-squares IK, iterated from ``seed`` (its null-space variant does not converge
    this precisely).
    """
    world.set_joints(seed)
    for _ in range(20):
        sol = pybullet.calculateInverseKinematics(
            world.robot,
            world.ee_link,
            position.tolist(),
            list(quat),
            maxNumIterations=100,
            residualThreshold=1e-8,
            physicsClientId=world.client,
        )
        q = np.array(sol[:7])
        world.set_joints(q)
        pos, got = world.link_pose(world.ee_link)
        if np.linalg.norm(np.array(pos) - position) < 1e-5 and abs(float(np.dot(got, quat))) > 1 - 1e-8:
            assert np.all(q >= world.lower) and np.all(q <= world.upper), f"IK left the joint limits: {q}"
            return q
    raise AssertionError(f"IK did not converge to {position}")


def straight_line(world: World, q0: np.ndarray, p0: np.ndarray, p1: np.ndarray, quat: tuple[float, ...]) -> np.ndarray:
    """Joint waypoints (N, 7) of a straight tool line p0 -> p1 in 1 cm steps, starting at ``q0``."""
    n = max(1, int(np.ceil(np.linalg.norm(p1 - p0) / 0.01)))
    path = [q0]
    for i in range(1, n + 1):
        path.append(solve_ik(world, p0 + (p1 - p0) * i / n, quat, path[-1]))
    return np.array(path)


@dataclass(frozen=True)
class PickPlan:
    """Hand-made segments for the one-box scenario."""

    scenario: Scenario
    segments: tuple[Segment, ...]
    down: tuple[float, ...]
    home: np.ndarray


@pytest.fixture(scope="session")
def small_scenario(tmp_path_factory: pytest.TempPathFactory) -> Scenario:
    path: Path = tmp_path_factory.mktemp("scenario") / "small_pick.yaml"
    path.write_text(SMALL_YAML, encoding="utf-8")
    return load_scenario(path)


@pytest.fixture(scope="session")
def pick_plan(small_scenario: Scenario) -> PickPlan:
    """transfer, approach, CLOSE, lift, transfer over the bin, OPEN, retreat."""
    with World.from_scenario(small_scenario) as plan:
        down = plan.link_pose(plan.ee_link)[1]  # the home orientation: fingers pointing down
        home = plan.joints()
        box = np.array(plan.object_pose("box")[0])
        above = box + up(0.12)
        q_above = solve_ik(plan, above, down, home)
        approach = straight_line(plan, q_above, above, box, down)
        lift = straight_line(plan, approach[-1], box, above, down)
        bin_spec = small_scenario.bins[0]
        over_bin = np.array(bin_spec.pose.position_m) + up(bin_spec.wall_thickness_m + RELEASE_HEIGHT_M)
        q_bin = solve_ik(plan, over_bin, down, lift[-1])
        retreat = straight_line(plan, q_bin, over_bin, over_bin + up(0.08), down)
    pick, place = "pick(box, table1)", "place(box, bin1)"
    k = SegmentKind
    grip = (gripper_touch("box", f"{pick}/approach, grasp", "the fingers close around it", Scope.PRIMITIVE),)
    leave = (held_touch("box", "table1", f"{pick}/lift", "it is lifted off the table"),)
    let_go = (gripper_touch("box", f"{place}/release, retreat", "the fingers let go", Scope.PRIMITIVE),)
    segments = (
        Segment(0, pick, "transfer", k.FREE, np.array([home, q_above])),
        Segment(0, pick, "approach", k.CARTESIAN, approach, allowances=grip),
        Segment(0, pick, "grasp", k.CLOSE, approach[-1:], obj="box", allowances=grip),
        Segment(0, pick, "lift", k.CARTESIAN, lift, obj="box", allowances=leave),
        Segment(1, place, "transfer", k.FREE, np.array([lift[-1], q_bin]), obj="box"),
        Segment(1, place, "release", k.OPEN, q_bin[None], obj="box", allowances=let_go),
        Segment(1, place, "retreat", k.CARTESIAN, retreat, allowances=let_go),
    )
    return PickPlan(small_scenario, segments, down, home)


@pytest.fixture()
def exec_world(small_scenario: Scenario) -> Iterator[World]:
    """A fresh execution world of the one-box scenario."""
    with World.from_scenario(small_scenario) as world:
        yield world
