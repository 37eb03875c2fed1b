"""The planning clearance: how close an unallowed pair may come while a motion is planned.

Both planners' checkers (:mod:`.collision`, :mod:`.boundcheck`) judge a state by the tolerance rule (no
tested pair penetrates deeper than ``tolerance_m``) outside a motion, and, inside a motion
(:meth:`~tamp_cli.world.collision.CollisionChecker.motion`), by the clearance rule: every tested pair (a
pair the allowed-collision matrix does not exempt) must stay at least its *need* apart, which is the
clearance, or less for a pair that an endpoint of the motion already puts close: its distance there less
half the clearance (:data:`ENDPOINT_DIP`), never less than ``-tolerance_m``. docs/safety.md, "The planning
clearance", gives the rule and the measurements behind the default.

:class:`NearPairs` lists the tested pairs (exactly the pairs the bound model tests, the fixed base against
obstacles aside) and measures, statelessly, every one whose PyBullet AABBs come within a distance.
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M
from tamp_cli.world import pb
from tamp_cli.world.acm import PairKey
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]
__all__ = ["DEFAULT_CLEARANCE_M", "NearPairs", "endpoint_needs", "pair_distance", "tested_pairs"]

#: ``getClosestPoints`` search distance beyond the clearance [m] (any positive distance selects GJK/EPA).
SEARCH_SLACK_M = 1e-5
#: Near an endpoint a pair may come this share of the clearance closer than it is there: a pair that an
#: endpoint puts closer than 1.5 clearances needs only its distance there less half a clearance.
ENDPOINT_DIP = 0.5
#: States whose distances :meth:`NearPairs.distances_at` keeps.
_RECENT_STATES = 8


def _shaped_links(body: int, client: int) -> list[int]:
    return [
        link
        for link in range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=client))
        if pybullet.getCollisionShapeData(body, link, physicsClientId=client)
    ]


def tested_pairs(world: World) -> list[PairKey]:
    """Every pair the planners' checkers test, robot link or held object first: each robot link but the
    fixed base and each link of the held object against each obstacle link, the robot's self pairs and the
    held object against every robot link, minus the pairs the world's ACM exempts."""
    c, r = world.client, world.robot
    skip = world.acm.exempt_pairs()
    held = world.attached.body if world.attached is not None else None
    robot_links = list(world.geometric_links)
    held_links = _shaped_links(held, c) if held is not None else []
    movers = [(r, link) for link in robot_links] + [(held, link) for link in held_links if held is not None]
    units = [(body, link) for body in world.environment_bodies() for link in _shaped_links(body, c)]
    keys: list[PairKey] = []
    for body, link in movers:
        if body == r and link == pb.BASE_LINK:
            continue
        keys += [(body, link, ob, ol) for ob, ol in units if (body, link, ob, ol) not in skip]
    for a, b in world.self_pairs:
        la, lb = world.link_index[a], world.link_index[b]
        if la in robot_links and lb in robot_links and (r, la, r, lb) not in skip:
            keys.append((r, la, r, lb))
    if held is not None:
        for link in held_links:
            keys += [(r, lr, held, link) for lr in robot_links if (r, lr, held, link) not in skip]
    return keys


class NearPairs:
    """The tested pairs of a world and their distances at the world's current state.

    The pair list and the obstacles' AABBs are rebuilt whenever ``env_version`` or the ACM's ``version``
    changes; the robot's and the held object's AABBs are read at every call (``getAABB`` follows the pose).
    """

    def __init__(self, world: World) -> None:
        self.world = world
        self._key: tuple[int, int] | None = None
        self.keys: list[PairKey] = []
        self._sides: list[tuple[int, int]] = []  # the (body, link) of each AABB row
        self._n_moving = 0
        self._boxes = np.zeros((0, 2, 3))
        self._a = np.zeros(0, dtype=np.int64)
        self._b = np.zeros(0, dtype=np.int64)
        #: The last few :meth:`distances_at` answers, by everything they depend on.
        self._recent: OrderedDict[tuple[object, ...], dict[PairKey, float]] = OrderedDict()

    def _refresh(self) -> None:
        w = self.world
        self._key = (w.env_version, w.acm.version)
        self.keys = tested_pairs(w)
        r = w.robot
        held = w.attached.body if w.attached is not None else r
        ends = {(k[i], k[i + 1]) for k in self.keys for i in (0, 2)}
        movers = {side for side in ends if side[0] in (r, held)}
        fixed = ends - movers
        self._sides = sorted(movers) + sorted(fixed)
        self._n_moving = len(movers)
        row = {side: i for i, side in enumerate(self._sides)}
        self._a = np.array([row[(k[0], k[1])] for k in self.keys], dtype=np.int64)
        self._b = np.array([row[(k[2], k[3])] for k in self.keys], dtype=np.int64)
        c = w.client
        self._boxes = np.zeros((len(self._sides), 2, 3))
        for i, (body, link) in enumerate(self._sides[self._n_moving :], start=self._n_moving):
            self._boxes[i] = pybullet.getAABB(body, link, physicsClientId=c)

    def distances(self, within: float) -> dict[PairKey, float]:
        """Signed distance [m] of every tested pair closer than ``within`` [m] at the current state
        (``getClosestPoints`` with a search distance of ``within`` plus :data:`SEARCH_SLACK_M`, on the pairs
        whose AABBs are closer than ``within``); pairs farther apart are left out."""
        w = self.world
        if self._key != (w.env_version, w.acm.version):
            self._refresh()
        if not self.keys:
            return {}
        c = w.client
        boxes = self._boxes
        for i in range(self._n_moving):
            body, link = self._sides[i]
            boxes[i] = pybullet.getAABB(body, link, physicsClientId=c)
        lo_a, hi_a = boxes[self._a, 0], boxes[self._a, 1]
        lo_b, hi_b = boxes[self._b, 0], boxes[self._b, 1]
        gap = np.maximum(np.maximum(lo_b - hi_a, lo_a - hi_b), 0.0)
        near = np.flatnonzero(np.einsum("ij,ij->i", gap, gap) < within * within)
        out: dict[PairKey, float] = {}
        search = within + SEARCH_SLACK_M
        for t in near.tolist():
            d = pair_distance(c, self.keys[t], search)
            if d < within:
                out[self.keys[t]] = d
        return out

    def distances_at(self, q: list[float], within: float) -> dict[PairKey, float]:
        """:meth:`distances` with the arm at ``q`` [rad] (where it is left), or the same answer as a recent
        call at the same state: the same joints, finger opening, obstacles (``env_version``, which also
        changes with every attachment) and allowed-collision matrix. A tool line's consecutive edges share a
        waypoint, so :func:`endpoint_needs` measures most waypoints twice otherwise."""
        w = self.world
        key = (tuple(q), within, w.finger_opening_m, w.env_version, w.acm.version)
        hit = self._recent.get(key)
        if hit is not None:
            self._recent.move_to_end(key)
            return hit
        w.set_joints(q)
        out = self._recent[key] = self.distances(within)
        while len(self._recent) > _RECENT_STATES:
            self._recent.popitem(last=False)
        return out


def pair_distance(client: int, key: PairKey, search_m: float) -> float:
    """The signed distance [m] of one pair by ``getClosestPoints`` with search distance ``search_m``;
    ``inf`` when nothing is closer than that."""
    points = pybullet.getClosestPoints(
        key[0], key[2], search_m, linkIndexA=key[1], linkIndexB=key[3], physicsClientId=client
    )
    return min((float(p[pb.CONTACT_DISTANCE]) for p in points), default=float("inf"))


def endpoint_needs(
    near: NearPairs, endpoints: list[list[float]], clearance_m: float, tolerance_m: float
) -> dict[PairKey, float]:
    """The needs [m] that differ from ``clearance_m``: for each tested pair closer than ``(1 + ENDPOINT_DIP)``
    clearances at an endpoint (arm joints [rad]), its smallest distance there less ``ENDPOINT_DIP``
    clearances, never below ``-tolerance_m``. Keys in both orders. The arm may be left at any endpoint."""
    needs: dict[PairKey, float] = {}
    dip = ENDPOINT_DIP * clearance_m
    for q in endpoints:
        for key, d in near.distances_at(q, clearance_m + dip).items():
            need = max(-tolerance_m, min(needs.get(key, clearance_m), d - dip))
            needs[key] = needs[(key[2], key[3], key[0], key[1])] = need
    return needs
