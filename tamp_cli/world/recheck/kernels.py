"""The re-check prefilter's lower bounds, compiled: the link frames and the capsule bounds, state by state.

Written for the re-check alone (it shares no code with the planners' bound-first checker). The bounds are
those of ``docs/safety.md`` ("The re-check's prefilter"), computed per state in one compiled loop instead
of numpy passes over batches: on the bench's table scene with a tray held, about 1 µs per state instead of
about 15 µs (numpy's per-call overhead on arrays of a few dozen capsules, and the batch-wide tests
that a per-state loop does not need). Every value is a lower bound of its pair's distance [m], refined only
until it exceeds ``margin``:

* capsule against capsule: the bounding balls (midpoint, radius + half length), then, where they do not
  reach the margin, the exact distance of the segments less both radii;
* capsule against obstacle: the bounding ball against the obstacle's world AABB, then against each of its
  oriented boxes, then (for capsules that are not spheres) ``min_j dist(p_j, box) - radius - h`` with
  ``p_j`` ``samples`` equally spaced points of the segment and ``h`` half their spacing; an obstacle's bound
  is its smallest over its boxes.

Arrays: coordinates last; link frames as in :class:`tamp_cli.world.kinematics.Kinematics` (frame 0 the
base's inertial frame, frame ``i + 1`` link ``i``'s URDF frame).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def frames(qs, base_r, base_t, step_i, step_p, step_col, step_c, step_t, n_frames):
    """Frame rotations (n, n_frames, 3, 3) and origins (n, n_frames, 3) [m] at states ``qs`` (n, 7) [rad].

    ``steps`` (S of them, in order): frame ``step_i`` from frame ``step_p`` as ``T_p * C * (t)`` with
    ``C = c0 + cos(q) c1 + sin(q) c2`` for a revolute arm joint (column ``step_col >= 0``) and ``C = c0``
    for a link fixed at calibration (``step_col == -1``); ``step_c`` (S, 3, 3, 3) holds c0, c1, c2 and
    ``step_t`` (S, 3) the translations. Frames no step computes are left undefined (zero).
    """
    n = qs.shape[0]
    rot = np.zeros((n, n_frames, 3, 3))
    org = np.zeros((n, n_frames, 3))
    c = np.empty((3, 3))
    for s in range(n):
        rot[s, 0] = base_r
        org[s, 0] = base_t
        for k in range(step_i.shape[0]):
            i, p, col = step_i[k], step_p[k], step_col[k]
            if col >= 0:
                cq, sq = math.cos(qs[s, col]), math.sin(qs[s, col])
                for u in range(3):
                    for v in range(3):
                        c[u, v] = step_c[k, 0, u, v] + cq * step_c[k, 1, u, v] + sq * step_c[k, 2, u, v]
            else:
                c[:, :] = step_c[k, 0]
            for u in range(3):
                for v in range(3):
                    rot[s, i, u, v] = rot[s, p, u, 0] * c[0, v] + rot[s, p, u, 1] * c[1, v] + rot[s, p, u, 2] * c[2, v]
                org[s, i, u] = org[s, p, u] + (
                    rot[s, p, u, 0] * step_t[k, 0] + rot[s, p, u, 1] * step_t[k, 1] + rot[s, p, u, 2] * step_t[k, 2]
                )
    return rot, org


@njit(cache=True)
def _point_segment(px, py, pz, ax, ay, az, dx, dy, dz, dd):
    """Distance from point p to the segment a + t d, t in [0, 1] (``dd`` = d . d)."""
    t = 0.0
    if dd > 0.0:
        t = min(max(((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / dd, 0.0), 1.0)
    ex, ey, ez = px - ax - t * dx, py - ay - t * dy, pz - az - t * dz
    return math.sqrt(ex * ex + ey * ey + ez * ez)


@njit(cache=True)
def segment_pair(a1, b1, a2, b2):
    """Distance [m] between the segments a1-b1 and a2-b2 (3,): the smallest of the four end-to-segment
    distances and, when the closest points of the two lines lie inside both segments, their distance."""
    d1x, d1y, d1z = b1[0] - a1[0], b1[1] - a1[1], b1[2] - a1[2]
    d2x, d2y, d2z = b2[0] - a2[0], b2[1] - a2[1], b2[2] - a2[2]
    e1 = d1x * d1x + d1y * d1y + d1z * d1z
    e2 = d2x * d2x + d2y * d2y + d2z * d2z
    best = min(
        min(
            _point_segment(a1[0], a1[1], a1[2], a2[0], a2[1], a2[2], d2x, d2y, d2z, e2),
            _point_segment(b1[0], b1[1], b1[2], a2[0], a2[1], a2[2], d2x, d2y, d2z, e2),
        ),
        min(
            _point_segment(a2[0], a2[1], a2[2], a1[0], a1[1], a1[2], d1x, d1y, d1z, e1),
            _point_segment(b2[0], b2[1], b2[2], a1[0], a1[1], a1[2], d1x, d1y, d1z, e1),
        ),
    )
    rx, ry, rz = a1[0] - a2[0], a1[1] - a2[1], a1[2] - a2[2]
    b = d1x * d2x + d1y * d2y + d1z * d2z
    c = d1x * rx + d1y * ry + d1z * rz
    f = d2x * rx + d2y * ry + d2z * rz
    denom = e1 * e2 - b * b
    if denom > 1e-12 * e1 * e2:
        s = (b * f - c * e2) / denom
        t = (e1 * f - b * c) / denom
        if 0.0 <= s <= 1.0 and 0.0 <= t <= 1.0:
            gx, gy, gz = rx + s * d1x - t * d2x, ry + s * d1y - t * d2y, rz + s * d1z - t * d2z
            best = min(best, math.sqrt(gx * gx + gy * gy + gz * gz))
    return best


@njit(cache=True)
def segment_distances(a1, b1, a2, b2):
    """:func:`segment_pair` for rows of (m, 3) arrays: distances (m,) [m]."""
    out = np.empty(a1.shape[0])
    for k in range(a1.shape[0]):
        out[k] = segment_pair(a1[k], b1[k], a2[k], b2[k])
    return out


@njit(cache=True)
def _box_point(x, y, z, centre, rot, half):
    """Distance from a world point to an oriented box (centre (3,), axes as the columns of ``rot``, half
    extents (3,))."""
    ox, oy, oz = x - centre[0], y - centre[1], z - centre[2]
    total = 0.0
    for u in range(3):
        local = rot[0, u] * ox + rot[1, u] * oy + rot[2, u] * oz
        gap = abs(local) - half[u]
        if gap > 0.0:
            total += gap * gap
    return math.sqrt(total)


@njit(cache=True)
def _capsule_box(a, b, m, reach, radius, half_length, centre, rot, half, samples, margin):
    """Lower bound [m] of a capsule's distance to an oriented box: its bounding ball, then, if that does not
    reach ``margin`` and the capsule is not a sphere, the sampled segment less half the samples' spacing."""
    e = _box_point(m[0], m[1], m[2], centre, rot, half) - reach
    if e <= margin and half_length > 0.0:
        low = np.inf
        for k in range(samples):
            w = k / (samples - 1)
            x = a[0] + w * (b[0] - a[0])
            y = a[1] + w * (b[1] - a[1])
            z = a[2] + w * (b[2] - a[2])
            low = min(low, _box_point(x, y, z, centre, rot, half))
        e = max(e, low - half_length / (samples - 1) - radius)
    return e


@njit(cache=True)
def box_box(ca, ra, ha, cb, rb, hb):
    """Lower bound [m] of the distance between two oriented boxes (centres (3,), axes as the columns of
    ``ra``/``rb``, half extents (3,)): the largest gap between their projections on the 15 separating axis
    candidates (each face normal, and each cross product of two edge directions, normalised). Projection onto
    a unit axis does not increase distances, so each gap is a lower bound; overlapping boxes give a negative
    value, which is below their signed distance too."""
    dx, dy, dz = cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]
    best = -np.inf
    for k in range(15):
        if k < 3:
            ux, uy, uz = ra[0, k], ra[1, k], ra[2, k]
        elif k < 6:
            ux, uy, uz = rb[0, k - 3], rb[1, k - 3], rb[2, k - 3]
        else:
            i, j = (k - 6) // 3, (k - 6) % 3
            ux = ra[1, i] * rb[2, j] - ra[2, i] * rb[1, j]
            uy = ra[2, i] * rb[0, j] - ra[0, i] * rb[2, j]
            uz = ra[0, i] * rb[1, j] - ra[1, i] * rb[0, j]
            norm = math.sqrt(ux * ux + uy * uy + uz * uz)
            if norm < 1e-6:
                continue
            ux, uy, uz = ux / norm, uy / norm, uz / norm
        extent = 0.0
        for v in range(3):
            extent += ha[v] * abs(ux * ra[0, v] + uy * ra[1, v] + uz * ra[2, v])
            extent += hb[v] * abs(ux * rb[0, v] + uy * rb[1, v] + uz * rb[2, v])
        best = max(best, abs(ux * dx + uy * dy + uz * dz) - extent)
    return best


@njit(cache=True)
def lower_bounds(
    rot,
    org,
    cap_frame,
    cap_a,
    cap_b,
    radius,
    half_length,
    pair_query,
    pair_i,
    pair_j,
    pair_radii,
    pair_reach,
    pair_floor,
    box_query,
    box_cap,
    box_obstacle,
    box_reach,
    obstacle_lo,
    obstacle_hi,
    box_first,
    box_count,
    box_centre,
    box_rotation,
    box_half,
    held_cap,
    held_centre,
    held_rotation,
    held_half,
    samples,
    margin,
    out,
):
    """Fill ``out`` (n, n_queries), pre-set to the constant bounds, with the capsule bounds [m] of the pair
    tests (columns ``pair_query``) and obstacle tests (columns ``box_query``) at the n posed states
    ``rot``, ``org`` (:func:`frames`). Capsule k: ends ``cap_a[k]``, ``cap_b[k]`` in frame ``cap_frame[k]``,
    ``radius[k]`` (inf: unbounded, never excluded). Capsule ``held_cap`` (-1: none) is the held object's;
    where it does not reach the margin, its boxes (``held_*``, in the capsule's frame) refine the bound:
    against an obstacle, :func:`box_box` for every pair of boxes; against a robot capsule, the capsule
    against each box. The smallest over the boxes is a lower bound, as for the obstacles' boxes."""
    n = rot.shape[0]
    n_caps = cap_frame.shape[0]
    a = np.empty((n_caps, 3))
    b = np.empty((n_caps, 3))
    m = np.empty((n_caps, 3))
    n_held = held_centre.shape[0] if held_cap >= 0 else 0
    hc = np.empty((n_held, 3))
    hr = np.empty((n_held, 3, 3))
    for s in range(n):
        if n_held:
            f = cap_frame[held_cap]
            for h in range(n_held):
                for u in range(3):
                    r0, r1, r2 = rot[s, f, u, 0], rot[s, f, u, 1], rot[s, f, u, 2]
                    hc[h, u] = r0 * held_centre[h, 0] + r1 * held_centre[h, 1] + r2 * held_centre[h, 2] + org[s, f, u]
                    for v in range(3):
                        hr[h, u, v] = (
                            r0 * held_rotation[h, 0, v] + r1 * held_rotation[h, 1, v] + r2 * held_rotation[h, 2, v]
                        )
        for k in range(n_caps):
            f = cap_frame[k]
            for u in range(3):
                r0, r1, r2 = rot[s, f, u, 0], rot[s, f, u, 1], rot[s, f, u, 2]
                a[k, u] = r0 * cap_a[k, 0] + r1 * cap_a[k, 1] + r2 * cap_a[k, 2] + org[s, f, u]
                b[k, u] = r0 * cap_b[k, 0] + r1 * cap_b[k, 1] + r2 * cap_b[k, 2] + org[s, f, u]
                m[k, u] = (a[k, u] + b[k, u]) / 2
        for p in range(pair_query.shape[0]):
            i, j = pair_i[p], pair_j[p]
            dx, dy, dz = m[i, 0] - m[j, 0], m[i, 1] - m[j, 1], m[i, 2] - m[j, 2]
            d = math.sqrt(dx * dx + dy * dy + dz * dz) - pair_reach[p]
            if d <= margin:
                d = max(d, segment_pair(a[i], b[i], a[j], b[j]) - pair_radii[p])
            if d <= margin and n_held and (i == held_cap or j == held_cap):
                c = j if i == held_cap else i
                best = np.inf
                for h in range(n_held):
                    e = _capsule_box(
                        a[c],
                        b[c],
                        m[c],
                        radius[c] + half_length[c],
                        radius[c],
                        half_length[c],
                        hc[h],
                        hr[h],
                        held_half[h],
                        samples,
                        margin,
                    )
                    best = min(best, e)
                d = max(d, best)
            out[s, pair_query[p]] = max(d, pair_floor[p])
        for t in range(box_query.shape[0]):
            c, o = box_cap[t], box_obstacle[t]
            total = 0.0
            for u in range(3):
                gap = max(max(obstacle_lo[o, u] - m[c, u], m[c, u] - obstacle_hi[o, u]), 0.0)
                total += gap * gap
            d = math.sqrt(total) - box_reach[t]
            if d <= margin and box_count[o] > 0:
                best = np.inf
                for q in range(box_first[o], box_first[o] + box_count[o]):
                    e = (
                        _box_point(m[c, 0], m[c, 1], m[c, 2], box_centre[q], box_rotation[q], box_half[q])
                        - box_reach[t]
                    )
                    if e <= margin and half_length[c] > 0.0:
                        low = np.inf
                        for k in range(samples):
                            w = k / (samples - 1)
                            x = a[c, 0] + w * (b[c, 0] - a[c, 0])
                            y = a[c, 1] + w * (b[c, 1] - a[c, 1])
                            z = a[c, 2] + w * (b[c, 2] - a[c, 2])
                            low = min(low, _box_point(x, y, z, box_centre[q], box_rotation[q], box_half[q]))
                        e = max(e, low - half_length[c] / (samples - 1) - radius[c])
                    best = min(best, e)
                d = max(d, best)
            if d <= margin and n_held and c == held_cap and box_count[o] > 0:
                best = np.inf
                for h in range(n_held):
                    for q in range(box_first[o], box_first[o] + box_count[o]):
                        e = box_box(hc[h], hr[h], held_half[h], box_centre[q], box_rotation[q], box_half[q])
                        best = min(best, e)
                d = max(d, best)
            out[s, box_query[t]] = d


def warm() -> None:
    """Load (or, on a fresh install, compile) :func:`frames` and :func:`lower_bounds` for the argument types
    of the prefilter's calls (C-contiguous float64 and int64 arrays, Python ints and floats), so that the
    first re-check of a run does not pay for it (about 60 ms from numba's cache, seconds cold)."""
    n = np.zeros(1, dtype=np.int64)
    rot, org = frames(
        np.zeros((1, 7)), np.eye(3), np.zeros(3), n, n, n - 1, np.zeros((1, 3, 3, 3)), np.zeros((1, 3)), 2
    )
    f = np.zeros((0, 3))
    lower_bounds(
        rot, org, n, f[:1] + 0.0, np.zeros((1, 3)), np.ones(1), np.zeros(1),
        n[:0], n[:0], n[:0], np.zeros(0), np.zeros(0), np.zeros(0),
        n[:0], n[:0], n[:0], np.zeros(0), f, f.copy(), n[:0], n[:0], f.copy(), np.zeros((0, 3, 3)), f.copy(),
        -1, f.copy(), np.zeros((0, 3, 3)), f.copy(), 8, 0.005, np.zeros((1, 1)),
    )  # fmt: skip
