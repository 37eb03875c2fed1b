"""Where objects are and whether goals hold, on the paper's scenario (no physics needed)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.execution.verify import GoalKind, Relation, locate, verify_goals, where_is
from tamp_cli.scenario.load import load_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.world.world import World

from ..conftest import PAPER_SCENARIO


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return load_scenario(PAPER_SCENARIO)


@pytest.fixture()
def world(paper: Scenario) -> Iterator[World]:
    with World.from_scenario(paper) as w:
        yield w


def put(world: World, name: str, x: float, y: float, bottom_z: float) -> None:
    """Place an object with the bottom of its AABB at ``bottom_z`` (keeping its orientation)."""
    import pybullet

    lo, hi = pybullet.getAABB(world.body_id(name), -1, physicsClientId=world.client)
    pos, quat = world.object_pose(name)
    dx, dy = x - (lo[0] + hi[0]) / 2, y - (lo[1] + hi[1]) / 2
    world.set_object_pose(name, (pos[0] + dx, pos[1] + dy, pos[2] + bottom_z - lo[2]), quat)


def test_initial_places(world: World, paper: Scenario) -> None:
    assert where_is(world, paper, "tray2") == "tray2 is on table1 at (0.55, 0.07, 0.60)"
    assert where_is(world, paper, "mug") == "mug is on table1 at (0.40, 0.20, 0.60)"
    assert locate(world, paper, "sponge").relation is Relation.ON_TABLE


def test_bin_floor_object_hand_and_air(world: World, paper: Scenario) -> None:
    put(world, "mug", 0.1, 0.5, 0.61)  # on bin1's floor (bin at z 0.6, walls 1 cm)
    assert where_is(world, paper, "mug") == "mug is in bin1"
    put(world, "tray1", 0.9, -0.9, 0.0)
    assert where_is(world, paper, "tray1") == "tray1 is on the floor at (0.90, -0.90, 0.00)"
    top = locate(world, paper, "tray2").position_m
    import pybullet

    tray_top = pybullet.getAABB(world.body_id("tray2"), -1, physicsClientId=world.client)[1][2]
    put(world, "sponge", top[0], top[1], tray_top)
    assert locate(world, paper, "sponge").support == "tray2"
    assert where_is(world, paper, "sponge").startswith("sponge is on tray2 at (0.55, 0.07,")
    assert where_is(world, paper, "tray2", held="tray2") == "tray2 is in the hand"
    put(world, "tray2", 0.3, 0.2, 0.8)
    assert where_is(world, paper, "tray2") == "tray2 is in the air at (0.30, 0.20, 0.80)"
    put(world, "tray2", 0.1, 0.5, 0.8)  # above bin1's rim (0.74): not in it
    assert locate(world, paper, "tray2").relation is Relation.IN_AIR


def test_goals_at_the_start_all_fail(world: World, paper: Scenario) -> None:
    checks = verify_goals(world, paper, None)
    assert [c.goal for c in checks] == [
        "in_bin(tray1, bin1)",
        "in_bin(tray2, bin1)",
        "in_bin(mug, bin1)",
        "clean(table1)",
    ]
    assert not any(c.passed for c in checks)
    assert checks[1].message == "tray2 should be in bin1, but tray2 is on table1 at (0.55, 0.07, 0.60)"
    clean = checks[3]
    assert clean.kind is GoalKind.CLEAN and clean.coverage == 0.0
    assert clean.left_on_table == ("tray1", "tray2", "mug")
    assert clean.message.startswith("table1 is not clean: 0.0% of the wipe area wiped (needs 95%); tray1 is on table1")


def test_goals_pass_when_everything_is_in_the_bin_and_wiped(world: World, paper: Scenario) -> None:
    put(world, "tray1", 0.1, 0.5, 0.61)
    put(world, "tray2", 0.1, 0.5, 0.65)  # stacked inside the bin: still in it
    put(world, "mug", 0.1, 0.5, 0.66)
    coverage = CoverageGrid.for_scenario(paper)
    coverage.hits[:] = 1
    coverage.hits[:2, :] = 0  # 2 of 48 columns unwiped: 95.8%
    checks = verify_goals(world, paper, coverage)
    assert all(c.passed for c in checks), [c.message for c in checks]
    assert checks[-1].message == "table1 is clean: 95.8% of the wipe area wiped; no object left on it"
    coverage.hits[:4, :] = 0  # 91.7%
    assert not verify_goals(world, paper, coverage)[-1].passed
