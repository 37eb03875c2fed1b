"""The inner bound: its volumes lie inside PyBullet's shapes, its proven depths never exceed PyBullet's, and
the batched check gives the PyBullet checker's verdicts, with proven collisions and PyBullet both used."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.world import pb
from tamp_cli.world.boundcheck import BoundChecker
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.inscribed import ROUNDING_M, held_link_inner, inner_arrays, obstacle_solids, robot_link_inner
from tamp_cli.world.proofkernels import inner_depths
from tamp_cli.world.world import World

from .conftest import tray_grasp
from .test_boundcheck import SHELF_SPEC

_PROBE_M = 1e-4


@pytest.fixture()
def shelf() -> Iterator[World]:
    with World.from_spec(SHELF_SPEC) as w:
        yield w


def _probe(world: World) -> int:
    shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=_PROBE_M, physicsClientId=world.client)
    return int(pybullet.createMultiBody(0.0, shape, basePosition=(5.0, 5.0, 5.0), physicsClientId=world.client))


def _inside(world: World, probe: int, body: int, link: int, points: np.ndarray) -> np.ndarray:
    """PyBullet's distance [m] from each point (world) to the link, a probe ball's radius subtracted back:
    at most 0 for a point inside the shape."""
    c = world.client
    out = []
    for p in points:
        pybullet.resetBasePositionAndOrientation(probe, p.tolist(), (0, 0, 0, 1), physicsClientId=c)
        pts = pybullet.getClosestPoints(body, probe, 0.05, linkIndexA=link, physicsClientId=c)
        out.append(min((x[pb.CONTACT_DISTANCE] for x in pts), default=0.05) + _PROBE_M)
    return np.array(out)


def _sphere_points(centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Points on the balls' surfaces: the 6 axis directions and the 8 diagonals."""
    dirs = np.vstack([np.eye(3), -np.eye(3), np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])])
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    return (centres[:, None, :] + radii[:, None, None] * dirs[None]).reshape(-1, 3)


def _frame(world: World, body: int, link: int) -> tuple[np.ndarray, np.ndarray]:
    if link == pb.BASE_LINK:
        pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=world.client)
    else:
        state = pybullet.getLinkState(body, link, physicsClientId=world.client)
        pos, quat = state[pb.LINK_FRAME_POSITION], state[pb.LINK_FRAME_ORIENTATION]
    return np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3), np.array(pos)


@pytest.mark.parametrize("held", [None, "tray1", "mug"])
def test_inner_volumes_lie_inside_bullet_shapes(world: World, checker: CollisionChecker, held: str | None) -> None:
    """Points on every inner ball and on every grown polytope's vertex balls of every robot link (and of the
    held object) are inside the link as PyBullet sees it; a mesh of several groups (the mug) gets none."""
    rng = np.random.default_rng(3)
    if held is not None:
        q = tray_grasp(world, checker, held) if held == "tray1" else world.joints()
        world.attach(held, at_q=q)
    world.set_joints(rng.uniform(world.lower, world.upper))
    probe = _probe(world)
    parts = [(world.robot, link, robot_link_inner(world, link)) for link in world.geometric_links]
    if held is not None:
        att = world.attached
        assert att is not None
        parts += [(att.body, pb.BASE_LINK, held_link_inner(world, pb.BASE_LINK))]
    n_checked = 0
    for body, link, inner in parts:
        if body == world.robot:
            r, t = _frame(world, body, link)
        else:
            r, t = _frame(world, world.robot, world.hand_link)
        points = [_sphere_points(inner.balls[:, :3] @ r.T + t, inner.balls[:, 3])]
        for verts, _, grow in inner.polytopes:
            points.append(_sphere_points(verts @ r.T + t, np.full(len(verts), grow)))
        pts = np.vstack(points)
        if not len(pts):
            continue
        n_checked += len(pts)
        d = _inside(world, probe, body, link, pts)
        assert d.max() <= 1e-5, (world.name_of(body, link), float(d.max()))
    assert n_checked > 2000
    if held == "mug":
        assert not len(parts[-1][2].balls) and not parts[-1][2].polytopes


def test_obstacle_solids_lie_inside_bullet_shapes(shelf: World) -> None:
    """Points on the rounded solids (boxes, a tilted box, a cylinder) are inside the obstacles as PyBullet
    sees them, corners and rims included."""
    w = shelf
    if True:
        probe = _probe(w)
        rng = np.random.default_rng(4)
        n_solids = 0
        for body in w.environment_bodies():
            for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=w.client)):
                for kind, f in obstacle_solids(w, body, link):
                    n_solids += 1
                    r, t, core, grow = f[:9].reshape(3, 3), f[9:12], f[12:15], f[15]
                    u = rng.normal(size=(40, 3))
                    u /= np.linalg.norm(u, axis=1, keepdims=True)
                    if kind == 0:  # box: corners of the core, then outward by the rounding
                        local = np.sign(rng.normal(size=(40, 3))) * core + grow * u
                    elif kind == 1:  # cylinder: rim of the core
                        a = rng.uniform(0, 2 * np.pi, 40)
                        rim = np.column_stack([core[0] * np.cos(a), core[0] * np.sin(a), np.sign(u[:, 2]) * core[1]])
                        local = rim + grow * u
                    else:
                        local = grow * u
                    d = _inside(w, probe, body, link, local @ r.T + t)
                    assert d.max() <= 1e-5, (w.name_of(body, link), kind, float(d.max()))
        assert n_solids >= 6


def test_bullet_rounds_primitives_by_at_most_the_assumed_radius(shelf: World) -> None:
    """A probe just off a box corner (along the diagonal) measures Bullet's rounding: the distance exceeds the
    corner distance by (sqrt 3 - 1) x the margin; it must not exceed what :data:`ROUNDING_M` assumes."""
    c = shelf.client
    box = pybullet.createCollisionShapeArray([pybullet.GEOM_BOX], halfExtents=[[0.1, 0.1, 0.1]], physicsClientId=c)
    body = pybullet.createMultiBody(0.0, box, basePosition=(3.0, 0.0, 0.0), physicsClientId=c)
    probe = _probe(shelf)
    corner = np.array([3.1, 0.1, 0.1])
    pybullet.resetBasePositionAndOrientation(probe, (corner + 0.001).tolist(), (0, 0, 0, 1), physicsClientId=c)
    d = min(p[pb.CONTACT_DISTANCE] for p in pybullet.getClosestPoints(body, probe, 0.05, physicsClientId=c))
    margin = (d + _PROBE_M - np.sqrt(3) * 0.001) / (np.sqrt(3) - 1)
    assert 0.0 <= margin <= ROUNDING_M / 2 + 1e-6


def _held_world(world: World, checker: CollisionChecker) -> World:
    world.attach("tray1", at_q=tray_grasp(world, checker))
    return world


@pytest.mark.parametrize("scene", ["table+tray1", "shelf"])
def test_proven_depths_never_exceed_bullets(world: World, checker: CollisionChecker, shelf: World, scene: str) -> None:
    """On random states, every test's proven penetration depth is at most PyBullet's depth of that pair (to
    0.01 mm, its EPA's error), and the proofs reach deep penetrations (self-collision and the held object)."""
    w = _held_world(world, checker) if scene == "table+tray1" else shelf
    bound = BoundChecker(w)
    model = bound.model()
    inner = tuple(inner_arrays(w, model.part_keys, model.unit_keys))
    rng = np.random.default_rng(5)
    out = np.zeros(model.n_tests)
    proven_kinds: set[int] = set()
    worst = -1.0
    for q in rng.uniform(w.lower, w.upper, (150, 7)):
        inner_depths(np.ascontiguousarray(q), model.args, model.scratch, inner, out)
        w.set_joints(q)
        for t in np.flatnonzero(out > 0.0).tolist():
            a_body, a_link, b_body, b_link = model.test_keys[t]
            pts = pybullet.getClosestPoints(
                a_body, b_body, 1e-5, linkIndexA=a_link, linkIndexB=b_link, physicsClientId=w.client
            )
            depth = -min((p[pb.CONTACT_DISTANCE] for p in pts), default=1.0)
            worst = max(worst, out[t] - depth)
            if out[t] > 0.005:
                proven_kinds.add(int(model.args[12][t, 0]))
    assert worst <= 1e-5, worst
    assert proven_kinds == {0, 1}  # obstacle pairs and self / held-object pairs were proven


@pytest.mark.parametrize("scene", ["table+tray1", "shelf"])
def test_batched_verdicts_are_the_pybullet_checkers(
    world: World, checker: CollisionChecker, shelf: World, scene: str
) -> None:
    """``valid_many`` and ``is_valid`` give the PyBullet checker's verdict on every state; states proven
    colliding are colliding for PyBullet, and the states the bounds leave undecided go to PyBullet."""
    w = _held_world(world, checker) if scene == "table+tray1" else shelf
    reference, bound = CollisionChecker(w), BoundChecker(w)
    rng = np.random.default_rng(6)
    states = rng.uniform(w.lower, w.upper, (400, 7))
    states[:5] = w.upper + 0.1  # outside the joint bounds
    expected = np.array([reference.is_valid(q) for q in states])
    assert (bound.valid_many(states) == expected).all()
    assert bound.n_proven_collisions > 50 and bound.n_pybullet_states > 0
    for q, verdict in zip(states, expected, strict=True):
        proven, asked = bound.n_proven_collisions, bound.n_pybullet_states
        assert bound.is_valid(q) == verdict
        if bound.n_proven_collisions > proven:
            assert not verdict
        if bound.n_pybullet_states > asked:
            assert bound.n_proven_collisions == proven  # PyBullet decides only what the proofs do not


def test_without_proofs_pybullet_decides(shelf: World) -> None:
    """``prove=False`` asks PyBullet about every state the bounds do not clear, with the same verdicts."""
    states = np.random.default_rng(9).uniform(shelf.lower, shelf.upper, (200, 7))
    with_proofs, without = BoundChecker(shelf), BoundChecker(shelf, prove=False)
    assert (with_proofs.valid_many(states) == without.valid_many(states)).all()
    assert without.n_proven_collisions == 0
    assert without.n_pybullet_states > with_proofs.n_pybullet_states


def test_batched_verdicts_inside_a_motion_follow_the_clearance_rule(shelf: World) -> None:
    """Inside a motion (the planning clearance), ``valid_many`` still gives the PyBullet checker's verdicts:
    states the clearance rejects and the tolerance accepts are invalid in both."""
    reference, bound = CollisionChecker(shelf), BoundChecker(shelf)
    states = np.random.default_rng(10).uniform(shelf.lower, shelf.upper, (300, 7))
    outside = bound.valid_many(states)
    with reference.motion(), bound.motion():
        expected = np.array([reference.is_valid(q) for q in states])
        inside = bound.valid_many(states)
    assert (inside == expected).all()
    assert (outside & ~inside).any()  # some states are valid only without the clearance
