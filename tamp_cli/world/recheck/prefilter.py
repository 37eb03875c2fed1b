"""Which ``getClosestPoints`` queries of the path re-check can be skipped, for many states at once.

A query is skipped at a state only when a lower bound on its pair's distance exceeds
:data:`~tamp_cli.world.bounds.PREFILTER_MARGIN_M` (5 mm), so the re-check's verdict is unchanged. The
bounds (fixed pairs, capsules, pair tables, boxes) and why each is a lower bound: ``docs/safety.md``.
"""

from __future__ import annotations

import weakref
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.bounds import (
    PREFILTER_MARGIN_M,
    Boxes,
    Capsule,
    body_boxes,
    held_capsule,
    link_capsules,
    rotation,
)
from tamp_cli.world.kinematics import Kinematics
from tamp_cli.world.pairtable import PairTable
from tamp_cli.world.recheck import kernels
from tamp_cli.world.weak import HoldsWorld
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]

#: A query's (body_a, link_a, body_b, link_b); a link of None means every link of that body.
QueryKey = tuple[int, int | None, int, int | None]

#: Points per capsule segment in the refined capsule-vs-box bound.
_SAMPLES = 8
#: Search distance [m] when measuring a link fixed to the hand against the held object, and the
#: allowance [m] for the numerical noise of measuring that constant distance at different poses.
_RIGID_SEARCH_M, _RIGID_NOISE_M = 0.1, 1e-6


def segment_distance(a1: FloatArray, b1: FloatArray, a2: FloatArray, b2: FloatArray) -> FloatArray:
    """Distance [m] between segments a1-b1 and a2-b2 (arrays (3, ...), coordinate first; why: docs/safety.md),
    computed by the prefilter's compiled kernel."""
    shape = np.shape(a1)[1:]
    rows = [np.ascontiguousarray(np.reshape(x, (3, -1)).T, dtype=np.float64) for x in (a1, b1, a2, b2)]
    result: FloatArray = kernels.segment_distances(*rows).reshape(shape)
    return result


class Prefilter(HoldsWorld):
    """Decides, for batches of states, which of a fixed list of queries must really be run.

    Args:
        world: the world (its robot, held object and obstacles).
        keys: the queries, in order (see :data:`QueryKey`); robot links are single links here.
        static_hits: indices of queries that are known to collide at every state (they are always
            needed); every other query whose two sides never move is known free (never needed).
    """

    def __init__(self, world: World, keys: Sequence[QueryKey], static_hits: frozenset[int]) -> None:
        r = world.robot
        held = world.attached.body if world.attached is not None else None
        caps: list[Capsule | None] = []
        frames: list[int] = []
        cap_of: dict[tuple[int, int], int] = {}
        links = link_capsules(world)

        def capsule(body: int, link: int | None) -> int:
            key = (body, -2 if link is None else link)
            if key not in cap_of:
                cap_of[key] = len(caps)
                if body == r:  # a link in its frame (a whole robot is not bounded: never skipped)
                    caps.append(links.get(link) if link is not None else None)
                    frames.append(link + 1 if link is not None else 0)
                else:  # the held object, in the hand frame
                    caps.append(held_capsule(world) if body == held else None)
                    frames.append(world.hand_link + 1)
            return cap_of[key]

        obstacle_of: dict[int, int] = {}
        boxes: list[Boxes] = []
        box_tests: list[tuple[int, int, int]] = []  # (query, capsule, obstacle)
        pair_tests: list[tuple[int, int, int]] = []  # (query, capsule, capsule)
        self.constant = np.full(len(keys), np.inf)  # lower bounds of queries decided up front
        for j, (body_a, link_a, body_b, link_b) in enumerate(keys):
            moving_b = body_b in (r, held)
            if body_a == r and link_a == pb.BASE_LINK and not moving_b:
                self.constant[j] = -np.inf if j in static_hits else np.inf
            elif moving_b:
                pair_tests.append((j, capsule(body_a, link_a), capsule(body_b, link_b)))
            else:
                if body_b not in obstacle_of:
                    obstacle_of[body_b] = len(boxes)
                    boxes.append(body_boxes(world, body_b))
                box_tests.append((j, capsule(body_a, link_a), obstacle_of[body_b]))
        self.n_queries = len(keys)
        self.frames = np.array(frames, dtype=int)
        bounded = [c if c is not None else Capsule(np.zeros(3), np.zeros(3), np.inf) for c in caps]
        self.cap_a = np.array([c.a for c in bounded]).reshape(-1, 3)
        self.cap_b = np.array([c.b for c in bounded]).reshape(-1, 3)
        self.radius = np.array([c.radius for c in bounded], dtype=float)
        self.half_length = np.linalg.norm(self.cap_b - self.cap_a, axis=1) / 2
        # Boxes flattened, grouped by obstacle; each obstacle's AABB (far away if it has no geometry).
        empty = Boxes(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)))
        self.box_centre = np.concatenate([g.centre for g in [empty, *boxes]])
        self.box_rotation = np.concatenate([g.rotation for g in [empty, *boxes]])
        self.box_half = np.concatenate([g.half for g in [empty, *boxes]])
        self.box_count = np.array([len(g.centre) for g in boxes], dtype=int)
        self.box_first = np.cumsum([0, *self.box_count[:-1]]).astype(int)
        corners = [g.aabb() if len(g.centre) else (np.full((1, 3), 1e9), np.full((1, 3), 1e9)) for g in boxes]
        self.obstacle_lo = np.array([lo.min(axis=0) for lo, _ in corners]).reshape(-1, 3)
        self.obstacle_hi = np.array([hi.max(axis=0) for _, hi in corners]).reshape(-1, 3)
        self.box_query = np.array([t[0] for t in box_tests], dtype=int)
        self.box_cap = np.array([t[1] for t in box_tests], dtype=int)
        self.box_obstacle = np.array([t[2] for t in box_tests], dtype=int)
        self.pair_query = np.array([t[0] for t in pair_tests], dtype=int)
        self.pair_i = np.array([t[1] for t in pair_tests], dtype=int)
        self.pair_j = np.array([t[2] for t in pair_tests], dtype=int)
        self.pair_radii = self.radius[self.pair_i] + self.radius[self.pair_j]
        self.pair_reach = self.pair_radii + self.half_length[self.pair_i] + self.half_length[self.pair_j]
        self.box_reach = self.radius[self.box_cap] + self.half_length[self.box_cap]
        self._hold(world)
        self._caps = caps
        # The held object's boxes in the hand frame, which refine its capsule's bounds (a rigid body only).
        self.held_cap = cap_of.get((held, -2), -1) if held is not None else -1
        self.held_boxes = empty
        rigid = held is not None and not pybullet.getNumJoints(held, physicsClientId=world.client)
        if self.held_cap >= 0 and caps[self.held_cap] is not None and rigid:
            self.held_boxes = _held_boxes(world)
        # Self pairs moved by one or two arm joints only, robot links fixed to the hand against the held
        # object, and links one or two arm joints from the hand against a held object without joints: their
        # tables and distances are set up at calibration. ``None`` as the second link: the held object.
        self.kinematics = Kinematics(world, frames)
        self._table_pairs: list[tuple[int, int, int | None]] = []
        self._rigid_pairs: list[tuple[int, int]] = []
        rigid_held = held is not None and not pybullet.getNumJoints(held, physicsClientId=world.client)
        for p, (j, _, _) in enumerate(pair_tests):
            body_a, link_a, body_b, link_b = keys[j]
            if body_a != r or link_a is None:
                continue
            if body_b == r and link_b is not None:
                chain = self.kinematics.chain(link_a + 1, link_b + 1)
                if chain is not None and 1 <= len(chain[1]) <= 2:
                    self._table_pairs.append((p, link_a, link_b))
            elif body_b == held:
                chain = self.kinematics.chain(link_a + 1, world.hand_link + 1)
                if chain is not None and not chain[1]:
                    self._rigid_pairs.append((p, link_a))
                elif chain is not None and len(chain[1]) <= 2 and rigid_held and link_b is None:
                    self._table_pairs.append((p, link_a, None))
        self.tables: list[tuple[int, PairTable]] = []
        self._steps: tuple[IntArray, IntArray, IntArray, FloatArray, FloatArray, int] | None = None
        self.pair_floor = np.full(len(pair_tests), -np.inf)  # state-independent lower bounds [m]

    def prepare(self, q0: Sequence[float] | FloatArray) -> bool:
        """Make the prefilter ready for a re-check starting at ``q0`` [rad]: check the calibrated chain at
        ``q0`` and calibrate (:meth:`calibrate`) if it is not right there. False: nothing will be skipped.

        Leaves the world posed at ``q0`` or at the chain's check configuration.
        """
        if self.kinematics.ok and self.kinematics.matches(q0):
            return True
        return self.calibrate(q0)

    def calibrate(self, q0: Sequence[float] | FloatArray) -> bool:
        """Calibrate the kinematics at ``q0`` (see :meth:`Kinematics.calibrate`), build the pair tables and
        measure the rigid pairs; False (nothing will be skipped) if the kinematics do not check out."""
        kin = self.kinematics
        self.tables = []
        self.pair_floor[:] = -np.inf
        self._steps = None
        if not kin.calibrate(q0):
            return False
        self._steps = _packed_steps(kin)
        for p, link_a, link_b in self._table_pairs:
            chain = kin.chain(link_a + 1, (self.world.hand_link if link_b is None else link_b) + 1)
            assert chain is not None
            distal, columns, reach = chain
            cap = self._caps[self.pair_i[p]] if distal == link_a + 1 else self._caps[self.pair_j[p]]
            if cap is not None:
                rho = max(float(np.linalg.norm(cap.a)), float(np.linalg.norm(cap.b))) + cap.radius
                self.tables.append((p, PairTable(self.world, link_a, link_b, columns, [x + rho for x in reach])))
        w = self.world
        for p, link in self._rigid_pairs:
            assert w.attached is not None
            # Fixed to the hand, like the held object: their distance is the same at every state.
            points = pybullet.getClosestPoints(
                w.robot, w.attached.body, _RIGID_SEARCH_M, linkIndexA=link, physicsClientId=w.client
            )
            d = min([_RIGID_SEARCH_M, *(float(x[pb.CONTACT_DISTANCE]) for x in points)])
            self.pair_floor[p] = d - _RIGID_NOISE_M
        return True

    def needed(self, qs: FloatArray) -> BoolArray:
        """For states ``qs`` (n, 7) [rad]: True where query j must be run at state i, shape (n, n_queries)."""
        result: BoolArray = ~(self.lower_bounds(qs) > PREFILTER_MARGIN_M)
        return result

    def lower_bounds(self, qs: FloatArray) -> FloatArray:
        """Lower bounds [m] of each query's distance at states ``qs`` (n, 7) [rad], shape (n, n_queries).

        ``-inf`` where nothing is proven (the kinematics disagree with PyBullet, an unbounded shape); the
        bounds are refined only until they exceed :data:`PREFILTER_MARGIN_M`; they carry the forward
        kinematics' error (at most 1 µm, see :mod:`tamp_cli.world.kinematics`). The frames and the capsule
        bounds are computed state by state by :mod:`.kernels`; then the pair tables, where needed.
        """
        n = len(qs)
        if not self.kinematics.ok:
            return np.full((n, self.n_queries), -np.inf)
        qs = np.ascontiguousarray(qs, dtype=np.float64)
        lower = np.empty((n, self.n_queries))
        lower[:] = self.constant
        if self._steps is not None:
            rot, org = kernels.frames(qs, self.kinematics.base_r, self.kinematics.base_t, *self._steps)
        else:  # a prismatic arm joint: numpy's frames
            rot, org = self.kinematics.frames(qs)
        kernels.lower_bounds(
            rot,
            org,
            self.frames,
            self.cap_a,
            self.cap_b,
            self.radius,
            self.half_length,
            self.pair_query,
            self.pair_i,
            self.pair_j,
            self.pair_radii,
            self.pair_reach,
            self.pair_floor,
            self.box_query,
            self.box_cap,
            self.box_obstacle,
            self.box_reach,
            self.obstacle_lo,
            self.obstacle_hi,
            self.box_first,
            self.box_count,
            self.box_centre,
            self.box_rotation,
            self.box_half,
            self.held_cap,
            self.held_boxes.centre,
            self.held_boxes.rotation,
            self.held_boxes.half,
            _SAMPLES,
            PREFILTER_MARGIN_M,
            lower,
        )
        for p, table in self.tables:
            column = self.pair_query[p]
            rows = np.flatnonzero(lower[:, column] <= PREFILTER_MARGIN_M)
            if len(rows):
                lower[rows, column] = np.maximum(lower[rows, column], table.bound(qs[rows]))
        return lower


def _held_boxes(world: World) -> Boxes:
    """Boxes containing the held object, in the hand frame implied by its attachment (as
    :func:`~tamp_cli.world.bounds.held_capsule` computes its capsule): contiguous arrays for the kernel."""
    att = world.attached
    assert att is not None
    c = world.client
    boxes = body_boxes(world, att.body)
    base_pos, base_quat = pybullet.getBasePositionAndOrientation(att.body, physicsClientId=c)
    hand = pybullet.multiplyTransforms(
        base_pos, base_quat, *pybullet.invertTransform(att.position_in_hand_m, att.quat_in_hand_xyzw)
    )
    to_pos, to_quat = pybullet.invertTransform(*hand)
    r, t = rotation(to_quat), np.asarray(to_pos, dtype=float)
    return Boxes(
        np.ascontiguousarray(boxes.centre @ r.T + t).reshape(-1, 3),
        np.ascontiguousarray(np.einsum("ij,kjl->kil", r, boxes.rotation)).reshape(-1, 3, 3),
        np.ascontiguousarray(boxes.half, dtype=float).reshape(-1, 3),
    )


def _packed_steps(kin: Kinematics) -> tuple[IntArray, IntArray, IntArray, FloatArray, FloatArray, int] | None:
    """The calibrated chain's steps as arrays for :func:`.kernels.frames` (None if it has a prismatic arm
    joint, which the kernel does not handle)."""
    if any(col < -1 for _, _, col, *_ in kin.steps):
        return None
    i = np.array([st[0] for st in kin.steps], dtype=np.int64)
    p = np.array([st[1] for st in kin.steps], dtype=np.int64)
    col = np.array([st[2] for st in kin.steps], dtype=np.int64)
    c = np.array([[st[3], st[4], st[5]] for st in kin.steps], dtype=np.float64).reshape(-1, 3, 3, 3)
    t = np.array([st[6] for st in kin.steps], dtype=np.float64).reshape(-1, 3)
    return i, p, col, c, t, kin.n_links + 1


_PLANS: weakref.WeakKeyDictionary[World, tuple[tuple[object, ...], Prefilter]] = weakref.WeakKeyDictionary()


def _signature(world: World, keys: Sequence[QueryKey], static_hits: frozenset[int]) -> tuple[object, ...]:
    """What a :class:`Prefilter` is built from: the queries, the held object, the finger opening, and the
    pose and Bullet AABBs of every obstacle (so that a body moved behind the world's back is noticed)."""
    c = world.client
    movers = {world.robot, world.attached.body if world.attached is not None else world.robot}
    obstacles = sorted({k[2] for k in keys} - movers)
    poses = tuple(
        (
            tuple(pybullet.getBasePositionAndOrientation(b, physicsClientId=c)),
            tuple(
                tuple(pybullet.getAABB(b, link, physicsClientId=c))
                for link in range(pb.BASE_LINK, pybullet.getNumJoints(b, physicsClientId=c))
            ),
        )
        for b in obstacles
    )
    return (tuple(keys), static_hits, world.attached, world.finger_opening_m, poses)


def plan_for(world: World, keys: Sequence[QueryKey], static_hits: frozenset[int]) -> Prefilter:
    """A :class:`Prefilter` for these queries, reused while nothing it was built from has changed."""
    signature = _signature(world, keys, static_hits)
    cached = _PLANS.get(world)
    if cached is not None and cached[0] == signature:
        return cached[1]
    plan = Prefilter(world, keys, static_hits)
    _PLANS[world] = (signature, plan)
    return plan
