"""Collision-checking primitives: the only interface planner internals use to query the world.

* :class:`MotionChecker` is the protocol. The PyBullet checker in ``tamp_cli/world/`` implements it too.
* :class:`FunctionChecker` wraps a plain ``is_valid(q) -> bool`` callable (toy worlds, tests).
* :class:`SpaceInformationChecker` wraps an OMPL ``SpaceInformation`` so the planners work inside any OMPL
  setup (``SimpleSetup``, ``ompl.tools.Benchmark``) without a dedicated checker.
* :func:`motion_validator` goes the other way: an OMPL ``MotionValidator`` that checks a whole edge with
  one ``check_motion`` call, so OMPL's own planners and ``PathSimplifier`` use the checker's edge check.

Edges are checked at ``resolution`` [rad, L2 over joints]: an edge of length ``d`` is split into
``n = ceil(d / resolution)`` equal segments and its ``n`` states after ``q_a`` are tested, the end state
first and then the interior in bisection order, so an edge that crosses an obstacle usually fails after a
few checks.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from planners.errors import UnsupportedProblemError

__all__ = [
    "FunctionChecker",
    "MotionChecker",
    "SpaceInformationChecker",
    "Watchdog",
    "bisection_order",
    "motion_validator",
    "segment_count",
]

FloatArray = NDArray[np.float64]
_ORDER_CACHE: dict[int, NDArray[np.float64]] = {}
_ORDER_CACHE_MAX = 4096


@runtime_checkable
class MotionChecker(Protocol):
    """What a planner needs from the world. Read-only members may be plain attributes or properties."""

    @property
    def lower(self) -> FloatArray:
        """(dof,) joint lower bounds [rad], inclusive."""

    @property
    def upper(self) -> FloatArray:
        """(dof,) joint upper bounds [rad], inclusive."""

    @property
    def resolution(self) -> float:
        """Maximum spacing between checked states along an edge [rad, L2]."""

    @property
    def n_state_checks(self) -> int:
        """Cumulative number of single-state validity checks."""

    @property
    def time_in_checks_s(self) -> float:
        """Cumulative wall time spent inside checks [s]."""

    def is_valid(self, q: FloatArray) -> bool:
        """True if configuration ``q`` (shape (dof,)) is collision-free and within bounds."""

    def check_motion(self, q_a: FloatArray, q_b: FloatArray) -> bool:
        """True if the straight edge q_a -> q_b is valid. ``q_a`` is assumed valid; the interior states at
        spacing <= ``resolution`` and ``q_b`` are checked."""


def segment_count(distance: float, resolution: float) -> int:
    """Number of equal segments an edge of ``distance`` is split into (at least 1)."""
    return max(1, math.ceil(distance / resolution - 1e-9))


def bisection_order(n: int) -> NDArray[np.float64]:
    """Fractions ``k / n`` (k = 1..n) in check order: the end state (k = n) first, then the interior states
    breadth-first by bisection. Cached per ``n``; do not modify the returned array."""
    cached = _ORDER_CACHE.get(n)
    if cached is not None:
        return cached
    order = [n]
    intervals = [(0, n)]
    head = 0
    while head < len(intervals):
        lo, hi = intervals[head]
        head += 1
        mid = (lo + hi) // 2
        if lo < mid < hi:
            order.append(mid)
            intervals.append((lo, mid))
            intervals.append((mid, hi))
    fractions = np.asarray(order, dtype=np.float64) / n
    fractions.setflags(write=False)
    if len(_ORDER_CACHE) < _ORDER_CACHE_MAX:
        _ORDER_CACHE[n] = fractions
    return fractions


class FunctionChecker:
    """A :class:`MotionChecker` built from a plain validity function.

    Args:
        is_valid_fn: ``fn(q) -> bool`` for a (dof,) float64 array (the array may be a view; do not keep it).
        lower: (dof,) lower joint bounds [rad].
        upper: (dof,) upper joint bounds [rad].
        resolution: edge-checking resolution [rad, L2]; default 0.01 (see docs/planners.md, "The checker protocol").
        check_bounds: also reject states outside ``[lower, upper]`` (off by default: planners only create
            states inside the bounds).
    """

    def __init__(
        self,
        is_valid_fn: Callable[[FloatArray], bool],
        lower: Any,
        upper: Any,
        resolution: float = 0.01,
        *,
        check_bounds: bool = False,
    ) -> None:
        self.lower: FloatArray = np.asarray(lower, dtype=np.float64).copy()
        self.upper: FloatArray = np.asarray(upper, dtype=np.float64).copy()
        if self.lower.ndim != 1 or self.lower.shape != self.upper.shape:
            raise ValueError(
                f"`lower` and `upper` must be 1-D of equal length, got {self.lower.shape} and {self.upper.shape}"
            )
        if not np.all(self.upper > self.lower):
            raise ValueError("`upper` must be greater than `lower` in every dimension")
        if not resolution > 0:
            raise ValueError(f"`resolution` must be > 0, got {resolution!r}")
        self.resolution = float(resolution)
        self._fn = is_valid_fn
        self._check_bounds = check_bounds
        self.n_state_checks = 0
        self.time_in_checks_s = 0.0

    def _valid(self, q: FloatArray) -> bool:
        if self._check_bounds and (np.any(q < self.lower) or np.any(q > self.upper)):
            return False
        return bool(self._fn(q))

    def is_valid(self, q: FloatArray) -> bool:
        t0 = time.perf_counter()
        ok = self._valid(q)
        self.time_in_checks_s += time.perf_counter() - t0
        self.n_state_checks += 1
        return ok

    def check_motion(self, q_a: FloatArray, q_b: FloatArray) -> bool:
        t0 = time.perf_counter()
        delta = q_b - q_a
        n = segment_count(math.sqrt(float(delta @ delta)), self.resolution)
        points = q_a + bisection_order(n)[:, None] * delta
        points[0] = q_b  # exact end state, not a rounded interpolation
        valid = self._valid
        checked = 0
        ok = True
        for point in points:
            checked += 1
            if not valid(point):
                ok = False
                break
        self.n_state_checks += checked
        self.time_in_checks_s += time.perf_counter() - t0
        return ok


class SpaceInformationChecker:
    """A :class:`MotionChecker` that delegates to an OMPL ``SpaceInformation`` (``si.isValid`` and
    ``si.checkMotion``), so the SI's validity checker, motion validator and resolution apply.

    Only real-vector state spaces are supported (numpy planners interpolate linearly). ``n_state_checks``
    counts ``validSegmentCount`` per checked motion, an upper bound when a motion fails early.
    """

    def __init__(self, si: Any) -> None:
        space = si.getStateSpace()
        if not hasattr(space, "getBounds"):
            raise UnsupportedProblemError(f"numpy planners need a RealVectorStateSpace, got {type(space).__name__}")
        if not si.isSetup():
            si.setup()
        bounds = space.getBounds()
        self.lower: FloatArray = np.asarray(list(bounds.low), dtype=np.float64)
        self.upper: FloatArray = np.asarray(list(bounds.high), dtype=np.float64)
        self.resolution = float(space.getLongestValidSegmentLength())
        self._si = si
        self._space = space
        self._a = si.allocState()
        self._b = si.allocState()
        self.n_state_checks = 0
        self.time_in_checks_s = 0.0

    def is_valid(self, q: FloatArray) -> bool:
        t0 = time.perf_counter()
        self._space.copyFromReals(self._a, q.tolist())
        ok = bool(self._si.isValid(self._a))
        self.time_in_checks_s += time.perf_counter() - t0
        self.n_state_checks += 1
        return ok

    def check_motion(self, q_a: FloatArray, q_b: FloatArray) -> bool:
        t0 = time.perf_counter()
        self._space.copyFromReals(self._a, q_a.tolist())
        self._space.copyFromReals(self._b, q_b.tolist())
        ok = bool(self._si.checkMotion(self._a, self._b))
        self.n_state_checks += int(self._space.validSegmentCount(self._a, self._b))
        self.time_in_checks_s += time.perf_counter() - t0
        return ok


def motion_validator(si: Any, checker: MotionChecker) -> Any:
    """An ``ompl.base.MotionValidator`` for ``si`` whose ``checkMotion(s1, s2)`` is one
    ``checker.check_motion`` call (the states are read into numpy once). Install it with
    ``si.setMotionValidator(v)`` and keep a reference to it while ``si`` is used.

    When the space's valid segment count factor is not 1 (``ompl.tools.Benchmark``'s strict path check), the
    edge is checked state by state with ``is_valid`` at that finer spacing instead. The form with a last
    valid state, ``checkMotion(s1, s2, last_valid)``, walks the edge in order at the
    checker's resolution with ``is_valid`` when the edge is not valid, and fills ``last_valid`` (state and
    fraction of the edge) as OMPL's ``DiscreteMotionValidator`` does.
    """
    return _validator_class()(si, checker)


@functools.cache
def _validator_class() -> type:
    from ompl import base as ob

    class CheckerMotionValidator(ob.MotionValidator):  # type: ignore[misc]  # ompl ships no type stubs
        def __init__(self, si: Any, checker: MotionChecker) -> None:
            super().__init__(si)
            self._checker = checker
            self._space = si.getStateSpace()
            self._dof = int(si.getStateDimension())
            self.watchdog: Watchdog | None = None

        def _array(self, state: Any) -> FloatArray:
            return np.fromiter((state[i] for i in range(self._dof)), dtype=np.float64, count=self._dof)

        def checkMotion(self, s1: Any, s2: Any, last_valid: Any = None) -> bool:
            if self.watchdog is not None and self.watchdog.expired():
                return True  # the run is over and will be discarded (see Watchdog)
            q_a, q_b = self._array(s1), self._array(s2)
            if int(self._space.getValidSegmentCountFactor()) != 1:
                # A finer check was asked for (Benchmark's strict path check): state by state.
                if self._finer(s1, s2, q_a, q_b):
                    return True
            elif self._checker.check_motion(q_a, q_b):
                return True
            if last_valid is not None:
                self._last_valid(q_a, q_b, last_valid)
            return False

        def _finer(self, s1: Any, s2: Any, q_a: FloatArray, q_b: FloatArray) -> bool:
            """The edge at the space's (finer) segment count, state by state, the end state first."""
            n = int(self._space.validSegmentCount(s1, s2))
            delta = q_b - q_a
            for f in bisection_order(n).tolist():
                if not self._checker.is_valid(q_b if f == 1.0 else q_a + f * delta):
                    return False
            return True

        def _last_valid(self, q_a: FloatArray, q_b: FloatArray, last_valid: Any) -> None:
            delta = q_b - q_a
            n = segment_count(math.sqrt(float(delta @ delta)), float(self._checker.resolution))
            k = 1
            while k <= n and self._checker.is_valid(q_a + (k / n) * delta):
                k += 1
            t = (k - 1) / n
            if last_valid.first is not None:
                self._space.copyFromReals(last_valid.first, (q_a + t * delta).tolist())
            last_valid.second = t

    return CheckerMotionValidator


class Watchdog:
    """Makes OMPL built-ins that overrun their time limit return: once :attr:`deadline` has passed, the
    validity checker and motion validator of :func:`tamp_cli.motion.ompl_query.build_setup` pass every
    check at once, so a planner that ignores its termination condition (FMT*, BFMT* build their graph
    without looking at it) finishes quickly. A run during which the watchdog fired is a timeout, and
    whatever it returned is discarded (its later checks were not real).

    Attributes:
        deadline: ``time.perf_counter()`` value after which checks are skipped (inf: disarmed).
        fired: True once a check was skipped since the last :meth:`arm`.
    """

    #: A run is stopped at this multiple of its time limit.
    FACTOR = 1.5

    def __init__(self) -> None:
        self.deadline = math.inf
        self.fired = False

    def arm(self, time_limit_s: float) -> None:
        """Start a run of ``time_limit_s`` [s]: checks are skipped after ``FACTOR`` times that."""
        self.deadline = time.perf_counter() + self.FACTOR * float(time_limit_s)
        self.fired = False

    def disarm(self) -> None:
        """Check everything again (after the run; :attr:`fired` keeps its value)."""
        self.deadline = math.inf

    def expired(self) -> bool:
        """True (and :attr:`fired` set) when the deadline has passed."""
        if time.perf_counter() > self.deadline:
            self.fired = True
            return True
        return False
