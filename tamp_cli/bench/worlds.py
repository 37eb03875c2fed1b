"""Per-process PyBullet worlds for benchmark workers, and the two checkers a benchmark run needs.

PyBullet clients cannot be pickled, so a worker builds a :class:`~tamp_cli.world.world.World` from the
picklable :class:`~tamp_cli.geometry.WorldSpec` the first time it sees it and keeps it for later
experiments in the same scene (a few scenes at most; the oldest is closed).
"""

from __future__ import annotations

import time
from collections import OrderedDict
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from tamp_cli.bench.spec import HeldObject
from tamp_cli.geometry import WorldSpec
from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M
from tamp_cli.world.checkers import DEFAULT_CHECKER

if TYPE_CHECKING:
    from tamp_cli.world.collision import CollisionChecker
    from tamp_cli.world.world import World

__all__ = ["CACHE_SIZE", "TimedValidity", "cached_world", "close_worlds"]

FloatArray = NDArray[np.float64]
#: Worlds kept per process.
CACHE_SIZE = 4
_CACHE: OrderedDict[tuple[WorldSpec, str, HeldObject | None, float], tuple[World, CollisionChecker]] = OrderedDict()


def cached_world(
    spec: WorldSpec,
    checker: str = DEFAULT_CHECKER,
    held: HeldObject | None = None,
    clearance_m: float = DEFAULT_CLEARANCE_M,
) -> tuple[World, CollisionChecker]:
    """This process's world and collision checker ``checker`` (0.01 rad edges, planning clearance
    ``clearance_m`` [m]) for ``spec``, with ``held`` attached to the hand (at its grasp configuration), built
    on first use."""
    from tamp_cli.world.checkers import make_checker
    from tamp_cli.world.world import World

    key = (spec, checker, held, clearance_m)
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    from tamp_cli.world.recheck import kernels

    kernels.warm()  # the re-check's compiled bounds, loaded before the first run's validation is timed
    world = World(spec)
    if held is not None:
        world.attach(held.name, at_q=np.asarray(held.grasp_q, dtype=np.float64))
    entry = (world, make_checker(world, checker, clearance_m=clearance_m))
    _CACHE[key] = entry
    while len(_CACHE) > CACHE_SIZE:
        _, (old, _) = _CACHE.popitem(last=False)
        old.close()
    return entry


def close_worlds() -> None:
    """Close every cached world of this process."""
    while _CACHE:
        _, (world, _) = _CACHE.popitem()
        world.close()


class TimedValidity:
    """The validity checker OMPL sees (``SimpleSetup``, OMPL's planners, ``Benchmark``'s path checks): the
    collision checker's bounds and resolution, with the duration of every state check kept since the last
    :meth:`reset`, so a run's checks can be split into the planner's and ``Benchmark``'s own.

    Attributes:
        lower / upper: the checker's inclusive joint bounds [rad].
        resolution: the checker's edge resolution [rad].
        durations: wall time of each ``is_valid`` call since :meth:`reset` [s], in call order.
    """

    def __init__(self, checker: CollisionChecker) -> None:
        self._checker = checker
        self.lower: FloatArray = checker.lower
        self.upper: FloatArray = checker.upper
        self.resolution = checker.resolution
        self.durations: list[float] = []

    def reset(self) -> None:
        """Forget the recorded durations (called before each run)."""
        self.durations = []

    def is_valid(self, q: FloatArray) -> bool:
        """The collision checker's verdict on ``q`` (7,) [rad], timed."""
        t0 = time.perf_counter()
        ok = self._checker.is_valid(q)
        self.durations.append(time.perf_counter() - t0)
        return ok

    def check_motion(self, q_a: FloatArray, q_b: FloatArray) -> bool:
        """The collision checker's verdict on the edge ``q_a -> q_b``, timed: one duration per state it
        resolved (the edge's time shared equally), so counts and totals stay per state."""
        t0 = time.perf_counter()
        before = self._checker.n_state_checks
        ok = self._checker.check_motion(q_a, q_b)
        states = max(1, self._checker.n_state_checks - before)
        self.durations.extend([(time.perf_counter() - t0) / states] * states)
        return ok
