"""The arrays the bound-first checker's kernels read: kinematics, moving parts, obstacles and the tests.

A :class:`BoundModel` is built from a :class:`~tamp_cli.world.world.World` at one moment: the held object,
the finger opening, the obstacles' poses and the allowed-collision matrix are frozen into it, and
:func:`~tamp_cli.world.modelcache.model_for` rebuilds it when any of them changes. The arrays are described
in :mod:`.statekernels`.

Which pairs are tested is decided exactly as for the PyBullet checker (:mod:`.collision`): a robot link
or the held object against each link of each obstacle, the robot's self-collision pairs, and the held
object against the robot's links, minus every pair the world's allowed-collision matrix exempts
(:meth:`~tamp_cli.world.acm.AllowedCollisionMatrix.exempt_pairs`). The fixed base against obstacles is
not tested here: it never moves, and the checker handles it once per change.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.bounds import rotation, transform
from tamp_cli.world.covers import (
    Balls,
    Hull,
    held_balls,
    held_link_in_hand,
    inertial_in_link,
    link_balls,
    link_hulls,
    shape_hull,
)
from tamp_cli.world.kernels import GJK_SCRATCH, KIND_BOX, KIND_CYLINDER, KIND_HULL, KIND_POINT, KIND_SEGMENT
from tamp_cli.world.kinematics import Kinematics
from tamp_cli.world.world import Attachment, World

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Grid cell of the covering balls [m] (see :mod:`.covers`): a few balls per Panda link.
COVER_CELL_M = 0.1
#: A link's primitive pieces must lie within Bullet's AABB of the link plus this [m], or the AABB is used.
_AABB_SLACK_M = 1e-3
_SHAPE_TYPE, _SHAPE_DIMENSIONS, _SHAPE_POSITION, _SHAPE_ORIENTATION = 2, 3, 5, 6


@dataclass
class _Pieces:
    """Convex pieces being collected: rows of ``piece_i`` / ``piece_f`` and the vertex list."""

    ints: list[list[int]]
    floats: list[FloatArray]
    poses: list[FloatArray]
    verts: list[FloatArray]
    n_verts: int = 0

    def add(self, kind: int, frame: int, dims: FloatArray, grow: float, pose: tuple[FloatArray, FloatArray],
            verts: FloatArray | None = None) -> None:  # fmt: skip
        v0 = self.n_verts
        if verts is not None:
            self.verts.append(np.asarray(verts, dtype=float).reshape(-1, 3))
            self.n_verts += len(self.verts[-1])
        self.ints.append([kind, frame, v0, self.n_verts])
        t, r = pose
        self.floats.append(np.concatenate([dims, [grow]]))
        self.poses.append(np.concatenate([r.reshape(9), t]))


@dataclass
class BoundModel:
    """Everything the kernels need for one world state (see the module docstring).

    Attributes:
        ok: False when the kinematics could not be reproduced, or a shape cannot be bounded; then nothing
            may be cleared.
        args: the model arrays, in :func:`~tamp_cli.world.statekernels.state_radius` order.
        scratch: the kernels' work arrays (``rot`` .. ``hint``), with the fixed pieces' poses filled in.
        n_tests: number of tested pairs.
        part_names: readable name of each part (for diagnostics).
        test_keys: each test's (body_a, link_a, body_b, link_b), as PyBullet names the pair.
        part_keys / unit_keys: each part's and each obstacle unit's (body, link).
        motion: the motion arrays of :func:`~tamp_cli.world.statekernels.edge_radius` (joint axes, which
            joints lie beyond which) and their scratch, in its order.
        edge: scratch of :func:`~tamp_cli.world.statekernels.edge_scan` (per test, the states proven clear
            along the current edge; which parts are posed).
    """

    ok: bool
    args: tuple[npt.NDArray[np.generic], ...]
    scratch: tuple[npt.NDArray[np.generic], ...]
    n_tests: int
    part_names: list[str]
    test_keys: list[tuple[int, int, int, int]]
    part_keys: list[tuple[int, int]]
    unit_keys: list[tuple[int, int]]
    motion: tuple[npt.NDArray[np.generic], ...] = ()
    edge: tuple[npt.NDArray[np.generic], ...] = ()


def _primitive(shape: tuple[object, ...]) -> tuple[int, FloatArray, float] | None:
    """(kind, dims, growth) of a primitive shape in its own frame; None for meshes and other shapes."""
    kind = int(shape[_SHAPE_TYPE])  # type: ignore[call-overload]
    dims = np.asarray(shape[_SHAPE_DIMENSIONS], dtype=float)
    if kind == pybullet.GEOM_BOX:
        return KIND_BOX, dims / 2, 0.0
    if kind == pybullet.GEOM_CYLINDER:
        return KIND_CYLINDER, np.array([dims[1], dims[0] / 2, 0.0]), 0.0
    if kind == pybullet.GEOM_SPHERE:
        return KIND_POINT, np.zeros(3), float(dims[0])
    if kind == pybullet.GEOM_CAPSULE:
        return KIND_SEGMENT, np.array([0.0, dims[0] / 2, 0.0]), float(dims[1])
    return None


def _piece_aabb(kind: int, t: FloatArray, r: FloatArray, dims: FloatArray, grow: float) -> FloatArray:
    """Half extents of the world AABB of one primitive piece about its centre ``t``."""
    a = np.abs(r)
    if kind == KIND_BOX:
        reach = a @ dims
    elif kind == KIND_CYLINDER:
        reach = a[:, 0] * dims[0] + a[:, 1] * dims[0] + a[:, 2] * dims[1]
    elif kind == KIND_SEGMENT:
        reach = a[:, 2] * dims[1]
    else:
        reach = np.zeros(3)
    result: FloatArray = reach + grow
    return result


def _obstacle_unit(world: World, body: int, link: int, pieces: _Pieces) -> tuple[FloatArray, FloatArray] | None:
    """Add the pieces of one obstacle link (fixed in the world); returns its AABB, None without geometry."""
    c = world.client
    shapes = pybullet.getCollisionShapeData(body, link, physicsClientId=c)
    if not shapes:
        return None
    lo_b, hi_b = (np.asarray(x, dtype=float) for x in pybullet.getAABB(body, link, physicsClientId=c))
    if link == pb.BASE_LINK:
        frame = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
    else:
        state = pybullet.getLinkState(body, link, physicsClientId=c)
        frame = (state[0], state[1])
    rows: list[tuple[int, FloatArray, FloatArray, FloatArray, float, FloatArray | None]] = []
    for shape in shapes:
        prim = _primitive(shape)
        if prim is not None:
            pos, quat = pybullet.multiplyTransforms(*frame, shape[_SHAPE_POSITION], shape[_SHAPE_ORIENTATION])
            kind, dims, grow = prim
            rows.append((kind, np.asarray(pos, dtype=float), rotation(quat), dims, grow, None))
            continue
        hull = shape_hull(shape)
        if hull is None:
            rows = []
            break
        world_points = transform(frame[0], frame[1], hull.points)
        lo, hi = world_points.min(axis=0), world_points.max(axis=0)
        centre = (lo + hi) / 2
        rows.append((KIND_HULL, centre, np.eye(3), (hi - lo) / 2, hull.grow, world_points - centre))
    lo_u = np.full(3, np.inf)
    hi_u = np.full(3, -np.inf)
    for kind, t, r, dims, grow, _ in rows:
        reach = _piece_aabb(kind, t, r, dims, grow) if kind != KIND_HULL else dims + grow
        lo_u, hi_u = np.minimum(lo_u, t - reach), np.maximum(hi_u, t + reach)
    if not rows or np.any(lo_u < lo_b - _AABB_SLACK_M) or np.any(hi_u > hi_b + _AABB_SLACK_M):
        # An unbounded shape, or pieces that disagree with Bullet's AABB: use the AABB as a box.
        centre = (lo_b + hi_b) / 2
        rows = [(KIND_BOX, centre, np.eye(3), (hi_b - lo_b) / 2, 0.0, None)]
        lo_u, hi_u = lo_b, hi_b
    for kind, t, r, dims, grow, verts in rows:
        pieces.add(kind, -1, dims, grow, (t, r), verts)
    return lo_u, hi_u


def _reach(kin: Kinematics, frame: int) -> dict[int, float]:
    """For every arm joint column that moves ``frame``: the summed frame offsets [m] from that joint's
    frame (its axis passes through the frame's origin) to ``frame``."""
    out: dict[int, float] = {}
    total, f = 0.0, frame
    while f != 0:
        if kin.column[f] >= 0:
            out[kin.column[f]] = total
        total += float(kin.lengths[f])
        f = kin.parent[f]
    return out


Part = tuple[str, int, int, int, Balls, list[Hull]]  # name, body, link, frame, covering balls, hulls
# Per world: the robot's parts (per finger opening and cell), the held object's (per attachment and cell),
# the calibrated kinematics (per finger opening and frames). What they are built from never changes
# otherwise, so rebuilding a model after an ACM or obstacle change costs only the obstacles and tests.
_PART_CACHE: weakref.WeakKeyDictionary[World, dict[tuple[object, ...], tuple[list[Part], bool]]] = (
    weakref.WeakKeyDictionary()
)
_KIN_CACHE: weakref.WeakKeyDictionary[World, dict[tuple[object, ...], Kinematics]] = weakref.WeakKeyDictionary()


def _robot_parts(world: World, cell_m: float) -> tuple[list[Part], bool]:
    """The robot's links as parts, and whether every link could be bounded."""
    cache = _PART_CACHE.setdefault(world, {})
    key = ("robot", world.finger_opening_m, cell_m)
    if key not in cache:
        r = world.robot
        parts: list[Part] = []
        bounded = True
        for link in world.geometric_links:
            balls = link_balls(world, link, cell_m)
            hulls = link_hulls(world, r, link)
            if balls is None or hulls is None:
                bounded = False
                continue
            pose = inertial_in_link(world, r, link)
            hulls = [Hull(transform(pose[0], pose[1], h.points), h.grow) for h in hulls]
            parts.append((world.link_names[link], r, link, link + 1, balls, hulls))
        cache[key] = (parts, bounded)
    return cache[key]


def _held_parts(world: World, held: Attachment, cell_m: float) -> tuple[list[Part], bool]:
    """The held object's links as parts (in the hand frame), and whether each could be bounded."""
    cache = _PART_CACHE.setdefault(world, {})
    key = ("held", held, cell_m)
    if key not in cache:
        parts: list[Part] = []
        bounded = True
        for link, balls in held_balls(world, cell_m):
            if balls is None:
                bounded = False
                continue
            parts.append((f"{held.name}:{link}", held.body, link, world.hand_link + 1, balls, _held_hulls(world, link)))
        if pybullet.getNumJoints(held.body, physicsClientId=world.client) == 0:
            cache[key] = (parts, bounded)  # links that could move relative to each other: not cached
        return parts, bounded
    return cache[key]


def _kinematics(world: World, frames: tuple[int, ...]) -> Kinematics:
    """The calibrated kinematics of these frames (the arm is moved during calibration, then restored)."""
    cache = _KIN_CACHE.setdefault(world, {})
    key = (world.finger_opening_m, frames)
    if key not in cache:
        previous = world.joints()
        kin = Kinematics(world, frames)
        try:
            kin.calibrate(previous)
        finally:
            world.set_joints(previous)
        cache[key] = kin
    return cache[key]


def build_model(world: World, cell_m: float = COVER_CELL_M) -> BoundModel:
    """The bound model of ``world`` as it is now (the arm is moved during calibration, then restored)."""
    r = world.robot
    held = world.attached
    skip = world.acm.exempt_pairs()
    robot_parts, bounded = _robot_parts(world, cell_m)
    parts = list(robot_parts)
    if held is not None:
        held_parts, held_bounded = _held_parts(world, held, cell_m)
        parts += held_parts
        bounded = bounded and held_bounded
    kin = _kinematics(world, tuple(sorted({p[3] for p in parts})))
    ok = kin.ok and bounded and all(step[2] >= -1 for step in kin.steps)
    pieces = _Pieces([], [], [], [])
    part_i, part_f, part_r, ball_rows = [], [], [], []
    n_balls = 0
    for _, _, _, frame, balls, hulls in parts:
        c0 = len(pieces.ints)
        for h in hulls:
            pieces.add(KIND_HULL, frame, np.zeros(3), h.grow, (np.zeros(3), np.eye(3)), h.points)
        centre = _bounding_centre(balls)
        radius = float(np.max(np.linalg.norm(balls.centre - centre, axis=1) + balls.radius)) + 1e-9
        part_i.append([frame, n_balls, n_balls + balls.size, c0, len(pieces.ints)])
        part_f.append([*centre, radius])
        ball_rows.append(np.column_stack([balls.centre, balls.radius]))
        n_balls += balls.size
        rho = float(np.max(np.linalg.norm(balls.centre, axis=1) + balls.radius))
        row = np.zeros(7)
        for col, reach in _reach(kin, frame).items():
            row[col] = reach + rho
        part_r.append(row)
    units: list[tuple[int, int]] = []
    unit_i, unit_f = [], []
    for body in world.environment_bodies():
        for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=world.client)):
            c0 = len(pieces.ints)
            box = _obstacle_unit(world, body, link, pieces)
            if box is None:
                continue
            units.append((body, link))
            unit_i.append([c0, len(pieces.ints)])
            unit_f.append(np.concatenate(box))
    tests: list[list[int]] = []
    for p, (_, body, link, _, _, _) in enumerate(parts):
        if body == r and link == pb.BASE_LINK:
            continue  # the fixed base against obstacles: checked once per change by the checker
        for u, (ob, ol) in enumerate(units):
            if (body, link, ob, ol) not in skip:
                tests.append([0, p, u])
    index = {(body, link): p for p, (_, body, link, _, _, _) in enumerate(parts)}
    pairs = [(world.link_index[a], world.link_index[b]) for a, b in world.self_pairs]
    for a, b in pairs:
        if (r, a) in index and (r, b) in index and (r, a, r, b) not in skip:
            tests.append([1, index[(r, a)], index[(r, b)]])
    if held is not None:
        for p, (_, body, link, _, _, _) in enumerate(parts):
            if body != held.body:
                continue
            for q_, (_, body_r, link_r, _, _, _) in enumerate(parts):
                if body_r == r and (r, link_r, body, link) not in skip:
                    tests.append([1, q_, p])
    steps = kin.steps
    n_frames = 1 + max([s[0] for s in steps], default=0)
    ball_array = np.vstack(ball_rows) if ball_rows else np.zeros((0, 4))
    args = (
        np.concatenate([np.asarray(kin.base_r, dtype=float).reshape(9), np.asarray(kin.base_t, dtype=float)]),
        np.array([[s[0], s[1], s[2]] for s in steps], dtype=np.int64).reshape(-1, 3),
        np.array(
            [np.concatenate([s[3].reshape(9), s[4].reshape(9), s[5].reshape(9), s[6]]) for s in steps], dtype=float
        ).reshape(-1, 30),
        np.array(part_i, dtype=np.int64).reshape(-1, 5),
        np.array(part_f, dtype=float).reshape(-1, 4),
        np.array(part_r, dtype=float).reshape(-1, 7),
        ball_array,
        np.array(pieces.ints, dtype=np.int64).reshape(-1, 4),
        np.array(pieces.floats, dtype=float).reshape(-1, 4),
        np.ascontiguousarray(np.vstack(pieces.verts) if pieces.verts else np.zeros((0, 3)), dtype=float),
        np.array(unit_i, dtype=np.int64).reshape(-1, 2),
        np.array(unit_f, dtype=float).reshape(-1, 6),
        np.array(tests, dtype=np.int64).reshape(-1, 3),
    )
    scratch = (
        np.zeros((n_frames, 3, 3)),
        np.zeros((n_frames, 3)),
        np.array(pieces.poses, dtype=float).reshape(-1, 12),
        np.zeros((len(ball_array), 3)),
        np.zeros((len(parts), 3)),
        np.zeros(len(parts)),
        np.zeros((4, 3)),
        np.zeros(GJK_SCRATCH),
        np.zeros((len(tests), 3)),
    )
    keys = []
    for kind, a, b in tests:
        body_a, link_a = parts[a][1], parts[a][2]
        body_b, link_b = units[b] if kind == 0 else (parts[b][1], parts[b][2])
        keys.append((body_a, link_a, body_b, link_b))
    motion = (
        *_joint_axes(kin),
        np.zeros((len(parts), 7)),
        np.zeros((len(parts), 7)),
        np.zeros(len(parts), dtype=bool),
        np.zeros(len(parts)),
        np.zeros(len(parts)),
    )
    edge = (np.zeros((len(tests), 2), dtype=np.int64), np.zeros(len(parts), dtype=bool))
    part_keys = [(p[1], p[2]) for p in parts]
    return BoundModel(bool(ok), args, scratch, len(tests), [p[0] for p in parts], keys, part_keys, units, motion, edge)


def _joint_axes(kin: Kinematics) -> tuple[IntArray, FloatArray, FloatArray]:
    """For each arm joint column: the frame whose origin its axis passes through, the unit axis in that
    frame, and which columns lie beyond it (``distal[j, i]``: joint i's frame descends from joint j's)."""
    n_cols = 7
    axis_i = np.zeros(n_cols, dtype=np.int64)
    axis_f = np.zeros((n_cols, 3))
    frame_of = {kin.column[f]: f for f in range(len(kin.column)) if kin.column[f] >= 0}
    for col, f in frame_of.items():
        axis_i[col] = f
        axis_f[col] = kin.axis[f] / np.linalg.norm(kin.axis[f])
    distal = np.zeros((n_cols, n_cols))
    for i, f in frame_of.items():
        p = kin.parent[f]
        while p != 0:
            if kin.column[p] >= 0:
                distal[kin.column[p], i] = 1.0
            p = kin.parent[p]
    return axis_i, axis_f, distal


def _bounding_centre(balls: Balls) -> FloatArray:
    lo = (balls.centre - balls.radius[:, None]).min(axis=0)
    hi = (balls.centre + balls.radius[:, None]).max(axis=0)
    result: FloatArray = (lo + hi) / 2
    return result


def _held_hulls(world: World, link: int) -> list[Hull]:
    """Hulls of one link of the held object in the ``panda_hand`` frame (at the attachment's offset)."""
    att = world.attached
    assert att is not None
    body = att.body
    pose = held_link_in_hand(world, link)
    hulls = link_hulls(world, body, link) or []
    return [Hull(transform(pose[0], pose[1], h.points), h.grow) for h in hulls]
