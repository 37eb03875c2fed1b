"""Seed retry: a path the independent check rejects is planned again with another seed, not lost.

A real case: the planners' checker at a coarse edge resolution (0.5 rad) accepts edges whose states between
its samples clip the table or the robot itself; the re-check (every 0.005 rad) and the certificate reject
them. A new seed gives another path, and some of those pass.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from tamp_cli.motion.context import RECHECK_RETRIES, MotionContext, MotionSettings
from tamp_cli.motion.ompl_query import MotionStatus
from tamp_cli.scenario import load_scenario
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.recheck.certify import certify_path
from tamp_cli.world.recheck.validate import validate_path
from tamp_cli.world.robot import HOME_Q
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO

#: A valid goal on the paper scene that no straight edge from home reaches (drawn with seed 0).
GOAL_Q = np.array([-1.200914, -0.349934, 2.726066, -2.857431, 1.630051, 1.774852, -2.144735])
COARSE_RESOLUTION_RAD = 0.5


@pytest.fixture(scope="module")
def world() -> Iterator[World]:
    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as w:
        yield w


def test_a_rejected_path_leads_to_a_new_seed_that_can_succeed(world: World) -> None:
    home = np.array(HOME_Q)
    fine = CollisionChecker(world)
    assert fine.is_valid(GOAL_Q) and not fine.check_motion(home, GOAL_Q)  # the premise: a detour is needed
    rescued = 0
    for seed in range(8):
        coarse = CollisionChecker(world, resolution=COARSE_RESOLUTION_RAD)
        ctx = MotionContext(world, coarse, MotionSettings(planner="birrt", time_limit_s=2.0, seed=seed))
        result = ctx.free(0, "transfer", home, GOAL_Q)
        records = ctx.records
        assert 1 <= len(records) <= 1 + RECHECK_RETRIES
        assert [r.attempt for r in records] == list(range(len(records)))
        assert len({r.seed for r in records}) == len(records)  # every try has its own seed
        assert all(r.status == MotionStatus.FAILED_CHECK.value for r in records[:-1])
        if records[0].status == MotionStatus.FAILED_CHECK.value and result.status is MotionStatus.SOLVED:
            rescued += 1
            assert records[-1].label == "transfer (again)"
            assert result.path is not None
            assert validate_path(world, result.path).ok and certify_path(world, result.path).ok
            assert ctx.verifier.verdict_of(result.path) is not None  # the step may execute it
    assert rescued >= 1
