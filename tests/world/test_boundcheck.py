"""The bound-first checker: its volumes contain PyBullet's geometry, its bounds never exceed PyBullet's
distances, and its verdicts are the PyBullet checker's on random states and edges."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pybullet
import pytest

from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.world import pb
from tamp_cli.world.acm import gripper_touch, held_touch
from tamp_cli.world.boundcheck import BoundChecker
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.covers import held_balls, link_balls
from tamp_cli.world.modelcache import model_for
from tamp_cli.world.statekernels import pair_bounds
from tamp_cli.world.world import World

from .conftest import tray_grasp

#: A shelf, a box and a can in front of the robot, fingers open as in MotionBenchMaker's problems.
SHELF_SPEC = WorldSpec(
    bodies=(
        Primitive(name="shelf_top", kind="box", position_m=(0.6, 0.0, 0.8), size_m=(0.4, 0.8, 0.02)),
        Primitive(name="shelf_mid", kind="box", position_m=(0.6, 0.0, 0.45), size_m=(0.4, 0.8, 0.02)),
        Primitive(
            name="shelf_side", kind="box", position_m=(0.6, 0.41, 0.4), size_m=(0.4, 0.02, 0.8),
            quat_xyzw=(0.0, 0.0, 0.0998, 0.995),
        ),
        Primitive(name="can", kind="cylinder", position_m=(0.55, -0.15, 0.52), radius_m=0.033, height_m=0.12),
        Primitive(name="block", kind="box", position_m=(0.45, 0.2, 0.2), size_m=(0.1, 0.1, 0.4)),
    ),
    finger_opening_m=0.065,
    joint4_upper_rad=0.0873,
)  # fmt: skip


@pytest.fixture()
def shelf() -> Iterator[World]:
    with World.from_spec(SHELF_SPEC) as w:
        yield w


def _probe(world: World) -> int:
    shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=1e-4, physicsClientId=world.client)
    return int(pybullet.createMultiBody(0.0, shape, basePosition=(5.0, 5.0, 5.0), physicsClientId=world.client))


def _inside_balls(points: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(points[:, None, :] - centres[None, :, :], axis=2) - radii[None, :]
    return d.min(axis=1)


@pytest.mark.parametrize("held", [None, "tray1", "mug"])
def test_covering_balls_contain_bullet_geometry(world: World, held: str | None) -> None:
    """Bullet's closest points on every link (and the held object), seen from probes all around it, lie
    inside the union of its covering balls."""
    if held is not None:
        world.attach(held, at_q=world.joints())
    probe, c = _probe(world), world.client
    rng = np.random.default_rng(5)
    targets = [(world.robot, link, link, link_balls(world, link, 0.1)) for link in world.geometric_links]
    if held is not None:
        body = world.body_id(held)
        targets += [(body, link, world.hand_link, balls) for link, balls in held_balls(world, 0.1)]
    for body, link, frame, balls in targets:
        assert balls is not None
        if frame == pb.BASE_LINK:
            pos, quat = pybullet.getBasePositionAndOrientation(world.robot, physicsClientId=c)
        else:
            pos, quat = world.link_pose(frame)
        r = np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
        centres = balls.centre @ r.T + np.asarray(pos)
        surface = []
        for _ in range(150):
            u = rng.normal(size=3)
            x = centres.mean(axis=0) + rng.uniform(0.0, 0.3) * u / np.linalg.norm(u)
            pybullet.resetBasePositionAndOrientation(probe, x, (0, 0, 0, 1), physicsClientId=c)
            points = pybullet.getClosestPoints(probe, body, 1.0, linkIndexB=link, physicsClientId=c)
            surface += [p[pb.CONTACT_POSITION_ON_B] for p in points if p[pb.CONTACT_DISTANCE] > 0]
        assert len(surface) > 50
        gap = _inside_balls(np.asarray(surface), centres, balls.radius)
        assert gap.max() <= 1e-6, (world.name_of(body, link), gap.max())


def _bounds(world: World, q: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
    model = model_for(world)
    out = np.zeros(model.n_tests)
    pair_bounds(np.asarray(q, dtype=float), *model.args, *model.scratch, out)
    return out, model.test_keys


@pytest.mark.parametrize("scene", ["table", "shelf"])
def test_bounds_never_exceed_bullet_distances(world: World, shelf: World, scene: str) -> None:
    """At random states, every tested pair's lower bound is at most PyBullet's distance for that pair (and at
    most 0 where PyBullet finds them penetrating)."""
    w = world if scene == "table" else shelf
    if scene == "table":
        w.attach("mug", at_q=w.joints())
    rng = np.random.default_rng(6)
    tight = 0
    for q in rng.uniform(w.lower, w.upper, (25, 7)):
        bounds, keys = _bounds(w, q)
        w.set_joints(q)
        for bound, (ba, la, bb, lb) in zip(bounds, keys, strict=True):
            points = pybullet.getClosestPoints(ba, bb, 0.5, linkIndexA=la, linkIndexB=lb, physicsClientId=w.client)
            if not points:
                continue  # farther than 0.5 m: nothing to compare
            d = min(p[pb.CONTACT_DISTANCE] for p in points)
            # Penetrating pairs get a bound of at most 0; PyBullet's own distances are accurate to about
            # 1e-5 of the distance (measured: 5.6 µm at 0.2-0.5 m, under 0.3 µm below 5 cm).
            far = max(d, 0.0)
            assert bound <= far + 1e-6 + 2e-5 * far, (w.name_of(ba, la), w.name_of(bb, lb), bound, d)
            tight += bound > d - 1e-3
    assert tight > 100  # GJK bounds are within 1 mm of PyBullet's distance on many pairs


def _edges(checker: CollisionChecker, rng: np.random.Generator, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    starts: list[np.ndarray] = []
    while len(starts) < n:
        q = rng.uniform(checker.lower, checker.upper)
        if checker.is_valid(q):
            starts.append(q)
    edges = []
    for q in starts:
        d = rng.normal(size=7)
        length = rng.choice([0.05, 0.3, 1.5])
        edges.append((q, np.clip(q + length * d / np.linalg.norm(d), checker.lower, checker.upper)))
    return edges


def _agree(w: World, rng: np.random.Generator, n_states: int, n_edges: int) -> BoundChecker:
    reference, bound = CollisionChecker(w), BoundChecker(w)
    for q in rng.uniform(w.lower, w.upper, (n_states, 7)):
        assert bound.is_valid(q) == reference.is_valid(q), q
    for q_a, q_b in _edges(reference, rng, n_edges):
        reference.reset_counters()
        bound.reset_counters()
        assert bound.check_motion(q_a, q_b) == reference.check_motion(q_a, q_b), (q_a, q_b)
        assert bound.n_state_checks == reference.n_state_checks  # the same first failing state
    return bound


def test_verdicts_are_the_pybullet_checkers_in_the_shelf(shelf: World) -> None:
    bound = _agree(shelf, np.random.default_rng(7), 600, 150)
    assert bound.n_pybullet_states < bound.n_state_checks / 5


def test_verdicts_with_a_held_object_and_allowed_contacts(world: World, checker: CollisionChecker) -> None:
    rng = np.random.default_rng(8)
    q = tray_grasp(world, checker)
    world.attach("tray1", at_q=q)
    _agree(world, rng, 300, 60)
    with world.acm.allowing(held_touch("tray1", "table1", "lift", "it leaves the table")):
        _agree(world, rng, 200, 40)
    with world.acm.allowing(gripper_touch("bin1", "release", "the fingers reach into it")):
        _agree(world, rng, 200, 40)


def test_the_model_follows_the_world(shelf: World) -> None:
    """Moving an obstacle, attaching and changing the fingers rebuild the model."""
    bound = BoundChecker(shelf)
    q_a = np.array([-1.0, 0.6, 0.0, -1.2, 0.0, 1.8, 0.785])
    q_b = q_a.copy()
    q_b[0] = 1.0
    free_before = bound.check_motion(q_a, q_b)
    shelf.set_object_pose("block", (0.45, -0.1, 0.5), (0.0, 0.0, 0.0, 1.0))
    assert bound.check_motion(q_a, q_b) == CollisionChecker(shelf).check_motion(q_a, q_b)
    shelf.set_object_pose("block", (2.0, 2.0, 0.2), (0.0, 0.0, 0.0, 1.0))
    assert bound.check_motion(q_a, q_b) == CollisionChecker(shelf).check_motion(q_a, q_b)
    assert isinstance(free_before, bool)
    key = model_for(shelf)
    shelf.set_fingers(0.01)
    assert model_for(shelf) is not key


def test_models_are_kept_by_what_they_are_built_from(shelf: World) -> None:
    """The same exemptions again give the kept model (not a rebuild); moving an obstacle or changing the
    exemptions gives another one, and the checker's verdicts stay the PyBullet checker's throughout."""
    bound, reference = BoundChecker(shelf), CollisionChecker(shelf)
    q_a = np.array([-1.0, 0.6, 0.0, -1.2, 0.0, 1.8, 0.785])
    q_b = q_a.copy()
    q_b[0] = 1.0
    first = model_for(shelf)
    touch = gripper_touch("block", "test", "the fingers may touch the block")
    with shelf.acm.allowing(touch):
        allowed = model_for(shelf)
        assert allowed is not first and allowed.n_tests < first.n_tests
    assert model_for(shelf) is first  # the ACM's version moved on; what the model is built from did not
    with shelf.acm.allowing(touch):
        assert model_for(shelf) is allowed
    shelf.set_object_pose("block", (0.45, -0.1, 0.5), (0.0, 0.0, 0.0, 1.0))
    moved = model_for(shelf)
    assert moved is not first
    assert bound.check_motion(q_a, q_b) == reference.check_motion(q_a, q_b)
    with shelf.acm.allowing(touch):
        assert model_for(shelf) is not allowed
        assert bound.check_motion(q_a, q_b) == reference.check_motion(q_a, q_b)
    assert model_for(shelf) is moved
    rng = np.random.default_rng(4)
    for q in rng.uniform(shelf.lower, shelf.upper, (50, 7)):
        assert bound.is_valid(q) == reference.is_valid(q)


def test_ompl_planners_check_whole_edges_through_the_checker(world: World, home: np.ndarray) -> None:
    """OMPL's RRTConnect and PathSimplifier reach the checker's check_motion through the motion validator,
    and the path they return passes the independent re-check."""
    from tamp_cli.motion.ompl_query import MotionStatus, plan_motion
    from tamp_cli.world.recheck.validate import validate_path

    bound = BoundChecker(world)
    goal = np.array([1.2, 0.3, -0.4, -1.9, 0.2, 2.2, 0.3])
    calls = 0
    check_motion = bound.check_motion

    def counted(q_a: np.ndarray, q_b: np.ndarray) -> bool:
        nonlocal calls
        calls += 1
        return check_motion(q_a, q_b)

    bound.check_motion = counted  # type: ignore[method-assign]
    result = plan_motion(
        bound, home, goal, planner="ompl.RRTConnect", time_limit_s=2.0, seed=1,
        independent_check=lambda path: (validate_path(world, path).ok, "re-check"),
    )  # fmt: skip
    assert result.status is MotionStatus.SOLVED, result.message
    assert calls > 0


def test_the_motion_bound_never_clears_a_colliding_state(shelf: World) -> None:
    """From random states, the kernel's proven radius along a random direction: the farthest states it
    covers, on both sides, are free for PyBullet (every tested pair measured)."""
    from tamp_cli.world.statekernels import state_radius

    model = model_for(shelf)
    reference = CollisionChecker(shelf)
    rng = np.random.default_rng(9)
    checked = 0
    for q in rng.uniform(shelf.lower, shelf.upper, (400, 7)):
        d = rng.normal(size=7)
        step = 0.01 * d / np.linalg.norm(d)
        r = state_radius(q, np.abs(step), 200, 0, False, 1e-5, *model.args, *model.scratch)
        if r <= 0:
            continue
        for k in (r, -r):
            end = np.clip(q + k * step, shelf.lower, shelf.upper)
            if np.array_equal(end, q + k * step):
                checked += 1
                assert reference.is_valid(end), (q, k, r)
    assert checked > 200


def test_mesh_hulls_keep_only_hull_vertices_and_contain_every_vertex() -> None:
    """A Panda link's mesh is described by the vertices of its convex hull: fewer points (faster support
    functions), and every vertex of the mesh inside their hull."""
    import pybullet_data
    from scipy.spatial import ConvexHull

    from tamp_cli.world.bounds import obj_vertices
    from tamp_cli.world.covers import hull_vertices

    vertices = obj_vertices(f"{pybullet_data.getDataPath()}/franka_panda/meshes/collision/link5.obj")
    reduced = hull_vertices(vertices)
    assert len(reduced) < len(vertices) / 3
    equations = ConvexHull(reduced).equations
    assert float((vertices @ equations[:, :3].T + equations[:, 3]).max()) <= 1e-9
