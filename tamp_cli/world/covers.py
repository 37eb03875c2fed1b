"""Unions of balls that provably contain PyBullet's collision geometry of a robot link or a held object.

The bound-first checker (:mod:`.boundcheck`) needs volumes that are cheap to measure against obstacles and
that *contain* the geometry, so that a positive distance between volumes proves a positive distance
between the shapes. One capsule per link (:mod:`.bounds`) is loose on the Panda's hand and elbow; a few
balls per shape follow it more closely.

How a shape is covered
----------------------
Each collision shape is described as a point set ``P`` and a growth ``e`` such that the shape lies in
``conv(P) + B(e)`` (the convex hull grown by ``e``): a mesh is the convex hull of its vertices (scaled) grown
by Bullet's 1 mm margin (:data:`~tamp_cli.world.bounds.MESH_MARGIN_M`), a box the hull of its corners, a
cylinder the hull of two regular 16-gons circumscribing its end discs, a capsule two points grown by its
radius, a sphere its centre grown by its radius.

The hull is cut into ``k`` slabs ``a_j <= u . x <= b_j`` along its principal axis ``u``. A point ``x = y + z``
of the grown hull with ``y`` in ``conv(P)`` and ``|z| <= e`` that lies in slab ``j`` has ``y`` in the wider
slab ``a_j - e <= u . y <= b_j + e``. That piece of ``conv(P)`` is the convex hull of the points of ``P``
inside it and of the points where the segments between points of ``P`` on opposite sides of either plane
cross it (a polytope cut by a plane is the hull of those crossings). A ball containing all those points
contains the piece (a ball is convex); grown by ``e`` it contains slab ``j`` of the shape. The union of the
``k`` balls therefore contains the shape, whatever centres are chosen; the centre only makes it tighter.
``tests/world/test_boundcheck.py`` checks the union against Bullet's own closest points.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pybullet
from scipy.spatial import ConvexHull, QhullError

from tamp_cli.world import pb
from tamp_cli.world.bounds import MESH_MARGIN_M, obj_vertices, rotation, transform
from tamp_cli.world.geomcache import cached
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

#: Sides of the polygons that circumscribe a cylinder's end discs.
_CYLINDER_SIDES = 16
#: Rounding slack added to every radius [m].
_SLACK_M = 1e-9
# getCollisionShapeData fields.
_SHAPE_TYPE, _SHAPE_DIMENSIONS, _SHAPE_FILE, _SHAPE_POSITION, _SHAPE_ORIENTATION = 2, 3, 4, 5, 6
_LOCAL_INERTIAL_POSITION, _LOCAL_INERTIAL_ORIENTATION = 2, 3


class Balls(NamedTuple):
    """Balls in some frame: centres (M, 3) [m] and radii (M,) [m]."""

    centre: FloatArray
    radius: FloatArray

    @staticmethod
    def empty() -> Balls:
        return Balls(np.zeros((0, 3)), np.zeros(0))

    @property
    def size(self) -> int:
        return int(self.radius.shape[0])


class Hull(NamedTuple):
    """A shape described as ``conv(points) + B(grow)`` (points (M, 3) [m], grow [m])."""

    points: FloatArray
    grow: float


def shape_hull(shape: tuple[object, ...]) -> Hull | None:
    """The hull description of one ``getCollisionShapeData`` record, in the frame the record refers to
    (the link's inertial frame). None for unbounded or unreadable shapes (planes, height fields)."""
    kind = int(shape[_SHAPE_TYPE])  # type: ignore[call-overload]
    dims = np.asarray(shape[_SHAPE_DIMENSIONS], dtype=float)
    if kind == pybullet.GEOM_MESH:
        try:
            path = bytes(shape[_SHAPE_FILE]).decode()  # type: ignore[call-overload]
            vertices = obj_vertices(path) if path.lower().endswith(".obj") else np.zeros((0, 3))
        except (OSError, ValueError, UnicodeDecodeError):
            return None
        if len(vertices) == 0:
            return None
        points, grow = hull_vertices(vertices * dims), MESH_MARGIN_M
    elif kind == pybullet.GEOM_BOX:
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        points, grow = signs * (dims / 2), 0.0
    elif kind == pybullet.GEOM_SPHERE:
        points, grow = np.zeros((1, 3)), float(dims[0])
    elif kind == pybullet.GEOM_CYLINDER:
        half, radius = float(dims[0]) / 2, float(dims[1])
        angle = 2 * np.pi * np.arange(_CYLINDER_SIDES) / _CYLINDER_SIDES
        reach = radius / math.cos(np.pi / _CYLINDER_SIDES)  # the polygon's corners: its sides touch the circle
        ring = np.stack([reach * np.cos(angle), reach * np.sin(angle)], axis=1)
        points = np.vstack([np.column_stack([ring, np.full(len(ring), z)]) for z in (-half, half)])
        grow = 0.0
    elif kind == pybullet.GEOM_CAPSULE:
        half = float(dims[0]) / 2
        points, grow = np.array([[0.0, 0.0, -half], [0.0, 0.0, half]]), float(dims[1])
    else:
        return None
    pos, quat = shape[_SHAPE_POSITION], shape[_SHAPE_ORIENTATION]
    return Hull(transform(pos, quat, points), grow)  # type: ignore[arg-type]


def hull_vertices(points: FloatArray) -> FloatArray:
    """The vertices of ``conv(points)``: the same hull with fewer points (a Panda link's 900 mesh vertices
    have 152 on the hull), so that support functions scan fewer. The points themselves when Qhull cannot
    build a full-dimensional hull, or when a dropped point lies more than 1 nm outside the hull Qhull built
    (facet merging), so that the hull returned always contains every point. Memoised by the points' bytes:
    the bound model is rebuilt after every world change, from the same meshes."""
    if len(points) <= 8:
        return points
    flat = np.ascontiguousarray(points, dtype=np.float64)
    reduced: FloatArray = _hull_vertices(flat.tobytes(), len(flat)).copy()
    return reduced


@functools.lru_cache(maxsize=256)
def _hull_vertices(key: bytes, rows: int) -> FloatArray:
    points = np.frombuffer(key, dtype=np.float64).reshape(rows, 3)
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return points.copy()
    outside = points @ hull.equations[:, :3].T + hull.equations[:, 3]
    if float(outside.max()) > 1e-9:
        return points.copy()
    reduced: FloatArray = points[np.sort(hull.vertices)]
    return reduced


def _minimax_centre(points: FloatArray, iterations: int = 200) -> FloatArray:
    """A centre that roughly minimises max_i |p_i - c| (Badoiu-Clarkson steps; any centre is sound)."""
    c: FloatArray = (points.min(axis=0) + points.max(axis=0)) / 2
    for k in range(iterations):
        far = int(np.argmax(np.einsum("ij,ij->i", points - c, points - c)))
        c = c + (points[far] - c) / (k + 2)
    return c


def _reduce(points: FloatArray) -> FloatArray:
    """The vertices of ``conv(points)`` (the same hull, fewer points); the points themselves when Qhull
    cannot build a full-dimensional hull (a flat or tiny set)."""
    if len(points) <= 8:
        return points
    try:
        reduced: FloatArray = points[ConvexHull(points).vertices]
        return reduced
    except (QhullError, ValueError):
        return points


def _clip(points: FloatArray, axis: FloatArray, level: float, keep_below: bool) -> FloatArray:
    """Points whose convex hull is ``conv(points)`` cut to ``x . axis <= level`` (or ``>=``): the points on
    the kept side and the crossings of the plane by segments between points on opposite sides."""
    t = points @ axis
    if not keep_below:
        t, level = -t, -level
    inside, outside = np.flatnonzero(t <= level), np.flatnonzero(t > level)
    if not len(outside) or not len(inside):
        return points if len(inside) else np.zeros((0, 3))
    ti, to = t[inside][:, None], t[outside][None, :]
    s = (level - ti) / (to - ti)  # in [0, 1): where the segment inside -> outside meets the plane
    pi, po = points[inside][:, None, :], points[outside][None, :, :]
    crossing = (pi + s[..., None] * (po - pi)).reshape(-1, 3)
    return _reduce(np.vstack([points[inside], crossing]))


def _cover(points: FloatArray, grow: float, cell_m: float) -> Balls:
    """Balls covering ``conv(points) + B(grow)``: one per cell of a grid of about ``cell_m`` along the
    points' principal axes that the grown hull reaches (see the module docstring)."""
    points = _reduce(points)
    if len(points) < 4:
        c = _minimax_centre(points)
        r = float(np.sqrt(np.einsum("ij,ij->i", points - c, points - c)).max()) + grow + _SLACK_M
        return Balls(c[None], np.array([r]))
    mean = points.mean(axis=0)
    _, axes = np.linalg.eigh(np.cov((points - mean).T))
    axes = axes.T  # rows: the principal axes
    t = points @ axes.T
    cuts = []
    for k in range(3):
        lo, hi = float(t[:, k].min()), float(t[:, k].max())
        n = max(1, math.ceil((hi - lo) / cell_m - 1e-9))
        cuts.append(np.linspace(lo, hi, n + 1))
    centres, radii = [], []

    def split(part: FloatArray, k: int) -> None:
        edges = cuts[k]
        for j in range(len(edges) - 1):
            piece = part
            if j > 0:
                piece = _clip(piece, axes[k], float(edges[j]) - grow, keep_below=False)
            if j < len(edges) - 2 and len(piece):
                piece = _clip(piece, axes[k], float(edges[j + 1]) + grow, keep_below=True)
            if not len(piece):
                continue
            if k < 2:
                split(piece, k + 1)
                continue
            c = _minimax_centre(piece)
            centres.append(c)
            radii.append(float(np.sqrt(np.einsum("ij,ij->i", piece - c, piece - c)).max()) + grow + _SLACK_M)

    split(points, 0)
    return Balls(np.array(centres).reshape(-1, 3), np.array(radii))


@functools.lru_cache(maxsize=256)
def _cover_cached(key: bytes, rows: int, grow: float, cell_m: float) -> Balls:
    # Also kept on disk across runs (:mod:`.geomcache`): the same links are covered in every run.
    return cached(
        "cover",
        key + np.array([rows, grow, cell_m], dtype=np.float64).tobytes(),
        lambda: _cover(np.frombuffer(key, dtype=np.float64).reshape(rows, 3), grow, cell_m),
    )


def cover_hull(hull: Hull, cell_m: float) -> Balls:
    """Balls whose union contains ``conv(hull.points) + B(hull.grow)``, one per grid cell of about
    ``cell_m`` [m] that the shape reaches (see the module docstring). Cached per shape and cell size."""
    points = np.ascontiguousarray(hull.points, dtype=np.float64)
    balls = _cover_cached(points.tobytes(), len(points), float(hull.grow), float(cell_m))
    return Balls(balls.centre.copy(), balls.radius.copy())


def inertial_in_link(world: World, body: int, link: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The pose of a link's inertial frame in its URDF link frame (the base: in its inertial frame)."""
    if link == pb.BASE_LINK:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
    state = pybullet.getLinkState(body, link, physicsClientId=world.client)
    return tuple(state[_LOCAL_INERTIAL_POSITION]), tuple(state[_LOCAL_INERTIAL_ORIENTATION])


def held_link_in_hand(world: World, link: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The pose of one link of the held object (its inertial frame; the base: the base frame) in the
    ``panda_hand`` frame, at the attachment's offset (hand = object * inverse(object in hand))."""
    att = world.attached
    assert att is not None
    c, body = world.client, att.body
    base_pos, base_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
    hand = pybullet.multiplyTransforms(
        base_pos, base_quat, *pybullet.invertTransform(att.position_in_hand_m, att.quat_in_hand_xyzw)
    )
    to_hand = pybullet.invertTransform(*hand)
    if link == pb.BASE_LINK:
        frame = (base_pos, base_quat)
    else:
        state = pybullet.getLinkState(body, link, physicsClientId=c)
        frame = (state[0], state[1])
    pos, quat = pybullet.multiplyTransforms(*to_hand, *frame)
    return tuple(pos), tuple(quat)


def link_hulls(world: World, body: int, link: int) -> list[Hull] | None:
    """Hulls of every collision shape of one link, in its inertial frame; None if one is unbounded."""
    shapes = pybullet.getCollisionShapeData(body, link, physicsClientId=world.client)
    hulls = [shape_hull(s) for s in shapes]
    if any(h is None for h in hulls):
        return None
    return [h for h in hulls if h is not None]


def cover_hulls(hulls: list[Hull], pose: tuple[tuple[float, ...], tuple[float, ...]], cell_m: float) -> Balls:
    """Balls covering every hull, mapped by ``pose`` (position, quaternion) into the target frame (covered in
    the hull's own frame and then moved: a rigid motion keeps a ball a ball, and the cover is cached per
    shape whatever the pose, e.g. for every grasp of the same object)."""
    centres, radii = [], []
    for hull in hulls:
        balls = cover_hull(hull, cell_m)
        centres.append(transform(pose[0], pose[1], balls.centre))
        radii.append(balls.radius)
    if not centres:
        return Balls.empty()
    return Balls(np.vstack(centres), np.concatenate(radii))


def link_balls(world: World, link: int, cell_m: float) -> Balls | None:
    """Balls covering a robot link in its URDF link frame (the base: its inertial frame); None if unbounded."""
    hulls = link_hulls(world, world.robot, link)
    if hulls is None:
        return None
    return cover_hulls(hulls, inertial_in_link(world, world.robot, link), cell_m)


def held_balls(world: World, cell_m: float) -> list[tuple[int, Balls | None]]:
    """For each link of the held object with geometry: (link, balls covering it in the ``panda_hand``
    frame, or None if unbounded), at the attachment's fixed hand offset. Empty when nothing is held."""
    att = world.attached
    if att is None:
        return []
    c, body = world.client, att.body
    base_pos, base_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
    hand = pybullet.multiplyTransforms(
        base_pos, base_quat, *pybullet.invertTransform(att.position_in_hand_m, att.quat_in_hand_xyzw)
    )
    to_hand = pybullet.invertTransform(*hand)
    out: list[tuple[int, Balls | None]] = []
    for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=c)):
        if not pybullet.getCollisionShapeData(body, link, physicsClientId=c):
            continue
        hulls = link_hulls(world, body, link)
        if hulls is None:
            out.append((link, None))
            continue
        if link == pb.BASE_LINK:
            frame = (base_pos, base_quat)  # the base's inertial frame
        else:
            state = pybullet.getLinkState(body, link, physicsClientId=c)
            frame = (state[0], state[1])  # the link's inertial frame
        out.append((link, cover_hulls(hulls, pybullet.multiplyTransforms(*to_hand, *frame), cell_m)))
    return out


def world_centres(balls: Balls, position: tuple[float, ...], quat: tuple[float, ...]) -> FloatArray:
    """The balls' centres in the world, for a frame at ``position``/``quat`` (tests, diagnostics)."""
    result: FloatArray = balls.centre @ rotation(quat).T + np.asarray(position, dtype=float)
    return result
