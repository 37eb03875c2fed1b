"""Edge certificates: a path that passed the sampled re-check is shown collision-free *between* its samples.

For each query of the re-check (one robot link, or the held object, against one body) and each interval
between two consecutive samples, the motion bound :mod:`tamp_cli.world.motion_bound` gives ``m``, the most
that query's signed distance can change over the interval. With lower bounds ``c_a``, ``c_b`` of the
distance at the two samples, the distance anywhere in the interval is at least ``(c_a + c_b - m) / 2``.
An interval is *certified* when that exceeds ``-tolerance`` for every query (plus a 10 µm allowance for
PyBullet's distance noise). Otherwise it is bisected, and the new sample checked, until it is certified,
a collision is found, or its motion bound is below the tolerance: then it is *dense*, and no point can
penetrate deeper than 1.5 times the tolerance anywhere in it. Proof: ``docs/safety.md``.

The distance lower bounds at a sample come from the re-check's prefilter (proven bounding volumes) and,
where those are not enough, from ``getClosestPoints`` with a search distance of the interval's motion bound.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from tamp_cli.world import pb
from tamp_cli.world.collision import DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M
from tamp_cli.world.motion_bound import HELD, MotionBound, motion_bound_for
from tamp_cli.world.recheck.prefilter import Prefilter, QueryKey, plan_for
from tamp_cli.world.recheck.queries import _Query, _relevant_queries, _split
from tamp_cli.world.recheck.validate import (
    VALIDATE_RESOLUTION_RAD,
    PathCheck,
    SampleBounds,
    _by_row,
    _collision_failure,
)
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

#: Allowance for the error of PyBullet's distances and of the forward kinematics [m], at each sample.
DISTANCE_NOISE_M = 1e-5
#: States per prefilter pass over the edges' samples (larger batches sweep larger boxes, see :mod:`.prefilter`).
_BOUND_BATCH = 512
#: Bisection stops at this depth even if an interval is neither certified nor dense (then the edge fails).
MAX_DEPTH = 24


@dataclass
class EdgeCertificate:
    """How one edge ``path[edge] -> path[edge + 1]`` was shown free.

    Attributes:
        edge: the edge's index.
        intervals: (query, interval) pairs checked in all.
        dense: of those, the ones closed by the dense rule (motion bound below the tolerance).
        added_samples: samples added by bisection.
    """

    edge: int
    intervals: int = 0
    dense: int = 0
    added_samples: int = 0

    @property
    def certified(self) -> bool:
        """True when every interval of the edge is certified (none needed the dense rule)."""
        return self.dense == 0


@dataclass
class PathCertificate:
    """The certificate of a path (see the module docstring).

    Attributes:
        ok: no collision found, and every interval certified or dense.
        edges: one :class:`EdgeCertificate` per edge checked (all of them when ``ok``).
        failure: the collision found between the re-check's samples, or why the edge could not be closed.
    """

    ok: bool
    edges: list[EdgeCertificate] = field(default_factory=list)
    failure: PathCheck | None = None

    @property
    def certified(self) -> bool:
        """True when every edge is certified."""
        return self.ok and all(e.certified for e in self.edges)

    @property
    def n_certified(self) -> int:
        return sum(e.certified for e in self.edges)

    @property
    def n_dense(self) -> int:
        return sum(not e.certified for e in self.edges)

    def summary(self) -> str:
        """One line, e.g. ``12 of 12 edges certified``."""
        if not self.ok:
            return self.failure.reason if self.failure is not None else "not certified"
        text = f"{self.n_certified} of {len(self.edges)} edges certified"
        return text + (f", {self.n_dense} densely checked" if self.n_dense else "")


class _Queries:
    """The re-check's queries, split per link, with their motion weights, tolerances and prefilter."""

    def __init__(self, world: World, tolerance_m: float, base_tolerance_m: float) -> None:
        self.world = world
        subs = _split(world, _relevant_queries(world, tolerance_m, base_tolerance_m))
        self.queries: list[_Query] = [q for _, q in subs]
        bound = motion_bound_for(world)
        known = _WEIGHTS.setdefault(bound, {})  # a query's weights depend on its pair and the bound alone
        for q in self.queries:
            if q.key not in known:
                known[q.key] = _weights(world, bound, q)
        self.weights = np.array([known[q.key] for q in self.queries]).reshape(-1, 7)
        # Queries between two bodies that never move (the base against obstacles) are decided by the
        # re-check's samples alone: their distance is the same everywhere.
        self.moving = np.flatnonzero(self.weights.sum(axis=1) > 0)
        self.tolerance = np.array(
            [
                q.base_tolerance if q.link_a == pb.BASE_LINK and q.body_a == world.robot else q.tolerance
                for q in self.queries
            ]
        )
        self.plan: Prefilter = plan_for(world, [q.key for q in self.queries], frozenset())

    def clearance(
        self, states: FloatArray, wanted: npt.NDArray[np.intp], search: FloatArray, bounds: FloatArray | None = None
    ) -> FloatArray:
        """Lower bounds [m] of the distances of queries ``wanted`` (Q,) at ``states`` (n, 7), shape (n, Q):
        exact up to each query's ``search`` distance (Q,) (nothing closer: ``search``). The world is left
        at the last state where a query ran.

        ``bounds``: the prefilter's lower bounds of every query at ``states`` (n, n_queries), if already
        computed. Which batch they came from does not change the result: a query whose bound reaches
        ``search`` is at least that far, so measuring it would give ``search`` too."""
        if bounds is None:
            bounds = self.plan.lower_bounds(states)
        lower = bounds[:, wanted] - DISTANCE_NOISE_M
        out = np.minimum(lower, search)
        client = self.world.client
        queries = [self.queries[j] for j in wanted.tolist()]
        searches = search.tolist()
        rows: list[int] = []
        columns: list[int] = []
        measured: list[float] = []
        for k, needed in _by_row(lower < search):
            self.world.set_joints(states[k])
            for i in needed:
                rows.append(k)
                columns.append(i)
                measured.append(queries[i].min_distance(client, searches[i]))
        out[rows, columns] = measured
        return out


_WEIGHTS: weakref.WeakKeyDictionary[MotionBound, dict[QueryKey, FloatArray]] = weakref.WeakKeyDictionary()


def _weights(world: World, bound: MotionBound, query: _Query) -> FloatArray:
    """How fast the query's distance can change: |dq| @ weights [m] bounds its change."""
    r = world.robot
    held = world.attached.body if world.attached is not None else None

    def body(b: int, link: int | None) -> int | None:
        if b == r:
            assert link is not None
            return link
        return HELD if b == held else None  # None: an obstacle, which does not move

    a, b = body(query.body_a, query.link_a), body(query.body_b, query.link_b)
    if a is None and b is None:
        return np.zeros(7)
    if a is None or b is None:
        return bound.absolute(a if a is not None else b)  # type: ignore[arg-type]
    return bound.relative(a, b)


def certify_path(
    world: World,
    path: FloatArray,
    resolution: float = VALIDATE_RESOLUTION_RAD,
    *,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
    samples: SampleBounds | None = None,
) -> PathCertificate:
    """Certify a path (N, 7) [rad] that :func:`~.validate.validate_path` accepted at ``resolution``.

    Starts from the re-check's samples (every ``resolution``, L2) and bisects where needed; the world is
    left at the path's first state. ``samples``: the re-check's prefilter bounds at those samples
    (:func:`~.validate.validate_path_with_bounds`), used instead of computing them again when they come
    from the same prefilter and spacing; the certificate is the same either way (see
    :meth:`_Queries.clearance`). Raises ValueError for a path that is not (N, 7), N >= 1.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 7 or path.shape[0] < 1:
        raise ValueError(f"`path` must have shape (N, 7) with N >= 1; got {path.shape}")
    start_q = world.joints()
    qs = _Queries(world, tolerance_m, base_tolerance_m)
    qs.plan.prepare(path[0])
    certificate = PathCertificate(True)
    grids = [_grid(path[i], path[i + 1], resolution) for i in range(path.shape[0] - 1)]
    bounds: list[FloatArray | None] = [None] * len(grids)
    if len(qs.moving):
        bounds = _known_bounds(qs, path, grids, samples, resolution) or _grid_bounds(qs, grids)
    try:
        for i in range(path.shape[0] - 1):
            edge = _certify_edge(qs, i, path[i], path[i + 1], grids[i], bounds[i])
            certificate.edges.append(edge[0])
            if edge[1] is not None:
                certificate.ok, certificate.failure = False, edge[1]
                break
    finally:
        world.set_joints(path[0] if certificate.ok else start_q)
    return certificate


def _grid(q_a: FloatArray, q_b: FloatArray, resolution: float) -> FloatArray:
    """The re-check's samples of the edge ``q_a`` -> ``q_b``, both ends included: (n + 1, 7) [rad]."""
    n = max(1, math.ceil(float(np.linalg.norm(q_b - q_a)) / resolution))
    states: FloatArray = q_a + (q_b - q_a) * (np.arange(n + 1) / n)[:, None]
    return states


def _known_bounds(
    qs: _Queries, path: FloatArray, grids: list[FloatArray], samples: SampleBounds | None, resolution: float
) -> list[FloatArray | None] | None:
    """Every edge's sample bounds from the re-check's (the waypoints inside the path measured here: the
    re-check reached them as the end of the previous edge, which may differ in the last bit), or None if
    they are not the ones this certificate needs."""
    if samples is None or samples.plan is not qs.plan or samples.resolution != resolution:
        return None
    if len(samples.edges) != len(grids) or any(len(e) != len(g) - 1 for e, g in zip(samples.edges, grids, strict=True)):
        return None
    inner = qs.plan.lower_bounds(path[1:-1]) if len(path) > 2 else samples.first[:0]
    firsts = [samples.first, *(inner[i : i + 1] for i in range(len(inner)))]
    return [np.concatenate([first, rows]) for first, rows in zip(firsts, samples.edges, strict=True)]


def _grid_bounds(qs: _Queries, grids: list[FloatArray]) -> list[FloatArray | None]:
    """The prefilter's lower bounds at every edge's samples, computed for many edges at once (batches of
    about :data:`_BOUND_BATCH` states: one numpy pass instead of one per edge)."""
    out: list[FloatArray | None] = []
    start = 0
    while start < len(grids):
        stop, size = start, 0
        while stop < len(grids) and (stop == start or size + len(grids[stop]) <= _BOUND_BATCH):
            size += len(grids[stop])
            stop += 1
        bounds = qs.plan.lower_bounds(np.concatenate(grids[start:stop]))
        rows = np.cumsum([len(g) for g in grids[start:stop]])[:-1]
        out += np.split(bounds, rows)
        start = stop
    return out


def _certify_edge(
    qs: _Queries, index: int, q_a: FloatArray, q_b: FloatArray, states: FloatArray, bounds: FloatArray | None
) -> tuple[EdgeCertificate, PathCheck | None]:
    """Certify one edge from its samples ``states`` (:func:`_grid`) and their prefilter bounds, if known."""
    cert = EdgeCertificate(index)
    moving = qs.moving
    if not len(moving):
        return cert, None
    n = len(states) - 1
    step_motion = np.abs((q_b - q_a) / n) @ qs.weights[moving].T  # (Q,) motion bound of one grid interval
    grid = qs.clearance(states, moving, step_motion + DISTANCE_NOISE_M, bounds)  # (n + 1, Q)
    tol = qs.tolerance[moving]
    # Work list: (start state, end state, clearances at both ends for the queries, query columns, motion, depth)
    work: list[tuple[FloatArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.intp], FloatArray, int]] = []
    cert.intervals += n * len(moving)
    failing = grid[:-1] + grid[1:] - step_motion <= -2 * tol + 2 * DISTANCE_NOISE_M  # (n, Q), all intervals at once
    for k in np.flatnonzero(failing.any(axis=1)).tolist():
        fail = np.flatnonzero(failing[k])
        work.append((states[k], states[k + 1], grid[k, fail], grid[k + 1, fail], fail, step_motion[fail], 0))
    while work:
        s_a, s_b, c_a, c_b, cols, motion, depth = work.pop()
        t = tol[cols]
        dense = motion <= t
        cert.dense += int(dense.sum())
        cols, c_a, c_b, motion, t = cols[~dense], c_a[~dense], c_b[~dense], motion[~dense], t[~dense]
        if not len(cols):
            continue
        if depth >= MAX_DEPTH:
            reason = f"edge {index}: could not be certified between samples (bisection depth {depth})"
            return cert, PathCheck(False, 0, index, s_a.copy(), None, None, reason)
        mid = (s_a + s_b) / 2
        half = motion / 2
        c_mid = qs.clearance(mid[None], moving[cols], half + DISTANCE_NOISE_M)[0]
        cert.added_samples += 1
        cert.intervals += len(cols)
        hit = np.flatnonzero(c_mid < -t)
        if len(hit):
            j = int(moving[cols[hit[np.argmin(c_mid[hit])]]])
            qs.world.set_joints(mid)
            found = qs.queries[j].collision(qs.world.client)
            assert found is not None  # it was just measured deeper than the tolerance
            failure = _collision_failure(mid, index, 0, found)
            reason = failure.reason.replace(" penetrate", " penetrate between the re-check's samples,")
            return cert, PathCheck(False, 0, index, mid.copy(), failure.pair, failure.distance_m, reason)
        for lo, hi, c_lo, c_hi in ((s_a, mid, c_a, c_mid), (mid, s_b, c_mid, c_b)):
            fail = np.flatnonzero(c_lo + c_hi - half <= -2 * t + 2 * DISTANCE_NOISE_M)
            if len(fail):
                work.append((lo, hi, c_lo[fail], c_hi[fail], cols[fail], half[fail], depth + 1))
    return cert, None
