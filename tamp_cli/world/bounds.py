"""Bounding volumes that provably contain PyBullet's collision geometry.

Robot links and the held object get one capsule each, obstacles oriented boxes; the re-check's prefilter
(:mod:`tamp_cli.world.recheck.prefilter`) skips a query when they are farther apart than
:data:`PREFILTER_MARGIN_M`. Why the volumes contain the geometry: ``docs/safety.md``.
"""

from __future__ import annotations

import functools
import weakref
from pathlib import Path
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.geomcache import cached
from tamp_cli.world.world import Attachment, World

FloatArray = npt.NDArray[np.float64]

#: Bullet's collision margin on convex-hull meshes loaded by its URDF importer [m]
#: (``gUrdfDefaultCollisionMargin``); verified against Bullet by the probe test.
MESH_MARGIN_M = 1e-3
#: Two volumes closer than this are always measured with ``getClosestPoints`` [m]. Skipping needs only
#: a proof that the pair is apart (distance > 0 > -tolerance); the margin adds the tolerances (at most
#: 2 mm, the base's) plus an allowance for the error of the forward kinematics (PyBullet reports frames
#: to float32 precision, about 1e-7 m) and of the distance formulas (under 1e-9 m).
PREFILTER_MARGIN_M = 5e-3

# getCollisionShapeData fields.
_SHAPE_TYPE, _SHAPE_DIMENSIONS, _SHAPE_FILE, _SHAPE_POSITION, _SHAPE_ORIENTATION = 2, 3, 4, 5, 6
# getLinkState fields: the inertial frame in the link frame.
_LOCAL_INERTIAL_POSITION, _LOCAL_INERTIAL_ORIENTATION = 2, 3


class Capsule(NamedTuple):
    """Points within ``radius`` [m] of the segment ``a``-``b`` [m] (3,) in some frame; a sphere if a == b."""

    a: FloatArray
    b: FloatArray
    radius: float


def rotation(quat_xyzw: tuple[float, ...] | list[float]) -> FloatArray:
    """The 3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    return np.array(pybullet.getMatrixFromQuaternion(quat_xyzw), dtype=float).reshape(3, 3)


def transform(position: tuple[float, ...], quat_xyzw: tuple[float, ...], points: FloatArray) -> FloatArray:
    """Points (M, 3) [m] mapped from a frame into its parent, given the frame's pose in the parent."""
    result: FloatArray = points @ rotation(quat_xyzw).T + np.asarray(position, dtype=float)
    return result


@functools.lru_cache(maxsize=64)
def obj_vertices(path: str) -> FloatArray:
    """The vertices (M, 3) of a Wavefront ``.obj`` file, unscaled (read-only array)."""
    rows = []
    with Path(path).open(encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("v "):
                rows.append([float(x) for x in line.split()[1:4]])
    out = np.array(rows, dtype=float).reshape(-1, 3)
    out.setflags(write=False)
    return out


def shape_points(shape: tuple[object, ...]) -> tuple[FloatArray, FloatArray] | None:
    """Balls (centres (M, 3) [m], radii (M,) [m]) whose convex hull contains one collision shape.

    ``shape`` is one record of ``getCollisionShapeData``; the centres are in the frame the record's
    local frame refers to (the link's inertial frame). None for unbounded or unreadable shapes.
    """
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
        centres, radius = vertices * dims, MESH_MARGIN_M
    elif kind == pybullet.GEOM_BOX:
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        centres, radius = signs * (dims / 2), 0.0
    elif kind == pybullet.GEOM_SPHERE:
        centres, radius = np.zeros((1, 3)), float(dims[0])
    elif kind in (pybullet.GEOM_CYLINDER, pybullet.GEOM_CAPSULE):
        half = float(dims[0]) / 2
        centres, radius = np.array([[0.0, 0.0, -half], [0.0, 0.0, half]]), float(dims[1])
    else:
        return None
    pos, quat = shape[_SHAPE_POSITION], shape[_SHAPE_ORIENTATION]
    return transform(pos, quat, centres), np.full(len(centres), radius)  # type: ignore[arg-type]


def point_segment_distance(p: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """Distances [m] from points (M, 3) to the segment a-b (3,)."""
    d = b - a
    dd = float(d @ d)
    t = np.zeros(len(p)) if dd == 0.0 else np.clip((p - a) @ d / dd, 0.0, 1.0)
    result: FloatArray = np.linalg.norm(p - (a + t[:, None] * d), axis=1)
    return result


def _minimax_centre(points: FloatArray, extras: FloatArray, iterations: int = 150) -> FloatArray:
    """A centre that roughly minimises max_i |p_i - c| + e_i (Badoiu-Clarkson steps; any c is sound)."""
    c: FloatArray = (points.min(axis=0) + points.max(axis=0)) / 2
    for k in range(iterations):
        far = int(np.argmax(np.linalg.norm(points - c, axis=1) + extras))
        c = c + (points[far] - c) / (k + 2)
    return c


def fit_capsule(points: FloatArray, extras: FloatArray) -> Capsule:
    """A small capsule containing every ball ``B(points[i], extras[i])`` (see docs/safety.md).

    Tries a sphere and capsules along the principal axis, keeps the smallest by volume; whatever the
    choice, the radius is the exact ``max_i dist(p_i, segment) + e_i`` (plus 1 nm of rounding slack).
    Kept on disk across runs (:mod:`.geomcache`): the same links are fitted in every run.
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    extras = np.ascontiguousarray(extras, dtype=np.float64)
    key = np.array(points.shape, dtype=np.int64).tobytes() + points.tobytes() + extras.tobytes()
    return cached("capsule", key, lambda: _fit_capsule(points, extras))


def _fit_capsule(points: FloatArray, extras: FloatArray) -> Capsule:
    best: tuple[float, FloatArray, FloatArray] | None = None

    def consider(a: FloatArray, b: FloatArray) -> None:
        nonlocal best
        r = float(np.max(point_segment_distance(points, a, b) + extras))
        volume = np.pi * r * r * float(np.linalg.norm(b - a)) + 4 / 3 * np.pi * r**3
        if best is None or volume < best[0]:
            best = (volume, a, b)

    c = _minimax_centre(points, extras)
    consider(c, c.copy())
    if len(points) > 1:
        mean = points.mean(axis=0)
        _, vectors = np.linalg.eigh(np.cov((points - mean).T))
        u = vectors[:, -1]
        t = (points - mean) @ u
        perp = (points - mean) - t[:, None] * u
        origin = mean + _minimax_centre(perp, extras)  # the axis passes through the perpendicular centre
        t = (points - origin) @ u
        rho = np.linalg.norm((points - origin) - t[:, None] * u, axis=1) + extras
        r_sphere = float(np.max(np.linalg.norm(points - c, axis=1) + extras))
        for r in np.linspace(float(rho.max()), max(float(rho.max()), r_sphere), 40):
            half = np.sqrt(np.maximum((r - extras) ** 2 - (rho - extras) ** 2, 0.0))
            lo, hi = float(np.max(t - half)), float(np.min(t + half))
            s0, s1 = (hi, lo) if hi <= lo else ((lo + hi) / 2, (lo + hi) / 2)
            consider(origin + s0 * u, origin + s1 * u)
    assert best is not None
    _, a, b = best
    radius = float(np.max(point_segment_distance(points, a, b) + extras)) + 1e-9
    return Capsule(a, b, radius)


def _link_points(world: World, body: int, link: int) -> tuple[FloatArray, FloatArray] | None:
    """Balls containing every collision shape of one link, in its inertial frame; None if unbounded."""
    shapes = pybullet.getCollisionShapeData(body, link, physicsClientId=world.client)
    if not shapes:
        return None
    parts = [shape_points(s) for s in shapes]
    if any(p is None for p in parts):
        return None
    return np.vstack([p[0] for p in parts if p]), np.concatenate([p[1] for p in parts if p])


def _inertial_in_link(world: World, body: int, link: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The pose of a link's inertial frame in its URDF link frame (the base: in its inertial frame)."""
    if link == pb.BASE_LINK:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
    state = pybullet.getLinkState(body, link, physicsClientId=world.client)
    return tuple(state[_LOCAL_INERTIAL_POSITION]), tuple(state[_LOCAL_INERTIAL_ORIENTATION])


_JOINT_FIELDS = (1, 2, 13, 14, 15, 16)  # getJointInfo: name, type, axis, parent frame pose, parent index
_MODEL_KEYS: weakref.WeakKeyDictionary[World, tuple[object, ...]] = weakref.WeakKeyDictionary()
_LINK_CACHE: dict[tuple[object, ...], dict[int, Capsule | None]] = {}


def model_key(world: World) -> tuple[object, ...]:
    """Everything the robot's link geometry and kinematics depend on: collision shape data, joint
    frames and axes, inertial frames (a hashable tuple; worlds with the same robot share it)."""
    key = _MODEL_KEYS.get(world)
    if key is None:
        c, r = world.client, world.robot
        links = range(pb.BASE_LINK, pybullet.getNumJoints(r, physicsClientId=c))
        shapes = tuple(
            tuple(tuple(s[1:]) for s in pybullet.getCollisionShapeData(r, i, physicsClientId=c)) for i in links
        )
        joints = tuple(
            tuple(pybullet.getJointInfo(r, j, physicsClientId=c)[k] for k in _JOINT_FIELDS)
            for j in links
            if j != pb.BASE_LINK
        )
        inertial = tuple(tuple(pybullet.getDynamicsInfo(r, i, physicsClientId=c)[3:5]) for i in links)
        key = (shapes, joints, inertial, tuple(world.geometric_links))
        _MODEL_KEYS[world] = key
    return key


def link_capsules(world: World) -> dict[int, Capsule | None]:
    """For every robot link with geometry, a capsule in its URDF link frame (the base: in its inertial
    frame, whose world pose ``getBasePositionAndOrientation`` gives); None for an unbounded link.

    Computed once per robot model (:func:`model_key`) and process.
    """
    key = model_key(world)
    cached = _LINK_CACHE.get(key)
    if cached is not None:
        return cached
    out: dict[int, Capsule | None] = {}
    for link in world.geometric_links:
        balls = _link_points(world, world.robot, link)
        if balls is None:
            out[link] = None
            continue
        pos, quat = _inertial_in_link(world, world.robot, link)
        out[link] = fit_capsule(transform(pos, quat, balls[0]), balls[1])
    _LINK_CACHE[key] = out
    return out


_HELD_CACHE: weakref.WeakKeyDictionary[World, dict[Attachment, Capsule | None]] = weakref.WeakKeyDictionary()


def held_capsule(world: World) -> Capsule | None:
    """A capsule containing the held object in the ``panda_hand`` frame, or None (nothing held, or an
    unbounded shape). Uses the attachment's fixed hand offset, not the arm's current pose."""
    att = world.attached
    if att is None:
        return None
    if pybullet.getNumJoints(att.body, physicsClientId=world.client):
        return _held_capsule(world)  # links could move relative to each other: not cached
    cache = _HELD_CACHE.setdefault(world, {})
    if att not in cache:
        cache[att] = _held_capsule(world)
    return cache[att]


def _held_capsule(world: World) -> Capsule | None:
    att = world.attached
    assert att is not None
    c, body = world.client, att.body
    base_pos, base_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
    # World pose of the hand implied by the attachment: hand = object * inverse(object in hand).
    hand = pybullet.multiplyTransforms(
        base_pos, base_quat, *pybullet.invertTransform(att.position_in_hand_m, att.quat_in_hand_xyzw)
    )
    to_hand = pybullet.invertTransform(*hand)
    centres, radii = [], []
    for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=c)):
        balls = _link_points(world, body, link)
        if balls is None:
            if pybullet.getCollisionShapeData(body, link, physicsClientId=c):
                return None  # a shape we cannot bound
            continue
        if link == pb.BASE_LINK:
            frame = (base_pos, base_quat)  # the base's inertial frame
        else:
            state = pybullet.getLinkState(body, link, physicsClientId=c)
            frame = (state[0], state[1])  # the link's inertial frame
        pose = pybullet.multiplyTransforms(*to_hand, *frame)
        centres.append(transform(pose[0], pose[1], balls[0]))
        radii.append(balls[1])
    if not centres:
        return None
    return fit_capsule(np.vstack(centres), np.concatenate(radii))


class Boxes(NamedTuple):
    """Oriented boxes in the world frame [m]: centres (K, 3), rotations (K, 3, 3) (box axes as columns),
    half extents (K, 3)."""

    centre: FloatArray
    rotation: FloatArray
    half: FloatArray

    def aabb(self) -> tuple[FloatArray, FloatArray]:
        """The world AABBs of the boxes: lower (K, 3) and upper (K, 3) corners [m]."""
        reach = np.einsum("kij,kj->ki", np.abs(self.rotation), self.half)
        return self.centre - reach, self.centre + reach


def _primitive_half(shape: tuple[object, ...]) -> FloatArray | None:
    """Half extents [m] of the box around a primitive shape in its own frame (margins are inside Bullet's
    primitives); None for meshes and other shapes."""
    kind = int(shape[_SHAPE_TYPE])  # type: ignore[call-overload]
    dims: FloatArray = np.asarray(shape[_SHAPE_DIMENSIONS], dtype=np.float64)
    if kind == pybullet.GEOM_BOX:
        return dims / 2
    if kind == pybullet.GEOM_SPHERE:
        return np.full(3, dims[0])
    if kind == pybullet.GEOM_CYLINDER:
        return np.array([dims[1], dims[1], dims[0] / 2])
    if kind == pybullet.GEOM_CAPSULE:
        return np.array([dims[1], dims[1], dims[0] / 2 + dims[1]])
    return None


def body_boxes(world: World, body: int) -> Boxes:
    """Boxes containing the geometry of every link of an obstacle at its current pose.

    Boxes, spheres, cylinders and capsules get their own oriented box (the link's inertial frame
    composed with the shape's local frame); a link with any other shape (a mesh, say) gets Bullet's
    ``getAABB`` instead, which contains the shape with whatever margin Bullet gives it. As a check of
    the frame conventions, a link's oriented boxes must lie within its Bullet AABB (plus 1 mm), or the
    AABB is used.
    """
    c = world.client
    centres: list[FloatArray] = []
    rotations: list[FloatArray] = []
    halves: list[FloatArray] = []
    for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=c)):
        shapes = pybullet.getCollisionShapeData(body, link, physicsClientId=c)
        if not shapes:
            continue
        lo, hi = (np.asarray(x, dtype=float) for x in pybullet.getAABB(body, link, physicsClientId=c))
        if link == pb.BASE_LINK:
            frame = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
        else:
            state = pybullet.getLinkState(body, link, physicsClientId=c)
            frame = (state[0], state[1])
        parts = [_primitive_half(s) for s in shapes]
        if all(h is not None for h in parts):
            poses = [pybullet.multiplyTransforms(*frame, s[_SHAPE_POSITION], s[_SHAPE_ORIENTATION]) for s in shapes]
            boxes = Boxes(
                np.array([p[0] for p in poses], dtype=float),
                np.array([rotation(p[1]) for p in poses]),
                np.array(parts, dtype=float),
            )
            box_lo, box_hi = boxes.aabb()
            if np.all(box_lo >= lo - 1e-3) and np.all(box_hi <= hi + 1e-3):
                centres += list(boxes.centre)
                rotations += list(boxes.rotation)
                halves += list(boxes.half)
                continue
        centres.append((lo + hi) / 2)
        rotations.append(np.eye(3))
        halves.append((hi - lo) / 2)
    return Boxes(
        np.array(centres, dtype=float).reshape(-1, 3),
        np.array(rotations, dtype=float).reshape(-1, 3, 3),
        np.array(halves, dtype=float).reshape(-1, 3),
    )
