"""The re-check's ``getClosestPoints`` queries: which pairs matter in a world, and one query's verdict.

:func:`_relevant_queries` enumerates the pairs from first principles (see :mod:`.validate`), each a
:class:`_Query`; :func:`_split` turns whole-robot queries into one per link (the same pairs, tolerances and
points), the form the prefilter works on.
"""

from __future__ import annotations

import numpy as np
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.collision import CLOSEST_QUERY_M, DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M
from tamp_cli.world.recheck.prefilter import QueryKey
from tamp_cli.world.world import World


class _Query:
    """One ``getClosestPoints`` call: body A (all links, or one) against body B (all links, or one).

    Points on links of A listed in ``skip_links_a`` do not count; a point counts as a collision when
    its distance is below minus the tolerance of its link on A (``base_tolerance`` for the base).
    """

    __slots__ = (
        "base_tolerance",
        "body_a",
        "body_b",
        "kwargs",
        "link_a",
        "link_b",
        "name_a",
        "name_b",
        "skip_links_a",
        "tolerance",
    )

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
        self.link_a, self.link_b = link_a, link_b
        self.kwargs: dict[str, int] = {}
        if link_a is not None:
            self.kwargs["linkIndexA"] = link_a
        if link_b is not None:
            self.kwargs["linkIndexB"] = link_b
        self.name_a, self.name_b = name_a, name_b
        self.tolerance = tolerance
        self.base_tolerance = tolerance if base_tolerance is None else base_tolerance
        self.skip_links_a = skip_links_a

    def for_link(self, link: int) -> _Query:
        """The same query restricted to link ``link`` of body A."""
        return _Query(
            self.body_a,
            self.body_b,
            link_a=link,
            link_b=self.link_b,
            name_a=self.name_a,
            name_b=self.name_b,
            tolerance=self.tolerance,
            base_tolerance=self.base_tolerance,
            skip_links_a=self.skip_links_a,
        )

    @property
    def key(self) -> QueryKey:
        """(body_a, link_a, body_b, link_b); a link of None means all links."""
        return (self.body_a, self.link_a, self.body_b, self.link_b)

    def min_distance(self, client: int, search_m: float) -> float:
        """The smallest signed distance [m] of this query's counting points, or ``search_m`` if none is
        within ``search_m``."""
        points = pybullet.getClosestPoints(self.body_a, self.body_b, search_m, physicsClientId=client, **self.kwargs)
        distances = [
            float(p[pb.CONTACT_DISTANCE]) for p in points if int(p[pb.CONTACT_LINK_A]) not in self.skip_links_a
        ]
        return min([search_m, *distances])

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
    """The queries of a state check, from first principles and the world's ACM entries (by name)."""
    r = world.robot
    acm = world.acm
    entries = acm.entries
    held = world.attached
    obstacles = [(n, world.body_id(n)) for n in world.body_names if held is None or n != held.name]
    links = world.link_names
    queries: list[_Query] = []
    for obj_name, body in obstacles:
        queries.append(
            _Query(
                r,
                body,
                name_a=links,
                name_b=obj_name,
                tolerance=tolerance_m,
                base_tolerance=base_tolerance_m,
                skip_links_a=acm.robot_links_allowed(obj_name, entries),
            )
        )
    index = world.link_index
    for a, b in world.self_pairs:
        queries.append(_Query(r, r, link_a=index[a], link_b=index[b], name_a=a, name_b=b, tolerance=tolerance_m))
    if held is not None:
        for obj_name, body in obstacles:
            if not acm.held_allowed(obj_name, entries):
                queries.append(_Query(held.body, body, name_a=held.name, name_b=obj_name, tolerance=tolerance_m))
        queries.append(
            _Query(
                r,
                held.body,
                name_a=links,
                name_b=held.name,
                tolerance=tolerance_m,
                skip_links_a=acm.robot_links_allowed(held.name, entries),
            )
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


Hit = tuple[tuple[str, str], float]


def _split(world: World, queries: list[_Query]) -> list[tuple[int, _Query]]:
    """Every query as (index of the query, query), whole-robot queries split into one per link.

    Links come in ascending index order (the base first), the order in which a whole-robot query
    reports its points, so the deepest point and its ties come out as in the whole-robot query.
    """
    out: list[tuple[int, _Query]] = []
    for i, query in enumerate(queries):
        if query.body_a == world.robot and query.link_a is None:
            out += [(i, query.for_link(link)) for link in world.geometric_links if link not in query.skip_links_a]
        else:
            out.append((i, query))
    return out
