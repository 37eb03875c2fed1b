"""Fixtures for the world tests: the paper's table scene, its checker, and a tray grasp."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet
import pytest

from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKStatus, solve_ik
from tamp_cli.world.world import World

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "table_cleaning.yaml"

#: Arm pitched forward and down: links 5-7 go into the table top (nothing else is there).
INTO_TABLE_Q = np.array([-1.2, 1.4, 0.0, -1.2, 0.0, 1.571, 0.785])
#: The same direction, higher: free.
ABOVE_TABLE_Q = np.array([-1.2, 1.0, 0.0, -0.9, 0.0, 1.571, 0.785])
#: Elbow folded shut: link 5 hits link 7 (self-collision only).
SELF_COLLISION_Q = np.array([0.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.785])
#: Gripper pointing down with the fingers closing along world x.
DOWN_ACROSS_X = pybullet.getQuaternionFromEuler((math.pi, 0.0, math.pi / 2))


@pytest.fixture(scope="session")
def scenario() -> Scenario:
    return load_scenario(SCENARIO)


@pytest.fixture()
def world(scenario: Scenario) -> Iterator[World]:
    with World.from_scenario(scenario) as w:
        yield w


@pytest.fixture()
def checker(world: World) -> CollisionChecker:
    return CollisionChecker(world)


@pytest.fixture()
def home(scenario: Scenario) -> np.ndarray:
    return np.array(scenario.robot.home_joints_rad)


def tray_grasp(world: World, checker: CollisionChecker, name: str = "tray1") -> np.ndarray:
    """A collision-free top grasp of the tray's +x wall (fingers open, allowed to touch the tray)."""
    lo, hi = pybullet.getAABB(world.body_id(name), physicsClientId=world.client)
    target = (hi[0] - 0.01, 0.5 * (lo[1] + hi[1]), hi[2] - 0.005)
    with world.acm.allowing(gripper_touch(name, "grasp IK", "the fingers reach around it")):
        result = solve_ik(world, checker, target, DOWN_ACROSS_X, seeds=10, rng=np.random.default_rng(0))
    assert result.status is IKStatus.OK and result.q is not None, result
    return result.q
