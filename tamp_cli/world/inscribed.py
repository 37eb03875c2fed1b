"""Geometry provably *inside* PyBullet's collision shapes: the inner bound that proves collisions.

The bound-first checker (:mod:`.boundcheck`) clears a pair when volumes that contain both shapes are apart.
This module gives the opposite direction: volumes that the shapes contain, so that a penetration between
them proves one between the shapes. Penetration depth (the shortest translation that separates two sets)
only grows with the sets, so if the inner volumes of a pair penetrate deeper than the tolerance plus a slack
for PyBullet's own error (:data:`PROOF_SLACK_M`), PyBullet's ``getClosestPoints`` reports a distance below
``-tolerance`` for that pair, and the state collides without asking it.

The inner volumes
-----------------
* **Moving parts** (robot links, the held object): balls. For a mesh, PyBullet builds one convex hull of
  the ``.obj``'s vertices grown by its 1 mm margin when the file holds one group (``createConvexHullFromShapes``
  makes one hull per ``o``/``g`` group); every ball whose centre's distance to each face
  plane of ``conv(vertices)`` is at least its radius lies inside it. Meshes with several groups get no balls.
  A box or cylinder is a solid whose edges Bullet rounds by its collision margin (1 mm, measured; twice that
  is assumed, :data:`ROUNDING_M`), so the shape contains every ball of radius at least :func:`rounding_m` inside
  the solid (a ball of radius ``R`` inside a convex solid lies in the solid shrunk by ``R`` and grown by ``R``).
  A cylinder is replaced by the prism on a 16-gon inscribed in its end discs. A sphere is its own ball; a
  capsule gets balls of its radius along its axis.
* **Obstacles**: their primitives with edges rounded by :func:`rounding_m` (a box shrunk by ``R`` and grown
  by ``R``, which PyBullet's box contains). A ball of radius ``r`` whose centre has signed distance ``s`` to
  such a solid penetrates it by exactly ``r - s``. Obstacle meshes get no inner volume.

The balls are picked from a grid of candidate centres 1 cm apart inside the solid, largest first, skipping
candidates whose centre lies inside a ball already picked, at most :data:`MAX_BALLS_PER_SHAPE` per shape.
Each radius is the centre's smallest face distance less 1 µm (rounding). ``tests/world/test_inscribed.py``
checks, with probes, that PyBullet finds every ball inside its shape.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pybullet
from scipy.spatial import ConvexHull, QhullError

from tamp_cli.world import pb
from tamp_cli.world.bounds import obj_vertices, rotation
from tamp_cli.world.covers import held_link_in_hand, hull_vertices, inertial_in_link
from tamp_cli.world.geomcache import cached, digest_of_file
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

#: A proof needs the inner volumes to penetrate this much deeper than the tolerance [m], for PyBullet's own
#: error. Measured: no proven depth came within 0.19 mm of PyBullet's depth of the pair, over 141,649 pairs
#: in every shipped scene (``benchmarks/checker_agreement.py``, ``proof_excess_max_m``).
PROOF_SLACK_M = 1e-3
#: Edges of boxes and cylinders are assumed rounded by this much [m]: twice the 1 mm margin Bullet gives
#: them (measured for URDF and ``createCollisionShapeArray`` shapes, ``tests/world/test_inscribed.py``).
ROUNDING_M = 2e-3
#: Candidate ball centres are this far apart [m].
GRID_M = 0.01
#: At most this many balls per collision shape.
MAX_BALLS_PER_SHAPE = 8
#: Balls smaller than this are not kept [m].
MIN_RADIUS_M = 2e-3
_ROUNDING_SLACK_M = 1e-6
_CYLINDER_SIDES = 16
# getCollisionShapeData fields.
_SHAPE_TYPE, _SHAPE_DIMENSIONS, _SHAPE_FILE, _SHAPE_POSITION, _SHAPE_ORIENTATION = 2, 3, 4, 5, 6
#: Kinds of obstacle primitives in :class:`InnerSolids`.
SOLID_BOX, SOLID_CYLINDER, SOLID_POINT, SOLID_SEGMENT = 0, 1, 2, 3


def rounding_m(half_extents: FloatArray) -> float:
    """The rounding radius assumed for a box or cylinder [m]: :data:`ROUNDING_M`, or the solid's smallest
    half extent if that is smaller (a margin cannot exceed it)."""
    return min(ROUNDING_M, float(np.min(half_extents)))


def _single_group(path: str) -> bool:
    """True when the ``.obj`` file makes one convex hull in PyBullet: at most one ``o``/``g`` group (each
    group becomes a hull of its own; materials do not split one: ``link6.obj``, 17 materials, is one hull,
    probed inside where no material's own hull reaches)."""
    groups = 0
    with Path(path).open(encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith(("o ", "g ")):
                groups += 1
    return groups <= 1


def _polytope_balls(normals: FloatArray, offsets: FloatArray, points: FloatArray, min_radius: float) -> FloatArray:
    """Balls (M, 4) inside ``{x : normals x <= offsets}`` (unit normals), radius at least ``min_radius``,
    picked from a grid over the bounding box of ``points`` (see the module docstring)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    axes = [np.arange(lo[k] + (hi[k] - lo[k]) % GRID_M / 2, hi[k] + 1e-12, GRID_M) for k in range(3)]
    axes = [a if len(a) else np.array([(lo[k] + hi[k]) / 2]) for k, a in enumerate(axes)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    radius = (offsets[None, :] - grid @ normals.T).min(axis=1) - _ROUNDING_SLACK_M
    keep = radius >= max(min_radius, MIN_RADIUS_M)
    grid, radius = grid[keep], radius[keep]
    order = np.argsort(-radius, kind="stable")
    picked: list[int] = []
    for i in order.tolist():
        if len(picked) >= MAX_BALLS_PER_SHAPE:
            break
        if all(float(np.linalg.norm(grid[i] - grid[j])) >= radius[j] for j in picked):
            picked.append(i)
    return np.column_stack([grid[picked], radius[picked]]).reshape(-1, 4)


class Inner(NamedTuple):
    """Inner volumes of one link in some frame: balls (M, 4) (centre, radius [m]) and grown convex polytopes,
    each its vertices (V, 3) [m], face planes (F, 4) (unit normal ``n`` and offset ``b``: ``n . x <= b``) and
    growth ``g`` [m]: the shape contains the polytope grown by ``g`` (a ball of radius ``g`` about each of its
    points)."""

    balls: FloatArray
    polytopes: list[tuple[FloatArray, FloatArray, float]]

    def moved(self, pose: tuple[tuple[float, ...], tuple[float, ...]]) -> Inner:
        """The same volumes, mapped by ``pose`` (position, quaternion) into the parent frame."""
        r, t = rotation(pose[1]), np.asarray(pose[0], dtype=float)
        balls = np.column_stack([self.balls[:, :3] @ r.T + t, self.balls[:, 3]]).reshape(-1, 4)
        polys = []
        for verts, planes, grow in self.polytopes:
            normals = planes[:, :3] @ r.T
            polys.append((verts @ r.T + t, np.column_stack([normals, planes[:, 3] + normals @ t]), grow))
        return Inner(balls, polys)


_NOTHING = Inner(np.zeros((0, 4)), [])


@functools.lru_cache(maxsize=256)
def _mesh_inner(path: str, scale: tuple[float, float, float]) -> Inner:
    # Also kept on disk across runs (:mod:`.geomcache`), by the file's content: the same meshes every run.
    if not os.path.isfile(path):
        return _mesh_inner_of(path, scale)
    key = digest_of_file(path) + path.lower().encode() + np.array(scale, dtype=np.float64).tobytes()
    return cached("mesh_inner", key, lambda: _mesh_inner_of(path, scale))


def _mesh_inner_of(path: str, scale: tuple[float, float, float]) -> Inner:
    if not path.lower().endswith(".obj") or not _single_group(path):
        return _NOTHING
    points = hull_vertices(obj_vertices(path) * np.asarray(scale))
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return _NOTHING
    normals, offsets = hull.equations[:, :3], -hull.equations[:, 3]
    # Qhull's planes hold every point to 1 nm (hull_vertices checks it); moved in by 1 nm, depths measured
    # against them never exceed the depth inside conv(points).
    planes = np.column_stack([normals, offsets - 1e-9])
    return Inner(_polytope_balls(normals, offsets, points, 0.0), [(points, planes, 0.0)])


def _box_balls(half: FloatArray) -> FloatArray:
    normals = np.vstack([np.eye(3), -np.eye(3)])
    offsets = np.concatenate([half, half])
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float) * half
    return _polytope_balls(normals, offsets, corners, rounding_m(half))


def _cylinder_balls(radius: float, half: float) -> FloatArray:
    angle = 2 * np.pi * (np.arange(_CYLINDER_SIDES) + 0.5) / _CYLINDER_SIDES
    side = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(_CYLINDER_SIDES)])
    normals = np.vstack([side, [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]])
    # The inscribed 16-gon: its corners on the circle, its sides radius * cos(pi / 16) from the axis.
    offsets = np.concatenate([np.full(_CYLINDER_SIDES, radius * math.cos(math.pi / _CYLINDER_SIDES)), [half, half]])
    corners = np.array([[x, y, z] for x in (-radius, radius) for y in (-radius, radius) for z in (-half, half)])
    return _polytope_balls(normals, offsets, corners, rounding_m(np.array([radius, half])))


def shape_inner(shape: tuple[object, ...]) -> Inner:
    """The inner volumes of one ``getCollisionShapeData`` record's shape, in the frame the record refers to
    (the link's inertial frame); none for shapes that cannot be proven. Meshes and boxes get a polytope (a
    box: its core, grown by the rounding)."""
    kind = int(shape[_SHAPE_TYPE])  # type: ignore[call-overload]
    dims = np.asarray(shape[_SHAPE_DIMENSIONS], dtype=float)
    if kind == pybullet.GEOM_MESH:
        try:
            path = bytes(shape[_SHAPE_FILE]).decode()  # type: ignore[call-overload]
            inner = _mesh_inner(path, (float(dims[0]), float(dims[1]), float(dims[2])))
        except (OSError, ValueError, UnicodeDecodeError):
            return _NOTHING
    elif kind == pybullet.GEOM_BOX:
        # The box shrunk by its rounding and grown by it again: inside the rounded box.
        half = dims / 2
        grow = rounding_m(half)
        core = half - grow
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        planes = np.column_stack([np.vstack([np.eye(3), -np.eye(3)]), np.concatenate([core, core])])
        inner = Inner(_box_balls(half), [(signs * core, planes, grow - _ROUNDING_SLACK_M)])
    elif kind == pybullet.GEOM_CYLINDER:
        inner = Inner(_cylinder_balls(float(dims[1]), float(dims[0]) / 2), [])
    elif kind == pybullet.GEOM_SPHERE:
        inner = Inner(np.array([[0.0, 0.0, 0.0, float(dims[0]) - _ROUNDING_SLACK_M]]), [])
    elif kind == pybullet.GEOM_CAPSULE:
        half, r = float(dims[0]) / 2, float(dims[1])
        n = min(MAX_BALLS_PER_SHAPE, 1 + math.ceil(2 * half / max(r, 1e-9)))
        z = np.linspace(-half, half, n)
        inner = Inner(np.column_stack([np.zeros((n, 2)), z, np.full(n, r - _ROUNDING_SLACK_M)]), [])
    else:
        return _NOTHING
    return inner.moved((shape[_SHAPE_POSITION], shape[_SHAPE_ORIENTATION]))  # type: ignore[arg-type]


def _link_inner(world: World, body: int, link: int, pose: tuple[tuple[float, ...], tuple[float, ...]]) -> Inner:
    parts = [
        shape_inner(s).moved(pose) for s in pybullet.getCollisionShapeData(body, link, physicsClientId=world.client)
    ]
    balls = np.vstack([p.balls for p in parts]) if parts else np.zeros((0, 4))
    return Inner(balls, [poly for p in parts for poly in p.polytopes])


def robot_link_inner(world: World, link: int) -> Inner:
    """Inner volumes of a robot link in its URDF link frame (the base: its inertial frame)."""
    return _link_inner(world, world.robot, link, inertial_in_link(world, world.robot, link))


def held_link_inner(world: World, link: int) -> Inner:
    """Inner volumes of one link of the held object, in the ``panda_hand`` frame."""
    att = world.attached
    assert att is not None
    return _link_inner(world, att.body, link, held_link_in_hand(world, link))


class InnerArrays(NamedTuple):
    """The inner volumes of one bound model, in the kernels' argument order (:mod:`.proofkernels`).

    ``in_part`` (P, 2) first and end ball of each moving part, ``in_ball`` (I, 4) centre in the part's frame
    and radius [m]; ``in_unit`` (U, 2) first and end solid of each obstacle unit, ``in_kind`` (K,) its kind
    (``SOLID_*``), ``in_f`` (K, 16) rotation (row-major, local to world), centre, core dimensions (box: half
    extents; cylinder: radius, half height; segment: half length) and rounding radius [m]; ``in_wc`` (I, 3)
    scratch; ``in_poly_part`` (P, 2) first and end polytope of each part, ``in_poly`` (Y, 4) first and end
    vertex and plane of each, ``in_poly_g`` (Y,) its growth [m], ``in_vert`` (V, 3) and ``in_plane`` (F, 4) in
    the part's frame."""

    in_part: npt.NDArray[np.int64]
    in_ball: FloatArray
    in_unit: npt.NDArray[np.int64]
    in_kind: npt.NDArray[np.int64]
    in_f: FloatArray
    in_wc: FloatArray
    in_poly_part: npt.NDArray[np.int64]
    in_poly: npt.NDArray[np.int64]
    in_poly_g: FloatArray
    in_vert: FloatArray
    in_plane: FloatArray


def inner_arrays(world: World, part_keys: list[tuple[int, int]], unit_keys: list[tuple[int, int]]) -> InnerArrays:
    """The inner volumes of a bound model's parts (robot links in their link frames, the held object's links
    in the hand frame) and obstacle units, each given as (body, link)."""
    inners = [robot_link_inner(world, link) if body == world.robot else held_link_inner(world, link)
              for body, link in part_keys]  # fmt: skip
    balls = [i.balls for i in inners]
    polys = [i.polytopes for i in inners]
    poly_ends = np.cumsum([0] + [len(p) for p in polys])
    flat_polys = [poly for p in polys for poly in p]
    vert_ends = np.cumsum([0] + [len(v) for v, _, _ in flat_polys])
    plane_ends = np.cumsum([0] + [len(f) for _, f, _ in flat_polys])
    solids = [obstacle_solids(world, body, link) for body, link in unit_keys]
    ends = np.cumsum([0] + [len(b) for b in balls])
    solid_ends = np.cumsum([0] + [len(s) for s in solids])
    flat = [row for rows in solids for row in rows]
    ball = np.vstack(balls) if balls else np.zeros((0, 4))
    return InnerArrays(
        np.column_stack([ends[:-1], ends[1:]]).astype(np.int64).reshape(-1, 2),
        np.ascontiguousarray(ball, dtype=float).reshape(-1, 4),
        np.column_stack([solid_ends[:-1], solid_ends[1:]]).astype(np.int64).reshape(-1, 2),
        np.array([k for k, _ in flat], dtype=np.int64),
        np.array([f for _, f in flat], dtype=float).reshape(-1, 16),
        np.zeros((len(ball), 3)),
        np.column_stack([poly_ends[:-1], poly_ends[1:]]).astype(np.int64).reshape(-1, 2),
        np.column_stack([vert_ends[:-1], vert_ends[1:], plane_ends[:-1], plane_ends[1:]])
        .astype(np.int64)
        .reshape(-1, 4),
        np.array([g for _, _, g in flat_polys], dtype=float),
        np.ascontiguousarray(np.vstack([v for v, _, _ in flat_polys]) if flat_polys else np.zeros((0, 3))),
        np.ascontiguousarray(np.vstack([f for _, f, _ in flat_polys]) if flat_polys else np.zeros((0, 4))),
    )


def obstacle_solids(world: World, body: int, link: int) -> list[tuple[int, FloatArray]]:
    """The rounded primitives inside one obstacle link, as (kind, row of ``in_f``, see :class:`InnerArrays`);
    none when the link has a mesh or its primitives do not lie inside Bullet's AABB of the link (1 mm)."""
    c = world.client
    shapes = pybullet.getCollisionShapeData(body, link, physicsClientId=c)
    if link == pb.BASE_LINK:
        frame = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
    else:
        state = pybullet.getLinkState(body, link, physicsClientId=c)
        frame = (state[0], state[1])
    lo_b, hi_b = (np.asarray(x, dtype=float) for x in pybullet.getAABB(body, link, physicsClientId=c))
    out: list[tuple[int, FloatArray]] = []
    for shape in shapes:
        kind = int(shape[_SHAPE_TYPE])
        dims = np.asarray(shape[_SHAPE_DIMENSIONS], dtype=float)
        pos, quat = pybullet.multiplyTransforms(*frame, shape[_SHAPE_POSITION], shape[_SHAPE_ORIENTATION])
        r = rotation(quat)
        if kind == pybullet.GEOM_BOX:
            half = dims / 2
            rr = rounding_m(half)
            solid, core, reach = SOLID_BOX, half - rr, np.abs(r) @ half
        elif kind == pybullet.GEOM_CYLINDER:
            radius, half_h = float(dims[1]), float(dims[0]) / 2
            rr = rounding_m(np.array([radius, half_h]))
            solid, core = SOLID_CYLINDER, np.array([radius - rr, half_h - rr, 0.0])
            reach = np.abs(r) @ np.array([radius, radius, half_h])
        elif kind == pybullet.GEOM_SPHERE:
            rr = float(dims[0])
            solid, core, reach = SOLID_POINT, np.zeros(3), np.full(3, rr)
        elif kind == pybullet.GEOM_CAPSULE:
            rr = float(dims[1])
            solid, core = SOLID_SEGMENT, np.array([float(dims[0]) / 2, 0.0, 0.0])
            reach = np.abs(r[:, 2]) * float(dims[0]) / 2 + rr
        else:
            return []
        t = np.asarray(pos, dtype=float)
        if np.any(t - reach < lo_b - 1e-3) or np.any(t + reach > hi_b + 1e-3):
            return []  # not where Bullet has the link: prove nothing there
        out.append((solid, np.concatenate([r.reshape(9), t, core, [rr]])))
    return out
