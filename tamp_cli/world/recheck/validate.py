"""An independent, stateless re-check of a joint-space path before it is executed.

It deliberately shares nothing with :class:`~tamp_cli.world.collision.CollisionChecker`'s fast path:
no ``performCollisionDetection``, no contact cache, no Bullet collision filters. It enumerates (:mod:`.queries`) the
pairs that matter from first principles and measures each with ``getClosestPoints`` (search
distance 10 µm: see :data:`~tamp_cli.world.collision.CLOSEST_QUERY_M`), pair by pair, at every state:

* every robot link with geometry (except the fixed base) against every obstacle body;
* the fixed base ``panda_link0`` against every obstacle, with the base tolerance (its mount);
* the robot's self-collision pairs (:attr:`World.self_pairs`);
* the held object against every obstacle and every robot link;
* minus what the world's allowed-collision matrix (:mod:`tamp_cli.world.acm`) allows now, read from its
  entries by name: the robot links an entry lets touch a body, the held object where an entry lets it
  (while held, the gripper links may touch it).

Edges are checked in order, every ``resolution`` (0.005 rad by default: twice as fine as the
planners' 0.01 rad edge check).

By default a sound prefilter (:mod:`.prefilter`) skips the queries whose pair it proves to be more
than 5 mm apart at a state, from bounding volumes that contain the geometry (:mod:`tamp_cli.world.bounds`), distance
tables of link pairs that only two joints move (:mod:`tamp_cli.world.pairtable`) and distances that cannot change
(the fixed base against obstacles, ``panda_link7`` against the held object), measured once per re-check.
Whole-robot queries are split into one query per link for it: the same pairs, tolerances and points.
Every other query runs as without it, so the verdict, the failing state and pair, the distance and the
state count are those of ``prefilter=False`` (about 6-15x slower; ``tests/world/test_validate.py`` and
``benchmarks/validate_speed.py --verify`` compare the two).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from tamp_cli.world import pb
from tamp_cli.world.bounds import PREFILTER_MARGIN_M
from tamp_cli.world.collision import DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M
from tamp_cli.world.recheck.prefilter import Prefilter, plan_for
from tamp_cli.world.recheck.queries import Hit, _first, _Query, _relevant_queries, _split
from tamp_cli.world.world import World

#: Default state spacing of the re-check [rad, L2].
VALIDATE_RESOLUTION_RAD = 0.005
#: Interpolating between two states at a joint bound may overshoot it by a few ulps [rad].
BOUND_SLACK_RAD = 1e-9


@dataclass(frozen=True)
class PathCheck:
    """Verdict of :func:`validate_path`.

    Attributes:
        ok: True when every state of every edge is within bounds and collision-free.
        n_states: states checked.
        edge_index: index ``i`` of the first failing edge ``path[i] -> path[i + 1]`` (-1 when the
            first waypoint itself fails), or None.
        q: the first failing configuration [rad] (7,), or None.
        pair: names of its colliding pair, or None (e.g. when a joint bound is violated).
        distance_m: signed distance of that pair [m], or None.
        reason: a one-line explanation, empty when ``ok``.
    """

    ok: bool
    n_states: int
    edge_index: int | None = None
    q: np.ndarray | None = None
    pair: tuple[str, str] | None = None
    distance_m: float | None = None
    reason: str = ""

    @property
    def message(self) -> str:
        """Alias of :attr:`reason`."""
        return self.reason


def validate_path(
    world: World,
    path: np.ndarray,
    resolution: float = VALIDATE_RESOLUTION_RAD,
    *,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
    prefilter: bool = True,
) -> PathCheck:
    """Re-check a path; see :func:`validate_path_with_bounds` (this is its verdict alone)."""
    return validate_path_with_bounds(
        world, path, resolution, tolerance_m=tolerance_m, base_tolerance_m=base_tolerance_m, prefilter=prefilter
    )[0]


@dataclass(frozen=True)
class SampleBounds:
    """The prefilter's lower bounds [m] at the re-check's samples of a path that passed, for the edge
    certificate (:func:`~.certify.certify_path`), which starts from the same samples.

    Attributes:
        plan: the prefilter that computed them (its queries are the columns).
        resolution: the re-check's state spacing [rad].
        first: the bounds at the path's first waypoint (1, n_queries).
        edges: per edge ``i``, the bounds at its samples ``k = 1 .. n`` (n, n_queries), in order.
    """

    plan: Prefilter
    resolution: float
    first: np.ndarray
    edges: list[np.ndarray]


def validate_path_with_bounds(
    world: World,
    path: np.ndarray,
    resolution: float = VALIDATE_RESOLUTION_RAD,
    *,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
    prefilter: bool = True,
) -> tuple[PathCheck, SampleBounds | None]:
    """Re-check a path (N, 7) [rad] state by state; the world is left at the path's last state checked.
    Returns the verdict and, when the path passed with the prefilter, the prefilter's bounds at its
    samples (:class:`SampleBounds`, for the edge certificate), else None.

    With ``prefilter`` (the default), a query is skipped at a state only when bounding volumes prove its
    pair farther apart than :data:`~tamp_cli.world.bounds.PREFILTER_MARGIN_M` (see :mod:`.prefilter`);
    the verdict, the failing state and pair and the state count are those of ``prefilter=False``, which
    runs every query at every state.

    Raises:
        ValueError: ``path`` is not an (N, 7) array with N >= 1, or ``resolution`` is not positive.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 7 or path.shape[0] < 1:
        raise ValueError(f"`path` must have shape (N, 7) with N >= 1; got {path.shape}")
    if not resolution > 0:
        raise ValueError(f"`resolution` must be > 0 rad; got {resolution}")
    queries = _relevant_queries(world, tolerance_m, base_tolerance_m)
    if prefilter and _n_states(path, resolution) > _PLAIN_MAX_STATES:
        return _validate_prefiltered(world, path, resolution, queries)
    return _validate_plain(world, path, resolution, queries), None


def _validate_plain(world: World, path: np.ndarray, resolution: float, queries: list[_Query]) -> PathCheck:
    lower, upper = world.lower, world.upper
    n_states = 0

    def check(q: np.ndarray, edge: int) -> PathCheck | None:
        nonlocal n_states
        n_states += 1
        bounds = _bounds_failure(q, lower, upper, edge, n_states)
        if bounds is not None:
            return bounds
        world.set_joints(q)
        hit = _first(world.client, queries)
        return None if hit is None else _collision_failure(q, edge, n_states, hit)

    failure = check(path[0], -1)
    if failure is not None:
        return failure
    for i in range(path.shape[0] - 1):
        q_a, q_b = path[i], path[i + 1]
        n = max(1, math.ceil(float(np.linalg.norm(q_b - q_a)) / resolution))
        for k in range(1, n + 1):
            failure = check(q_a + (q_b - q_a) * (k / n), i)
            if failure is not None:
                return failure
    return PathCheck(True, n_states)


def _out_of_bounds(qs: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    # Inclusive bounds, with slack for the last bit of interpolation round-off at a bound.
    out: np.ndarray = (qs < lower - BOUND_SLACK_RAD) | (qs > upper + BOUND_SLACK_RAD)
    return out


def _bounds_failure(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, edge: int, n_states: int) -> PathCheck | None:
    out = _out_of_bounds(q, lower, upper)
    if not np.any(out):
        return None
    bad = int(np.argmax(out))
    return PathCheck(
        False,
        n_states,
        edge,
        q.copy(),
        None,
        None,
        f"edge {edge}: joint {bad + 1} = {q[bad]:.4f} rad is outside [{lower[bad]:.4f}, {upper[bad]:.4f}]",
    )


def _collision_failure(q: np.ndarray, edge: int, n_states: int, hit: Hit) -> PathCheck:
    (a, b), d = hit
    return PathCheck(
        False, n_states, edge, q.copy(), (a, b), d, f"edge {edge}: {a} vs {b} penetrate by {-d * 1000:.2f} mm"
    )


# ------------------------------------------------------------------------------------- prefiltered
#: States per batch of the prefilter: the first batches are small (a colliding path often fails early).
_FIRST_BATCH, _LARGEST_BATCH = 16, 512
#: Paths of at most this many states are checked without the prefilter: setting it up (about 0.5 ms)
#: costs more than it saves on them. The verdict is the same either way.
_PLAIN_MAX_STATES = 4


def _n_states(path: np.ndarray, resolution: float) -> int:
    """About how many states the re-check visits on ``path`` (exactly, up to rounding at step multiples)."""
    lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
    return 1 + int(np.maximum(1, np.ceil(lengths / resolution)).sum())


def _batches(path: np.ndarray, resolution: float) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """The states of :func:`validate_path` in order, bit for bit, as batches (states (m, 7), edge (m,))."""
    yield path[:1], np.array([-1])
    size = _FIRST_BATCH
    states: list[np.ndarray] = []
    edges: list[np.ndarray] = []
    count = 0
    for i in range(path.shape[0] - 1):
        q_a, q_b = path[i], path[i + 1]
        n = max(1, math.ceil(float(np.linalg.norm(q_b - q_a)) / resolution))
        for start in range(1, n + 1, _LARGEST_BATCH):
            k = np.arange(start, min(start + _LARGEST_BATCH, n + 1))
            states.append(q_a + (q_b - q_a) * (k / n)[:, None])
            edges.append(np.full(len(k), i))
            count += len(k)
            if count >= size:
                yield np.concatenate(states), np.concatenate(edges)
                states, edges, count = [], [], 0
                size = min(2 * size, _LARGEST_BATCH)
    if count:
        yield np.concatenate(states), np.concatenate(edges)


def _validate_prefiltered(
    world: World, path: np.ndarray, resolution: float, queries: list[_Query]
) -> tuple[PathCheck, SampleBounds | None]:
    lower, upper = world.lower, world.upper
    client = world.client
    start_q = world.joints()
    subs = _split(world, queries)
    static: dict[int, Hit | None] = {}  # the fixed base against obstacles: the same at every state
    held = world.attached.body if world.attached is not None else None
    for j, (_, query) in enumerate(subs):
        if query.body_a == world.robot and query.link_a == pb.BASE_LINK and query.body_b not in (world.robot, held):
            static[j] = query.collision(client)
    plan = plan_for(world, [q.key for _, q in subs], frozenset(j for j, hit in static.items() if hit is not None))
    plan.prepare(path[0])
    parents = [i for i, _ in subs]
    n_states = 0
    last_q = start_q  # the state the unfiltered check would leave the world at
    kept: list[tuple[np.ndarray, np.ndarray]] = []  # (edge of each state, bounds) of every batch
    for qs, edges in _batches(path, resolution):
        out = _out_of_bounds(qs, lower, upper).any(axis=1)
        n_ok = int(np.argmax(out)) if out.any() else len(qs)
        if n_ok:
            bounds = plan.lower_bounds(qs[:n_ok])
            kept.append((edges[:n_ok], bounds))
            needed = ~(bounds > PREFILTER_MARGIN_M)  # Prefilter.needed
            for k, columns in _by_row(needed):
                world.set_joints(qs[k])
                hit = _first_of(client, subs, parents, static, columns)
                if hit is not None:
                    return _collision_failure(qs[k], int(edges[k]), n_states + k + 1, hit), None
            last_q = qs[n_ok - 1]
        n_states += n_ok
        if n_ok < len(qs):
            world.set_joints(last_q)
            failure = _bounds_failure(qs[n_ok], lower, upper, int(edges[n_ok]), n_states + 1)
            assert failure is not None
            return failure, None
    world.set_joints(last_q)
    return PathCheck(True, n_states), _sample_bounds(plan, resolution, path, kept)


def _sample_bounds(
    plan: Prefilter, resolution: float, path: np.ndarray, kept: list[tuple[np.ndarray, np.ndarray]]
) -> SampleBounds | None:
    """The bounds of a passed re-check, split by edge (None if a batch is missing)."""
    edges = np.concatenate([e for e, _ in kept])
    bounds = np.concatenate([b for _, b in kept])
    if not len(edges) or edges[0] != -1:
        return None
    per_edge = [bounds[edges == i] for i in range(path.shape[0] - 1)]
    return SampleBounds(plan, resolution, bounds[:1], per_edge)


def _by_row(mask: np.ndarray) -> Iterator[tuple[int, list[int]]]:
    """The rows of a boolean (n, m) array with any True, in order, each with its True columns (ascending):
    one numpy pass instead of one per row."""
    rows, columns = np.nonzero(mask)
    if not len(rows):
        return
    starts = [0, *(np.flatnonzero(np.diff(rows)) + 1).tolist(), len(rows)]
    row_list, column_list = rows.tolist(), columns.tolist()
    for a, b in itertools.pairwise(starts):
        yield row_list[a], column_list[a:b]


def _first_of(
    client: int,
    subs: list[tuple[int, _Query]],
    parents: list[int],
    static: dict[int, Hit | None],
    indices: np.ndarray | list[int],
) -> Hit | None:
    """The reference verdict from the needed sub-queries ``indices`` (ascending): the deepest hit of the
    first query with a hit (skipped sub-queries cannot hit)."""
    worst: Hit | None = None
    current = -1
    for j in indices.tolist() if isinstance(indices, np.ndarray) else indices:
        if parents[j] != current:
            if worst is not None:
                return worst
            current = parents[j]
        hit = static[j] if j in static else subs[j][1].collision(client)
        if hit is not None and (worst is None or hit[1] < worst[1]):
            worst = hit
    return worst
