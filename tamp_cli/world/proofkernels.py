"""Compiled collision proofs from the inner volumes (:mod:`.inscribed`), and the batched state check.

Arrays of an :class:`~tamp_cli.world.inscribed.InnerArrays` (per :class:`~tamp_cli.world.boundmodel.BoundModel`):

* ``in_part`` (P, 2) int: first and end inner ball of each moving part; ``in_ball`` (I, 4): the balls,
  centre in the part's frame and radius [m];
* ``in_unit`` (U, 2) int: first and end inner solid of each obstacle unit; ``in_kind`` (K,) int and
  ``in_f`` (K, 16): the solids (see :class:`~tamp_cli.world.inscribed.InnerSolids`);
* ``in_wc`` (I, 3): scratch, the balls' centres in the world.

A ball of radius ``r`` penetrates a convex solid whose signed distance at its centre is ``s`` by ``r - s``,
and two balls by ``r_a + r_b - |c_a - c_b|``. A test is *proven* to collide when one of its inner pairs
penetrates deeper than ``depth`` (the tolerance plus :data:`~tamp_cli.world.inscribed.PROOF_SLACK_M`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tamp_cli.world.inscribed import SOLID_BOX, SOLID_CYLINDER, SOLID_SEGMENT
from tamp_cli.world.statekernels import state_radius

#: :func:`classify` codes: out of bounds or proven colliding, cleared by the bounds, left to PyBullet.
CODE_COLLIDES, CODE_FREE, CODE_UNDECIDED = 0, 1, 2


@njit(cache=True)
def _solid_distance(x, y, z, kind, f, k):
    """Signed distance [m] from (x, y, z) to solid ``k`` (negative inside)."""
    dx, dy, dz = x - f[k, 9], y - f[k, 10], z - f[k, 11]
    lx = f[k, 0] * dx + f[k, 3] * dy + f[k, 6] * dz
    ly = f[k, 1] * dx + f[k, 4] * dy + f[k, 7] * dz
    lz = f[k, 2] * dx + f[k, 5] * dy + f[k, 8] * dz
    if kind in (SOLID_BOX, SOLID_CYLINDER):
        if kind == SOLID_BOX:
            qx, qy, qz = abs(lx) - f[k, 12], abs(ly) - f[k, 13], abs(lz) - f[k, 14]
            outside = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
            inside = min(max(qx, max(qy, qz)), 0.0)
        else:
            qr, qz = math.sqrt(lx * lx + ly * ly) - f[k, 12], abs(lz) - f[k, 13]
            outside = math.sqrt(max(qr, 0.0) ** 2 + max(qz, 0.0) ** 2)
            inside = min(max(qr, qz), 0.0)
        return outside + inside - f[k, 15]
    if kind == SOLID_SEGMENT:
        gz = max(abs(lz) - f[k, 12], 0.0)
        return math.sqrt(lx * lx + ly * ly + gz * gz) - f[k, 15]
    return math.sqrt(lx * lx + ly * ly + lz * lz) - f[k, 15]


@njit(cache=True)
def _depth(x, y, z, plane, f0, f1, need):
    """Depth [m] of a point inside the polytope of planes ``f0:f1`` (negative outside); once it is known to be
    at most ``need``, an upper bound of it."""
    d = 1e300
    for f in range(f0, f1):
        v = plane[f, 3] - (plane[f, 0] * x + plane[f, 1] * y + plane[f, 2] * z)
        if v < d:
            d = v
            if d <= need:
                return d
    return d


@njit(cache=True)
def _into(fa, fb, rot, org, v, x):
    """Point ``v`` of frame ``fa`` expressed in frame ``fb`` (written to ``x``)."""
    wx = rot[fa, 0, 0] * v[0] + rot[fa, 0, 1] * v[1] + rot[fa, 0, 2] * v[2] + org[fa, 0] - org[fb, 0]
    wy = rot[fa, 1, 0] * v[0] + rot[fa, 1, 1] * v[1] + rot[fa, 1, 2] * v[2] + org[fa, 1] - org[fb, 1]
    wz = rot[fa, 2, 0] * v[0] + rot[fa, 2, 1] * v[1] + rot[fa, 2, 2] * v[2] + org[fa, 2] - org[fb, 2]
    for k in range(3):
        x[k] = rot[fb, 0, k] * wx + rot[fb, 1, k] * wy + rot[fb, 2, k] * wz


@njit(cache=True)
def _pair_depth(a, b, need, part_i, rot, org, in_part, in_ball, in_wc, in_poly_part, in_poly, in_poly_g, in_vert,
                in_plane, x):  # fmt: skip
    """A lower bound [m] of the penetration depth of parts ``a`` and ``b`` (-1e300 without witnesses), the best
    of: two inner balls; a ball of one whose centre lies inside a grown polytope of the other (its radius
    plus the centre's depth there); a vertex of a grown polytope of one (a ball of its growth) inside a grown
    polytope of the other. A point at depth ``d >= 0`` in a polytope grown by ``g`` is the centre of a ball of
    radius ``d + g`` inside the shape, and two balls about one point penetrate by their radii's sum. Returns as
    soon as it exceeds ``need``."""
    best = -1e300
    for i in range(in_part[a, 0], in_part[a, 1]):
        for j in range(in_part[b, 0], in_part[b, 1]):
            ex, ey, ez = in_wc[i, 0] - in_wc[j, 0], in_wc[i, 1] - in_wc[j, 1], in_wc[i, 2] - in_wc[j, 2]
            best = max(best, in_ball[i, 3] + in_ball[j, 3] - math.sqrt(ex * ex + ey * ey + ez * ez))
            if best > need:
                return best
    for side in range(2):
        pa, pb = (a, b) if side == 0 else (b, a)
        fa, fb = part_i[pa, 0], part_i[pb, 0]
        for y in range(in_poly_part[pb, 0], in_poly_part[pb, 1]):
            f0, f1, gb = in_poly[y, 2], in_poly[y, 3], in_poly_g[y]
            for i in range(in_part[pa, 0], in_part[pa, 1]):
                _into(fa, fb, rot, org, in_ball[i], x)
                r = in_ball[i, 3] + gb
                d = _depth(x[0], x[1], x[2], in_plane, f0, f1, max(best - r, 0.0))
                if d >= 0.0:
                    best = max(best, r + d)
                    if best > need:
                        return best
            for ya in range(in_poly_part[pa, 0], in_poly_part[pa, 1]):
                r = in_poly_g[ya] + gb
                for v in range(in_poly[ya, 0], in_poly[ya, 1]):
                    _into(fa, fb, rot, org, in_vert[v], x)
                    d = _depth(x[0], x[1], x[2], in_plane, f0, f1, max(best - r, 0.0))
                    if d >= 0.0:
                        best = max(best, r + d)
                        if best > need:
                            return best
    return best


@njit(cache=True)
def _obstacle_depth(a, u, need, part_i, rot, org, in_part, in_ball, in_wc, in_unit, in_kind, in_f, in_poly_part,
                    in_poly, in_poly_g, in_vert):  # fmt: skip
    """A lower bound [m] of the penetration depth of part ``a`` and obstacle unit ``u`` (-1e300 without
    witnesses): an inner ball, or the ball of a grown polytope's growth about one of its vertices, against one
    of the unit's rounded solids. Returns as soon as it exceeds ``need``."""
    best = -1e300
    for i in range(in_part[a, 0], in_part[a, 1]):
        for k in range(in_unit[u, 0], in_unit[u, 1]):
            best = max(
                best, in_ball[i, 3] - _solid_distance(in_wc[i, 0], in_wc[i, 1], in_wc[i, 2], in_kind[k], in_f, k)
            )
            if best > need:
                return best
    fa = part_i[a, 0]
    for y in range(in_poly_part[a, 0], in_poly_part[a, 1]):
        g = in_poly_g[y]
        for v in range(in_poly[y, 0], in_poly[y, 1]):
            x0, x1, x2 = in_vert[v, 0], in_vert[v, 1], in_vert[v, 2]
            wx = rot[fa, 0, 0] * x0 + rot[fa, 0, 1] * x1 + rot[fa, 0, 2] * x2 + org[fa, 0]
            wy = rot[fa, 1, 0] * x0 + rot[fa, 1, 1] * x1 + rot[fa, 1, 2] * x2 + org[fa, 1]
            wz = rot[fa, 2, 0] * x0 + rot[fa, 2, 1] * x1 + rot[fa, 2, 2] * x2 + org[fa, 2]
            for k in range(in_unit[u, 0], in_unit[u, 1]):
                best = max(best, g - _solid_distance(wx, wy, wz, in_kind[k], in_f, k))
                if best > need:
                    return best
    return best


@njit(cache=True)
def _world_balls(part_i, rot, org, in_part, in_ball, in_wc):
    for p in range(part_i.shape[0]):
        fr = part_i[p, 0]
        for b in range(in_part[p, 0], in_part[p, 1]):
            for a in range(3):
                in_wc[b, a] = (
                    rot[fr, a, 0] * in_ball[b, 0] + rot[fr, a, 1] * in_ball[b, 1] + rot[fr, a, 2] * in_ball[b, 2]
                ) + org[fr, a]


@njit(cache=True)
def _test_depth(t, need, tests, part_i, part_f, unit_f, rot, org, bc, x, in_part, in_ball, in_unit, in_kind, in_f,
                in_wc, in_poly_part, in_poly, in_poly_g, in_vert, in_plane):  # fmt: skip
    """Test ``t``'s proven penetration depth [m] at the posed frames (``in_wc`` filled), returning once it
    exceeds ``need``; -1e300 when the test's bounding volumes are apart (nothing can penetrate)."""
    kind, a, b = tests[t, 0], tests[t, 1], tests[t, 2]
    if kind == 0:
        gx = max(unit_f[b, 0] - bc[a, 0], bc[a, 0] - unit_f[b, 3], 0.0)
        gy = max(unit_f[b, 1] - bc[a, 1], bc[a, 1] - unit_f[b, 4], 0.0)
        gz = max(unit_f[b, 2] - bc[a, 2], bc[a, 2] - unit_f[b, 5], 0.0)
        if math.sqrt(gx * gx + gy * gy + gz * gz) > part_f[a, 3]:
            return -1e300
        return _obstacle_depth(a, b, need, part_i, rot, org, in_part, in_ball, in_wc, in_unit, in_kind, in_f,
                               in_poly_part, in_poly, in_poly_g, in_vert)  # fmt: skip
    gx, gy, gz = bc[a, 0] - bc[b, 0], bc[a, 1] - bc[b, 1], bc[a, 2] - bc[b, 2]
    if math.sqrt(gx * gx + gy * gy + gz * gz) > part_f[a, 3] + part_f[b, 3]:
        return -1e300
    return _pair_depth(a, b, need, part_i, rot, org, in_part, in_ball, in_wc, in_poly_part, in_poly, in_poly_g,
                       in_vert, in_plane, x)  # fmt: skip


@njit(cache=True)
def proven_state(q, first, margin, depth, model, scratch, inner):
    """The first test not cleared at ``q`` whose inner volumes penetrate deeper than ``depth`` [m], or -1.

    ``scratch`` holds ``q``'s frames (posed by the ``state_radius`` call that found ``first``, the first test
    not cleared above ``margin``); the tests are tried in order, each uncleared one found by resuming that
    scan, so only tests the bounds cannot clear are ever tried."""
    tests, part_i, part_f, unit_f = model[12], model[3], model[4], model[11]
    rot, org, bc = scratch[0], scratch[1], scratch[4]
    _world_balls(part_i, rot, org, inner[0], inner[1], inner[5])
    x = np.empty(3)
    zero = np.zeros(q.shape[0])
    t = first
    while t >= 0:
        if _test_depth(t, depth, tests, part_i, part_f, unit_f, rot, org, bc, x, *inner) > depth:
            return t
        r = state_radius(q, zero, 0, t + 1, True, margin, *model, *scratch)
        t = -1 if r >= 0 else -1 - r
    return -1


@njit(cache=True)
def inner_depths(q, model, scratch, inner, out):
    """Every test's proven penetration depth [m] at ``q`` (-1e300: no witness), in ``out`` (T,) (diagnostics,
    tests and the slack measurement)."""
    zero = np.zeros(q.shape[0])
    state_radius(q, zero, 0, 0, False, -1e300, *model, *scratch)  # poses the frames (nothing is cleared)
    tests, part_i = model[12], model[3]
    in_part, in_ball, in_unit, in_kind, in_f, in_wc, in_poly_part, in_poly, in_poly_g, in_vert, in_plane = inner
    rot, org = scratch[0], scratch[1]
    _world_balls(part_i, rot, org, in_part, in_ball, in_wc)
    x = np.empty(3)
    for t in range(tests.shape[0]):
        kind, a, b = tests[t, 0], tests[t, 1], tests[t, 2]
        if kind == 0:
            out[t] = _obstacle_depth(a, b, 1e300, part_i, rot, org, in_part, in_ball, in_wc, in_unit, in_kind, in_f,
                                     in_poly_part, in_poly, in_poly_g, in_vert)  # fmt: skip
        else:
            out[t] = _pair_depth(a, b, 1e300, part_i, rot, org, in_part, in_ball, in_wc, in_poly_part, in_poly,
                                 in_poly_g, in_vert, in_plane, x)  # fmt: skip


@njit(cache=True)
def classify(states, lower, upper, margin, depth, model, scratch, inner, codes, firsts):
    """Decide each row of ``states`` (M, 7) [rad] where the bounds can: ``codes[i]`` is :data:`CODE_COLLIDES`
    (outside the inclusive joint bounds, or a test proven colliding), :data:`CODE_FREE` (every test's
    lower bound above ``margin``) or :data:`CODE_UNDECIDED`, with ``firsts[i]`` the first test not cleared.
    ``model`` and ``scratch`` are a bound model's ``args`` and ``scratch``, ``inner`` its
    :class:`~tamp_cli.world.inscribed.InnerArrays` as a plain tuple."""
    zero = np.zeros(states.shape[1])
    for i in range(states.shape[0]):
        q = states[i]
        inside = True
        for j in range(states.shape[1]):
            if not (lower[j] <= q[j] <= upper[j]):
                inside = False
        firsts[i] = -1
        if not inside:
            codes[i] = CODE_COLLIDES
            continue
        r = state_radius(q, zero, 0, 0, False, margin, *model, *scratch)
        if r >= 0:
            codes[i] = CODE_FREE
            continue
        t = -1 - r
        if proven_state(q, t, margin, depth, model, scratch, inner) >= 0:
            codes[i] = CODE_COLLIDES
        else:
            codes[i] = CODE_UNDECIDED
            firsts[i] = t
