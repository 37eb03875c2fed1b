"""The World: its own client, names, joints, attachments and physics mode."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from tamp_cli.errors import InputError, UnknownNameError
from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.scenario import Scenario
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import rotation_angle
from tamp_cli.world.world import World

from .conftest import INTO_TABLE_Q


def test_two_worlds_do_not_interfere(scenario: Scenario, home: np.ndarray) -> None:
    a = World.from_scenario(scenario)
    b = World.from_scenario(scenario)
    assert a.client != b.client
    a.set_joints(INTO_TABLE_Q)
    b.set_joints(home)
    ca, cb = CollisionChecker(a), CollisionChecker(b)
    assert not ca.is_valid(INTO_TABLE_Q)
    state = pybullet.getJointState(b.robot, b.arm_joint_indices[1], physicsClientId=b.client)
    assert state[0] == pytest.approx(home[1])
    a.close()
    assert a.closed
    with pytest.raises(pybullet.error):
        pybullet.getNumBodies(physicsClientId=a.client)
    assert cb.is_valid(home) and not cb.is_valid(INTO_TABLE_Q)
    b.close()
    b.close()  # idempotent


def test_context_manager_closes(scenario: Scenario) -> None:
    with World.from_scenario(scenario) as w:
        client = w.client
    assert w.closed
    with pytest.raises(pybullet.error):
        pybullet.getNumBodies(physicsClientId=client)


def test_joints_round_trip(world: World, home: np.ndarray) -> None:
    np.testing.assert_allclose(world.joints(), home)
    q = home + 0.1
    world.set_joints(q)
    np.testing.assert_allclose(world.joints(), q)
    got = [pybullet.getJointState(world.robot, j, physicsClientId=world.client)[0] for j in world.arm_joint_indices]
    np.testing.assert_allclose(got, q)
    fingers = [
        pybullet.getJointState(world.robot, j, physicsClientId=world.client)[0] for j in world.finger_joint_indices
    ]
    assert fingers == pytest.approx([0.04, 0.04])


def test_fingers_beyond_the_urdf_limit_are_kept() -> None:
    with World.from_spec(WorldSpec(finger_opening_m=0.065)) as w:
        j = w.finger_joint_indices[0]
        assert pybullet.getJointState(w.robot, j, physicsClientId=w.client)[0] == pytest.approx(0.065)
    with pytest.raises(InputError, match="finger_opening_m"):
        World.from_spec(WorldSpec(finger_opening_m=0.2))


def test_unknown_names_list_the_valid_ones(world: World) -> None:
    with pytest.raises(UnknownNameError, match="valid: bin1, floor, mug"):
        world.body_id("tray9")
    with pytest.raises(InputError, match="static"):
        world.attach("bin1")


def test_attached_object_follows_the_hand(world: World, home: np.ndarray) -> None:
    world.set_object_pose("sponge", (0.3, 0.0, 0.9), (0.0, 0.0, 0.0, 1.0))
    world.attach("sponge")
    hand0 = world.link_pose(world.hand_link)
    obj0 = world.object_pose("sponge")
    rel0 = pybullet.multiplyTransforms(*pybullet.invertTransform(*hand0), *obj0)
    world.set_joints(home + np.array([0.5, -0.2, 0.3, 0.2, 0.4, -0.3, 1.0]))
    hand1 = world.link_pose(world.hand_link)
    obj1 = world.object_pose("sponge")
    assert np.linalg.norm(np.subtract(obj1[0], obj0[0])) > 0.05
    rel1 = pybullet.multiplyTransforms(*pybullet.invertTransform(*hand1), *obj1)
    np.testing.assert_allclose(rel1[0], rel0[0], atol=1e-6)
    assert rotation_angle(np.array(rel1[1]), np.array(rel0[1])) < 1e-6
    with pytest.raises(InputError, match="already holds"):
        world.attach("mug")
    with pytest.raises(InputError, match="detach"):
        world.set_object_pose("sponge", (0, 0, 1), (0, 0, 0, 1))
    assert world.detach() == "sponge"
    assert world.detach() is None
    world.set_joints(home)
    assert world.object_pose("sponge")[0] == pytest.approx(obj1[0])  # released where it was


def test_physics_mode_lets_objects_rest_and_restores_checking(world: World, home: np.ndarray) -> None:
    checker = CollisionChecker(world)
    tray_before = world.object_pose("tray1")[0]
    with world.physics_mode():
        pybullet.setGravity(0, 0, -9.81, physicsClientId=world.client)
        for _ in range(120):
            pybullet.stepSimulation(physicsClientId=world.client)
        pybullet.setGravity(0, 0, 0, physicsClientId=world.client)
    tray_after = world.object_pose("tray1")[0]
    assert tray_after[2] == pytest.approx(tray_before[2], abs=2e-3)  # resting, not falling through
    assert tray_after[:2] == pytest.approx(tray_before[:2], abs=1e-3)
    pybullet.performCollisionDetection(physicsClientId=world.client)
    pairs = {
        (world.name_of(p[1]), world.name_of(p[2])) for p in pybullet.getContactPoints(physicsClientId=world.client)
    }
    assert ("tray1", "table1") not in pairs and ("table1", "tray1") not in pairs  # checking filters again
    assert checker.is_valid(home)


def test_world_from_spec_with_primitives() -> None:
    spec = WorldSpec(
        bodies=(
            Primitive(name="pillar", kind="box", position_m=(0.5, 0.0, 0.5), size_m=(0.1, 0.1, 1.0)),
            Primitive(name="can", kind="cylinder", position_m=(0.4, 0.4, 0.06), radius_m=0.03, height_m=0.12),
        )
    )
    with World.from_spec(spec) as w:
        assert w.body_names == ("floor", "pillar", "can")
        lo, hi = pybullet.getAABB(w.body_id("can"), physicsClientId=w.client)
        assert hi[2] - lo[2] == pytest.approx(0.12, abs=1e-6)
    with pytest.raises(InputError, match="size_m"):
        World.from_spec(WorldSpec(bodies=(Primitive(name="bad", kind="box", position_m=(0, 0, 0)),)))


def test_object_pose_is_the_urdf_frame_even_with_an_inertial_offset() -> None:
    # duck_vhacd.urdf's inertial origin is 2 cm off its frame; poses are reported in the frame.
    spec = WorldSpec(
        bodies=(
            Primitive(
                name="duck",
                kind="urdf",
                position_m=(0.5, 0.5, 0.1),
                urdf_path="duck_vhacd.urdf",
                movable=True,
                mass_kg=0.1,
            ),
        )
    )
    with World.from_spec(spec) as w:
        assert w.object_pose("duck")[0] == pytest.approx((0.5, 0.5, 0.1))
        w.set_object_pose("duck", (0.4, 0.4, 0.2), (0.0, 0.0, 0.0, 1.0))
        assert w.object_pose("duck")[0] == pytest.approx((0.4, 0.4, 0.2))


def test_in_physics_an_object_cannot_fall_through_the_fixed_base(world: World) -> None:
    """An object that falls or rolls onto the robot's base is stopped by it (seen in a generated scene: a
    cylinder that fell off the table sank 43 mm into ``panda_link0``)."""
    aabb_lo, aabb_hi = pybullet.getAABB(world.robot, -1, physicsClientId=world.client)
    # behind the first arm link, above the base's back
    above = ((aabb_lo[0] + aabb_hi[0]) / 2 - 0.08, (aabb_lo[1] + aabb_hi[1]) / 2, aabb_hi[2] + 0.05)
    world.set_object_pose("mug", above, (0.0, 0.0, 0.0, 1.0))
    mug = world.body_id("mug")
    with world.physics_mode():
        pybullet.setGravity(0, 0, -9.81, physicsClientId=world.client)
        deepest = 0.0
        for _ in range(240):
            pybullet.stepSimulation(physicsClientId=world.client)
            for p in pybullet.getClosestPoints(world.robot, mug, 0.0, linkIndexA=-1, physicsClientId=world.client):
                deepest = max(deepest, -p[8])
        pybullet.setGravity(0, 0, 0, physicsClientId=world.client)
    final = pybullet.getClosestPoints(world.robot, mug, 0.0, linkIndexA=-1, physicsClientId=world.client)
    assert deepest < 5e-3  # the impact's transient, not 60 mm through the base
    assert max((-p[8] for p in final), default=0.0) < 5e-4  # at rest against it, not inside it
