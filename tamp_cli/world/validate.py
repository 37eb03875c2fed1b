"""An independent, stateless re-check of a joint-space path before it is executed.

It deliberately shares nothing with :class:`~tamp_cli.world.collision.CollisionChecker`'s fast path:
no ``performCollisionDetection``, no contact cache, no Bullet collision filters. It enumerates the
pairs that matter from first principles and measures each with ``getClosestPoints`` (search
distance 10 µm: see :data:`~tamp_cli.world.collision.CLOSEST_QUERY_M`), pair by pair, at every state:

* every robot link with geometry (except the fixed base) against every obstacle body;
* the fixed base ``panda_link0`` against every obstacle, with the base tolerance (its mount);
* the robot's self-collision pairs (:attr:`World.self_pairs`);
* the held object against every obstacle and every robot link except the gripper links;
* minus ignored bodies, and minus the gripper links and the held object against bodies whose contact
  is currently allowed.

Edges are checked in order, every ``resolution`` (0.005 rad by default: twice as fine as the
planners' 0.01 rad edge check).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet

from tamp_cli.world import pb, robot
from tamp_cli.world.collision import CLOSEST_QUERY_M, DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M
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


class _Query:
    """One ``getClosestPoints`` call: body A (all links, or one) against body B (all links, or one).

    Points on links of A listed in ``skip_links_a`` do not count; a point counts as a collision when
    its distance is below minus the tolerance of its link on A (``base_tolerance`` for the base).
    """

    __slots__ = ("base_tolerance", "body_a", "body_b", "kwargs", "name_a", "name_b", "skip_links_a", "tolerance")

    def __init__(
        self,
        body_a: int,
        body_b: int,
        *,
        link_a: int | None = None,
        link_b: int | None = None,
        name_a: dict[int, str] | str,
        name_b: dict[int, str] | str,
        tolerance: float,
        base_tolerance: float | None = None,
        skip_links_a: frozenset[int] = frozenset(),
    ) -> None:
        self.body_a, self.body_b = body_a, body_b
        self.kwargs: dict[str, int] = {}
        if link_a is not None:
            self.kwargs["linkIndexA"] = link_a
        if link_b is not None:
            self.kwargs["linkIndexB"] = link_b
        self.name_a, self.name_b = name_a, name_b
        self.tolerance = tolerance
        self.base_tolerance = tolerance if base_tolerance is None else base_tolerance
        self.skip_links_a = skip_links_a

    def collision(self, client: int) -> tuple[tuple[str, str], float] | None:
        """The deepest counting penetration of this query, or None."""
        points = pybullet.getClosestPoints(
            self.body_a, self.body_b, CLOSEST_QUERY_M, physicsClientId=client, **self.kwargs
        )
        worst: tuple[tuple[str, str], float] | None = None
        for p in points:
            link_a, link_b, d = int(p[pb.CONTACT_LINK_A]), int(p[pb.CONTACT_LINK_B]), float(p[pb.CONTACT_DISTANCE])
            if link_a in self.skip_links_a:
                continue
            tol = self.base_tolerance if link_a == pb.BASE_LINK else self.tolerance
            if d < -tol and (worst is None or d < worst[1]):
                worst = ((_name(self.name_a, link_a), _name(self.name_b, link_b)), d)
        return worst


def _name(names: dict[int, str] | str, link: int) -> str:
    return names if isinstance(names, str) else names.get(link, f"link{link}")


def _relevant_queries(world: World, tolerance_m: float, base_tolerance_m: float) -> list[_Query]:
    r = world.robot
    ignored = set(world.filters.ignored)
    allowed = set(world.filters.allowed)
    held = world.attached
    obstacles = [
        (n, world.body_id(n)) for n in world.body_names if n not in ignored and (held is None or n != held.name)
    ]
    links = world.link_names
    gripper = frozenset(world.link_index[n] for n in robot.GRIPPER_LINK_NAMES)
    queries: list[_Query] = []
    for obj_name, body in obstacles:
        queries.append(
            _Query(r, body, name_a=links, name_b=obj_name, tolerance=tolerance_m, base_tolerance=base_tolerance_m,
                   skip_links_a=gripper if obj_name in allowed else frozenset())
        )
    index = world.link_index
    for a, b in world.self_pairs:
        queries.append(_Query(r, r, link_a=index[a], link_b=index[b], name_a=a, name_b=b, tolerance=tolerance_m))
    if held is not None and held.name not in ignored:
        for obj_name, body in obstacles:
            if obj_name not in allowed:
                queries.append(_Query(held.body, body, name_a=held.name, name_b=obj_name, tolerance=tolerance_m))
        queries.append(
            _Query(r, held.body, name_a=links, name_b=held.name, tolerance=tolerance_m, skip_links_a=gripper)
        )
    return queries


def first_collision(
    world: World,
    q: np.ndarray,
    *,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
) -> tuple[tuple[str, str], float] | None:
    """The first colliding pair at ``q`` and its distance [m], or None if free (the reference check)."""
    queries = _relevant_queries(world, tolerance_m, base_tolerance_m)
    world.set_joints(q)
    return _first(world.client, queries)


def _first(client: int, queries: list[_Query]) -> tuple[tuple[str, str], float] | None:
    for query in queries:
        hit = query.collision(client)
        if hit is not None:
            return hit
    return None


def validate_path(
    world: World,
    path: np.ndarray,
    resolution: float = VALIDATE_RESOLUTION_RAD,
    *,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
) -> PathCheck:
    """Re-check a path (N, 7) [rad] state by state; the world is left at the path's last state checked.

    Raises:
        ValueError: ``path`` is not an (N, 7) array with N >= 1, or ``resolution`` is not positive.
    """
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 7 or path.shape[0] < 1:
        raise ValueError(f"`path` must have shape (N, 7) with N >= 1; got {path.shape}")
    if not resolution > 0:
        raise ValueError(f"`resolution` must be > 0 rad; got {resolution}")
    queries = _relevant_queries(world, tolerance_m, base_tolerance_m)
    lower, upper = world.lower, world.upper
    n_states = 0

    def check(q: np.ndarray, edge: int) -> PathCheck | None:
        nonlocal n_states
        n_states += 1
        # Inclusive bounds, with slack for the last bit of interpolation round-off at a bound.
        out = (q < lower - BOUND_SLACK_RAD) | (q > upper + BOUND_SLACK_RAD)
        if np.any(out):
            bad = int(np.argmax(out))
            return PathCheck(False, n_states, edge, q.copy(), None, None,
                             f"edge {edge}: joint {bad + 1} = {q[bad]:.4f} rad is outside "
                             f"[{lower[bad]:.4f}, {upper[bad]:.4f}]")
        world.set_joints(q)
        hit = _first(world.client, queries)
        if hit is None:
            return None
        (a, b), d = hit
        return PathCheck(False, n_states, edge, q.copy(), (a, b), d,
                         f"edge {edge}: {a} vs {b} penetrate by {-d * 1000:.2f} mm")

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
