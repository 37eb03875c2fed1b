"""The fast collision checker the motion planners call millions of times.

One state check poses the arm with one ``resetJointStatesMultiDof`` call, moves the held object with
the hand, runs ``performCollisionDetection`` and reads every contact with one ``getContactPoints()``
call. Bullet only computes the pairs that can matter (see :mod:`.filters`), contacts of pairs that the
world's allowed-collision matrix exempts (:mod:`.acm`) are dropped, and each reported penetration
is then confirmed with a stateless ``getClosestPoints`` on that pair, because the contact cache
sometimes still holds a penetration from an earlier pose (about 1 state in 20,000 on MotionBenchMaker's
table sets; ``benchmarks/checker_agreement.py`` compares against a stateless reference), and
because Bullet's box-box contact algorithm over-reports the depth of shallow edge contacts (a tilted
box resting on a table by 1 µm is reported 0.38 mm deep).

A pair is in collision when its signed distance is below ``-tolerance_m`` (default 0.1 mm):
penetration counts, touching does not (Bullet's GJK/EPA noise on touching convex shapes is about
1e-6 m, and an object resting on the table or placed in a bin touches it exactly).
The fixed base link is never reported by the contact pass; it is checked against the obstacles once
per obstacle change, with ``base_tolerance_m`` (2 mm), because pybullet_data's ``panda_link0`` mesh
reaches 1.03 mm below its frame and so always penetrates the surface the robot is mounted on.

Inside a motion (:meth:`CollisionChecker.motion`, what a planning query runs in) the rule is stricter: every
tested pair must stay at least the planning clearance ``clearance_m`` apart, or, for a pair an endpoint of
the motion already puts close, at least its distance there less half the clearance (:mod:`.clearance`,
docs/safety.md). Then each state measures, with ``getClosestPoints``, every tested pair whose AABBs come
within the clearance.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Iterator
from contextlib import contextmanager
from operator import le

import numpy as np
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.acm import PairKey
from tamp_cli.world.clearance import DEFAULT_CLEARANCE_M, NearPairs, endpoint_needs
from tamp_cli.world.world import World

#: Penetration deeper than this is a collision [m].
DEFAULT_TOLERANCE_M = 1e-4
#: Penetration of the fixed base into obstacles tolerated (its mount) [m].
DEFAULT_BASE_TOLERANCE_M = 2e-3
#: Default edge resolution: the largest joint-space step [rad, L2] between checked states.
DEFAULT_RESOLUTION_RAD = 0.01
#: ``getClosestPoints`` search distance [m]. It must be positive: with exactly 0, PyBullet answers
#: some shape pairs (boxes inside compounds) with its contact algorithm, whose box-box depth is off
#: by up to 0.7 mm for tilted boxes; any positive distance selects the exact GJK/EPA closest points.
CLOSEST_QUERY_M = 1e-5

_BODY_A, _BODY_B = pb.CONTACT_BODY_A, pb.CONTACT_BODY_B
_LINK_A, _LINK_B = pb.CONTACT_LINK_A, pb.CONTACT_LINK_B
_DIST = pb.CONTACT_DISTANCE


@functools.lru_cache(maxsize=4096)
def edge_order(n: int) -> tuple[int, ...]:
    """Order in which to check states ``1..n`` of an edge cut into ``n`` steps.

    The far end ``n`` first (a planner's new state is the likeliest to collide), then the interior
    by bisection (midpoint, then quarter points, ...), so a colliding edge fails after few checks.
    """
    order = [n]
    intervals = [(0, n)]
    while intervals:
        nxt = []
        for lo, hi in intervals:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        intervals = nxt
    return tuple(order)


class CollisionChecker:
    """Validity of arm configurations and straight joint-space edges in one :class:`World`.

    Attributes:
        lower / upper: inclusive joint bounds [rad], shape (7,).
        resolution: largest L2 step [rad] between states checked along an edge.
        tolerance_m: penetration depth [m] above which a pair collides.
        clearance_m: planning clearance [m]: inside :meth:`motion`, the distance every tested pair must keep
            (less where an endpoint puts it close); 0 switches the clearance rule off.
        n_state_checks: state checks so far (``is_valid`` calls plus states inside ``check_motion``).
        time_in_checks_s: wall time spent in ``is_valid`` and ``check_motion`` [s].
        n_unconfirmed_contacts: reported penetrations that ``getClosestPoints`` did not confirm
            (stale contacts and over-reported box-box depths).
    """

    def __init__(
        self,
        world: World,
        *,
        resolution: float = DEFAULT_RESOLUTION_RAD,
        tolerance_m: float = DEFAULT_TOLERANCE_M,
        base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
        clearance_m: float = DEFAULT_CLEARANCE_M,
    ) -> None:
        if not resolution > 0:
            raise ValueError(f"`resolution` must be > 0 rad; got {resolution}")
        if not tolerance_m >= 0 or not base_tolerance_m >= 0:
            raise ValueError("`tolerance_m` and `base_tolerance_m` must be >= 0")
        if not clearance_m >= 0:
            raise ValueError(f"`clearance_m` must be >= 0 m; got {clearance_m}")
        self.world = world
        self.lower: np.ndarray = world.lower.copy()
        self.upper: np.ndarray = world.upper.copy()
        self._lower_list: list[float] = self.lower.tolist()
        self._upper_list: list[float] = self.upper.tolist()
        self.resolution = float(resolution)
        self.tolerance_m = float(tolerance_m)
        self.base_tolerance_m = float(base_tolerance_m)
        self.clearance_m = float(clearance_m)
        #: Inside a motion: the needs [m] of the pairs that differ from the clearance; None outside one.
        self._needs: dict[PairKey, float] | None = None
        self._near = NearPairs(world)
        self.n_state_checks = 0
        self.time_in_checks_s = 0.0
        self.n_unconfirmed_contacts = 0
        self._base_key: tuple[int, int] | None = None
        self._base_hits: list[tuple[int, int, int, int]] = []

    # ------------------------------------------------------------------------------ the protocol
    def is_valid(self, q: np.ndarray) -> bool:
        """True when ``q`` [rad] (7,) is within the inclusive bounds and collision-free."""
        t0 = time.perf_counter()
        self.n_state_checks += 1
        values = q.tolist()
        ok = self._in_bounds(values) and self._free(values)
        self.time_in_checks_s += time.perf_counter() - t0
        return ok

    def valid_many(self, states: np.ndarray) -> np.ndarray:
        """``[is_valid(q) for q in states]`` for ``states`` (M, 7) [rad], as a bool array (M,). The
        bound-first checker decides the whole batch in one compiled call."""
        return np.array([self.is_valid(q) for q in np.asarray(states, dtype=float).reshape(-1, 7)], dtype=bool)

    def check_motion(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """True when the straight edge ``q_a`` -> ``q_b`` is free (``q_a`` is assumed valid).

        Checks ``q_b`` and interior states at most :attr:`resolution` apart (L2), far end first and
        then by bisection.
        """
        t0 = time.perf_counter()
        try:
            end = q_b.tolist()
            if not self._in_bounds(end):
                self.n_state_checks += 1
                return False
            delta = q_b - q_a
            n = max(1, math.ceil(float(np.linalg.norm(delta)) / self.resolution))
            if n == 1:
                self.n_state_checks += 1
                return self._free(end)
            states = (q_a + np.outer(np.arange(n + 1) / n, delta)).tolist()
            states[n] = end
            for i in edge_order(n):
                self.n_state_checks += 1
                if not self._free(states[i]):
                    return False
            return True
        finally:
            self.time_in_checks_s += time.perf_counter() - t0

    # ------------------------------------------------------------------------------ the clearance
    @contextmanager
    def motion(self, *endpoints: np.ndarray) -> Iterator[None]:
        """Within the block, states are judged by the clearance rule for a motion between ``endpoints``
        (each (7,) [rad]; none: the clearance for every pair). See :meth:`begin_motion`. Afterwards the rule
        in force before the block holds again (an enclosing motion's, or the tolerance rule)."""
        outer = self._needs
        self.begin_motion(*endpoints)
        try:
            yield
        finally:
            self._needs = outer

    def begin_motion(self, *endpoints: np.ndarray) -> None:
        """Judge states by the clearance rule from now on: every tested pair must keep its need, the
        clearance, or, where an endpoint puts it closer than 1.5 clearances, its smallest distance there less
        half the clearance (never below ``-tolerance_m``; :func:`~.clearance.endpoint_needs`). The arm is
        left where it was. With ``clearance_m == 0`` nothing changes."""
        if self.clearance_m <= 0:
            self._needs = None
            return
        w = self.world
        before = w.joints()
        try:
            self._needs = endpoint_needs(
                self._near, [np.asarray(q, dtype=float).tolist() for q in endpoints], self.clearance_m, self.tolerance_m
            )
        finally:
            w.set_joints(before)

    def end_motion(self) -> None:
        """Back to the tolerance rule."""
        self._needs = None

    @property
    def in_motion(self) -> bool:
        """True while states are judged by the clearance rule."""
        return self._needs is not None

    def need_of(self, key: PairKey) -> float:
        """The distance [m] pair ``key`` must keep at a state now (``-tolerance_m`` outside a motion)."""
        if self._needs is None:
            return -self.tolerance_m
        return self._needs.get(key, self.clearance_m)

    def _clear(self) -> bool:
        """The clearance rule at the current state: every tested pair at least its need apart."""
        needs = self._needs
        assert needs is not None
        clearance = self.clearance_m
        return all(d >= needs.get(key, clearance) for key, d in self._near.distances(clearance).items())

    def reset_counters(self) -> None:
        """Zero :attr:`n_state_checks`, :attr:`time_in_checks_s` and :attr:`n_unconfirmed_contacts`."""
        self.n_state_checks = 0
        self.time_in_checks_s = 0.0
        self.n_unconfirmed_contacts = 0

    # ------------------------------------------------------------------------------ diagnostics
    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Names of every colliding pair at ``q`` (robot link or held object first), sorted; inside a
        motion, the pairs closer than their need too.

        Example: ``[("panda_link5", "bin1")]``. Joint bounds are not considered.
        """
        w = self.world
        self._refresh_base()
        w.set_joints(q)
        c = w.client
        pybullet.performCollisionDetection(physicsClientId=c)
        keys = set(self._base_hits)
        skip = w.acm.exempt_pairs()
        seen: set[tuple[int, int, int, int]] = set()
        movers = {w.robot, w.attached.body if w.attached is not None else w.robot}
        for pt in pybullet.getContactPoints(physicsClientId=c):
            if pt[_DIST] < -self.tolerance_m:
                key = (pt[_BODY_A], pt[_LINK_A], pt[_BODY_B], pt[_LINK_B])
                if key in skip or key in seen:
                    continue
                if key[0] not in movers and key[2] not in movers:
                    continue
                seen.add(key)
                seen.add((key[2], key[3], key[0], key[1]))
                if self._confirmed(key):
                    keys.add(key)
        if self._needs is not None:
            keys |= {k for k, d in self._near.distances(self.clearance_m).items() if d < self.need_of(k)}
        return sorted({self._names(k) for k in keys})

    def _names(self, key: tuple[int, int, int, int]) -> tuple[str, str]:
        w = self.world
        a, b = (key[0], key[1]), (key[2], key[3])
        held = w.attached.body if w.attached is not None else None
        rank_a = 0 if a[0] == w.robot else 1 if a[0] == held else 2
        rank_b = 0 if b[0] == w.robot else 1 if b[0] == held else 2
        if rank_b < rank_a:
            a, b = b, a
        return (w.name_of(*a), w.name_of(*b))

    # ------------------------------------------------------------------------------- internals
    def _in_bounds(self, values: list[float]) -> bool:
        return all(map(le, self._lower_list, values)) and all(map(le, values, self._upper_list))

    def _free(self, values: list[float]) -> bool:
        """Collision-free at ``values`` (a list of 7 floats); no bounds check, no counting. Inside a motion
        the clearance rule replaces the contact pass (``getClosestPoints`` measures every near pair)."""
        w = self.world
        if self._base_key != (w.env_version, w.acm.version):
            self._refresh_base()
        if self._base_hits:
            return False
        w.set_joints(values)
        if self._needs is not None:
            return self._clear()
        c = w.client
        pybullet.performCollisionDetection(physicsClientId=c)
        limit = -self.tolerance_m
        skip = w.acm.exempt_pairs()
        robot_body = w.robot
        held = w.attached.body if w.attached is not None else robot_body
        refuted: set[tuple[int, int, int, int]] | None = None  # pairs already re-measured as free
        for pt in pybullet.getContactPoints(physicsClientId=c):
            if pt[_DIST] < limit:
                key = (pt[_BODY_A], pt[_LINK_A], pt[_BODY_B], pt[_LINK_B])
                if key in skip or (refuted and key in refuted):
                    continue
                if key[0] != robot_body and key[2] != robot_body and key[0] != held and key[2] != held:
                    continue  # obstacle vs obstacle (only computed in physics mode)
                if self._confirmed(key):
                    return False
                refuted = refuted or set()
                refuted.add(key)
        return True

    def _confirmed(self, key: tuple[int, int, int, int]) -> bool:
        """Re-measure one reported pair statelessly; count it as unconfirmed if it is not penetrating."""
        points = pybullet.getClosestPoints(
            key[0], key[2], CLOSEST_QUERY_M, linkIndexA=key[1], linkIndexB=key[3], physicsClientId=self.world.client
        )
        if any(p[_DIST] < -self.tolerance_m for p in points):
            return True
        self.n_unconfirmed_contacts += 1
        return False

    def _refresh_base(self) -> None:
        """Check the fixed base link against every obstacle (it never moves, so once per change)."""
        w = self.world
        self._base_key = (w.env_version, w.acm.version)
        hits = []
        skip = w.acm.exempt_pairs()
        for body in w.environment_bodies():
            points = pybullet.getClosestPoints(
                w.robot, body, CLOSEST_QUERY_M, linkIndexA=pb.BASE_LINK, physicsClientId=w.client
            )
            for p in points:
                if p[_DIST] < -self.base_tolerance_m and (w.robot, pb.BASE_LINK, body, int(p[_LINK_B])) not in skip:
                    hits.append((w.robot, pb.BASE_LINK, body, int(p[_LINK_B])))
                    break
        self._base_hits = hits
