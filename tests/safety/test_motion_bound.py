"""The kinematic motion bound over-estimates how far PyBullet's geometry moves, on random pairs of states."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.scenario import load_scenario
from tamp_cli.world import pb
from tamp_cli.world.bounds import _link_points
from tamp_cli.world.motion_bound import HELD, MotionBound, motion_bound_for
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO

Q_GRASP_TRAY = np.array([-0.0882, 0.734, -0.1515, -1.7972, 0.174, 2.5183, -1.1282])


@pytest.fixture()
def world() -> Iterator[World]:
    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as w:
        yield w


def _points(world: World, body: int, link: int) -> np.ndarray:
    """World positions of the ball centres whose hull contains the link's geometry (mesh vertices etc.)."""
    balls = _link_points(world, body, link)
    assert balls is not None
    if link == pb.BASE_LINK:
        pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=world.client)
    else:
        state = pybullet.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=world.client)
        pos, quat = state[0], state[1]  # the inertial frame, in which the shapes are given
    rot = np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
    result: np.ndarray = balls[0] @ rot.T + np.asarray(pos)
    return result


def _pairs(world: World, rng: np.random.Generator, n: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    for k in range(n):
        q = rng.uniform(world.lower, world.upper)
        scale = [0.003, 0.05, 0.5, 3.0][k % 4]
        yield q, np.clip(q + rng.normal(0.0, scale, 7), world.lower, world.upper)


def test_no_point_moves_farther_than_the_bound(world: World) -> None:
    world.attach("tray1", at_q=Q_GRASP_TRAY)
    bound = MotionBound(world)
    assert bound.bodies[-1] == HELD and np.all(np.isfinite(bound.radii))
    held = world.attached
    assert held is not None
    rng = np.random.default_rng(7)
    tightness = []
    for q_a, q_b in _pairs(world, rng, 120):
        limit = bound.displacement(q_a, q_b)
        world.set_joints(q_a)
        before = [_points(world, world.robot, b) if b != HELD else _points(world, held.body, -1) for b in bound.bodies]
        world.set_joints(q_b)
        for i, b in enumerate(bound.bodies):
            after = _points(world, world.robot, b) if b != HELD else _points(world, held.body, -1)
            moved = float(np.linalg.norm(after - before[i], axis=1).max())
            assert moved <= limit[i] + 1e-6, (b, moved, limit[i])
            if limit[i] > 0:
                tightness.append(moved / limit[i])
    assert max(tightness) > 0.5  # an over-estimate, but not a vacuous one


def test_distance_changes_no_more_than_the_bound() -> None:
    """PyBullet's own distances, to a fixed obstacle and between robot links, change by at most the bound."""
    post = Primitive(name="post", kind="cylinder", position_m=(0.4, 0.1, 0.5), radius_m=0.05, height_m=0.1)
    spec = WorldSpec(bodies=(post,))
    with World.from_spec(spec) as world:
        c, r, ball = world.client, world.robot, world.body_id("post")
        bound = motion_bound_for(world)
        assert motion_bound_for(world) is bound
        links = [b for b in bound.bodies if b != pb.BASE_LINK]
        pairs = [(a, b) for a in links for b in links if a < b]

        def distances() -> tuple[list[float], list[float]]:
            to_ball = [
                min(
                    p[pb.CONTACT_DISTANCE]
                    for p in pybullet.getClosestPoints(r, ball, 5.0, linkIndexA=k, physicsClientId=c)
                )
                for k in links
            ]
            between = []
            for a, b in pairs:
                points = pybullet.getClosestPoints(r, r, 5.0, linkIndexA=a, linkIndexB=b, physicsClientId=c)
                between.append(min(p[pb.CONTACT_DISTANCE] for p in points))
            return to_ball, between

        rng = np.random.default_rng(3)
        for q_a, q_b in _pairs(world, rng, 40):
            world.set_joints(q_a)
            ball_a, self_a = distances()
            world.set_joints(q_b)
            ball_b, self_b = distances()
            dq = np.abs(q_b - q_a)
            for k, link in enumerate(links):
                assert abs(ball_b[k] - ball_a[k]) <= dq @ bound.absolute(link) + 1e-6
            for k, (a, b) in enumerate(pairs):
                assert abs(self_b[k] - self_a[k]) <= dq @ bound.relative(a, b) + 1e-6, (a, b)


def test_the_bound_follows_the_held_object(world: World) -> None:
    free = motion_bound_for(world)
    world.attach("tray1", at_q=Q_GRASP_TRAY)
    holding = motion_bound_for(world)
    assert holding is not free and HELD in holding.bodies and HELD not in free.bodies
    assert holding.relative(world.hand_link, HELD).max() == 0.0  # rigid in the hand
    assert holding.relative(world.link_index["panda_link5"], HELD)[:4].max() == 0.0  # joints 1-4 move both
