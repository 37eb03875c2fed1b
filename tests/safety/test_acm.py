"""The allowed-collision matrix: one set of entries for the planners' checker, the re-check and the monitor.

The decisive test: during a lift and during a wipe stroke (with the very entries the pick and wipe
primitives produce), an arm link other than the hand passing through the table is caught by each of the
three checks. With the former body-wide allowance (``touching(table)``), none of the three caught it.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.errors import UnknownNameError
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.motion.actions import ActionPlanner
from tamp_cli.motion.context import MotionContext, MotionSettings
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.acm import GRIPPER_LINKS, Allowance, Scope, grasp, gripper_touch, held_touch
from tamp_cli.world.checkers import CHECKER_NAMES, make_checker
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.recheck.validate import validate_path
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO

#: A grasp of the sponge found by IK (fingers around it, sponge on the table).
Q_GRASP = np.array([1.51020305, -0.55933183, -2.51580134, -2.41683291, -0.91333679, 2.73807656, -0.99473417])
#: Holding the sponge above the table, everything free.
Q_FREE = np.array([0.832, -0.747, -2.769, -2.426, 0.645, 1.566, 0.984])
#: Close by: panda_link6 (the wrist, not the hand) is in the table; the hand and the sponge are above it.
Q_WRIST_IN_TABLE = np.array([0.848, -0.925, -2.63, -2.416, 0.694, 1.483, 0.646])
ARM_LINKS = {f"panda_link{i}" for i in range(1, 8)}


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return load_scenario(PAPER_SCENARIO)


@pytest.fixture(scope="module")
def primitive_entries(scenario: Scenario) -> dict[str, tuple[Allowance, ...]]:
    """Segment label -> the ACM entries the real wipe primitive (which picks the sponge first) gave it."""
    with World.from_scenario(scenario) as world:
        for name in ("tray1", "tray2", "mug"):  # as if already in the bin: out of the wipe area
            world.set_object_pose(name, (-1.0, 0.0, 0.6), (0.0, 0.0, 0.0, 1.0))
        ctx = MotionContext(world, CollisionChecker(world), MotionSettings(time_limit_s=2.0))
        motion = ActionPlanner(ctx, scenario).wipe(0, "wipe(table1, sponge)", "table1", "sponge")
        assert motion.ok, motion.failure
        return {s.label: s.allowances for s in motion.segments}


@pytest.fixture()
def holding(scenario: Scenario) -> Iterator[World]:
    """The table scene holding the sponge, the arm at :data:`Q_FREE`."""
    with World.from_scenario(scenario) as world:
        world.attach("sponge", at_q=Q_GRASP)
        world.set_joints(Q_FREE)
        yield world


@pytest.mark.parametrize("checker_name", CHECKER_NAMES)
@pytest.mark.parametrize(("label", "kind"), [("take sponge: lift", "cartesian"), ("wipe strokes", "wipe")])
def test_an_arm_link_through_the_table_is_caught_by_all_three_checks(
    scenario: Scenario,
    primitive_entries: dict[str, tuple[Allowance, ...]],
    holding: World,
    label: str,
    kind: str,
    checker_name: str,
) -> None:
    entries = primitive_entries[label]
    assert entries and all(e.body == "table1" and not (e.links - GRIPPER_LINKS) for e in entries), entries
    world, checker = holding, make_checker(holding, checker_name)
    assert checker.is_valid(Q_FREE)
    assert checker.colliding_pairs(Q_WRIST_IN_TABLE) == [("panda_link6", "table1")]  # the premise
    path = np.stack([Q_FREE, Q_WRIST_IN_TABLE])
    with world.acm.allowing(*entries):
        # 1. the planners' checker
        assert not checker.check_motion(Q_FREE, Q_WRIST_IN_TABLE)
        assert checker.colliding_pairs(Q_WRIST_IN_TABLE) == [("panda_link6", "table1")]
        # 2. the independent re-check
        result = validate_path(world, path)
        assert not result.ok and result.pair is not None
        assert result.pair[0] in ARM_LINKS and result.pair[1] == "table1", result
    # 3. the execution monitor, on its own world, under the segment's entries
    if checker_name != CHECKER_NAMES[0]:
        return  # the monitor does not depend on the planners' checker
    with World.from_scenario(scenario) as execution:
        execution.attach("sponge", at_q=Q_GRASP)
        execution.set_joints(Q_FREE)
        segment = Segment(0, "wipe(table1, sponge)", label, SegmentKind(kind), path, "sponge", entries, 0.0)
        with PhysicsExecutor(execution, scenario) as executor:
            outcome = executor.execute_segment(segment)
    hits = {(e.robot_part, e.other) for e in outcome.contacts}
    assert any(part in ARM_LINKS and other == "table1" for part, other in hits), hits


def test_the_entries_of_the_primitives_are_tight(primitive_entries: dict[str, tuple[Allowance, ...]]) -> None:
    """No primitive lets an arm link touch anything, and every entry names its segment and a reason."""
    assert primitive_entries["take sponge: approach"] == primitive_entries["take sponge: grasp"]
    for label, entries in primitive_entries.items():
        for e in entries:
            assert not (e.links - GRIPPER_LINKS), (label, e)
            assert e.where.startswith("wipe(table1, sponge)/") and e.reason, e
    assert {e.held for e in primitive_entries["wipe strokes"]} == {"sponge"}
    assert primitive_entries["move sponge to the table"] == ()  # a free move allows nothing


def test_exempt_pairs_and_version(holding: World) -> None:
    world = holding
    acm = world.acm
    r, table, sponge = world.robot, world.body_id("table1"), world.body_id("sponge")
    hand = world.hand_link
    base = acm.exempt_pairs()
    assert (r, hand, sponge, -1) in base and (sponge, -1, r, hand) in base  # the grasp, both orders
    assert (sponge, -1, table, -1) not in base
    assert acm.entries == (grasp("sponge"),)
    version = acm.version
    entry = held_touch("sponge", "table1", "test/lift", "it leaves the table")
    with acm.allowing(entry):
        assert acm.version > version
        assert (sponge, -1, table, -1) in acm.exempt_pairs() and (table, -1, sponge, -1) in acm.exempt_pairs()
        assert not any(k[0] == r and k[2] == table for k in acm.exempt_pairs())  # no robot link
    assert acm.exempt_pairs() == base
    world.detach()
    assert not any(sponge in (k[0], k[2]) for k in acm.exempt_pairs())
    # the robot model's pairs are always exempt: adjacent links, never the checked self pairs
    names = {frozenset((world.link_names[k[1]], world.link_names[k[3]])) for k in acm.exempt_pairs()}
    assert frozenset(("panda_link5", "panda_link6")) in names
    assert all(frozenset(p) not in names for p in world.self_pairs)


def test_bullet_filters_follow_the_acm(holding: World) -> None:
    """An entry switches Bullet's pair filter off; leaving its scope switches it back on."""
    world = holding
    c, sponge, table = world.client, world.body_id("sponge"), world.body_id("table1")
    checker = CollisionChecker(world)
    q_low = Q_GRASP.copy()
    q_low[1] -= 0.02  # pushes the held sponge into the table
    world.set_joints(q_low)
    assert checker.colliding_pairs(q_low) == [("sponge", "table1")]
    with world.acm.allowing(held_touch("sponge", "table1", "test/lift", "it leaves the table")):
        pybullet.performCollisionDetection(physicsClientId=c)
        assert not pybullet.getContactPoints(sponge, table, physicsClientId=c)
        assert checker.is_valid(q_low) and validate_path(world, q_low[None]).ok
    assert not checker.is_valid(q_low) and not validate_path(world, q_low[None]).ok


def test_bad_entries_are_refused(holding: World) -> None:
    with pytest.raises(ValueError, match="floor"):
        gripper_touch("floor", "test", "never")
    with pytest.raises(ValueError, match="robot links or a held object"):
        Allowance("table1", frozenset(), None, Scope.SEGMENT, "test", "nothing")
    with pytest.raises(UnknownNameError, match="tabel1"), holding.acm.allowing(gripper_touch("tabel1", "t", "typo")):
        pass
    bad = Allowance("table1", frozenset({"panda_elbow"}), None, Scope.SEGMENT, "test", "typo")
    with pytest.raises(UnknownNameError, match="panda_elbow"), holding.acm.allowing(bad):
        pass
    assert holding.acm.entries == (grasp("sponge"),)  # nothing was left pushed
