"""The bound-first collision checker: PyBullet's verdicts, asked only where proven bounds cannot decide.

:class:`BoundChecker` is a :class:`~tamp_cli.world.collision.CollisionChecker` (same bounds, resolution,
tolerances, allowed contacts and diagnostics) whose ``is_valid`` and ``check_motion`` first evaluate
lower bounds of every tested pair's distance (:mod:`.statekernels`, on the model of :mod:`.boundmodel`):

* a state whose bounds exceed :data:`CLEAR_MARGIN_M` for every pair is free: each pair's geometry is
  farther apart than that, so PyBullet would find no penetration (let alone one deeper than the
  tolerance). Along an edge, one evaluated state also clears its neighbours up to the distance its
  bounds leave after the motion bound between them (see :mod:`.statekernels`);
* a state where the *inner* volumes of a tested pair (:mod:`.inscribed`: balls inside the moving part,
  rounded primitives inside the obstacle) penetrate deeper than the tolerance plus
  :data:`~tamp_cli.world.inscribed.PROOF_SLACK_M` collides: the pair's shapes penetrate at least that
  deeply, so PyBullet would report it closer than ``-tolerance_m``, which breaks the tolerance rule and the
  clearance rule alike (every need is at least ``-tolerance_m``); the proof is tried only where the bounds
  did not clear the state;
* every other state is checked by PyBullet exactly as the PyBullet checker checks it
  (:meth:`CollisionChecker._free`), in the same order (the far end first, then bisection), so the
  verdict of an edge and the first failing state are the PyBullet checker's.

Inside a motion (the clearance rule, :mod:`.clearance`) the bounds must exceed the clearance plus
:data:`CLEAR_MARGIN_M`, and an uncleared pair is measured against its need instead of ``-tolerance_m``.

If the kinematics cannot be reproduced (:class:`~tamp_cli.world.kinematics.Kinematics`), or a link has
a shape that cannot be bounded, nothing is cleared and every state goes to PyBullet.
"""

from __future__ import annotations

import bisect
import functools
import math
import time
from typing import Any

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import edgepretest, pb, proofkernels, statekernels
from tamp_cli.world.boundmodel import COVER_CELL_M, BoundModel
from tamp_cli.world.clearance import DEFAULT_CLEARANCE_M, SEARCH_SLACK_M
from tamp_cli.world.collision import (
    CLOSEST_QUERY_M,
    DEFAULT_BASE_TOLERANCE_M,
    DEFAULT_RESOLUTION_RAD,
    DEFAULT_TOLERANCE_M,
    CollisionChecker,
    edge_order,
)
from tamp_cli.world.inscribed import PROOF_SLACK_M, inner_arrays
from tamp_cli.world.modelcache import model_for
from tamp_cli.world.warmup import state_array, warm_kernels
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

#: A state is cleared when every pair's lower bound exceeds this [m]. Any positive value would do (the
#: tolerance adds 0.1 mm more); 10 µm covers the rounding of the kinematics and of the distance formulas.
CLEAR_MARGIN_M = 1e-5
_ZERO_STEP = np.zeros(7)
#: Free edge ends kept (:meth:`BoundChecker._known_free_end`); more than a planner's trees hold.
_ENDS_KEPT = 20_000
_DIST = pb.CONTACT_DISTANCE
# The compiled kernels, typed loosely (numba's dispatchers declare no argument list).
_edge_scan: Any = statekernels.edge_scan
_edge_pretest: Any = edgepretest.edge_pretest
PRETEST_POSITIONS = edgepretest.PRETEST_POSITIONS
#: The pre-test runs while at least this share of recent edges failed at a pre-tested state: it saves about
#: 25-30 µs on such an edge and costs about 40-50 µs on any other (the states it clears are evaluated again
#: by the edge scan), measured on the edges of Bi-RRT* and RRT* (``benchmarks/star_edges.py``).
PRETEST_WORTH = 0.6
#: Weight of the latest edge in that share (a moving average over about 16 edges).
_EARLY_WEIGHT = 1.0 / 16.0
_state_radius: Any = statekernels.state_radius
_proven_state: Any = proofkernels.proven_state
_classify: Any = proofkernels.classify
#: How a state the bounds do not clear is decided: ``pairs``, PyBullet's stateless ``getClosestPoints``
#: on each uncleared pair; ``state``, the PyBullet checker's whole-state contact pass.
EXACT_MODES = ("pairs", "state")


@functools.lru_cache(maxsize=4096)
def _order_arrays(n: int) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """The PyBullet checker's order of states 1..n, and for each how far its bounds are worth extending: the
    longer of the two runs of states between it and its nearest neighbours earlier in that order."""
    order = np.asarray(edge_order(n), dtype=np.int64)
    seen = [0, n + 1]  # state 0 and a sentinel past the end
    wants = np.empty(n, dtype=np.int64)
    for pos, k in enumerate(order.tolist()):
        i = bisect.bisect_left(seen, k)
        wants[pos] = max(k - seen[i - 1], seen[i] - k) - 1
        seen.insert(i, k)
    order.setflags(write=False)
    wants.setflags(write=False)
    return order, wants


class BoundChecker(CollisionChecker):
    """A :class:`CollisionChecker` that asks PyBullet only about states its bounds do not clear.

    Attributes (beyond the PyBullet checker's):
        n_pybullet_states: states that went to PyBullet.
        n_bound_evaluations: states at which the bounds were evaluated.
        n_proven_collisions: states the inner volumes proved colliding (no PyBullet query).
        cell_m: grid cell of the covering balls [m] (see :mod:`.covers`).
        prove: whether collisions are proven from the inner volumes (False: PyBullet decides every state
            the bounds do not clear, for comparison).
    """

    def __init__(
        self,
        world: World,
        *,
        resolution: float = DEFAULT_RESOLUTION_RAD,
        tolerance_m: float = DEFAULT_TOLERANCE_M,
        base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
        clearance_m: float = DEFAULT_CLEARANCE_M,
        cell_m: float = COVER_CELL_M,
        exact: str = "pairs",
        prove: bool = True,
    ) -> None:
        super().__init__(
            world,
            resolution=resolution,
            tolerance_m=tolerance_m,
            base_tolerance_m=base_tolerance_m,
            clearance_m=clearance_m,
        )
        if exact not in EXACT_MODES:
            raise ValueError(f"`exact` must be one of {', '.join(EXACT_MODES)}; got {exact!r}")
        self.cell_m = float(cell_m)
        self.exact = exact
        self.n_pybullet_states = 0
        self.n_bound_evaluations = 0
        self.n_proven_collisions = 0
        self.prove = bool(prove)
        self._covered = np.zeros(64, dtype=np.bool_)
        # Edge ends this checker found free, and the rules they were found under (model, motion rule).
        self._free_ends: set[bytes] = set()
        self._ends_rule: tuple[object, object] = (None, None)
        self._inner: tuple[BoundModel, tuple[npt.NDArray[np.generic], ...]] | None = None
        # The recent share of edges that failed at a pre-tested state (see :data:`PRETEST_WORTH`).
        self._early = 1.0
        warm_kernels(self)  # compiled now, not inside the first (timed) planner query

    def reset_counters(self) -> None:
        """Zero every counter (the PyBullet checker's and :attr:`n_pybullet_states`, ...)."""
        super().reset_counters()
        self.n_pybullet_states = 0
        self.n_bound_evaluations = 0
        self.n_proven_collisions = 0

    def clear_margin(self) -> float:
        """The bound [m] above which a pair is cleared now: :data:`CLEAR_MARGIN_M`, plus the clearance inside
        a motion (every need is at most the clearance)."""
        return CLEAR_MARGIN_M + (self.clearance_m if self.in_motion else 0.0)

    def model(self) -> BoundModel:
        """The bound model of the world as it is now (rebuilt after any change)."""
        return model_for(self.world, self.cell_m)

    # ------------------------------------------------------------------------------ the protocol
    def is_valid(self, q: np.ndarray) -> bool:
        """True when ``q`` [rad] (7,) is within the inclusive bounds and collision-free."""
        t0 = time.perf_counter()
        self.n_state_checks += 1
        values = q.tolist()
        ok = self._in_bounds(values) and self._free_bounded(q, values)
        self.time_in_checks_s += time.perf_counter() - t0
        return ok

    def valid_many(self, states: np.ndarray) -> npt.NDArray[np.bool_]:
        """``[is_valid(q) for q in states]`` for ``states`` (M, 7) [rad], as a bool array (M,): the bounds and
        the collision proofs of every state in one compiled call, PyBullet only for the states they leave."""
        t0 = time.perf_counter()
        q_all = state_array(states).reshape(-1, 7)
        m = len(q_all)
        self.n_state_checks += m
        try:
            w = self.world
            if self._base_key != (w.env_version, w.acm.version):
                self._refresh_base()
            if self._base_hits:
                return np.zeros(m, dtype=np.bool_)
            model = self.model()
            if not model.ok or self.exact != "pairs":
                each = np.zeros(m, dtype=np.bool_)
                for i, q in enumerate(q_all):
                    values = q.tolist()
                    each[i] = self._in_bounds(values) and self._free_bounded(q, values)
                return each
            codes, firsts = np.empty(m, dtype=np.int64), np.empty(m, dtype=np.int64)
            depth = self.tolerance_m + PROOF_SLACK_M if self.prove else math.inf
            inner = self._inner_arrays(model)
            margin = self.clear_margin()
            _classify(q_all, self.lower, self.upper, margin, depth, model.args, model.scratch, inner, codes, firsts)
            inside = np.all((q_all >= self.lower) & (q_all <= self.upper), axis=1)
            self.n_bound_evaluations += int(inside.sum())
            self.n_proven_collisions += int((inside & (codes == proofkernels.CODE_COLLIDES)).sum())
            out: npt.NDArray[np.bool_] = codes == proofkernels.CODE_FREE
            for i in np.flatnonzero(codes == proofkernels.CODE_UNDECIDED).tolist():
                q, t = q_all[i], int(firsts[i])
                _state_radius(q, _ZERO_STEP, 0, t, False, margin, *model.args, *model.scratch)  # pose q again
                out[i] = self._query_pairs(q, q.tolist(), model, t, margin)
            return out
        finally:
            self.time_in_checks_s += time.perf_counter() - t0

    def check_motion(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """True when the straight edge ``q_a`` -> ``q_b`` is free (``q_a`` is assumed valid); the verdict of
        :meth:`CollisionChecker.check_motion`, with PyBullet asked only about states the bounds leave."""
        t0 = time.perf_counter()
        try:
            end = q_b.tolist()
            if not self._in_bounds(end):
                self.n_state_checks += 1
                return False
            delta = q_b - q_a
            n = max(1, math.ceil(math.sqrt(float(delta @ delta)) / self.resolution))  # np.linalg.norm's value
            w = self.world
            if self._base_key != (w.env_version, w.acm.version):
                self._refresh_base()
            model = self.model()
            if self._base_hits or not model.ok:
                return self._fallback(q_a, q_b, n, end)
            if len(self._covered) <= n:
                self._covered = np.zeros(2 * n + 2, dtype=np.bool_)
            a, b = state_array(q_a), state_array(q_b)
            order, wants = _order_arrays(n)
            covered, pos, margin = self._covered, 0, self.clear_margin()
            known = self._known_free_end(b, model)
            early = self._early >= PRETEST_WORTH
            failed = self._pretest(a, b, q_a, delta, n, order, 1 if known else 0, model, margin) if early else -1
            if failed >= 0:
                self._early += (1.0 - self._early) * _EARLY_WEIGHT
                self.n_state_checks += failed + 1
                if failed > 0:  # the end state comes first in the order: it was found free
                    self._free_ends.add(b.tobytes())
                return False
            while True:
                pos, evaluations, first = _edge_scan(
                    a, b, n, order, wants, pos, known, margin, *model.args, *model.scratch, covered,
                    *model.motion, *model.edge,
                )  # fmt: skip
                self.n_bound_evaluations += int(evaluations)
                if pos < 0:
                    break
                k = int(order[pos])
                state = q_b if k == n else q_a + (k / n) * delta
                if not self._exact(state, end if k == n else state.tolist(), model, first):
                    self._early += (float(pos < PRETEST_POSITIONS) - self._early) * _EARLY_WEIGHT
                    self.n_state_checks += pos + 1
                    if pos > 0:  # the end state comes first in the order: it was found free
                        self._free_ends.add(b.tobytes())
                    return False
                covered[k] = True
                pos += 1
            self._early -= self._early * _EARLY_WEIGHT
            self.n_state_checks += n
            self._free_ends.add(b.tobytes())
            return True
        finally:
            self.time_in_checks_s += time.perf_counter() - t0

    # ------------------------------------------------------------------------------- internals
    def _pretest(
        self, a: FloatArray, b: FloatArray, q_a: np.ndarray, delta: np.ndarray, n: int, order: npt.NDArray[np.int64],
        start: int, model: BoundModel, margin: float,
    ) -> int:  # fmt: skip
        """The position (in ``order``) of the first state of the edge ``a`` -> ``b`` found colliding among the
        first :data:`~.edgepretest.PRETEST_POSITIONS` (from ``start``), or -1: each state is cleared by its
        own bounds or else decided exactly, in order (:mod:`.edgepretest`)."""
        pos, stop = start, PRETEST_POSITIONS
        pairs = self.exact == "pairs"
        depth = self.tolerance_m + PROOF_SLACK_M if self.prove and pairs else math.inf
        inner = self._inner_arrays(model)
        while pos < stop:
            found, evaluations, first, proven = _edge_pretest(
                a, b, n, order, pos, stop, margin, depth, *model.args, *model.scratch, *inner
            )
            self.n_bound_evaluations += int(evaluations)
            if found < 0:
                return -1
            pos = int(found)
            if proven:
                self.n_proven_collisions += 1
                return pos
            k = int(order[pos])
            state = b if k == n else q_a + (k / n) * delta
            values = state.tolist()
            if pairs:
                if not self._query_pairs(state, values, model, int(first), margin):
                    return pos
            elif not self._exact(state, values, model):
                return pos
            pos += 1
        return -1

    def _known_free_end(self, q_b: np.ndarray, model: BoundModel) -> bool:
        """Whether an earlier edge check found the state ``q_b`` free under the rules in force now (the same
        model, so the same world and allowed contacts, and the same motion rule). A planner asks about many
        edges that end at one node (RRT*'s choose-parent and rewiring, CONNECT): that state's verdict is
        then reused instead of evaluated again. Forgotten whenever the rules change."""
        rule = (model, self._needs)
        if (
            self._ends_rule[0] is not model
            or self._ends_rule[1] is not self._needs
            or len(self._free_ends) > _ENDS_KEPT
        ):
            self._free_ends.clear()
            self._ends_rule = rule
        return q_b.tobytes() in self._free_ends

    def _free_bounded(self, q: np.ndarray, values: list[float]) -> bool:
        """Collision-free at ``q``: cleared by the bounds, or else by PyBullet."""
        w = self.world
        if self._base_key != (w.env_version, w.acm.version):
            self._refresh_base()
        if self._base_hits:
            return False
        model = self.model()
        if not model.ok:
            self.n_pybullet_states += 1
            return self._free(values)
        self.n_bound_evaluations += 1
        if self.exact == "pairs":
            return self._pairs_free(state_array(q), values, model)
        a = state_array(q)
        if _state_radius(a, _ZERO_STEP, 0, 0, False, self.clear_margin(), *model.args, *model.scratch) >= 0:
            return True
        self.n_pybullet_states += 1
        return self._free(values)

    def _exact(self, q: np.ndarray, values: list[float], model: BoundModel, first: int = -1) -> bool:
        """PyBullet's verdict on a state the bounds did not clear (``first``: the first test they did not
        clear, with every earlier test proven clear and the state posed in the scratch; -1: unknown)."""
        if self.exact == "pairs":
            return self._pairs_free(state_array(q), values, model, first)
        self.n_pybullet_states += 1
        return self._free(values)

    def _pairs_free(self, q: np.ndarray, values: list[float], model: BoundModel, first: int = -1) -> bool:
        """Free at ``q`` unless ``getClosestPoints`` finds a pair whose bound is not clear closer than its need
        (deeper than the tolerance outside a motion; the other pairs cannot be that close). Pairs are
        scanned in test order and measured as soon as one is found, so a colliding state usually costs one
        query. With ``first`` (see :meth:`_exact`) the scan resumes there."""
        scratch, margin = model.scratch, self.clear_margin()
        t = first if first >= 0 else -1 - _state_radius(q, _ZERO_STEP, 0, 0, False, margin, *model.args, *scratch)
        if t < 0:
            return True
        if self.prove and _proven_state(q, t, margin, self.tolerance_m + PROOF_SLACK_M, model.args, scratch,
                                        self._inner_arrays(model)) >= 0:  # fmt: skip
            self.n_proven_collisions += 1
            return False
        return self._query_pairs(q, values, model, t, margin)

    def _query_pairs(self, q: np.ndarray, values: list[float], model: BoundModel, t: int, margin: float) -> bool:
        """PyBullet's verdict on the pairs the bounds do not clear at ``q``, the first being test ``t`` (its
        frames in ``model.scratch``, from the scan that found ``t``)."""
        scratch = model.scratch
        self.n_pybullet_states += 1
        w = self.world
        w.set_joints(values)
        c, keys, motion = w.client, model.test_keys, self.in_motion
        search = self.clearance_m + SEARCH_SLACK_M if motion else CLOSEST_QUERY_M
        limit = -self.tolerance_m
        while t >= 0:
            key = keys[t]
            if motion:
                limit = self.need_of(key)
            points = pybullet.getClosestPoints(
                key[0], key[2], search, linkIndexA=key[1], linkIndexB=key[3], physicsClientId=c
            )
            for p in points:
                if p[_DIST] < limit:
                    return False
            t = -1 - _state_radius(q, _ZERO_STEP, 0, t + 1, True, margin, *model.args, *scratch)
        return True

    def _inner_arrays(self, model: BoundModel) -> tuple[npt.NDArray[np.generic], ...]:
        """The inner volumes of ``model`` as a plain tuple (numba unpacks no named tuple), built once per model."""
        if self._inner is None or self._inner[0] is not model:
            self._inner = (model, tuple(inner_arrays(self.world, model.part_keys, model.unit_keys)))
        return self._inner[1]

    def _fallback(self, q_a: np.ndarray, q_b: np.ndarray, n: int, end: list[float]) -> bool:
        """The PyBullet checker's edge check (no bounds)."""
        if self._base_hits:
            self.n_state_checks += 1
            return False
        delta = q_b - q_a
        if n == 1:
            self.n_state_checks += 1
            self.n_pybullet_states += 1
            return self._free(end)
        states = (q_a + np.outer(np.arange(n + 1) / n, delta)).tolist()
        states[n] = end
        for i in edge_order(n):
            self.n_state_checks += 1
            self.n_pybullet_states += 1
            if not self._free(states[i]):
                return False
        return True
