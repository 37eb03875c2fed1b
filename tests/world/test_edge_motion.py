"""The configuration-dependent motion bound of :func:`~tamp_cli.world.statekernels.edge_radius`: no point
of any part moves farther than it says, and the radius it proves never clears a colliding state."""

from __future__ import annotations

import numpy as np
import pybullet
import pytest

from tamp_cli.world import pb
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.modelcache import model_for
from tamp_cli.world.statekernels import edge_radius, part_motion, state_radius
from tamp_cli.world.world import World

from .conftest import tray_grasp


def _part_points(world: World, rng: np.random.Generator) -> list[tuple[int, np.ndarray]]:
    """For every moving part: its frame and points of its geometry in that frame (hull vertices, and points
    spread through its covering balls)."""
    model = model_for(world)
    part_i, ball, piece_i, verts = model.args[3], model.args[6], model.args[7], model.args[9]
    out = []
    for frame, b0, b1, c0, c1 in part_i.tolist():
        if frame == 0:
            continue  # the fixed base
        pts = [verts[piece_i[c, 2] : piece_i[c, 3]] for c in range(c0, c1)]
        for centre_r in ball[b0:b1]:
            d = rng.normal(size=(8, 3))
            d *= (rng.uniform(size=(8, 1)) * centre_r[3]) / np.linalg.norm(d, axis=1, keepdims=True)
            pts.append(centre_r[:3] + d)
        out.append((frame, np.vstack(pts)))
    return out


def _frame(world: World, frame: int) -> tuple[np.ndarray, np.ndarray]:
    """PyBullet's rotation and origin of kernel frame ``frame`` (link ``frame - 1``) at the current pose."""
    s = pybullet.getLinkState(world.robot, frame - 1, computeForwardKinematics=1, physicsClientId=world.client)
    rot = np.asarray(pybullet.getMatrixFromQuaternion(s[pb.LINK_FRAME_ORIENTATION])).reshape(3, 3)
    return rot, np.asarray(s[pb.LINK_FRAME_POSITION])


def _world_points(
    world: World, q: np.ndarray, parts: list[tuple[int, np.ndarray]], axis_i: np.ndarray, axis_f: np.ndarray
) -> tuple[list[np.ndarray], np.ndarray]:
    """The parts' points in the world at ``q``, posed by PyBullet, and each point set's largest distance
    from each arm joint's axis (parts x joints)."""
    world.set_joints(q)
    points = []
    for frame, pts in parts:
        rot, org = _frame(world, frame)
        points.append(pts @ rot.T + org)
    reach = np.zeros((len(parts), len(axis_i)))
    for j, (frame, u) in enumerate(zip(axis_i.tolist(), axis_f, strict=True)):
        rot, org = _frame(world, frame)
        a = rot @ u
        for p, x in enumerate(points):
            v = x - org
            reach[p, j] = np.max(np.linalg.norm(v - np.outer(v @ a, a), axis=1))
    return points, reach


@pytest.mark.parametrize("held", [None, "tray1"])
def test_no_point_moves_farther_than_the_motion_bound(
    world: World, checker: CollisionChecker, held: str | None
) -> None:
    """Random states, directions and step counts: PyBullet's poses of every part's points, at states every
    half step up to ``k`` steps away on both sides, stay within the bound of ``k`` steps, and their
    distances from each joint axis within the bound the motion bound integrates (``dj + t gj``)."""
    if held is not None:
        world.attach(held, at_q=tray_grasp(world, checker, held))
    rng = np.random.default_rng(4)
    model = model_for(world)
    parts = _part_points(world, rng)
    movers = [p for p, row in enumerate(model.args[3].tolist()) if row[0] != 0]
    bound = np.zeros(len(model.part_names))
    args, scratch, motion = model.args, model.scratch, model.motion
    worst = 0.0
    for i in range(20):
        q = rng.uniform(world.lower, world.upper)
        d = rng.normal(size=7)
        if i % 2:  # two joints only: the proximal one's reach then changes the most along the motion
            d[rng.permutation(7)[:5]] = 0.0
        step = 0.01 * d / np.linalg.norm(d)
        k = int(rng.integers(1, 60))
        part_motion(q, step, k, *args[:7], *scratch[:5], *motion, bound)
        dj, gj = motion[3][movers], motion[4][movers]
        here, _ = _world_points(world, q, parts, motion[0], motion[1])
        for t in [*range(-2 * k, 0), *range(1, 2 * k + 1)]:
            there, reach = _world_points(world, q + (t / 2) * step, parts, motion[0], motion[1])
            moves = args[5][movers] > 0.0  # the joints that move each part
            assert np.all(reach[moves] <= (dj + abs(t / 2) * gj)[moves] + 1e-9), (q, step, t / 2)
            for p, a, b in zip(movers, here, there, strict=True):
                moved = float(np.max(np.linalg.norm(b - a, axis=1)))
                assert moved <= bound[p] + 1e-9, (model.part_names[p], q, step, t / 2, moved, bound[p])
                if bound[p] > 0.0:
                    worst = max(worst, moved / bound[p])
    # The bound is tight enough to matter: some point moves more than a fifth of it.
    assert worst > 0.2


def test_the_state_motion_bound_proves_more_and_never_clears_a_colliding_state(world: World) -> None:
    """From random states, the radius ``edge_radius`` proves along a random direction is usually larger than
    ``state_radius``'s (not always: a smaller need can stop the refinement at a coarser level), and the
    farthest states it covers on both sides are free for PyBullet."""
    model = model_for(world)
    reference = CollisionChecker(world)
    args, scratch, motion = model.args, model.scratch, model.motion
    rng = np.random.default_rng(11)
    checked = larger = smaller = 0
    for q in rng.uniform(world.lower, world.upper, (400, 7)):
        d = rng.normal(size=7)
        step = 0.01 * d / np.linalg.norm(d)
        span, posed = model.edge
        span[:] = (1, 0)  # a new edge: nothing proven yet
        r = edge_radius(q, np.abs(step), 200, 1e-5, *args, *scratch, *motion, step, 0, span, posed)
        r0 = state_radius(q, np.abs(step), 200, 0, False, 1e-5, *args, *scratch)
        assert (r < 0) == (r0 < 0)
        larger += r > r0
        smaller += r < r0
        if r <= 0:
            continue
        for k in (r, -r):
            end = q + k * step
            if np.array_equal(np.clip(end, world.lower, world.upper), end):
                checked += 1
                assert reference.is_valid(end), (q, k, r)
    assert checked > 100 and larger > 100 and larger > 5 * smaller, (checked, larger, smaller)


def test_what_an_edge_scan_proves_per_test_holds_at_its_ends(world: World, checker: CollisionChecker) -> None:
    """With the tray held, after each edge scan: every test's span of states proven clear (the states later
    evaluations skip that test for) is clear for PyBullet at both of its ends, where the proof is weakest;
    and the checker's verdicts and first failing states are the PyBullet checker's."""
    from tamp_cli.world.boundcheck import BoundChecker

    world.attach("tray1", at_q=tray_grasp(world, checker, "tray1"))
    reference, bound = CollisionChecker(world), BoundChecker(world)
    model = bound.model()
    span = model.edge[0]
    c = world.client
    rng = np.random.default_rng(5)
    ends = free = 0
    for _ in range(100):
        q = rng.uniform(world.lower, world.upper)
        while not reference.is_valid(q):
            q = rng.uniform(world.lower, world.upper)
        d = rng.normal(size=7)
        end = np.clip(q + rng.choice([1.0, 2.6]) * d / np.linalg.norm(d), world.lower, world.upper)
        reference.reset_counters()
        bound.reset_counters()
        span[:, 0], span[:, 1] = 1, 0  # empty: an edge the pre-test decides leaves no span (edgepretest)
        verdict = reference.check_motion(q, end)
        assert bound.check_motion(q, end) == verdict, (q, end)
        assert bound.n_state_checks == reference.n_state_checks, (q, end)
        free += verdict
        n = max(1, int(np.ceil(np.linalg.norm(end - q) / bound.resolution)))
        for t, (lo, hi) in enumerate(span.tolist()):
            for k in {max(lo, 1), min(hi, n)} if lo <= n and hi >= 1 and lo <= hi else ():
                world.set_joints(q + (k / n) * (end - q))
                body_a, link_a, body_b, link_b = model.test_keys[t]
                points = pybullet.getClosestPoints(
                    body_a, body_b, 0.0, linkIndexA=link_a, linkIndexB=link_b, physicsClientId=c
                )
                assert not points, (model.part_names[model.args[12][t, 1]], model.test_keys[t], q, end, k, lo, hi)
                ends += 1
    assert ends > 5000 and 10 < free < 90, (ends, free)


def test_a_known_free_end_is_reused_only_under_the_same_rules(world: World, checker: CollisionChecker) -> None:
    """Edges from many states to one node (as RRT*'s choose-parent asks): the verdicts and state counts are
    the PyBullet checker's, and the node is evaluated once. After the world changes under it (the mug moved
    onto the hand), the same edge is checked again and fails."""
    from tamp_cli.world.boundcheck import BoundChecker

    reference, bound = CollisionChecker(world), BoundChecker(world)
    rng = np.random.default_rng(3)
    node = rng.uniform(world.lower, world.upper)
    while not reference.is_valid(node):
        node = rng.uniform(world.lower, world.upper)
    starts = []
    while len(starts) < 40:
        d = rng.normal(size=7)
        q = np.clip(node + rng.uniform(0.05, 1.5) * d / np.linalg.norm(d), world.lower, world.upper)
        if reference.is_valid(q):
            starts.append(q)
    evaluations = []
    for q in starts:
        reference.reset_counters()
        bound.reset_counters()
        assert bound.check_motion(q, node) == reference.check_motion(q, node)
        assert bound.n_state_checks == reference.n_state_checks
        evaluations.append(bound.n_bound_evaluations)
    unknown = []
    for q in starts:  # each edge by a checker that has seen no other
        fresh = BoundChecker(world)
        fresh.check_motion(q, node)
        unknown.append(fresh.n_bound_evaluations)
    assert evaluations[0] == unknown[0] and sum(evaluations) < sum(unknown)
    # A short edge: its only state is the node. Free now; then the mug sits on the hand.
    near = node + 1e-3 * (starts[0] - node) / np.linalg.norm(starts[0] - node)
    assert bound.check_motion(near, node) and reference.check_motion(near, node)
    world.set_joints(node)
    hand = world.link_pose(world.hand_link)[0]
    world.set_object_pose("mug", hand, (0.0, 0.0, 0.0, 1.0))
    assert not reference.check_motion(near, node)
    assert not bound.check_motion(near, node)
