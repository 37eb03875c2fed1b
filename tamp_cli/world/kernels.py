"""Compiled geometry kernels of the bound-first checker: forward kinematics, exact point distances, support
functions and a GJK that returns proven lower bounds.

Everything is plain loops over flat arrays, compiled by numba (``cache=True``: compiled once per machine,
then loaded from ``__pycache__``); no kernel allocates or slices inside its loops. A convex *piece* is a
row of ``pose`` (C, 12): its rotation (row-major) and translation in the world at the current state, with
``piece_i`` (C, 4) (kind, frame or -1 when fixed in the world, first and end vertex) and ``piece_f``
(C, 4) (dimensions, growth [m]). Kinds:

* :data:`KIND_BOX` (half extents), :data:`KIND_CYLINDER` (radius, half height, along local z): solids
  whose collision margin Bullet keeps inside them, growth 0;
* :data:`KIND_POINT` (a sphere's centre) and :data:`KIND_SEGMENT` (a capsule's axis, half height along
  local z), grown by the radius;
* :data:`KIND_HULL`: the convex hull of vertices given in the piece's frame, grown by the growth (a
  mesh: Bullet's margin); its dimensions are the half extents of a box about the frame that contains
  the hull's vertices.

GJK only *chooses directions*. For a direction ``v`` the bound it returns is
``(min over A of v.x - max over B of v.x) / |v|``, computed exactly from the vertices and the primitives'
support functions: a lower bound of the distance for any ``v`` (the slab between the two supporting
planes separates the pieces), so the bound is sound however well GJK converges.
"""

from __future__ import annotations

import math

from numba import njit

KIND_BOX, KIND_CYLINDER, KIND_POINT, KIND_SEGMENT, KIND_HULL = 0, 1, 2, 3, 4
_GJK_ITERATIONS = 32
#: GJK stops once its lower and upper bounds are this close [m].
GJK_GAP_M = 1e-4
#: Scratch floats :func:`separation` needs.
GJK_SCRATCH = 32


# ---------------------------------------------------------------------------------------- kinematics
@njit(cache=True)
def forward(q, base, steps_i, steps_c, rot, org):
    """Fill ``rot`` (F, 3, 3) and ``org`` (F, 3) with the link frames at ``q`` [rad].

    ``base`` (12,): frame 0 (rotation row-major, translation); ``steps_i`` (S, 3): frame, parent frame,
    joint column (-1: fixed); ``steps_c`` (S, 30): ``c0``, ``c1``, ``c2`` (3x3 each) and ``t`` with
    ``R_i = R_p (c0 + cos q c1 + sin q c2)``, ``o_i = o_p + R_p t`` (see :class:`.Kinematics`).
    """
    for a in range(3):
        for b in range(3):
            rot[0, a, b] = base[3 * a + b]
        org[0, a] = base[9 + a]
    for s in range(steps_i.shape[0]):
        i, p, col = steps_i[s, 0], steps_i[s, 1], steps_i[s, 2]
        cq, sq = 1.0, 0.0
        if col >= 0:
            cq, sq = math.cos(q[col]), math.sin(q[col])
        for a in range(3):
            p0, p1, p2 = rot[p, a, 0], rot[p, a, 1], rot[p, a, 2]
            for b in range(3):
                if col >= 0:
                    m0 = steps_c[s, b] + cq * steps_c[s, 9 + b] + sq * steps_c[s, 18 + b]
                    m1 = steps_c[s, 3 + b] + cq * steps_c[s, 12 + b] + sq * steps_c[s, 21 + b]
                    m2 = steps_c[s, 6 + b] + cq * steps_c[s, 15 + b] + sq * steps_c[s, 24 + b]
                else:
                    m0, m1, m2 = steps_c[s, b], steps_c[s, 3 + b], steps_c[s, 6 + b]
                rot[i, a, b] = p0 * m0 + p1 * m1 + p2 * m2
            org[i, a] = org[p, a] + p0 * steps_c[s, 27] + p1 * steps_c[s, 28] + p2 * steps_c[s, 29]


@njit(cache=True)
def frame_pose(rot, org, frame, pose, c):
    """Copy frame ``frame``'s rotation and origin into row ``c`` of ``pose``."""
    for a in range(3):
        for b in range(3):
            pose[c, 3 * a + b] = rot[frame, a, b]
        pose[c, 9 + a] = org[frame, a]


# ---------------------------------------------------------------------------------------- distances
@njit(cache=True)
def point_aabb(x, y, z, box, u):
    """Distance [m] from (x, y, z) to the AABB ``box[u]`` = (lo xyz, hi xyz)."""
    gx = max(box[u, 0] - x, x - box[u, 3], 0.0)
    gy = max(box[u, 1] - y, y - box[u, 4], 0.0)
    gz = max(box[u, 2] - z, z - box[u, 5], 0.0)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@njit(cache=True)
def point_piece(x, y, z, kind, pose, piece_f, c):
    """Exact distance [m] from (x, y, z) to the core of piece ``c`` (before its growth); a hull is
    measured against its box."""
    d0, d1, d2 = x - pose[c, 9], y - pose[c, 10], z - pose[c, 11]
    lx = pose[c, 0] * d0 + pose[c, 3] * d1 + pose[c, 6] * d2
    ly = pose[c, 1] * d0 + pose[c, 4] * d1 + pose[c, 7] * d2
    lz = pose[c, 2] * d0 + pose[c, 5] * d1 + pose[c, 8] * d2
    if kind in (KIND_BOX, KIND_HULL):
        gx = max(abs(lx) - piece_f[c, 0], 0.0)
        gy = max(abs(ly) - piece_f[c, 1], 0.0)
        gz = max(abs(lz) - piece_f[c, 2], 0.0)
        return math.sqrt(gx * gx + gy * gy + gz * gz)
    if kind == KIND_CYLINDER:
        gr = max(math.sqrt(lx * lx + ly * ly) - piece_f[c, 0], 0.0)
        gz = max(abs(lz) - piece_f[c, 1], 0.0)
        return math.sqrt(gr * gr + gz * gz)
    if kind == KIND_SEGMENT:
        gz = max(abs(lz) - piece_f[c, 1], 0.0)
        return math.sqrt(lx * lx + ly * ly + gz * gz)
    return math.sqrt(lx * lx + ly * ly + lz * lz)


@njit(cache=True)
def support(kind, pose, piece_f, c, verts, v0, v1, dx, dy, dz):
    """A point of piece ``c``'s core that maximises ``d . x`` (world frame), as a tuple."""
    l0 = pose[c, 0] * dx + pose[c, 3] * dy + pose[c, 6] * dz
    l1 = pose[c, 1] * dx + pose[c, 4] * dy + pose[c, 7] * dz
    l2 = pose[c, 2] * dx + pose[c, 5] * dy + pose[c, 8] * dz
    x0 = x1 = x2 = 0.0
    if kind == KIND_BOX:
        x0 = piece_f[c, 0] if l0 >= 0.0 else -piece_f[c, 0]
        x1 = piece_f[c, 1] if l1 >= 0.0 else -piece_f[c, 1]
        x2 = piece_f[c, 2] if l2 >= 0.0 else -piece_f[c, 2]
    elif kind == KIND_CYLINDER:
        n = math.sqrt(l0 * l0 + l1 * l1)
        if n > 0.0:
            x0 = piece_f[c, 0] * l0 / n
            x1 = piece_f[c, 0] * l1 / n
        x2 = piece_f[c, 1] if l2 >= 0.0 else -piece_f[c, 1]
    elif kind == KIND_SEGMENT:
        x2 = piece_f[c, 1] if l2 >= 0.0 else -piece_f[c, 1]
    elif kind == KIND_HULL:
        best = -1e300
        k = v0
        for j in range(v0, v1):
            s = l0 * verts[j, 0] + l1 * verts[j, 1] + l2 * verts[j, 2]
            if s > best:
                best = s
                k = j
        x0, x1, x2 = verts[k, 0], verts[k, 1], verts[k, 2]
    wx = pose[c, 0] * x0 + pose[c, 1] * x1 + pose[c, 2] * x2 + pose[c, 9]
    wy = pose[c, 3] * x0 + pose[c, 4] * x1 + pose[c, 5] * x2 + pose[c, 10]
    wz = pose[c, 6] * x0 + pose[c, 7] * x1 + pose[c, 8] * x2 + pose[c, 11]
    return wx, wy, wz


# ---------------------------------------------------------------------------------------- GJK
@njit(cache=True)
def _closest_on_simplex(w, m, g):
    """Reduce the simplex ``w[:m]`` (rows of 3) to the face holding its point closest to the origin and
    return (new size, closest point). Every subset is tried (at most 15): of the projections of the origin
    on the subsets' affine hulls with non-negative barycentric coordinates, the shortest is the closest
    point. ``g`` is scratch (at least 16 floats)."""
    best = 1e300
    best_mask = 1
    bx = by = bz = 0.0
    for mask in range(1, 1 << m):
        k = 0
        for j in range(m):
            if mask & (1 << j):
                g[12 + k] = j
                k += 1
        i0 = int(g[12])
        p0x, p0y, p0z = w[i0, 0], w[i0, 1], w[i0, 2]
        l0 = 1.0
        l1 = l2 = l3 = 0.0
        if k >= 2:
            # x = p0 + sum_j mu_j e_j with x orthogonal to every e_j = p_j - p0: G mu = rhs.
            for a in range(k - 1):
                ia = int(g[13 + a])
                ex, ey, ez = w[ia, 0] - p0x, w[ia, 1] - p0y, w[ia, 2] - p0z
                g[9 + a] = -(ex * p0x + ey * p0y + ez * p0z)
                for b in range(k - 1):
                    ib = int(g[13 + b])
                    g[3 * a + b] = ex * (w[ib, 0] - p0x) + ey * (w[ib, 1] - p0y) + ez * (w[ib, 2] - p0z)
            if k == 2:
                if g[0] <= 1e-30:
                    continue
                l1 = g[9] / g[0]
            elif k == 3:
                det = g[0] * g[4] - g[1] * g[3]
                if abs(det) <= 1e-30:
                    continue
                l1 = (g[9] * g[4] - g[1] * g[10]) / det
                l2 = (g[0] * g[10] - g[3] * g[9]) / det
            else:
                c00, c01, c02 = g[4] * g[8] - g[5] * g[7], g[3] * g[8] - g[5] * g[6], g[3] * g[7] - g[4] * g[6]
                det = g[0] * c00 - g[1] * c01 + g[2] * c02
                if abs(det) <= 1e-30:
                    continue
                r0, r1, r2 = g[9], g[10], g[11]
                l1 = (r0 * c00 - g[1] * (r1 * g[8] - g[5] * r2) + g[2] * (r1 * g[7] - g[4] * r2)) / det
                l2 = (g[0] * (r1 * g[8] - g[5] * r2) - r0 * c01 + g[2] * (g[3] * r2 - r1 * g[6])) / det
                l3 = (g[0] * (g[4] * r2 - r1 * g[7]) - g[1] * (g[3] * r2 - r1 * g[6]) + r0 * c02) / det
            l0 = 1.0 - l1 - l2 - l3
        if l0 < 0.0 or l1 < 0.0 or l2 < 0.0 or l3 < 0.0:
            continue
        x, y, z = l0 * p0x, l0 * p0y, l0 * p0z
        if k >= 2:
            i1 = int(g[13])
            x, y, z = x + l1 * w[i1, 0], y + l1 * w[i1, 1], z + l1 * w[i1, 2]
        if k >= 3:
            i2 = int(g[14])
            x, y, z = x + l2 * w[i2, 0], y + l2 * w[i2, 1], z + l2 * w[i2, 2]
        if k >= 4:
            i3 = int(g[15])
            x, y, z = x + l3 * w[i3, 0], y + l3 * w[i3, 1], z + l3 * w[i3, 2]
        nn = x * x + y * y + z * z
        if nn < best:
            best, best_mask, bx, by, bz = nn, mask, x, y, z
    k = 0
    for j in range(m):
        if best_mask & (1 << j):
            if k != j:
                w[k, 0], w[k, 1], w[k, 2] = w[j, 0], w[j, 1], w[j, 2]
            k += 1
    return k, bx, by, bz


@njit(cache=True)
def separation(ca, cb, piece_i, piece_f, pose, verts, vx, vy, vz, enough, hopeless, w, g, hint, t):
    """A lower bound [m] of the distance between the cores of pieces ``ca`` and ``cb`` (growths not
    subtracted). ``(vx, vy, vz)`` is a point of A - B to start from. Stops once the bound reaches
    ``enough``, or once the distance is known to be at most ``hopeless``. ``w`` (4, 3) and ``g`` are
    scratch. ``hint[t]`` is a direction to try first (the last one of this test, 0 for none); the final
    direction is stored there."""
    ka, a0, a1 = piece_i[ca, 0], piece_i[ca, 2], piece_i[ca, 3]
    kb, b0, b1 = piece_i[cb, 0], piece_i[cb, 2], piece_i[cb, 3]
    best = -1e300
    hx, hy, hz = hint[t, 0], hint[t, 1], hint[t, 2]
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    if hn > 0.0:
        # The last separating direction of this test: often still good, and then one pair of supports.
        ax, ay, az = support(ka, pose, piece_f, ca, verts, a0, a1, -hx, -hy, -hz)
        bx, by, bz = support(kb, pose, piece_f, cb, verts, b0, b1, hx, hy, hz)
        vx, vy, vz = ax - bx, ay - by, az - bz
        best = (hx * vx + hy * vy + hz * vz) / hn
        if best >= enough:
            return best
    w[0, 0], w[0, 1], w[0, 2] = vx, vy, vz
    m = 1
    for _ in range(_GJK_ITERATIONS):
        vv = vx * vx + vy * vy + vz * vz
        if vv <= 1e-24:
            return best
        hint[t, 0], hint[t, 1], hint[t, 2] = vx, vy, vz
        norm = math.sqrt(vv)
        if norm <= hopeless:
            return best
        ax, ay, az = support(ka, pose, piece_f, ca, verts, a0, a1, -vx, -vy, -vz)
        bx, by, bz = support(kb, pose, piece_f, cb, verts, b0, b1, vx, vy, vz)
        sx, sy, sz = ax - bx, ay - by, az - bz
        bound = (vx * sx + vy * sy + vz * sz) / norm
        if bound > best:
            best = bound
        if best >= enough or norm - best <= GJK_GAP_M or m == 4:
            return best
        w[m, 0], w[m, 1], w[m, 2] = sx, sy, sz
        m, vx, vy, vz = _closest_on_simplex(w, m + 1, g)
    return best
