"""The independent path re-check: rejects a path through an obstacle, accepts a free one."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.validate import first_collision, validate_path
from tamp_cli.world.world import World

from .conftest import INTO_TABLE_Q


@pytest.fixture()
def pillar_world() -> Iterator[World]:
    """The robot on the floor and a 1 m pillar 0.5 m in front of it."""
    spec = WorldSpec(bodies=(Primitive(name="pillar", kind="box", position_m=(0.5, 0.0, 0.5), size_m=(0.1, 0.1, 1.0)),))
    with World.from_spec(spec) as w:
        yield w


def _swing(q1_from: float, q1_to: float) -> np.ndarray:
    """The arm reaching forward at pillar height, turning about joint 1."""
    q_a = np.array([q1_from, 0.6, 0.0, -1.2, 0.0, 1.8, 0.785])
    q_b = q_a.copy()
    q_b[0] = q1_to
    return np.stack([q_a, q_b])


def test_rejects_a_path_through_the_pillar(pillar_world: World) -> None:
    path = _swing(-1.0, 1.0)
    checker = CollisionChecker(pillar_world)
    assert checker.is_valid(path[0]) and checker.is_valid(path[1])  # both ends are free...
    assert not checker.check_motion(path[0], path[1])  # ...the edge is not
    result = validate_path(pillar_world, path)
    assert not result.ok
    assert result.edge_index == 0
    assert result.pair is not None and result.pair[1] == "pillar"
    assert result.q is not None and -1.0 < result.q[0] < 0.0  # the first colliding state on the way
    assert result.distance_m is not None and result.distance_m < 0
    assert "pillar" in result.reason
    # The failing state really collides; the one just before it (0.005 rad earlier) does not.
    assert first_collision(pillar_world, result.q) is not None
    before = result.q - (path[1] - path[0]) / np.linalg.norm(path[1] - path[0]) * 0.005
    assert first_collision(pillar_world, before) is None


def test_accepts_a_free_path(pillar_world: World) -> None:
    path = np.concatenate([_swing(-1.0, -0.4), _swing(-0.4, -0.7)[1:]])
    result = validate_path(pillar_world, path)
    assert result.ok and result.reason == "" and result.edge_index is None
    # 0.6 rad then 0.3 rad at 0.005 rad, plus the first waypoint.
    assert result.n_states == 1 + 120 + 60


def test_reports_the_failing_edge_index(world: World, home: np.ndarray) -> None:
    mid = home.copy()
    mid[0] = -1.2
    path = np.stack([home, mid, INTO_TABLE_Q])
    result = validate_path(world, path)
    assert not result.ok and result.edge_index == 1
    assert result.pair is not None and result.pair[1] == "table1"


def test_first_waypoint_and_bounds(world: World, home: np.ndarray) -> None:
    result = validate_path(world, INTO_TABLE_Q[None])
    assert not result.ok and result.edge_index == -1 and result.n_states == 1
    out = home.copy()
    out[5] = world.upper[5] + 0.05
    result = validate_path(world, np.stack([home, out]))
    assert not result.ok and result.pair is None and "joint 6" in result.reason
    with pytest.raises(ValueError, match="shape"):
        validate_path(world, np.zeros((3, 6)))
    with pytest.raises(ValueError, match="resolution"):
        validate_path(world, home[None], resolution=0.0)


def test_held_object_and_allowed_contacts(world: World, home: np.ndarray) -> None:
    checker = CollisionChecker(world)
    world.set_joints(home)
    tip, _ = world.link_pose(world.ee_link)
    world.set_object_pose("sponge", tip, (0.0, 0.0, 0.0, 1.0))  # between the fingertips
    world.set_fingers(0.0)  # squeezed
    blocked = first_collision(world, home)
    assert blocked is not None and blocked[0][1] == "sponge"
    assert not checker.is_valid(home)
    with checker.allow_contacts_with("sponge"):
        assert first_collision(world, home) is None
        assert validate_path(world, home[None]).ok
        assert checker.is_valid(home)
    world.attach("sponge")  # held: the gripper links may touch it, the rest of the arm may not
    assert validate_path(world, home[None]).ok and checker.is_valid(home)
    result = validate_path(world, np.stack([home, INTO_TABLE_Q]))
    assert not result.ok and result.pair is not None and "table1" in result.pair
