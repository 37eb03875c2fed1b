"""The Panda's constants: joint bounds, and which self-collision pairs are checked and why."""

from __future__ import annotations

import itertools

import numpy as np
import pybullet
import pytest

from tamp_cli.world import robot
from tamp_cli.world.collision import CLOSEST_QUERY_M
from tamp_cli.world.selfpairs import separation_bound
from tamp_cli.world.world import World


def test_arm_bounds_are_the_datasheet_with_a_configurable_joint4() -> None:
    lower, upper = robot.arm_bounds()
    assert lower.shape == upper.shape == (7,)
    assert upper[3] == robot.JOINT4_UPPER_DATASHEET_RAD == -0.0698
    _, upper_mbm = robot.arm_bounds(robot.JOINT4_UPPER_MOTIONBENCHMAKER_RAD)
    assert upper_mbm[3] == 0.0873
    with pytest.raises(ValueError, match="joint4_upper_rad"):
        robot.arm_bounds(-3.5)


def test_joint_info_is_named(world: World) -> None:
    j4 = next(j for j in world.joint_infos if j.name == "panda_joint4")
    assert j4.link_name == "panda_link4"
    assert j4.joint_type == pybullet.JOINT_REVOLUTE
    assert world.link_index["panda_link0"] == -1


def test_self_pair_list(world: World) -> None:
    names = {world.link_names[i] for i in world.geometric_links}
    assert len(names) == 11 and "panda_link8" not in names and "panda_grasptarget" not in names
    checked = {frozenset(p) for p in world.self_pairs}
    assert len(checked) == 34
    adjacent = robot.adjacent_pairs(world.joint_infos, names)
    assert len(adjacent) == 10
    assert frozenset(("panda_link7", "panda_hand")) in adjacent  # through the geometry-less link8
    exempt = adjacent | {frozenset(p) for p in robot.ALWAYS_TOUCHING}
    exempt |= {frozenset((p.link_a, p.link_b)) for p in robot.PROVEN_SEPARATED}
    assert len(exempt) == 21
    assert checked.isdisjoint(exempt) and len(checked | exempt) == 55
    # Pairs that do collide at some joint values are checked.
    assert frozenset(("panda_link5", "panda_link7")) in checked
    assert frozenset(("panda_link2", "panda_link6")) in checked


def test_adjacent_links_always_penetrate_so_they_must_be_exempt(world: World, home: np.ndarray) -> None:
    names = [world.link_names[i] for i in world.geometric_links]
    rng = np.random.default_rng(3)
    for q in [home, *rng.uniform(world.lower, world.upper, size=(5, 7))]:
        world.set_joints(q)
        for pair in robot.adjacent_pairs(world.joint_infos, names):
            a, b = (world.link_index[n] for n in pair)
            points = pybullet.getClosestPoints(
                world.robot, world.robot, CLOSEST_QUERY_M, a, b, physicsClientId=world.client
            )
            assert min(p[8] for p in points) < 0, sorted(pair)


def test_no_checked_pair_collides_at_home(world: World, home: np.ndarray) -> None:
    world.set_joints(home)
    for a, b in world.self_pairs:
        points = pybullet.getClosestPoints(
            world.robot,
            world.robot,
            CLOSEST_QUERY_M,
            world.link_index[a],
            world.link_index[b],
            physicsClientId=world.client,
        )
        assert all(p[8] > -1e-4 for p in points), (a, b)


def test_proven_separated_pairs_re_prove_on_a_coarse_grid(world: World) -> None:
    # A coarser grid than the recorded 0.01 rad proof: a smaller but still positive lower bound.
    for pair in robot.PROVEN_SEPARATED:
        bound = separation_bound(world, pair, step_rad=0.05, finger_step_m=0.01)
        assert 0.0 < bound <= pair.bound_m + 1e-3, pair


def test_every_link_pair_depends_on_the_joints_listed(world: World) -> None:
    # A listed pair must not move when any *other* joint moves.
    rng = np.random.default_rng(5)
    for pair in robot.PROVEN_SEPARATED:
        a, b = world.link_index[pair.link_a], world.link_index[pair.link_b]
        q = rng.uniform(world.lower, world.upper)
        world.set_joints(q)
        before = _relative(world, a, b)
        others = [k for k in range(7) if k not in pair.joints]
        q2 = q.copy()
        q2[others] = rng.uniform(world.lower, world.upper)[others]
        world.set_joints(q2)
        np.testing.assert_allclose(_relative(world, a, b), before, atol=1e-5)


def _relative(world: World, a: int, b: int) -> np.ndarray:
    pa = (
        world.link_pose(a)
        if a != -1
        else pybullet.getBasePositionAndOrientation(world.robot, physicsClientId=world.client)
    )
    pb_ = world.link_pose(b)
    inv = pybullet.invertTransform(*pa)
    pos, quat = pybullet.multiplyTransforms(*inv, *pb_)
    quat = np.array(quat) * np.sign(quat[3] or 1.0)
    return np.concatenate([pos, quat])


def test_pairs_are_unique_and_sorted(world: World) -> None:
    assert list(world.self_pairs) == sorted(set(world.self_pairs))
    assert all(a != b for a, b in world.self_pairs)
    assert len(list(itertools.combinations(world.geometric_links, 2))) == 55
