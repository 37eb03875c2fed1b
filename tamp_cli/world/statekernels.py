"""Compiled lower bounds of a whole state, and the covering of an edge's states by them.

The model arrays (built by :mod:`.boundmodel`; pieces as in :mod:`.kernels`):

* ``part_i`` (P, 5) int: frame, first ball, end ball, first piece, end piece of each moving *part* (a
  robot link with geometry, or a link of the held object);
* ``part_f`` (P, 4): the part's bounding ball, centre in its frame and radius [m];
* ``part_r`` (P, 7): motion radii [m]: for each arm joint that moves the part, a bound on the distance of
  any of its points from that joint's axis at any configuration; 0 for joints that do not move it;
* ``ball`` (B, 4): covering balls (:mod:`.covers`), centre in the part's frame and radius [m];
* ``unit_i`` (U, 2) int / ``unit_f`` (U, 6): first and end piece, and world AABB, of each obstacle unit
  (one link of one obstacle body);
* ``tests`` (T, 3) int: (0, part, unit) for a part against an obstacle unit, (1, part, part) for a pair of
  parts.

Bounds are refined level by level (:mod:`.kernels`): bounding ball, covering balls, GJK on the hulls.

A test's *motion per step* ``mu`` [m] bounds how much its two sides can approach each other when the arm
moves by ``dstep`` [rad] per joint: ``sum_j dstep_j R_j`` over the joints that move one side and not the
other (each point turns about each axis by at most that angle times its distance from it). A lower bound
``lb`` at a state then holds, less ``k mu``, at every state ``k`` steps away along a straight edge: the
state and ``floor((lb - margin) / mu)`` neighbours on each side are free.

:func:`edge_radius` (used along edges) also bounds the motion *at the evaluated state* (Schwarzer, Saha &
Latombe, "Adaptive dynamic collision checking for single and multiple articulated robots in complex
environments", IEEE T-RO 21(3), 2005, doi:10.1109/TRO.2004.840912). With the *motion arrays*

* ``axis_i`` (7,) int / ``axis_f`` (7, 3): the frame whose origin lies on each arm joint's axis, and the
  axis (unit) in that frame;
* ``distal`` (7, 7): ``distal[j, i]`` is 1 when joint i lies between joint j and the end of the chain;
* ``dj``, ``gj`` (P, 7), ``done``, ``vt`` and ``at`` (P,): scratch;

``dj[p, j]`` = the distance of part p's bounding ball centre from joint j's axis at the state plus its
radius (at most ``R_j``) bounds every point's distance from the axis there, and ``gj[p, j]`` =
``sum_i distal[j, i] dstep_i R_i`` bounds how fast that distance grows per step (only the joints between j
and the part move a point relative to j's axis). ``k`` steps away a test's sides approach by at most
``min(k mu, k b + k^2 a)`` with ``b = sum_j dstep_j dj`` and ``a = sum_j dstep_j gj / 2`` over the test's
joints (the integral of the speed bound ``sum_j dstep_j (dj + t gj)``). A part against an obstacle also
moves at most ``k vt + k^2 at / 2``: ``vt[p]`` bounds the speed of its points at the state itself (the
velocity of its bounding ball's centre and its angular velocity, for the signed step ``sstep``), ``at[p]``
how fast that speed can change. Proof: ``docs/planners.md``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tamp_cli.world.kernels import forward, frame_pose
from tamp_cli.world.pairkernels import obstacle_bound, pair_bound

#: A covering-ball bound good for fewer than this many steps is refined by GJK.
GJK_BELOW_STEPS = 6
#: Added to a distance from a joint axis [m]: the calibrated kinematics' tolerance (1 µm) and rounding.
AXIS_SLACK_M = 2e-6


@njit(cache=True)
def _pose_frames(q, base, steps_i, steps_c, part_i, part_f, rot, org, bc):
    """The frames at ``q``, and the world centres of the parts' bounding balls."""
    forward(q, base, steps_i, steps_c, rot, org)
    for p in range(part_i.shape[0]):
        f = part_i[p, 0]
        for a in range(3):
            bc[p, a] = (
                rot[f, a, 0] * part_f[p, 0] + rot[f, a, 1] * part_f[p, 1] + rot[f, a, 2] * part_f[p, 2] + org[f, a]
            )


@njit(cache=True)
def _pose_part(p, part_i, ball, rot, org, pose, wc):
    """The world poses of part ``p``'s covering balls and pieces (its frame already computed)."""
    f = part_i[p, 0]
    for b in range(part_i[p, 1], part_i[p, 2]):
        for a in range(3):
            wc[b, a] = rot[f, a, 0] * ball[b, 0] + rot[f, a, 1] * ball[b, 1] + rot[f, a, 2] * ball[b, 2] + org[f, a]
    for c in range(part_i[p, 3], part_i[p, 4]):
        frame_pose(rot, org, f, pose, c)


@njit(cache=True)
def _pose_parts(q, base, steps_i, steps_c, part_i, part_f, ball, rot, org, pose, wc, bc):
    """The frames at ``q``, and the world poses of the parts' bounding balls, covering balls and pieces."""
    _pose_frames(q, base, steps_i, steps_c, part_i, part_f, rot, org, bc)
    for p in range(part_i.shape[0]):
        _pose_part(p, part_i, ball, rot, org, pose, wc)


@njit(cache=True)
def _tight_part(p, dstep, sstep, rot, org, part_f, part_r, bc, axis_i, axis_f, distal, dj, gj, vt, at):
    """Fill ``dj[p]``, ``gj[p]``, ``vt[p]`` and ``at[p]`` at the posed state (see the module docstring)."""
    vx_ = vy_ = vz_ = 0.0  # the velocity of the bounding ball's centre per signed step ``sstep`` [m]
    ox = oy = oz = 0.0  # the part's angular velocity per step [rad]
    acc = 0.0
    for j in range(7):
        if part_r[p, j] == 0.0:
            dj[p, j] = 0.0
            gj[p, j] = 0.0
            continue
        f = axis_i[j]
        ux = rot[f, 0, 0] * axis_f[j, 0] + rot[f, 0, 1] * axis_f[j, 1] + rot[f, 0, 2] * axis_f[j, 2]
        uy = rot[f, 1, 0] * axis_f[j, 0] + rot[f, 1, 1] * axis_f[j, 1] + rot[f, 1, 2] * axis_f[j, 2]
        uz = rot[f, 2, 0] * axis_f[j, 0] + rot[f, 2, 1] * axis_f[j, 1] + rot[f, 2, 2] * axis_f[j, 2]
        vx, vy, vz = bc[p, 0] - org[f, 0], bc[p, 1] - org[f, 1], bc[p, 2] - org[f, 2]
        along = vx * ux + vy * uy + vz * uz
        wx, wy, wz = vx - along * ux, vy - along * uy, vz - along * uz
        d = math.sqrt(wx * wx + wy * wy + wz * wz) + part_f[p, 3] + AXIS_SLACK_M
        dj[p, j] = min(d, part_r[p, j])
        g = 0.0
        turn = 0.0  # how fast the axis itself turns: the joints before j
        for i in range(7):
            if distal[j, i] != 0.0:
                g += dstep[i] * part_r[p, i]
            if distal[i, j] != 0.0:
                turn += dstep[i]
        gj[p, j] = g
        s = sstep[j]
        vx_ += s * (uy * vz - uz * vy)
        vy_ += s * (uz * vx - ux * vz)
        vz_ += s * (ux * vy - uy * vx)
        ox += s * ux
        oy += s * uy
        oz += s * uz
        acc += dstep[j] * (2.0 * turn * part_r[p, j] + dstep[j] * part_r[p, j] + g)
    vt[p] = (
        math.sqrt(vx_ * vx_ + vy_ * vy_ + vz_ * vz_)
        + math.sqrt(ox * ox + oy * oy + oz * oz) * part_f[p, 3]
        + AXIS_SLACK_M * (abs(ox) + abs(oy) + abs(oz))
    )
    at[p] = acc


@njit(cache=True)
def _steps_within(gap, mu, b, a, v, c):
    """The most steps ``k`` with ``min(k mu, k b + k^2 a, k v + k^2 c) <= gap`` (``gap`` >= 0), as a float."""
    best = math.floor(gap / mu) if mu > 0.0 else 1e18
    return max(best, _quadratic_steps(gap, b, a), _quadratic_steps(gap, v, c))


@njit(cache=True)
def _quadratic_steps(gap, b, a):
    """The most steps ``k`` with ``k b + k^2 a <= gap`` (``gap`` >= 0, ``b``, ``a`` >= 0), as a float."""
    if a > 0.0:
        k = math.floor((math.sqrt(b * b + 4.0 * a * gap) - b) / (2.0 * a))
    elif b > 0.0:
        k = math.floor(gap / b)
    else:
        k = 1e18
    while k > 0 and k * b + k * k * a > gap:
        k -= 1  # rounding of the root
    return k


@njit(cache=True)
def _radius(
    q,
    dstep,
    want,
    start,
    posed,
    margin,
    base,
    steps_i,
    steps_c,
    part_i,
    part_f,
    part_r,
    ball,
    piece_i,
    piece_f,
    verts,
    unit_i,
    unit_f,
    tests,
    rot,
    org,
    pose,
    wc,
    bc,
    mu_p,
    w,
    g,
    hint,
    tight,
    axis_i,
    axis_f,
    distal,
    dj,
    gj,
    done,
    vt,
    at,
    sstep,
    k,
    span,
    posed_p,
):
    """:func:`state_radius`, with the state's own motion bound when ``tight`` (see :func:`edge_radius`):
    then ``q`` is state ``k`` of an edge, ``span`` (T, 2) holds the states each test is already proven
    clear for along it (and is widened here), and the parts' balls and pieces are posed only when a test
    needs them (``posed_p``)."""
    n_parts = part_i.shape[0]
    if not posed:
        if tight:
            _pose_frames(q, base, steps_i, steps_c, part_i, part_f, rot, org, bc)
            for p in range(n_parts):
                posed_p[p] = False
        else:
            _pose_parts(q, base, steps_i, steps_c, part_i, part_f, ball, rot, org, pose, wc, bc)
    for p in range(n_parts):
        m = 0.0
        for j in range(7):
            m += dstep[j] * part_r[p, j]
        mu_p[p] = m
        if tight:
            done[p] = False
    radius = want
    for t in range(start, tests.shape[0]):
        if tight and span[t, 0] <= k - radius and k + radius <= span[t, 1]:
            continue  # proven clear for every state this one can clear, by an earlier state of the edge
        kind, a, b = tests[t, 0], tests[t, 1], tests[t, 2]
        if kind == 0:
            mu = mu_p[a]
        else:
            mu = 0.0
            for j in range(7):
                if part_r[b, j] == 0.0:
                    mu += dstep[j] * part_r[a, j]
                elif part_r[a, j] == 0.0:
                    mu += dstep[j] * part_r[b, j]
        need = margin + mu * radius
        # Level 0, inline: the bounding balls (against the obstacle's AABB).
        if kind == 0:
            gx = max(unit_f[b, 0] - bc[a, 0], bc[a, 0] - unit_f[b, 3], 0.0)
            gy = max(unit_f[b, 1] - bc[a, 1], bc[a, 1] - unit_f[b, 4], 0.0)
            gz = max(unit_f[b, 2] - bc[a, 2], bc[a, 2] - unit_f[b, 5], 0.0)
            lb = math.sqrt(gx * gx + gy * gy + gz * gz) - part_f[a, 3]
        else:
            gx, gy, gz = bc[a, 0] - bc[b, 0], bc[a, 1] - bc[b, 1], bc[a, 2] - bc[b, 2]
            lb = math.sqrt(gx * gx + gy * gy + gz * gz) - part_f[a, 3] - part_f[b, 3]
        if lb >= need:
            if tight:
                _widen(span, t, k, _steps_within(lb - margin, mu, mu, 0.0, mu, 0.0))
            continue
        # The motion bound at this state: ``k b + k^2 a`` for k steps.
        lin = 0.0
        quad = 0.0
        tv = mu  # the bound from the velocity at the state: ``k tv + k^2 ta`` (obstacle tests)
        ta = 0.0
        if tight and mu > 0.0:
            for p in (a, b) if kind == 1 else (a, a):
                if not done[p]:
                    _tight_part(p, dstep, sstep, rot, org, part_f, part_r, bc, axis_i, axis_f, distal, dj, gj, vt,
                                at)  # fmt: skip
                    done[p] = True
            if kind == 0:
                tv, ta = vt[a], 0.5 * at[a]
            for j in range(7):
                if kind == 0 or part_r[b, j] == 0.0:
                    lin += dstep[j] * dj[a, j]
                    quad += dstep[j] * gj[a, j]
                elif part_r[a, j] == 0.0:
                    lin += dstep[j] * dj[b, j]
                    quad += dstep[j] * gj[b, j]
            quad *= 0.5
            need = margin + min(mu * radius, lin * radius + quad * radius * radius, tv * radius + ta * radius * radius)
            if lb >= need:
                _widen(span, t, k, _steps_within(lb - margin, mu, lin, quad, tv, ta))
                continue
        else:
            lin = mu
        if tight:
            for p in (a, b) if kind == 1 else (a, a):
                if not posed_p[p]:
                    _pose_part(p, part_i, ball, rot, org, pose, wc)
                    posed_p[p] = True
        few = min(radius, GJK_BELOW_STEPS)
        need_gjk = margin + min(mu * few, lin * few + quad * few * few, tv * few + ta * few * few)
        if kind == 0:
            lb = obstacle_bound(
                a, b, need, need_gjk, margin, part_i, part_f, ball, wc, bc, piece_i, piece_f, pose, verts,
                unit_i, unit_f, w, g, hint, t,
            )  # fmt: skip
        else:
            lb = pair_bound(
                a, b, need, need_gjk, margin, part_i, part_f, ball, wc, bc, piece_i, piece_f, pose, verts, w, g,
                hint, t,
            )  # fmt: skip
        if not lb > margin:
            if tight:  # the caller resumes at ``t`` with every part posed (see :func:`edge_scan`)
                for p in range(n_parts):
                    if not posed_p[p]:
                        _pose_part(p, part_i, ball, rot, org, pose, wc)
                        posed_p[p] = True
            return -(t + 1)
        if mu > 0.0:
            steps = _steps_within(lb - margin, mu, lin, quad, tv, ta)
            if tight:
                _widen(span, t, k, steps)
            if steps < radius:
                radius = int(steps)
        elif tight:
            _widen(span, t, k, 1e18)
    return radius


@njit(cache=True)
def _widen(span, t, k, steps):
    """Test ``t`` is proven clear within ``steps`` of state ``k``: keep that, joined to what it had when
    the two overlap (a union of overlapping intervals is one)."""
    r = int(min(steps, 1e15))
    lo, hi = k - r, k + r
    if lo <= span[t, 1] + 1 and span[t, 0] <= hi + 1:
        span[t, 0] = min(lo, span[t, 0])
        span[t, 1] = max(hi, span[t, 1])
    elif hi - lo > span[t, 1] - span[t, 0]:
        span[t, 0] = lo
        span[t, 1] = hi


@njit(cache=True)
def state_radius(
    q,
    dstep,
    want,
    start,
    posed,
    margin,
    base,
    steps_i,
    steps_c,
    part_i,
    part_f,
    part_r,
    ball,
    piece_i,
    piece_f,
    verts,
    unit_i,
    unit_f,
    tests,
    rot,
    org,
    pose,
    wc,
    bc,
    mu_p,
    w,
    g,
    hint,
):
    """How many steps of ``dstep`` [rad] (per joint) around ``q`` are proven free, at most ``want``, from the
    tests ``start`` on; ``-(t + 1)`` when ``q`` itself is not, test ``t`` being the first whose bound is at
    most ``margin``. ``rot`` .. ``g`` are scratch (``pose`` holds the fixed pieces' poses); with ``posed``
    they already hold ``q``'s frames (a previous call at the same state). The motion bound is the
    configuration-independent one (``mu``)."""
    no_f = np.zeros((1, 7))
    return _radius(
        q, dstep, want, start, posed, margin, base, steps_i, steps_c, part_i, part_f, part_r, ball, piece_i,
        piece_f, verts, unit_i, unit_f, tests, rot, org, pose, wc, bc, mu_p, w, g, hint,
        False, np.zeros(1, dtype=np.int64), no_f, no_f, no_f, no_f, np.zeros(1, dtype=np.bool_), dstep, dstep, dstep, 0,
        np.zeros((1, 2), dtype=np.int64), np.zeros(1, dtype=np.bool_),
    )  # fmt: skip


@njit(cache=True)
def edge_radius(
    q,
    dstep,
    want,
    margin,
    base,
    steps_i,
    steps_c,
    part_i,
    part_f,
    part_r,
    ball,
    piece_i,
    piece_f,
    verts,
    unit_i,
    unit_f,
    tests,
    rot,
    org,
    pose,
    wc,
    bc,
    mu_p,
    w,
    g,
    hint,
    axis_i,
    axis_f,
    distal,
    dj,
    gj,
    done,
    vt,
    at,
    sstep,
    k,
    span,
    posed_p,
):
    """:func:`state_radius` from the first test, with the motion bound of the state itself (the module
    docstring), for state ``k`` of an edge: ``span`` (T, 2) keeps, per test, the states proven clear for it
    by earlier states of the edge (those tests are skipped where that covers the radius). Set every row
    to (1, 0) for a new edge. ``posed_p`` (P,) is scratch."""
    return _radius(
        q, dstep, want, 0, False, margin, base, steps_i, steps_c, part_i, part_f, part_r, ball, piece_i,
        piece_f, verts, unit_i, unit_f, tests, rot, org, pose, wc, bc, mu_p, w, g, hint,
        True, axis_i, axis_f, distal, dj, gj, done, vt, at, sstep, k, span, posed_p,
    )  # fmt: skip


@njit(cache=True)
def part_motion(q, sstep, k, base, steps_i, steps_c, part_i, part_f, part_r, ball, rot, org, pose, wc, bc, axis_i,
                axis_f, distal, dj, gj, done, vt, at, out):  # fmt: skip
    """``out[p]``: the bound [m] :func:`edge_radius` uses on how far any point of part p moves in the world
    within ``k`` steps of ``sstep`` [rad] (signed, per joint) from ``q`` (tests of the bound)."""
    _pose_parts(q, base, steps_i, steps_c, part_i, part_f, ball, rot, org, pose, wc, bc)
    dstep = np.abs(sstep)
    for p in range(part_i.shape[0]):
        _tight_part(p, dstep, sstep, rot, org, part_f, part_r, bc, axis_i, axis_f, distal, dj, gj, vt, at)
        done[p] = True
        mu = lin = quad = 0.0
        for j in range(7):
            mu += dstep[j] * part_r[p, j]
            lin += dstep[j] * dj[p, j]
            quad += dstep[j] * gj[p, j]
        out[p] = min(mu * k, lin * k + 0.5 * quad * k * k, vt[p] * k + 0.5 * at[p] * k * k)


@njit(cache=True)
def edge_scan(
    qa,
    qb,
    n,
    order,
    wants,
    start,
    known_end,
    margin,
    base,
    steps_i,
    steps_c,
    part_i,
    part_f,
    part_r,
    ball,
    piece_i,
    piece_f,
    verts,
    unit_i,
    unit_f,
    tests,
    rot,
    org,
    pose,
    wc,
    bc,
    mu_p,
    w,
    g,
    hint,
    covered,
    axis_i,
    axis_f,
    distal,
    dj,
    gj,
    done,
    vt,
    at,
    span,
    posed_p,
):
    """Walk the states of the edge ``qa -> qb`` (cut into ``n`` steps) in ``order`` from position ``start``
    and return (the position of the first state the bounds do not clear, or -1; bound evaluations; the
    first test not cleared there, or -1). Every test before that one is proven clear at that state, whose
    frames and poses are left in the scratch, so its exact check can resume at that test.

    State ``k`` is ``qa + (k / n) (qb - qa)``, state ``n`` is ``qb``. An evaluated state clears itself and
    as many neighbours on each side as its bounds allow, at most ``wants[pos]`` (the distance to the
    nearest state earlier in the order, less one); ``covered`` (>= n + 1) keeps what is cleared between
    calls and is reset when ``start`` is 0. The caller decides an uncleared state and resumes after it.
    With ``known_end`` the caller already knows ``qb`` is free (it decided that very state under the same
    rules), and it is not evaluated.
    """
    dof = qa.shape[0]
    dstep = np.empty(dof)
    sstep = np.empty(dof)
    q = np.empty(dof)
    for i in range(dof):
        sstep[i] = (qb[i] - qa[i]) / n
        dstep[i] = abs(sstep[i])
    if start == 0:
        for k in range(n + 1):
            covered[k] = False
        covered[n] = known_end
        for t in range(span.shape[0]):
            span[t, 0] = 1
            span[t, 1] = 0
    evaluations = 0
    for pos in range(start, order.shape[0]):
        k = order[pos]
        if covered[k]:
            continue
        if k == n:
            for i in range(dof):
                q[i] = qb[i]
        else:
            f = k / n
            for i in range(dof):
                q[i] = qa[i] + f * (qb[i] - qa[i])
        r = edge_radius(
            q, dstep, wants[pos], margin, base, steps_i, steps_c, part_i, part_f, part_r, ball, piece_i,
            piece_f, verts, unit_i, unit_f, tests, rot, org, pose, wc, bc, mu_p, w, g, hint, axis_i, axis_f,
            distal, dj, gj, done, vt, at, sstep, k, span, posed_p,
        )  # fmt: skip
        evaluations += 1
        if r < 0:
            return pos, evaluations, -1 - r
        for j in range(max(1, k - r), min(n, k + r) + 1):
            covered[j] = True
    return -1, evaluations, -1


@njit(cache=True)
def pair_bounds(
    q,
    base,
    steps_i,
    steps_c,
    part_i,
    part_f,
    part_r,
    ball,
    piece_i,
    piece_f,
    verts,
    unit_i,
    unit_f,
    tests,
    rot,
    org,
    pose,
    wc,
    bc,
    mu_p,
    w,
    g,
    hint,
    out,
):
    """Every test's lower bound [m] at ``q``, refined as far as the levels go (diagnostics and tests)."""
    _pose_parts(q, base, steps_i, steps_c, part_i, part_f, ball, rot, org, pose, wc, bc)
    for t in range(tests.shape[0]):
        kind, a, b = tests[t, 0], tests[t, 1], tests[t, 2]
        if kind == 0:
            out[t] = obstacle_bound(
                a, b, 1e300, 1e300, -1e300, part_i, part_f, ball, wc, bc, piece_i, piece_f, pose, verts,
                unit_i, unit_f, w, g, hint, t,
            )  # fmt: skip
        else:
            out[t] = pair_bound(
                a, b, 1e300, 1e300, -1e300, part_i, part_f, ball, wc, bc, piece_i, piece_f, pose, verts, w, g,
                hint, t,
            )  # fmt: skip
