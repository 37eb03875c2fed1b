"""Bi-RRT* (B-RRT*): two RRT* trees grown and rewired alternately, connected through the cheapest
collision-free edge, anytime, with informed sample rejection once a solution exists.

References:

* M. Jordan and A. Perez, "Optimal Bidirectional Rapidly-Exploring Random Trees", MIT CSAIL Technical
  Report MIT-CSAIL-TR-2013-021, 2013, http://hdl.handle.net/1721.1/79884.
* B. Akgun and M. Stilman, "Sampling Heuristics for Optimal Motion Planning in High Dimensions",
  IEEE/RSJ International Conference on Intelligent Robots and Systems (IROS), 2011, pp. 2640-2645,
  doi:10.1109/IROS.2011.6095077.

Each iteration: sample (from the informed PHS once a path of cost ``c_best`` exists, so
samples that cannot improve it are never used), extend the current tree by at most ``range``, choose the
lowest-cost collision-free parent in its RRT* neighbourhood, rewire that tree (descendant costs updated),
then try to connect the new node to the other tree: candidates are its RRT* neighbourhood plus its nearest
node there, in ascending total cost, and the first collision-free edge that beats ``c_best`` is stored as a
connection ``(start node, goal node)``. After every rewire the cost of every stored connection is
recomputed from the trees, so ``c_best`` only ever decreases. The trees then swap roles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from planners.base import NumpyPlanner, Outcome, Query, closest_branch
from planners.rrtstar import (
    REWIRE_RANGE_DOC,
    STAR_RANGE_DOC,
    neighbourhood,
    rewiring_constants,
    star_extend,
)
from planners.sampling import InformedSampler, UniformSampler
from planners.settings import PlannerSettings, setting
from planners.tree import Tree

__all__ = ["BiRRTstar", "BiRRTstarSettings"]

FloatArray = NDArray[np.float64]
_SAMPLING_ATTEMPTS = 100


@dataclass(frozen=True)
class BiRRTstarSettings(PlannerSettings):
    """Settings of :class:`BiRRTstar` (plus ``max_iterations``, ``seed``)."""

    range: float | None = setting(None, STAR_RANGE_DOC, low=0.0, low_open=True)

    rewire_factor: float = setting(
        1.1, "multiplier of the k_rrt / r_rrt lower bounds (as RRT*)", low=0.0, low_open=True, high=100.0
    )
    use_k_nearest: bool = setting(True, "k-nearest neighbourhood (OMPL's rule, as rrtstar); false = the radius rule")
    delay_collision_checking: bool = setting(
        True,
        "check parents and connection candidates lazily, in ascending cost order, up to the first "
        "collision-free one (as RRT*); false = check every candidate cheaper than the best so far",
    )
    informed_sampling: bool = setting(
        True, "once a solution of cost c_best exists, sample only the informed set (PHS) that can improve it"
    )
    cost_threshold: float | None = setting(
        None, "stop once the best path length [rad] is <= this; None = the OMPL objective's threshold", low=0.0
    )
    rewire_range: float | None = setting(None, REWIRE_RANGE_DOC, low=0.0, low_open=True)


class _Connections:
    """Connection edges between the start tree (0) and the goal tree (1)."""

    def __init__(self) -> None:
        self.start: list[int] = []
        self.goal: list[int] = []
        self.length: list[float] = []

    def __len__(self) -> int:
        return len(self.start)

    def add(self, i_start: int, i_goal: int, length: float) -> None:
        self.start.append(i_start)
        self.goal.append(i_goal)
        self.length.append(length)

    def best(self, trees: list[Tree]) -> tuple[float, int]:
        """(cost, index) of the cheapest connection with the trees' current costs."""
        total = trees[0].cost[self.start] + np.asarray(self.length) + trees[1].cost[self.goal]
        k = int(np.argmin(total))
        return float(total[k]), k


class BiRRTstar(NumpyPlanner):
    """Bi-RRT*, Jordan & Perez 2013 (MIT-CSAIL-TR-2013-021) with Akgun & Stilman's (IROS 2011,
    doi:10.1109/IROS.2011.6095077) informed rejection. Anytime, like :class:`~planners.rrtstar.RRTstar`."""

    NAME: ClassVar[str] = "birrtstar"
    Settings: ClassVar[type[PlannerSettings]] = BiRRTstarSettings

    def _search(self, query: Query, pdef: Any) -> Outcome:
        s = self.settings
        assert isinstance(s, BiRRTstarSettings) and self.checker is not None
        checker = self.checker
        check = checker.check_motion
        trees = [Tree(self._dof, track_children=True), Tree(self._dof, track_children=True)]
        for q in query.starts:
            trees[0].add(q, -1)
        for q in query.goals:
            trees[1].add(q, -1)
        self.trees = trees
        k_rrt, r_rrt = rewiring_constants(checker.lower, checker.upper, s.rewire_factor)
        uniform = UniformSampler(checker.lower, checker.upper, self._rng)
        informed = None
        if s.informed_sampling and len(query.starts) == 1 and len(query.goals) == 1:
            informed = InformedSampler(query.starts[0], query.goals[0], checker.lower, checker.upper, self._rng)
        conns = _Connections()
        best, best_k = math.inf, -1
        target_cost = self._cost_target(pdef)
        rng_max = self._range
        budget = self._budget()
        ptc = query.ptc
        grow = 0
        while self._iterations < budget and not ptc() and best > target_cost:
            self._iterations += 1
            tree, other = trees[grow], trees[1 - grow]
            grow = 1 - grow
            for q in query.more_goals(len(trees[1])):
                trees[1].add(q, -1)
                informed = None  # several goals: the single-pair PHS no longer bounds the informed set
            x = self._sample(uniform, informed, trees, best) if s.informed_sampling else self._uniform_sample(uniform)
            if x is None:
                continue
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
            if s.connection_threshold is not None:  # the other tree takes one RRT* step toward the new node
                self.counters.extends += 1
                pulled = star_extend(
                    other,
                    tree.q[i_new].copy(),
                    rng_max,
                    check,
                    use_k=s.use_k_nearest,
                    k_rrt=k_rrt,
                    r_rrt=r_rrt,
                    lazy=s.delay_collision_checking,
                    reach=s.rewire_range,
                )
                if pulled is None:
                    self.counters.extends_trapped += 1
                else:
                    self.counters.rewires += pulled.rewired
                    self.counters.parent_changes += pulled.parent_changed
                    changed = changed or pulled.rewired > 0
            link = self._connect(tree, other, i_new, best, k_rrt, r_rrt)
            if link is not None:
                self.counters.connections += 1
                j, length = link
                if tree is trees[0]:
                    conns.add(i_new, j, length)
                else:
                    conns.add(j, i_new, length)
                changed = True
            if changed and len(conns):
                current, k = conns.best(trees)
                if current < best:
                    best, best_k = current, k
                    self._record_cost(best)
                    if informed is not None:
                        informed.set_c_best(best)
        if best_k < 0:
            return closest_branch(self.trees[0], np.asarray(query.goals))
        start_branch = trees[0].branch(conns.start[best_k])[::-1]
        goal_branch = trees[1].branch(conns.goal[best_k])
        if conns.length[best_k] == 0.0:  # the two trees share this configuration: list it once
            goal_branch = goal_branch[1:]
        path = np.vstack([trees[0].q[start_branch], trees[1].q[goal_branch]])
        return Outcome(path, exact=True, difference=0.0)

    def _sample(
        self, uniform: UniformSampler, informed: InformedSampler | None, trees: list[Tree], best: float
    ) -> FloatArray | None:
        """A sample that can improve ``best``: direct PHS sampling for one start and one goal, rejection
        against ``min |x - start| + min |x - goal| < best`` otherwise. None after too many rejections."""
        if not math.isfinite(best):
            return self._uniform_sample(uniform)
        counters = self.counters
        if informed is not None:
            rejected = informed.n_rejected
            x = informed.sample()
            counters.informed_rejections += informed.n_rejected - rejected
            counters.informed_samples += x is not None
            return x
        starts = trees[0].q[trees[0].parent[: len(trees[0])] < 0]
        goals = trees[1].q[trees[1].parent[: len(trees[1])] < 0]
        for _ in range(_SAMPLING_ATTEMPTS):
            x = uniform.sample()
            h = np.min(np.linalg.norm(starts - x, axis=1)) + np.min(np.linalg.norm(goals - x, axis=1))
            if h < best:
                counters.informed_samples += 1
                return x
            counters.informed_rejections += 1
        return None

    def _uniform_sample(self, uniform: UniformSampler) -> FloatArray:
        self.counters.uniform_samples += 1
        return uniform.sample()

    def _connect(
        self, tree: Tree, other: Tree, i_new: int, best: float, k_rrt: float, r_rrt: float
    ) -> tuple[int, float] | None:
        """Cheapest collision-free edge from node ``i_new`` of ``tree`` into ``other`` that beats ``best``:
        ``(node of other, edge length [rad])`` or None. Candidates are the RRT* neighbourhood of the node in
        ``other`` plus its nearest node there. Lazy (``delay_collision_checking``): in ascending total
        solution cost, checked only until the first collision-free one. Eager: in ascending distance, every
        candidate cheaper than the best connection so far is checked."""
        s = self.settings
        assert isinstance(s, BiRRTstarSettings) and self.checker is not None
        q_new = tree.q[i_new]
        threshold = s.connection_threshold
        if threshold is not None:
            nbrs, dist = other.within(q_new, threshold)
        else:
            nbrs, dist = neighbourhood(
                other, q_new, use_k=s.use_k_nearest, k_rrt=k_rrt, r_rrt=r_rrt, max_dist=self._range
            )
        j_near = other.nearest(q_new)
        if threshold is None and not np.any(nbrs == j_near):
            d_near = other.q[j_near] - q_new
            nbrs = np.append(nbrs, j_near)
            dist = np.append(dist, math.sqrt(float(d_near @ d_near)))
        c_new = float(tree.cost[i_new])
        totals = c_new + dist + other.cost[nbrs]
        lazy = s.delay_collision_checking
        found: tuple[int, float] | None = None
        for k in np.argsort(totals if lazy else dist, kind="stable").tolist():
            if float(totals[k]) >= best:
                if lazy:
                    break
                continue
            j = int(nbrs[k])
            if self.checker.check_motion(q_new, other.q[j]):
                found, best = (j, float(dist[k])), float(totals[k])
                if lazy:
                    break
        return found
