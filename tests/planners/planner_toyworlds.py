"""Seeded toy worlds for planner tests: axis-aligned boxes or spheres in joint space.

The planner's checker sees obstacles inflated by ``margin`` (> resolution / 2); the independent dense check
uses the true obstacles. Every point of an edge lies within resolution / 2 of a checked state, so a path
accepted at ``resolution`` on the inflated world must pass the dense check on the true world.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from ompl import base as ob
from ompl import geometric as og

from planners import FunctionChecker

FloatArray = NDArray[np.float64]
RESOLUTION = 0.01
MARGIN = 0.006
DENSE_STEP = 1e-3

PANDA_LOWER = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
PANDA_UPPER = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])


@dataclass
class World:
    lower: FloatArray
    upper: FloatArray
    box_lo: FloatArray = field(default_factory=lambda: np.empty((0, 0)))
    box_hi: FloatArray = field(default_factory=lambda: np.empty((0, 0)))
    centers: FloatArray = field(default_factory=lambda: np.empty((0, 0)))
    radii: FloatArray = field(default_factory=lambda: np.empty(0))
    start: FloatArray = field(default_factory=lambda: np.empty(0))
    goal: FloatArray = field(default_factory=lambda: np.empty(0))
    margin: float = MARGIN

    @property
    def dof(self) -> int:
        return int(self.lower.shape[0])

    def collides(self, pts: FloatArray, padded: bool) -> NDArray[np.bool_]:
        """(m,) True where a point of ``pts`` ((m, dof)) is inside an obstacle."""
        pts = np.atleast_2d(pts)
        m = self.margin if padded else 0.0
        hit = np.zeros(len(pts), dtype=bool)
        if len(self.box_lo):
            inside = (pts[:, None, :] >= self.box_lo[None] - m) & (pts[:, None, :] <= self.box_hi[None] + m)
            hit |= np.any(np.all(inside, axis=2), axis=1)
        if len(self.centers):
            d2 = np.einsum("mkd,mkd->mk", pts[:, None, :] - self.centers[None], pts[:, None, :] - self.centers[None])
            hit |= np.any(d2 <= (self.radii[None] + m) ** 2, axis=1)
        return hit

    def __post_init__(self) -> None:
        m = self.margin
        self._lo = self.box_lo - m
        self._hi = self.box_hi + m
        self._r2 = (self.radii + m) ** 2

    def valid(self, q: FloatArray) -> bool:
        """The planners' validity function (inflated obstacles); fast for one configuration."""
        if len(self._lo) and bool(np.any(np.all((q >= self._lo) & (q <= self._hi), axis=1))):
            return False
        if len(self.centers):
            d = self.centers - q
            return bool(np.all(np.einsum("ij,ij->i", d, d) > self._r2))
        return True

    def checker(self, resolution: float = RESOLUTION) -> FunctionChecker:
        return FunctionChecker(self.valid, self.lower, self.upper, resolution)

    def dense_edge_ok(self, a: FloatArray, b: FloatArray, step: float = DENSE_STEP) -> bool:
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        in_bounds = np.all((pts >= self.lower - 1e-12) & (pts <= self.upper + 1e-12))
        return bool(in_bounds and not np.any(self.collides(pts, padded=False)))

    def dense_path_ok(self, path: FloatArray) -> bool:
        return all(self.dense_edge_ok(path[i], path[i + 1]) for i in range(len(path) - 1))

    def simple_setup(
        self, start: Sequence[float] | None = None, goal: Sequence[float] | None = None
    ) -> tuple[Any, Any]:
        """A SimpleSetup whose validity checker and resolution match :meth:`checker`."""
        space = ob.RealVectorStateSpace(self.dof)
        bounds = ob.RealVectorBounds(self.dof)
        for i in range(self.dof):
            bounds.setLow(i, float(self.lower[i]))
            bounds.setHigh(i, float(self.upper[i]))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        dof = self.dof
        ss.setStateValidityChecker(lambda s: self.valid(np.fromiter((s[i] for i in range(dof)), float, dof)))
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(RESOLUTION / space.getMaximumExtent())
        s = space.allocState()
        g = space.allocState()
        qs = self.start if start is None else np.asarray(start, dtype=float)
        qg = self.goal if goal is None else np.asarray(goal, dtype=float)
        for i in range(dof):
            s[i] = float(qs[i])
            g[i] = float(qg[i])
        ss.setStartAndGoalStates(s, g)
        return ss, si


def wall_2d() -> World:
    """[0, 1]^2 with a wall at x in [0.45, 0.55] and a gap at y in [0.8, 0.9]."""
    return World(
        lower=np.zeros(2),
        upper=np.ones(2),
        box_lo=np.array([[0.45, 0.0], [0.45, 0.9]]),
        box_hi=np.array([[0.55, 0.8], [0.55, 1.0]]),
        start=np.array([0.1, 0.1]),
        goal=np.array([0.9, 0.1]),
    )


def boxes_3d() -> World:
    """[0, 1]^3 with two slabs; the holes are on opposite corners, so the path must zig-zag."""
    lo, hi = [], []
    for x0, (h0, h1) in ((0.3, (0.7, 0.9)), (0.6, (0.1, 0.3))):
        # slab x in [x0, x0 + 0.1] minus the square hole (y, z) in [h0, h1]^2, as four boxes
        lo += [[x0, 0.0, 0.0], [x0, h1, 0.0], [x0, h0, 0.0], [x0, h0, h1]]
        hi += [[x0 + 0.1, h0, 1.0], [x0 + 0.1, 1.0, 1.0], [x0 + 0.1, h1, h0], [x0 + 0.1, h1, 1.0]]
    return World(
        lower=np.zeros(3),
        upper=np.ones(3),
        box_lo=np.array(lo),
        box_hi=np.array(hi),
        start=np.array([0.1, 0.5, 0.5]),
        goal=np.array([0.9, 0.5, 0.5]),
    )


def free(dof: int) -> World:
    return World(lower=np.zeros(dof), upper=np.ones(dof), start=np.full(dof, 0.2), goal=np.full(dof, 0.8))


def needle_7d(half_width: float = 5.0, gap: float = 1.0, wall: float = 0.6) -> World:
    """A large 7-D box ``[-half_width, half_width]^7`` with start and goal ``gap`` apart on the first axis and
    a small slab between them: the straight line is blocked, uniform samples fall mostly far away, and the
    start-goal ellipse is a tiny part of the box."""
    dof = 7
    start, goal = np.zeros(dof), np.zeros(dof)
    start[0], goal[0] = -gap / 2, gap / 2
    lo, hi = np.full((1, dof), -wall / 2), np.full((1, dof), wall / 2)
    lo[0, 0], hi[0, 0] = -0.1, 0.1
    return World(
        lower=np.full(dof, -half_width),
        upper=np.full(dof, half_width),
        box_lo=lo,
        box_hi=hi,
        start=start,
        goal=goal,
    )


def spheres_7d(n_obstacles: int = 60, radius: float = 2.3, seed: int = 7) -> World:
    """Panda joint limits with random sphere obstacles in joint space."""
    rng = np.random.default_rng(seed)
    centers = PANDA_LOWER + rng.random((n_obstacles, 7)) * (PANDA_UPPER - PANDA_LOWER)
    return World(
        lower=PANDA_LOWER.copy(), upper=PANDA_UPPER.copy(), centers=centers, radii=np.full(n_obstacles, radius)
    )


def long_queries(world: World, n: int, min_distance: float, seed: int = 11) -> list[tuple[FloatArray, FloatArray]]:
    """``n`` valid start/goal pairs at least ``min_distance`` apart (L2, rad)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        a = world.lower + rng.random(world.dof) * (world.upper - world.lower)
        b = world.lower + rng.random(world.dof) * (world.upper - world.lower)
        if world.valid(a) and world.valid(b) and np.linalg.norm(a - b) > min_distance:
            out.append((a, b))
    return out


def solution_array(ss: Any) -> FloatArray:
    """The SimpleSetup's solution path as an (m, dof) array."""
    path = ss.getSolutionPath()
    dof = ss.getSpaceInformation().getStateDimension()
    return np.array([[path.getState(i)[j] for j in range(dof)] for i in range(path.getStateCount())])
