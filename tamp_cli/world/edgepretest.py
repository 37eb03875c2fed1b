"""A state-only pre-test of an edge's first states, before the edge scan (:func:`edge_pretest`).

Most edges a star planner checks collide, and they collide at one of the first states of the PyBullet
checker's order (the far end, the midpoint, the quarter points; docs/planners.md, "The edge scan").
:func:`~tamp_cli.world.statekernels.edge_scan` evaluates each state with the motion bound of the whole
run of states it may clear, so a state there needs every test's bound above ``margin + mu * radius``,
which takes the covering balls and GJK for most tests, before it reaches the test that fails. Asked only
whether the state itself is clear (``want`` 0, the bound above ``margin``), most tests stop at their
bounding ball, and a colliding state costs a fraction of that.

The pre-test walks the first positions of the order in turn and stops at the first state whose bounds
do not clear it, trying the collision proof of :mod:`.proofkernels` there in the same call; the caller
decides an unproven state exactly (PyBullet), in the PyBullet checker's order, so the edge's verdict and
first failing state are unchanged. When every pre-tested state is cleared or found free, the caller runs
the edge scan as before, which evaluates those states again: on an edge that does not fail early the
pre-test is pure cost, so :class:`~tamp_cli.world.boundcheck.BoundChecker` runs it only while most recent
edges failed early (:data:`~tamp_cli.world.boundcheck.PRETEST_WORTH`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from tamp_cli.world.proofkernels import proven_state
from tamp_cli.world.statekernels import state_radius

#: Positions of the order pre-tested: the far end, the midpoint and the two quarter points. Of the 12,571
#: colliding edges Bi-RRT* checks on 2 pairs at 4 rad (``benchmarks/star_edges.py``), 97 % fail at one of
#: these.
PRETEST_POSITIONS = 4


@njit(cache=True)
def edge_pretest(
    qa,
    qb,
    n,
    order,
    start,
    stop,
    margin,
    depth,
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
    in_part,
    in_ball,
    in_unit,
    in_kind,
    in_f,
    in_wc,
    in_poly_part,
    in_poly,
    in_poly_g,
    in_vert,
    in_plane,
):
    """The first position in ``order[start:stop]`` whose state (``qa + (k / n) (qb - qa)``, state ``n`` being
    ``qb``) the bounds do not clear above ``margin`` [m]: ``(pos, evaluations, test, proven)``, or ``(-1,
    evaluations, -1, False)`` when they clear every one. ``test`` is the first test not cleared there
    (every earlier one is proven clear); ``proven``: the inner volumes of a test not cleared penetrate
    deeper than ``depth`` [m] (:func:`~tamp_cli.world.proofkernels.proven_state`; ``depth`` inf: not
    tried). Otherwise the state's frames and poses are left in the scratch (``rot`` .. ``hint``) as
    :func:`~tamp_cli.world.statekernels.state_radius` leaves them, for the caller's exact check from
    ``test`` on.

    The model arrays are a bound model's ``args``, ``scratch`` and inner arrays, unpacked (numba types a
    tuple of arrays far more slowly than the arrays one by one). The caller declares a state colliding only
    when every state before it in the order is cleared or was decided free, so the first failing state is
    the PyBullet checker's."""
    dof = qa.shape[0]
    zero = np.zeros(dof)
    q = np.empty(dof)
    model = (base, steps_i, steps_c, part_i, part_f, part_r, ball, piece_i, piece_f, verts, unit_i, unit_f, tests)
    scratch = (rot, org, pose, wc, bc, mu_p, w, g, hint)
    inner = (in_part, in_ball, in_unit, in_kind, in_f, in_wc, in_poly_part, in_poly, in_poly_g, in_vert, in_plane)
    evaluations = 0
    for pos in range(start, min(stop, order.shape[0])):
        k = order[pos]
        if k == n:
            for i in range(dof):
                q[i] = qb[i]
        else:
            f = k / n
            for i in range(dof):
                q[i] = qa[i] + f * (qb[i] - qa[i])
        evaluations += 1
        r = state_radius(q, zero, 0, 0, False, margin, *model, *scratch)
        if r < 0:
            t = -1 - r
            proven = depth < math.inf and proven_state(q, t, margin, depth, model, scratch, inner) >= 0
            return pos, evaluations, t, proven
    return -1, evaluations, -1, False
