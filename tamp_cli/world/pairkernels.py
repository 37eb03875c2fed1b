"""Compiled lower bounds [m] of one tested pair's distance at one posed state, refined level by level.

Used by :mod:`.statekernels` (the model arrays are described there): a part against an obstacle unit
(:func:`obstacle_bound`) or against another part (:func:`pair_bound`); each starts from the bounding balls,
then the covering balls, then GJK on the hulls (:mod:`.kernels`), and stops refining once the bound reaches
what the caller needs.
"""

from __future__ import annotations

import math

from numba import njit

from tamp_cli.world.kernels import KIND_HULL, KIND_POINT, KIND_SEGMENT, point_aabb, point_piece, separation


@njit(cache=True)
def _growth(piece_i, piece_f, c):
    kind = piece_i[c, 0]
    if kind in (KIND_POINT, KIND_SEGMENT, KIND_HULL):
        return piece_f[c, 3]
    return 0.0


@njit(cache=True)
def _start(piece_i, pose, verts, c):
    """A point of piece ``c``'s core in the world (its first vertex, or its centre)."""
    v0 = piece_i[c, 2]
    if piece_i[c, 0] == KIND_HULL and piece_i[c, 3] > v0:
        x, y, z = verts[v0, 0], verts[v0, 1], verts[v0, 2]
        return (
            pose[c, 0] * x + pose[c, 1] * y + pose[c, 2] * z + pose[c, 9],
            pose[c, 3] * x + pose[c, 4] * y + pose[c, 5] * z + pose[c, 10],
            pose[c, 6] * x + pose[c, 7] * y + pose[c, 8] * z + pose[c, 11],
        )
    return pose[c, 9], pose[c, 10], pose[c, 11]


@njit(cache=True)
def _gjk(ca, cb, piece_i, piece_f, pose, verts, enough, hopeless, w, g, hint, t):
    """Lower bound [m] of the distance between pieces ``ca`` and ``cb``, growths subtracted."""
    grow = _growth(piece_i, piece_f, ca) + _growth(piece_i, piece_f, cb)
    ax, ay, az = _start(piece_i, pose, verts, ca)
    bx, by, bz = _start(piece_i, pose, verts, cb)
    core = separation(
        ca, cb, piece_i, piece_f, pose, verts, ax - bx, ay - by, az - bz, enough + grow, hopeless + grow, w, g, hint, t
    )
    return core - grow


@njit(cache=True)
def obstacle_bound(
    p,
    u,
    need,
    need_gjk,
    margin,
    part_i,
    part_f,
    ball,
    wc,
    bc,
    piece_i,
    piece_f,
    pose,
    verts,
    unit_i,
    unit_f,
    w,
    g,
    hint,
    t,
):
    """Lower bound [m] of part ``p`` against obstacle unit ``u``, refined until it reaches ``need``."""
    lb = point_aabb(bc[p, 0], bc[p, 1], bc[p, 2], unit_f, u) - part_f[p, 3]
    if lb >= need:
        return lb
    best = 1e300
    for c in range(unit_i[u, 0], unit_i[u, 1]):
        grow = _growth(piece_i, piece_f, c)
        kind = piece_i[c, 0]
        d1 = 1e300
        for b in range(part_i[p, 1], part_i[p, 2]):
            d = point_piece(wc[b, 0], wc[b, 1], wc[b, 2], kind, pose, piece_f, c) - grow - ball[b, 3]
            if d < d1:
                d1 = d
        if d1 < need_gjk:
            # The part's hulls: the bound is the smallest of theirs (each at least its GJK bound).
            d2 = 1e300
            for h in range(part_i[p, 3], part_i[p, 4]):
                d = _gjk(h, c, piece_i, piece_f, pose, verts, need, max(d1, margin), w, g, hint, t)
                if d < d2:
                    d2 = d
            d1 = max(d1, d2)
        if d1 < best:
            best = d1
        if best <= margin:
            break  # the state is not cleared, whatever the other pieces give
    return max(lb, best)


@njit(cache=True)
def pair_bound(
    pa, pb, need, need_gjk, margin, part_i, part_f, ball, wc, bc, piece_i, piece_f, pose, verts, w, g, hint, t
):
    """Lower bound [m] of part ``pa`` against part ``pb``, refined until it reaches ``need``."""
    dx, dy, dz = bc[pa, 0] - bc[pb, 0], bc[pa, 1] - bc[pb, 1], bc[pa, 2] - bc[pb, 2]
    lb = math.sqrt(dx * dx + dy * dy + dz * dz) - part_f[pa, 3] - part_f[pb, 3]
    if lb >= need:
        return lb
    d1 = 1e300
    for i in range(part_i[pa, 1], part_i[pa, 2]):
        for j in range(part_i[pb, 1], part_i[pb, 2]):
            ex, ey, ez = wc[i, 0] - wc[j, 0], wc[i, 1] - wc[j, 1], wc[i, 2] - wc[j, 2]
            d = math.sqrt(ex * ex + ey * ey + ez * ez) - ball[i, 3] - ball[j, 3]
            if d < d1:
                d1 = d
    lb = max(lb, d1)
    if lb >= need_gjk:
        return lb
    best = 1e300
    for ha in range(part_i[pa, 3], part_i[pa, 4]):
        for hb in range(part_i[pb, 3], part_i[pb, 4]):
            d = _gjk(ha, hb, piece_i, piece_f, pose, verts, need, max(lb, margin), w, g, hint, t)
            if d < best:
                best = d
    return max(lb, best)
