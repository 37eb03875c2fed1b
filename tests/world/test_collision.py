"""The fast checker on known free and colliding configurations, edges, allowed contacts and counters."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.world.acm import gripper_touch, held_touch
from tamp_cli.world.collision import CollisionChecker, edge_order
from tamp_cli.world.ik import solve_ik
from tamp_cli.world.recheck.queries import first_collision
from tamp_cli.world.world import World

from .conftest import ABOVE_TABLE_Q, INTO_TABLE_Q, SELF_COLLISION_Q, tray_grasp


def test_home_is_free(checker: CollisionChecker, home: np.ndarray) -> None:
    assert checker.is_valid(home)
    assert checker.colliding_pairs(home) == []


def test_arm_driven_into_the_table(checker: CollisionChecker) -> None:
    assert checker.is_valid(ABOVE_TABLE_Q)
    assert not checker.is_valid(INTO_TABLE_Q)
    pairs = checker.colliding_pairs(INTO_TABLE_Q)
    assert ("panda_link6", "table1") in pairs
    assert all(b == "table1" for _, b in pairs)


def test_self_collision(checker: CollisionChecker) -> None:
    assert not checker.is_valid(SELF_COLLISION_Q)
    assert checker.colliding_pairs(SELF_COLLISION_Q) == [("panda_link5", "panda_link7")]


def test_bounds_are_inclusive(checker: CollisionChecker, home: np.ndarray) -> None:
    q = home.copy()
    q[0] = checker.upper[0]
    assert checker.is_valid(q)
    q[0] = np.nextafter(checker.upper[0], np.inf)
    assert not checker.is_valid(q)
    q = home.copy()
    q[3] = checker.upper[3] + 1e-9
    assert not checker.is_valid(q)


def test_held_tray_hits_the_bin_wall_while_the_arm_alone_is_free(world: World, checker: CollisionChecker) -> None:
    q_grasp = tray_grasp(world, checker)
    world.attach("tray1", at_q=q_grasp)
    assert checker.is_valid(q_grasp)  # resting on the table (touching) is not a collision
    # Ask for the hand pose that puts the tray across bin1's -y wall (top at z = 0.74 m).
    hand = world.link_pose(world.hand_link)
    ee = world.link_pose(world.ee_link)
    hand_to_ee = pybullet.multiplyTransforms(*pybullet.invertTransform(*hand), *ee)
    att = world.attached
    assert att is not None
    tray_to_hand = pybullet.invertTransform(att.position_in_hand_m, att.quat_in_hand_xyzw)
    hand_goal = pybullet.multiplyTransforms((0.1, 0.355, 0.72), (0, 0, 0, 1), *tray_to_hand)
    ee_goal = pybullet.multiplyTransforms(*hand_goal, *hand_to_ee)
    result = solve_ik(world, checker, ee_goal[0], ee_goal[1], seeds=6, rng=np.random.default_rng(1))
    assert result.colliding_pair == ("tray1", "bin1")
    q = result.best_q
    assert q is not None
    assert not checker.is_valid(q)
    assert checker.colliding_pairs(q) == [("tray1", "bin1")]
    assert world.detach() == "tray1"
    tray_pose = world.object_pose("tray1")
    world.set_object_pose("tray1", (2.0, 2.0, 0.6), tray_pose[1])  # the arm alone: the tray out of the way
    assert checker.is_valid(q)
    world.set_object_pose("tray1", *tray_pose)
    # Released, the tray is an obstacle: it sits between the open fingers, and obstacle-obstacle
    # contacts (tray1 inside bin1's wall) are not the robot's business.
    assert checker.is_valid(q)
    world.set_fingers(0.0)
    assert not checker.is_valid(q)


def test_allowed_contacts_with_the_object_being_grasped(world: World, checker: CollisionChecker) -> None:
    q_grasp = tray_grasp(world, checker)
    world.set_fingers(0.0)  # closed on the wall
    assert not checker.is_valid(q_grasp)
    pairs = checker.colliding_pairs(q_grasp)
    assert pairs and all(b == "tray1" and a in {"panda_leftfinger", "panda_rightfinger"} for a, b in pairs)
    grip = gripper_touch("tray1", "pick(tray1)/grasp", "the fingers close on it")
    with world.acm.allowing(grip):
        assert checker.is_valid(q_grasp)
        with world.acm.allowing(grip):  # nesting
            assert checker.is_valid(q_grasp)
        assert checker.is_valid(q_grasp)
    assert not checker.is_valid(q_grasp)


def test_base_in_collision_blocks_every_state(home: np.ndarray) -> None:
    spec = WorldSpec(bodies=(Primitive(name="crate", kind="box", position_m=(0.0, 0.0, 0.05), size_m=(0.3, 0.3, 0.1)),))
    with World.from_spec(spec) as w:
        c = CollisionChecker(w)
        assert not c.is_valid(home)
        assert ("panda_link0", "crate") in c.colliding_pairs(home)
        w.set_object_pose("crate", (1.5, 0.0, 0.05), (0, 0, 0, 1))  # obstacles moved: re-checked
        assert c.is_valid(home)


def test_counters(checker: CollisionChecker, home: np.ndarray) -> None:
    assert checker.n_state_checks == 0 and checker.time_in_checks_s == 0.0
    checker.is_valid(home)
    checker.is_valid(INTO_TABLE_Q)
    assert checker.n_state_checks == 2
    q_b = home.copy()
    q_b[0] += 0.1  # 0.1 rad: 10 states at 0.01 rad
    assert checker.check_motion(home, q_b)
    assert checker.n_state_checks == 12
    assert checker.time_in_checks_s > 0.0
    checker.reset_counters()
    assert checker.n_state_checks == 0 and checker.time_in_checks_s == 0.0


def test_check_motion(checker: CollisionChecker, home: np.ndarray) -> None:
    assert checker.check_motion(home, home)
    assert not checker.check_motion(ABOVE_TABLE_Q, INTO_TABLE_Q)
    # Both ends free, the middle dips into the table top.
    dip = ABOVE_TABLE_Q.copy()
    dip[0] = 1.2  # the same pose mirrored to the other side of the robot...
    assert checker.is_valid(dip)
    assert checker.check_motion(ABOVE_TABLE_Q, dip) == _swept_free(checker, ABOVE_TABLE_Q, dip)
    out = home.copy()
    out[2] = checker.upper[2] + 0.1
    before = checker.n_state_checks
    assert not checker.check_motion(home, out)
    assert checker.n_state_checks == before + 1  # rejected on bounds without collision checks


def test_a_colliding_edge_fails_early(checker: CollisionChecker) -> None:
    checker.reset_counters()
    assert not checker.check_motion(ABOVE_TABLE_Q, INTO_TABLE_Q)
    assert checker.n_state_checks == 1  # the far end is checked first


def _swept_free(checker: CollisionChecker, q_a: np.ndarray, q_b: np.ndarray) -> bool:
    n = int(np.ceil(np.linalg.norm(q_b - q_a) / checker.resolution))
    return all(checker.is_valid(q_a + (q_b - q_a) * k / n) for k in range(1, n + 1))


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8, 100])
def test_edge_order_is_a_permutation_starting_at_the_far_end(n: int) -> None:
    order = edge_order(n)
    assert order[0] == n
    assert sorted(order) == list(range(1, n + 1))
    if n >= 4:
        assert order[1] == n // 2


def test_fast_checker_agrees_with_the_stateless_reference(world: World, checker: CollisionChecker) -> None:
    """2,000 seeded uniform states, holding the tray: the fast path and the reference must agree."""
    q_grasp = tray_grasp(world, checker)
    world.attach("tray1", at_q=q_grasp)
    rng = np.random.default_rng(2024)
    states = rng.uniform(checker.lower, checker.upper, size=(2000, 7))
    disagreements = []
    n_free = 0
    for q in states:
        fast = checker.is_valid(q)
        reference = first_collision(world, q) is None
        n_free += reference
        if fast != reference:
            disagreements.append(q)
    assert 0.3 < n_free / len(states) < 0.95  # both outcomes are well represented
    assert disagreements == []


def test_allowed_contacts_cover_the_held_object_but_not_the_arm(world: World, checker: CollisionChecker) -> None:
    q_grasp = tray_grasp(world, checker)
    world.attach("tray1", at_q=q_grasp)
    q_low = q_grasp.copy()
    q_low[1] += 0.03  # push the held tray down into the table
    assert checker.colliding_pairs(q_low) == [("tray1", "table1")]
    with world.acm.allowing(held_touch("tray1", "table1", "pick(tray1)/lift", "it leaves the table")):
        assert checker.is_valid(q_low)
        assert first_collision(world, q_low) is None
        assert not checker.is_valid(INTO_TABLE_Q)  # but the arm links may not
        assert first_collision(world, INTO_TABLE_Q) is not None
    assert not checker.is_valid(q_low)
