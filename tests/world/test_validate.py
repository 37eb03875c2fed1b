"""The independent path re-check: rejects a path through an obstacle, accepts a free one."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.world import robot
from tamp_cli.world.acm import Allowance, Scope, gripper_touch
from tamp_cli.world.bounds import PREFILTER_MARGIN_M, Capsule, body_boxes, held_capsule, link_capsules, rotation
from tamp_cli.world.collision import DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M, CollisionChecker
from tamp_cli.world.kinematics import Kinematics
from tamp_cli.world.recheck.prefilter import Prefilter, segment_distance
from tamp_cli.world.recheck.queries import _relevant_queries, _split, first_collision
from tamp_cli.world.recheck.validate import PathCheck, _batches, validate_path
from tamp_cli.world.world import World

from .conftest import ABOVE_TABLE_Q, INTO_TABLE_Q, SELF_COLLISION_Q, tray_grasp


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
    with world.acm.allowing(gripper_touch("sponge", "pick(sponge)/grasp", "the fingers close on it")):
        assert first_collision(world, home) is None
        assert validate_path(world, home[None]).ok
        assert checker.is_valid(home)
    world.attach("sponge")  # held: the gripper links may touch it, the rest of the arm may not
    assert validate_path(world, home[None]).ok and checker.is_valid(home)
    result = validate_path(world, np.stack([home, INTO_TABLE_Q]))
    assert not result.ok and result.pair is not None and "table1" in result.pair


# ------------------------------------------------------------------------------- the prefilter
def _same(a: PathCheck, b: PathCheck) -> bool:
    """Identical verdicts: state count, failing edge, state (bit for bit), pair, distance and reason."""
    same_q = (a.q is None) == (b.q is None) and (a.q is None or b.q is None or np.array_equal(a.q, b.q))
    return same_q and (a.ok, a.n_states, a.edge_index, a.pair, a.distance_m, a.reason) == (
        b.ok,
        b.n_states,
        b.edge_index,
        b.pair,
        b.distance_m,
        b.reason,
    )


def _random_paths(world: World, rng: np.random.Generator, n: int, start: np.ndarray | None = None) -> list[np.ndarray]:
    """Paths of 2-4 waypoints with steps of about 0.3 rad per joint (from ``start`` when given)."""
    paths = []
    for _ in range(n):
        q = start.copy() if start is not None else rng.uniform(world.lower, world.upper)
        path = [q]
        for _ in range(int(rng.integers(1, 4))):
            path.append(np.clip(path[-1] + rng.normal(0.0, 0.3, 7), world.lower, world.upper))
        paths.append(np.array(path))
    return paths


def _compare(world: World, paths: list[np.ndarray]) -> int:
    """Assert both modes agree on every path (and leave the world alike); return the states checked."""
    n = 0
    for path in paths:
        fast = validate_path(world, path)
        q_fast = world.joints()
        slow = validate_path(world, path, prefilter=False)
        assert _same(fast, slow), (path, fast, slow)
        assert np.array_equal(q_fast, world.joints())
        n += slow.n_states
    return n


@pytest.mark.parametrize("setting", ["nothing held", "tray held", "allowed"])
def test_prefilter_gives_the_reference_verdicts(world: World, checker: CollisionChecker, setting: str) -> None:
    rng = np.random.default_rng(11)
    start = None
    entries: tuple[Allowance, ...] = ()
    if setting == "tray held":
        start = tray_grasp(world, checker)
        world.attach("tray1", at_q=start)
    elif setting == "allowed":
        everything = frozenset(world.link_index)
        entries = (
            gripper_touch("table1", "test", "the gripper may touch the table"),
            Allowance("sponge", everything, None, Scope.SEGMENT, "test", "every link may touch the sponge"),
        )
    with world.acm.allowing(*entries):
        paths = _random_paths(world, rng, 12) + _random_paths(world, rng, 12, start)
        paths += [np.stack([world.joints(), INTO_TABLE_Q]), np.stack([ABOVE_TABLE_Q, SELF_COLLISION_Q])]
        n_states = _compare(world, paths)
    assert n_states > 1500, n_states


def test_skipped_queries_are_farther_apart_than_the_margin(world: World, checker: CollisionChecker) -> None:
    """State by state: every query the prefilter skips finds nothing within the margin."""
    grasp = tray_grasp(world, checker)
    world.attach("tray1", at_q=grasp)
    rng = np.random.default_rng(5)
    states = np.concatenate(
        [rng.uniform(world.lower, world.upper, (300, 7))]
        + [qs for p in _random_paths(world, rng, 4, grasp) for qs, _ in _batches(p, 0.005)]
    )
    subs = _split(world, _relevant_queries(world, DEFAULT_TOLERANCE_M, DEFAULT_BASE_TOLERANCE_M))
    plan = Prefilter(world, [q.key for _, q in subs], frozenset())
    assert plan.calibrate(states[0])
    needed = plan.needed(states)
    held = world.body_id("tray1")
    exact = [q.body_a == world.robot and q.link_a == -1 and q.body_b != held for _, q in subs]
    skipped = 0
    for k, q in enumerate(states):
        world.set_joints(q)
        for j in np.flatnonzero(~needed[k]):
            query = subs[j][1]
            if exact[j]:
                continue
            skipped += 1
            assert not pybullet.getClosestPoints(
                query.body_a, query.body_b, PREFILTER_MARGIN_M - 1e-4, physicsClientId=world.client, **query.kwargs
            ), (q, query.key)
    assert skipped > 0.8 * needed.size


def _probe(world: World) -> int:
    shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=1e-3, physicsClientId=world.client)
    return int(pybullet.createMultiBody(0.0, shape, basePosition=(5.0, 5.0, 5.0), physicsClientId=world.client))


def _directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5**0.5) * k
    return np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], axis=1)


@pytest.mark.parametrize("held", ["mug", "tray1"])
def test_bounding_volumes_contain_bullet_geometry(world: World, held: str) -> None:
    """Bullet's distance from a far probe to every link, the held object and every obstacle is at least
    the probe's distance from the bounding volume: the volume contains the shape, margins included."""
    world.attach(held, at_q=world.joints())  # a mesh or a compound of boxes, held wherever it is
    probe, c = _probe(world), world.client
    rng = np.random.default_rng(2)
    for q in rng.uniform(world.lower, world.upper, (3, 7)):
        world.set_joints(q)
        volumes: list[tuple[int, int | None, int, Capsule | None]] = [
            (world.robot, link, link, cap) for link, cap in link_capsules(world).items()
        ]
        volumes.append((world.body_id(held), None, world.hand_link, held_capsule(world)))
        for body, link, frame, cap in volumes:
            assert cap is not None
            if frame == -1:
                pos, quat = pybullet.getBasePositionAndOrientation(world.robot, physicsClientId=c)
            else:
                pos, quat = world.link_pose(frame)
            a, b = (np.array(pybullet.multiplyTransforms(pos, quat, tuple(p), (0, 0, 0, 1))[0]) for p in (cap.a, cap.b))
            for u in _directions(60):
                centre = (a + b) / 2 + 0.6 * u
                pybullet.resetBasePositionAndOrientation(probe, centre, (0, 0, 0, 1), physicsClientId=c)
                kwargs = {} if link is None else {"linkIndexB": link}
                points = pybullet.getClosestPoints(probe, body, 2.0, physicsClientId=c, **kwargs)
                d = min(p[8] for p in points)
                t = np.clip(np.dot(centre - a, b - a) / max(np.dot(b - a, b - a), 1e-30), 0.0, 1.0)
                assert d >= np.linalg.norm(centre - a - t * (b - a)) - cap.radius - 1e-3 - 1e-6
    for name in world.body_names:
        if name == held:
            continue
        boxes = body_boxes(world, world.body_id(name))
        for centre_box, half in zip(boxes.centre, boxes.half, strict=True):
            for u in _directions(40):
                centre = centre_box + (np.linalg.norm(half) + 0.3) * u
                pybullet.resetBasePositionAndOrientation(probe, centre, (0, 0, 0, 1), physicsClientId=c)
                d = min(p[8] for p in pybullet.getClosestPoints(probe, world.body_id(name), 50.0, physicsClientId=c))
                # Every part of the body lies in one of its boxes: the probe is at least this far from them.
                bound = min(
                    np.linalg.norm(np.maximum(np.abs(r.T @ (centre - cb)) - h, 0.0))
                    for cb, r, h in zip(boxes.centre, boxes.rotation, boxes.half, strict=True)
                )
                assert bound == 0.0 or d >= bound - 1e-3 - 1e-6, (name, d, bound)  # 0: inside another part


def test_kinematics_reproduce_pybullet(world: World) -> None:
    kin = Kinematics(world, range(1, 12))
    assert kin.calibrate(np.array(robot.HOME_Q))
    rng = np.random.default_rng(3)
    qs = rng.uniform(world.lower, world.upper, (100, 7))
    rot, org = kin.frames(qs)
    for k, q in enumerate(qs):
        world.set_joints(q)
        for link in range(11):
            pos, quat = world.link_pose(link)
            # PyBullet reports frames to float32 precision (about 6e-8 m here).
            assert np.abs(org[k, link + 1] - pos).max() < 1e-6
            assert np.abs(rot[k, link + 1] - rotation(quat)).max() < 1e-6


def test_segment_distance_is_the_true_distance() -> None:
    rng = np.random.default_rng(4)
    a1, b1, a2 = rng.normal(size=(3, 3, 400))
    b2 = rng.normal(size=(3, 400))
    b2[:, :100] = a2[:, :100] + 0.7 * (b1 - a1)[:, :100]  # parallel pairs
    b1[:, 100:150] = a1[:, 100:150]  # degenerate (points)
    d = segment_distance(a1, b1, a2, b2)
    t = np.linspace(0.0, 1.0, 4001)
    for k in range(400):
        p = a1[:, k, None] + t * (b1 - a1)[:, k, None]  # fine samples of the first segment
        e = b2[:, k] - a2[:, k]
        s = np.clip((p - a2[:, k, None]).T @ e / max(e @ e, 1e-30), 0.0, 1.0)
        sampled = np.linalg.norm(p - a2[:, k, None] - s * e[:, None], axis=0).min()
        assert sampled - 1e-3 <= d[k] <= sampled + 1e-12


def test_pair_tables_bound_the_distance(world: World) -> None:
    subs = _split(world, _relevant_queries(world, DEFAULT_TOLERANCE_M, DEFAULT_BASE_TOLERANCE_M))
    plan = Prefilter(world, [q.key for _, q in subs], frozenset())
    assert plan.calibrate(np.array(robot.HOME_Q))
    assert {(world.link_names[t.link_a], world.link_names[t.link_b]) for _, t in plan.tables} == {
        ("panda_link5", "panda_link7"),
        ("panda_link5", "panda_hand"),
    }
    qs = np.random.default_rng(6).uniform(world.lower, world.upper, (300, 7))
    for _, table in plan.tables:
        bounds = table.bound(qs)
        for q, bound in zip(qs, bounds, strict=True):
            world.set_joints(q)
            points = pybullet.getClosestPoints(
                world.robot, world.robot, 1.0, table.link_a, table.link_b, physicsClientId=world.client
            )
            assert bound <= min(p[8] for p in points) + 1e-6


def test_held_object_tables_bound_the_distance(world: World, checker: CollisionChecker) -> None:
    """With a tray held, the links one or two joints from the hand get tables against it (their capsules
    overlap the tray's; the geometry is 15 cm apart), and the tables' bounds are below PyBullet's distance."""
    world.attach("tray1", at_q=tray_grasp(world, checker))
    subs = _split(world, _relevant_queries(world, DEFAULT_TOLERANCE_M, DEFAULT_BASE_TOLERANCE_M))
    plan = Prefilter(world, [q.key for _, q in subs], frozenset())
    assert plan.calibrate(np.array(robot.HOME_Q))
    held = [t for _, t in plan.tables if t.link_b is None]
    assert {world.link_names[t.link_a] for t in held} == {"panda_link5", "panda_link6"}
    qs = np.random.default_rng(8).uniform(world.lower, world.upper, (300, 7))
    tray = world.body_id("tray1")
    skipped = 0
    for table in held:
        bounds = table.bound(qs)
        for q, bound in zip(qs, bounds, strict=True):
            world.set_joints(q)
            points = pybullet.getClosestPoints(world.robot, tray, 1.0, table.link_a, physicsClientId=world.client)
            assert bound <= min(p[8] for p in points) + 1e-6, (world.link_names[table.link_a], q)
            skipped += bound > PREFILTER_MARGIN_M
    assert skipped > 500  # link 6 is always skipped now, link 5 mostly
    needed = plan.needed(qs)
    link6 = next(j for j, (_, q) in enumerate(subs) if q.key == (world.robot, 5, tray, None))
    assert not needed[:, link6].any()


def test_certificate_with_the_prefilter_is_the_one_measuring_everything(
    world: World, checker: CollisionChecker, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Tray held, paths pulled towards a colliding chord up to the accept/reject border (grazes): the
    certificate from the prefilter's bounds (held tables and boxes included) is the one computed with no
    bound at all (every query measured with getClosestPoints at every sample)."""
    from tamp_cli.world.recheck.certify import certify_path

    world.attach("tray1", at_q=tray_grasp(world, checker))
    rng = np.random.default_rng(21)
    paths = []
    for walk in _random_paths(world, rng, 16, world.joints()):
        chord = walk[0] + np.linspace(0.0, 1.0, len(walk))[:, None] * (walk[-1] - walk[0])
        lo, hi = 0.0, 1.0
        for _ in range(6):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if validate_path(world, walk + mid * (chord - walk)).ok else (lo, mid)
        paths += [walk, walk + lo * (chord - walk)]
    passed = [p for p in paths if validate_path(world, p).ok]
    assert len(passed) >= 8
    fast = [certify_path(world, p) for p in passed]
    monkeypatch.setattr(Prefilter, "lower_bounds", lambda self, qs: np.full((len(qs), self.n_queries), -np.inf))
    for path, cert in zip(passed, fast, strict=True):
        slow = certify_path(world, path)
        assert (cert.ok, cert.summary(), cert.edges) == (slow.ok, slow.summary(), slow.edges)
        assert (cert.failure is None) == (slow.failure is None)
        if cert.failure is not None and slow.failure is not None:
            assert cert.failure.reason == slow.failure.reason


def test_prefilter_notices_moved_obstacles(pillar_world: World) -> None:
    path = _swing(-1.0, -0.4)
    assert validate_path(pillar_world, path).ok
    pillar_world.set_object_pose("pillar", (0.38, -0.32, 0.5), (0.0, 0.0, 0.0, 1.0))  # into the swing
    blocked = validate_path(pillar_world, path)
    assert not blocked.ok and _same(blocked, validate_path(pillar_world, path, prefilter=False))
    body = pillar_world.body_id("pillar")  # moved back behind the world's back (no env_version change)
    pybullet.resetBasePositionAndOrientation(body, (0.5, 0.0, 0.5), (0, 0, 0, 1), physicsClientId=pillar_world.client)
    assert validate_path(pillar_world, path).ok
    pybullet.resetBasePositionAndOrientation(
        body, (0.38, -0.32, 0.5), (0, 0, 0, 1), physicsClientId=pillar_world.client
    )
    assert _same(validate_path(pillar_world, path), blocked)


def test_a_base_collision_is_reported_alike() -> None:
    crate = Primitive(name="crate", kind="box", position_m=(0.0, 0.0, 0.05), size_m=(0.1, 0.1, 0.1))
    with World.from_spec(WorldSpec(bodies=(crate,))) as w:
        path = _swing(-1.0, 1.0)
        fast, slow = validate_path(w, path), validate_path(w, path, prefilter=False)
        assert not fast.ok and fast.edge_index == -1 and _same(fast, slow)
