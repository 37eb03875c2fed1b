"""The planning clearance (docs/safety.md, "The planning clearance").

A plate is put across the sweep of the arm's farthest point while joint 1 turns from -0.6 to 0.6 rad, so
that at the middle state (a sample of both checkers' 0.01 rad edge checks) that point is a chosen
distance from it: 0.05 mm inside (a graze within the 0.1 mm tolerance) or 1 mm away.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet
import pytest

from tamp_cli.errors import InputError
from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.motion.ompl_query import MotionStatus, plan_motion
from tamp_cli.world.bounds import _link_points
from tamp_cli.world.checkers import CHECKER_NAMES, make_checker
from tamp_cli.world.clearance import DEFAULT_CLEARANCE_M, pair_distance
from tamp_cli.world.recheck.validate import validate_path
from tamp_cli.world.world import World

BASE_Q = np.array([0.0, 0.602, 0.853, -1.224, -0.674, 3.742, 2.786])


def _ends() -> tuple[np.ndarray, np.ndarray]:
    q_a, q_b = BASE_Q.copy(), BASE_Q.copy()
    q_a[0], q_b[0] = -0.6, 0.6
    return q_a, q_b


def _plate(gap_m: float) -> Primitive:
    """A 2 mm plate across the sweep whose near face is ``gap_m`` from the farthest point at joint 1 = 0."""
    with World.from_spec(WorldSpec(bodies=())) as probe:
        probe.set_joints(BASE_Q)
        best: tuple[float, np.ndarray] | None = None
        for link in probe.geometric_links[1:]:
            balls = _link_points(probe, probe.robot, link)
            assert balls is not None
            state = pybullet.getLinkState(probe.robot, link, computeForwardKinematics=1, physicsClientId=probe.client)
            rot = np.array(pybullet.getMatrixFromQuaternion(state[1])).reshape(3, 3)
            points = balls[0] @ rot.T + np.asarray(state[0])
            radius = np.hypot(points[:, 0], points[:, 1]) + balls[1]
            i = int(np.argmax(radius))
            if best is None or radius[i] > best[0]:
                best = (float(radius[i]), points[i])
    assert best is not None
    reach, point = best
    phi, length = math.atan2(point[1], point[0]), 0.05
    centre = (reach + gap_m + length / 2) * np.array([math.cos(phi), math.sin(phi), 0.0]) + [0.0, 0.0, point[2]]
    quat = pybullet.getQuaternionFromEuler((0.0, 0.0, phi))
    return Primitive(name="plate", kind="box", position_m=tuple(centre), quat_xyzw=quat, size_m=(length, 2e-3, 6e-3))


def _closest_to_plate(world: World, q: np.ndarray) -> float:
    """The smallest distance [m] of any robot link from the plate at ``q``."""
    world.set_joints(q)
    plate = world.body_id("plate")
    return min(pair_distance(world.client, (world.robot, link, plate, -1), 0.05) for link in world.geometric_links)


@pytest.fixture(scope="module")
def graze_world() -> Iterator[World]:
    with World.from_spec(WorldSpec(bodies=(_plate(-5e-5),))) as w:
        yield w


@pytest.mark.parametrize("name", CHECKER_NAMES)
def test_an_edge_grazing_within_the_tolerance_is_rejected_inside_a_motion(graze_world: World, name: str) -> None:
    world = graze_world
    q_a, q_b = _ends()
    depth = _closest_to_plate(world, BASE_Q)
    assert -1e-4 < depth < 0  # the premise: a penetration the tolerance accepts
    assert _closest_to_plate(world, q_a) > DEFAULT_CLEARANCE_M and _closest_to_plate(world, q_b) > DEFAULT_CLEARANCE_M
    checker = make_checker(world, name)
    # the tolerance rule (outside a motion, or with the clearance off) accepts the edge and the middle state
    assert checker.is_valid(BASE_Q) and checker.check_motion(q_a, q_b)
    off = make_checker(world, name, clearance_m=0.0)
    with off.motion(q_a, q_b):
        assert off.check_motion(q_a, q_b)
    # the clearance rule rejects both and names the pair
    with checker.motion(q_a, q_b):
        assert not checker.is_valid(BASE_Q)
        assert not checker.check_motion(q_a, q_b)
        assert any(other == "plate" for _, other in checker.colliding_pairs(BASE_Q))
    assert checker.is_valid(BASE_Q)  # and the tolerance rule is back after the motion


@pytest.mark.parametrize("name", CHECKER_NAMES)
def test_a_start_inside_the_clearance_but_free_still_plans(name: str) -> None:
    """A start 1 mm from the plate (free, but inside the 2 mm clearance) is valid for its own query, which
    plans to the far end and keeps the pair at least its need apart, 1 mm less half the clearance."""
    with World.from_spec(WorldSpec(bodies=(_plate(1e-3),))) as world:
        _, q_b = _ends()
        gap = _closest_to_plate(world, BASE_Q)
        assert 0 < gap < DEFAULT_CLEARANCE_M
        checker = make_checker(world, name)
        with checker.motion():  # the clearance for every pair: the start is inside it
            assert not checker.is_valid(BASE_Q)
        result = plan_motion(checker, BASE_Q, q_b, planner="birrt", time_limit_s=2.0, seed=1)
        assert result.status is MotionStatus.SOLVED and result.path is not None
        assert validate_path(world, result.path).ok
        dense = [a + (b - a) * t for a, b in itertools.pairwise(result.path) for t in np.linspace(0, 1, 50)]
        need = gap - DEFAULT_CLEARANCE_M / 2  # the rule of docs/safety.md
        with checker.motion(BASE_Q, q_b):
            assert checker.is_valid(BASE_Q)
            plate = world.body_id("plate")
            needs = [checker.need_of((world.robot, link, plate, -1)) for link in world.geometric_links]
            assert min(needs) == pytest.approx(need)
        assert min(_closest_to_plate(world, q) for q in dense) > need - 1e-4


def test_both_checkers_measure_the_pairs_the_bound_model_tests() -> None:
    """The clearance rule's verdicts agree only if both checkers measure the same pairs."""
    from tamp_cli.scenario import load_scenario
    from tamp_cli.world.clearance import tested_pairs
    from tamp_cli.world.modelcache import model_for
    from tests.conftest import PAPER_SCENARIO

    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as world:
        assert set(tested_pairs(world)) == set(model_for(world).test_keys)
        world.attach("mug", at_q=world.joints())
        keys = tested_pairs(world)
        assert set(keys) == set(model_for(world).test_keys)
        assert any(k[0] == world.body_id("mug") for k in keys)


def test_endpoint_distances_are_reused_only_at_the_same_state() -> None:
    """A tool line's consecutive edges share a waypoint: its endpoint distances are measured once, and
    measured again after anything they depend on changes (obstacles, allowed contacts, fingers)."""
    from tamp_cli.scenario import load_scenario
    from tamp_cli.world.acm import gripper_touch
    from tamp_cli.world.clearance import NearPairs
    from tests.conftest import PAPER_SCENARIO

    calls = 0
    real = NearPairs.distances

    def counted(self: NearPairs, within: float) -> dict[tuple[int, int, int, int], float]:
        nonlocal calls
        calls += 1
        return real(self, within)

    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as world:
        near = NearPairs(world)
        near.distances = counted.__get__(near)  # type: ignore[method-assign]
        q = [-0.2, 0.9, 0.0, -1.6, 0.0, 2.5, 0.785]  # the hand low over the table: some pairs are near
        first = near.distances_at(q, 0.05)
        assert first and calls == 1
        assert near.distances_at(q, 0.05) is first and calls == 1
        world.set_joints(BASE_Q)
        assert near.distances_at(q, 0.05) is first and calls == 1  # the arm is not where q puts it: same answer
        world.set_joints(q)
        fresh = real(near, 0.05)
        assert first == fresh
        for change in (
            lambda: world.set_object_pose("mug", *world.object_pose("mug")),
            lambda: world.set_fingers(0.01),
        ):
            change()
            again = near.distances_at(q, 0.05)
            assert again is not first and calls > 1
            calls, first = 1, again
        with world.acm.allowing(gripper_touch("tray1", "test", "the fingers reach around it")):
            assert near.distances_at(q, 0.05) is not first and calls == 2


def test_the_clearance_is_a_scenario_setting_that_the_cli_overrides(paper_yaml: str, tmp_path: Path) -> None:
    from tamp_cli.run.options import RunOptions
    from tamp_cli.scenario import load_scenario

    path = tmp_path / "s.yaml"
    path.write_text(paper_yaml.replace("planning:\n", "planning:\n  clearance_m: 0.004\n"), encoding="utf-8")
    scenario = load_scenario(path)
    assert scenario.planning.clearance_m == 0.004
    assert RunOptions.resolve(scenario).clearance_m == 0.004
    assert RunOptions.resolve(scenario, clearance_m=0.0).clearance_m == 0.0
    path.write_text(paper_yaml.replace("planning:\n", "planning:\n  clearance_m: 0.5\n"), encoding="utf-8")
    with pytest.raises(InputError, match="clearance_m"):
        load_scenario(path)
