"""Edge certificates: a path that passes every sampled check but penetrates between samples cannot be executed.

The case is built like the θ-cut shortcut found on MotionBenchMaker: one long edge (here 1.2 rad of
joint 1) whose samples, every 0.01 rad for the planners and every 0.005 rad for the re-check, are all
free, while a fingertip clips a thin plate between two samples by about 0.4 mm.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.motion.context import RECHECK_RETRIES, MotionContext, MotionSettings
from tamp_cli.motion.ompl_query import MotionStatus
from tamp_cli.scenario import load_scenario
from tamp_cli.world import pb
from tamp_cli.world.bounds import _link_points
from tamp_cli.world.collision import DEFAULT_TOLERANCE_M, CollisionChecker
from tamp_cli.world.recheck.certify import certify_path
from tamp_cli.world.recheck.queries import first_collision
from tamp_cli.world.recheck.validate import validate_path
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO

#: The arm's pose; joint 1 sweeps from -0.6 to 0.6 rad.
BASE_Q = np.array([0.0, 0.602, 0.853, -1.224, -0.674, 3.742, 2.786])
CLIP_M = 4e-4  # how far the plate reaches into the fingertip's sweep


def _edge() -> tuple[np.ndarray, np.ndarray, float]:
    q_a, q_b = BASE_Q.copy(), BASE_Q.copy()
    q_a[0], q_b[0] = -0.6, 0.6
    n = math.ceil(1.2 / 0.005)
    return q_a, q_b, (n // 2 + 0.5) / n  # the middle between two of the re-check's samples


def _plate() -> Primitive:
    """A 0.5 mm plate, across the sweep, that reaches CLIP_M into the path of the farthest point of the arm."""
    q_a, q_b, t = _edge()
    with World.from_spec(WorldSpec(bodies=())) as probe:
        probe.set_joints(q_a + (q_b - q_a) * t)
        best: tuple[float, np.ndarray] | None = None
        for link in probe.geometric_links[1:]:
            balls = _link_points(probe, probe.robot, link)
            assert balls is not None
            state = pybullet.getLinkState(probe.robot, link, computeForwardKinematics=1, physicsClientId=probe.client)
            rot = np.array(pybullet.getMatrixFromQuaternion(state[1])).reshape(3, 3)
            points = balls[0] @ rot.T + np.asarray(state[0])
            radius = np.hypot(points[:, 0], points[:, 1]) + balls[1]  # distance from joint 1's axis
            i = int(np.argmax(radius))
            if best is None or radius[i] > best[0]:
                best = (float(radius[i]), points[i])
    assert best is not None
    reach, point = best
    phi, length = math.atan2(point[1], point[0]), 0.05
    centre = (reach - CLIP_M + length / 2) * np.array([math.cos(phi), math.sin(phi), 0.0]) + [0.0, 0.0, point[2]]
    quat = pybullet.getQuaternionFromEuler((0.0, 0.0, phi))
    return Primitive(name="plate", kind="box", position_m=tuple(centre), quat_xyzw=quat, size_m=(length, 5e-4, 4e-3))


@pytest.fixture(scope="module")
def plate() -> Primitive:
    return _plate()


@pytest.fixture()
def world(plate: Primitive) -> Iterator[World]:
    with World.from_spec(WorldSpec(bodies=(plate,))) as w:
        yield w


def test_a_shortcut_that_passes_every_sampled_check_is_caught(world: World) -> None:
    q_a, q_b, t_mid = _edge()
    path = np.stack([q_a, q_b])
    # the premise: both sampled checks pass, yet the fingertip penetrates between two samples
    assert CollisionChecker(world).check_motion(q_a, q_b)
    assert validate_path(world, path).ok
    n = math.ceil(1.2 / 0.005)
    between = [q_a + (q_b - q_a) * t for t in np.linspace(t_mid - 0.5 / n, t_mid + 0.5 / n, 41)]
    deepest = min((hit[1] for q in between if (hit := first_collision(world, q)) is not None), default=0.0)
    assert deepest < -2.5e-4
    # the certificate bisects and finds it
    certificate = certify_path(world, path)
    assert not certificate.ok and certificate.failure is not None
    assert certificate.failure.pair is not None and certificate.failure.pair[1] == "plate"
    assert certificate.failure.distance_m is not None and certificate.failure.distance_m < -1e-4
    assert "between the re-check's samples" in certificate.failure.reason
    # and so the path cannot reach execution: the run executes only paths the verifier passed
    ctx = MotionContext(world, CollisionChecker(world), MotionSettings(planner="birrt", time_limit_s=1.0))
    ok, why = ctx.recheck(path)
    assert not ok and "plate" in why
    assert ctx.verifier.verdict_of(path) is None


def test_a_rejected_path_is_planned_again_with_another_seed_a_bounded_number_of_times(world: World) -> None:
    """The straight edge is what every planner's simplified path becomes here; each try is recorded. The
    planning clearance is off: with it, the planner keeps 2 mm from the plate and the path passes (see
    tests/safety/test_clearance.py)."""
    q_a, q_b, _ = _edge()
    checker = CollisionChecker(world, clearance_m=0.0)
    ctx = MotionContext(world, checker, MotionSettings(planner="birrt", time_limit_s=1.0))
    result = ctx.free(0, "transfer", q_a, q_b)
    assert result.status is MotionStatus.FAILED_CHECK and result.path is None
    assert [r.status for r in ctx.records] == [MotionStatus.FAILED_CHECK.value] * (1 + RECHECK_RETRIES)
    assert all("panda_leftfinger vs plate" in r.message for r in ctx.records)


def test_a_free_path_is_certified_without_new_samples(world: World) -> None:
    q_a, _, _ = _edge()
    q_c = q_a.copy()
    q_c[0] = -0.3  # stops well before the plate
    certificate = certify_path(world, np.stack([q_a, q_c, q_a]))
    assert certificate.ok and certificate.certified and len(certificate.edges) == 2
    assert certificate.summary() == "2 of 2 edges certified"


#: Fingertips 0.09 mm into the table top (touching within the tolerance), and 1 cm further along x.
GRAZE_A = np.array([0.37893584, 1.47303969, 0.00559281, -0.46700086, -0.00597041, 1.94180562, -0.40376167])
GRAZE_B = np.array([0.37462753, 1.47313727, 0.00474797, -0.46700122, -0.0050705, 1.9436682, -0.4084772])


def test_a_contact_within_the_tolerance_is_checked_densely() -> None:
    """Where the fingers graze the table within the tolerance, no interval can be certified: it is bisected
    until no point moves more than the tolerance between samples, and then penetrates at most 1.5 times it."""
    with World.from_scenario(load_scenario(PAPER_SCENARIO)) as world:
        path = np.stack([GRAZE_A, GRAZE_B])
        assert validate_path(world, path).ok
        depths = [d for q in path if (d := _finger_table_distance(world, q)) < 0]
        assert len(depths) == 2 and min(depths) > -DEFAULT_TOLERANCE_M
        certificate = certify_path(world, path)
        assert certificate.ok and not certificate.certified and certificate.n_dense == 1
        edge = certificate.edges[0]
        assert edge.dense > 0 and edge.added_samples > 0
        assert "densely checked" in certificate.summary()
        along = [_finger_table_distance(world, GRAZE_A + (GRAZE_B - GRAZE_A) * t) for t in np.linspace(0, 1, 201)]
        assert min(along) > -1.5 * DEFAULT_TOLERANCE_M


def _finger_table_distance(world: World, q: np.ndarray) -> float:
    world.set_joints(q)
    table = world.body_id("table1")
    points = [
        p[pb.CONTACT_DISTANCE]
        for link in world.gripper_links
        for p in pybullet.getClosestPoints(world.robot, table, 0.01, linkIndexA=link, physicsClientId=world.client)
    ]
    return float(min(points, default=0.01))


def test_the_certificate_reuses_the_recheck_bounds_and_is_the_same(
    world: World, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Certifying from the re-check's prefilter bounds (no second pass over the samples) gives the certificate
    computed from scratch, for a passing path of three edges and for the shortcut that clips the plate."""
    from tamp_cli.world.recheck import certify
    from tamp_cli.world.recheck.validate import validate_path_with_bounds

    q_a, q_b, _ = _edge()
    q_c, q_d = q_a.copy(), q_a.copy()
    q_c[0], q_d[0], q_d[3] = -0.3, -0.45, -1.0
    computed = certify._grid_bounds
    for path in (np.stack([q_a, q_c, q_d, q_a]), np.stack([q_a, q_b])):
        check, samples = validate_path_with_bounds(world, path)
        assert check.ok and samples is not None and len(samples.edges) == len(path) - 1
        fresh = certify_path(world, path)
        monkeypatch.setattr(certify, "_grid_bounds", lambda *_: pytest.fail("the samples were bounded again"))
        reused = certify_path(world, path, samples=samples)
        monkeypatch.setattr(certify, "_grid_bounds", computed)
        assert reused.ok == fresh.ok and reused.summary() == fresh.summary()
        assert reused.edges == fresh.edges
        assert (reused.failure is None) == (fresh.failure is None)
        if fresh.failure is not None and reused.failure is not None:
            assert reused.failure.reason == fresh.failure.reason
            np.testing.assert_array_equal(reused.failure.q, fresh.failure.q)
