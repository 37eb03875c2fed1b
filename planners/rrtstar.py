"""RRT*: a single tree with choose-parent and rewiring, anytime.

Reference: S. Karaman and E. Frazzoli, "Sampling-based algorithms for optimal motion planning",
The International Journal of Robotics Research 30(7):846-894, 2011, doi:10.1177/0278364911406761,
https://arxiv.org/abs/1105.1186. Neighbourhoods follow OMPL's ``RRTstar`` (``RRTstar.cpp``):

* k-nearest: ``k = ceil(k_rrt * ln(n + 1))``, ``k_rrt = rewire_factor * 2^(d+1) * e * (1 + 1/d)``;
  neighbours farther than ``range`` are ignored.
* radius: ``r = min(range, r_rrt * (ln(n + 1) / (n + 1))^(1/d))``,
  ``r_rrt = rewire_factor * (2 (1 + 1/d) * mu / zeta_d)^(1/d)`` with ``mu`` the box measure.

Collision checking follows OMPL's ``RRTstar``. With ``delay_collision_checking`` (the
default, as in OMPL) choose-parent sorts the neighbours by cost-to-come + edge length and checks them in that
order, stopping at the first collision-free edge; without it, every neighbour cheaper than the best parent
found so far is checked, in distance order (OMPL's eager mode). In both modes rewire checks an edge only if
it would lower the neighbour's cost, and reuses this iteration's results (the edge metric is symmetric).
Every tree edge has passed ``check_motion``; a rewire lowers the costs of the rewired node's descendants by
the same amount; the best cost never increases.

Defaults are OMPL's ``RRTstar``'s: ``range`` = 0.2 x the space's maximum extent (2.61 rad on the Panda),
the k-nearest rule, lazy collision checking, ``rewire_factor`` 1.1, ``goal_bias`` 0.05. In 7-D the rewiring
radius ``r_rrt (ln n / n)^(1/d)`` is still ~2.3 rad at n = 1000, and k-nearest covers the whole tree, so
the neighbourhood is bounded by ``range``: a short step would also make the neighbourhood short, and with
0.15 rad steps RRT* made no rewire in thousands of extends (docs/planners.md, "Defaults of the star
planners"). ``rewire_range`` bounds the choose-parent and rewire edges separately from the step, for
studies of that trade-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np
from numpy.typing import NDArray

from planners.base import NumpyPlanner, Outcome, Query, closest_branch
from planners.sampling import UniformSampler, unit_ball_volume
from planners.settings import PlannerSettings, setting
from planners.tree import Tree

__all__ = [
    "REWIRE_RANGE_DOC",
    "STAR_RANGE_DOC",
    "Extension",
    "GoalSet",
    "RRTstar",
    "RRTstarSettings",
    "choose_parent",
    "neighbourhood",
    "rewire",
    "rewiring_constants",
]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
STAR_RANGE_DOC = (
    "maximum length of one tree edge [rad]; None = 0.2 x the space's maximum extent (OMPL's rule: 2.61 rad on "
    "the Panda; it also bounds the rewiring neighbourhood, see rewire_range)"
)
REWIRE_RANGE_DOC = (
    "maximum length of a choose-parent or rewire edge [rad]; None = range (OMPL). Lets a short step keep "
    "a wide rewiring neighbourhood"
)


@dataclass(frozen=True)
class RRTstarSettings(PlannerSettings):
    """Settings of :class:`RRTstar` (plus ``max_iterations``, ``seed``)."""

    range: float | None = setting(None, STAR_RANGE_DOC, low=0.0, low_open=True)
    goal_bias: float = setting(0.05, "probability of sampling a goal state (OMPL default)", low=0.0, high=1.0)
    rewire_factor: float = setting(
        1.1, "multiplier of the k_rrt / r_rrt lower bounds (OMPL default)", low=0.0, low_open=True, high=100.0
    )
    delay_collision_checking: bool = setting(
        True,
        "check candidate parents lazily, in ascending cost order, up to the first collision-free one "
        "(OMPL default); false = check every neighbour cheaper than the best parent so far",
    )
    use_k_nearest: bool = setting(
        True,
        "k-nearest neighbourhood, k = ceil(k_rrt ln(n + 1)) (OMPL default), neighbours farther than the "
        "rewiring range dropped; false = the radius rule",
    )
    cost_threshold: float | None = setting(
        None,
        "stop once the best path length [rad] is <= this; None = use the OMPL objective's threshold "
        "(default 0: never, run the whole budget)",
        low=0.0,
    )
    rewire_range: float | None = setting(None, REWIRE_RANGE_DOC, low=0.0, low_open=True)


def rewiring_constants(lower: FloatArray, upper: FloatArray, rewire_factor: float) -> tuple[float, float]:
    """``(k_rrt, r_rrt)`` for the box ``[lower, upper]`` (OMPL ``calculateRewiringLowerBounds``)."""
    d = lower.shape[0]
    mu = float(np.prod(upper - lower))
    k_rrt = rewire_factor * 2.0 ** (d + 1) * math.e * (1.0 + 1.0 / d)
    r_rrt = rewire_factor * (2.0 * (1.0 + 1.0 / d) * mu / unit_ball_volume(d)) ** (1.0 / d)
    return k_rrt, r_rrt


def neighbourhood(
    tree: Tree, q: FloatArray, *, use_k: bool, k_rrt: float, r_rrt: float, max_dist: float
) -> tuple[IntArray, FloatArray]:
    """RRT* near set of ``q`` in ``tree`` (the node is not in the tree yet) and exact distances."""
    card = len(tree) + 1
    if use_k:
        k = math.ceil(k_rrt * math.log(card))
        idx, dist = tree.k_nearest(q, k)
        keep = dist <= max_dist
        return idx[keep], dist[keep]
    d = q.shape[0]
    radius = min(max_dist, r_rrt * (math.log(card) / card) ** (1.0 / d))
    return tree.within(q, radius)


def choose_parent(
    tree: Tree,
    q: FloatArray,
    nbrs: IntArray,
    dist: FloatArray,
    i_near: int,
    d_near: float,
    check: Any,
    valid_cache: dict[int, bool],
    *,
    lazy: bool = True,
) -> tuple[int, float]:
    """Lowest-cost collision-free parent of ``q`` among ``nbrs`` (``dist``: their distances [rad]) and
    ``i_near`` (``d_near`` away, its edge already checked). Returns ``(parent, cost-to-come)``.

    ``lazy`` (OMPL's ``delay_collision_checking``): candidates are checked in ascending cost-to-come + edge
    order, only while cheaper than going through ``i_near``, and the first collision-free one wins.
    Otherwise (OMPL's eager mode) they are visited in ascending distance and every candidate cheaper than
    the best parent so far is checked. Every result is stored in ``valid_cache`` (node -> edge valid)."""
    best_i, best_c = i_near, float(tree.cost[i_near]) + d_near
    if nbrs.size == 0:
        return best_i, best_c
    costs = tree.cost[nbrs] + dist
    order = np.argsort(costs if lazy else dist, kind="stable").tolist()
    for k in order:
        c = float(costs[k])
        if c >= best_c:
            if lazy:
                break
            continue
        j = int(nbrs[k])
        if j == i_near:
            continue
        ok = check(tree.q[j], q)
        valid_cache[j] = ok
        if ok:
            best_i, best_c = j, c
            if lazy:
                break
    return best_i, best_c


def rewire(tree: Tree, i_new: int, nbrs: IntArray, dist: FloatArray, check: Any, valid_cache: dict[int, bool]) -> int:
    """Re-parent neighbours through ``i_new`` where that is cheaper and the edge is collision-free. An edge
    is checked only if it would lower the neighbour's cost, and results already in ``valid_cache`` (this
    iteration's choose-parent checks; edges are symmetric) are reused. Returns the number of rewired
    neighbours."""
    if nbrs.size == 0:
        return 0
    c_new = float(tree.cost[i_new])
    q_new = tree.q[i_new]
    parent = int(tree.parent[i_new])
    improving = np.flatnonzero(c_new + dist < tree.cost[nbrs] - 1e-12)
    rewired = 0
    for k in improving.tolist():
        j = int(nbrs[k])
        new_cost = c_new + float(dist[k])
        if j == parent or new_cost >= float(tree.cost[j]) - 1e-12:  # may have dropped by an earlier rewire
            continue
        ok = valid_cache.get(j)
        if ok is None:
            ok = check(q_new, tree.q[j])
        if ok:
            tree.reparent(j, i_new, new_cost)
            rewired += 1
    return rewired


class Extension(NamedTuple):
    """A node added by :func:`star_extend`: its index, how many neighbours it rewired, and whether its
    cheapest valid parent is another node than the nearest one."""

    i_new: int
    rewired: int
    parent_changed: bool


def star_extend(
    tree: Tree,
    x: FloatArray,
    step: float,
    check: Any,
    *,
    use_k: bool,
    k_rrt: float,
    r_rrt: float,
    lazy: bool,
    reach: float | None = None,
) -> Extension | None:
    """RRT*'s EXTEND (Karaman & Frazzoli 2011, Alg. 6): steer from the nearest node towards ``x`` by at
    most ``step`` [rad]; if that edge is collision-free, add the new node under its cheapest valid parent
    and rewire its neighbourhood. Returns the :class:`Extension`, or None when nothing was added."""
    i_near = tree.nearest(x)
    q_near = tree.q[i_near]
    delta = x - q_near
    d = math.sqrt(float(delta @ delta))
    if d <= 1e-12:
        return None
    q_new = q_near + delta * (step / d) if d > step else x.copy()
    if not check(q_near, q_new):
        return None
    nbrs, dist = neighbourhood(tree, q_new, use_k=use_k, k_rrt=k_rrt, r_rrt=r_rrt, max_dist=reach or step)
    cache: dict[int, bool] = {i_near: True}
    parent, cost = choose_parent(tree, q_new, nbrs, dist, i_near, min(d, step), check, cache, lazy=lazy)
    i_new = tree.add(q_new, parent, cost)
    return Extension(i_new, rewire(tree, i_new, nbrs, dist, check, cache), parent != i_near)


class GoalSet:
    """Goal configurations of a single-tree search; a goal is *open* until a tree node reaches it."""

    def __init__(self, goals: list[FloatArray]) -> None:
        self.q: FloatArray = np.asarray(goals, dtype=np.float64).reshape(len(goals), -1)
        self.open = np.ones(len(goals), dtype=bool)
        self.n_open = len(goals)

    def add(self, q: FloatArray) -> None:
        self.q = np.vstack([self.q, q[None, :]])
        self.open = np.append(self.open, True)
        self.n_open += 1

    def sample_open(self, rng: np.random.Generator) -> FloatArray:
        idx = np.flatnonzero(self.open)
        row: FloatArray = self.q[idx[int(rng.integers(idx.size))] if idx.size > 1 else idx[0]]
        return row

    def nearest_open(self, q: FloatArray, tol: float) -> int | None:
        """Index of the open goal nearest to ``q`` if it is within ``tol``, else None."""
        diff = self.q - q
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        dist[~self.open] = math.inf
        k = int(np.argmin(dist))
        return None if dist[k] > tol else k

    def close(self, k: int) -> None:
        """Mark goal ``k`` as reached."""
        self.open[k] = False
        self.n_open -= 1

    def claim(self, q: FloatArray, tol: float) -> bool:
        """Mark and report the open goal within ``tol`` of ``q``, if any."""
        k = self.nearest_open(q, tol)
        if k is None:
            return False
        self.close(k)
        return True


def _reach_goal(tree: Tree, i_node: int, goals: GoalSet, threshold: float, check: Any) -> int | None:
    """``connection_threshold``: if an open goal lies within ``threshold`` of node ``i_node`` and the edge
    to it is collision-free, add the goal as the node's child and return its index."""
    q = tree.q[i_node]
    k = goals.nearest_open(q, threshold)
    if k is None or not check(q, goals.q[k]):
        return None
    goals.close(k)
    gap = goals.q[k] - q
    return tree.add(goals.q[k], i_node, float(tree.cost[i_node]) + math.sqrt(float(gap @ gap)))


class RRTstar(NumpyPlanner):
    """RRT*, Karaman & Frazzoli, IJRR 2011, doi:10.1177/0278364911406761. Anytime: keeps improving until
    the termination condition, the iteration budget, or ``cost_threshold`` is met."""

    NAME: ClassVar[str] = "rrtstar"
    Settings: ClassVar[type[PlannerSettings]] = RRTstarSettings

    def _search(self, query: Query, pdef: Any) -> Outcome:
        s = self.settings
        assert isinstance(s, RRTstarSettings) and self.checker is not None
        checker = self.checker
        check = checker.check_motion
        tree = Tree(self._dof, track_children=True)
        for q in query.starts:
            tree.add(q, -1)
        self.trees = [tree]
        k_rrt, r_rrt = rewiring_constants(checker.lower, checker.upper, s.rewire_factor)
        uniform = UniformSampler(checker.lower, checker.upper, self._rng)
        rng = self._rng
        target_cost = self._cost_target(pdef)
        goals = GoalSet(query.goals)
        goal_nodes: list[int] = []
        best = math.inf
        tol = max(query.goal_threshold, 1e-9)
        rng_max = self._range
        budget = self._budget()
        ptc = query.ptc
        while self._iterations < budget and not ptc() and best > target_cost:
            self._iterations += 1
            for q in query.more_goals(len(tree)):
                goals.add(q)
            x = goals.sample_open(rng) if goals.n_open and rng.random() < s.goal_bias else None
            if x is None:
                self.counters.uniform_samples += 1
                x = uniform.sample()
            else:
                self.counters.goal_samples += 1
            added = star_extend(
                tree,
                x,
                rng_max,
                check,
                use_k=s.use_k_nearest,
                k_rrt=k_rrt,
                r_rrt=r_rrt,
                lazy=s.delay_collision_checking,
                reach=s.rewire_range,
            )
            self.counters.extends += 1
            if added is None:
                self.counters.extends_trapped += 1
                continue
            i_new, changed = added.i_new, added.rewired > 0
            self.counters.rewires += added.rewired
            self.counters.parent_changes += added.parent_changed
            if goals.n_open and goals.claim(tree.q[i_new], tol):
                goal_nodes.append(i_new)
                changed = True
            elif goals.n_open and s.connection_threshold is not None:
                i_goal = _reach_goal(tree, i_new, goals, s.connection_threshold, check)
                if i_goal is not None:
                    goal_nodes.append(i_goal)
                    changed = True
            if goal_nodes and changed:
                current = float(tree.cost[goal_nodes].min())
                if current < best:
                    best = current
                    self._record_cost(best)
        self.goal_nodes = [(0, i) for i in goal_nodes]
        if goal_nodes:
            i_best = goal_nodes[int(np.argmin(tree.cost[goal_nodes]))]
            return Outcome(tree.q[tree.branch(i_best)[::-1]].copy(), exact=True, difference=0.0)
        return closest_branch(tree, goals.q)
