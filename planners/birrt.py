"""Bi-RRT in the RRT-Connect form: two trees grown alternately, each iteration an EXTEND toward a sample
followed by a greedy CONNECT of the other tree toward the new node.

Reference: J. J. Kuffner and S. M. LaValle, "RRT-Connect: An Efficient Approach to Single-Query Path
Planning", IEEE International Conference on Robotics and Automation (ICRA), 2000, pp. 995-1001,
doi:10.1109/ROBOT.2000.844730. Behaviour follows OMPL's ``RRTConnect`` (``RRTConnect.cpp``): no goal bias,
trees swap every iteration, edges at most ``range`` long, the search stops at the first connection.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from planners.base import NumpyPlanner, Outcome, Query, closest_branch
from planners.checker import MotionChecker
from planners.sampling import UniformSampler
from planners.settings import PlannerSettings
from planners.tree import Tree, path_length

__all__ = ["BiRRT", "BiRRTSettings", "GrowState", "join_trees"]

FloatArray = NDArray[np.float64]


class GrowState(enum.Enum):
    """Result of one EXTEND step (Kuffner & LaValle 2000)."""

    TRAPPED = 0  # no node added
    ADVANCED = 1  # a node was added, short of the target
    REACHED = 2  # the target itself was added


@dataclass(frozen=True)
class BiRRTSettings(PlannerSettings):
    """Settings of :class:`BiRRT`: ``range``, ``max_iterations`` and ``seed`` (see PlannerSettings)."""


def join_trees(start_tree: Tree, i_start: int, goal_tree: Tree, i_goal: int, *, shared: bool) -> FloatArray:
    """Waypoints root(start) .. i_start, i_goal .. root(goal). With ``shared`` the two nodes are the same
    configuration and it appears once."""
    head = start_tree.branch(i_start)[::-1]
    tail = goal_tree.branch(i_goal)
    if shared:
        tail = tail[1:]
    return np.vstack([start_tree.q[head], goal_tree.q[tail]]) if tail else start_tree.q[head].copy()


class BiRRT(NumpyPlanner):
    """Bi-RRT (RRT-Connect), Kuffner & LaValle, ICRA 2000, doi:10.1109/ROBOT.2000.844730.

    Subclasses customise :meth:`_target` (what EXTEND grows toward), :meth:`_advance` (the checked step),
    :meth:`_after_iteration` and :meth:`_postprocess`.
    """

    NAME: ClassVar[str] = "birrt"
    Settings: ClassVar[type[PlannerSettings]] = BiRRTSettings

    def __init__(self, si: Any, settings: PlannerSettings | None = None, checker: MotionChecker | None = None) -> None:
        super().__init__(si, settings, checker)
        self._alternate = True
        #: After a CONNECT that was blocked (it ended TRAPPED): (index of the tree that tried to connect, index
        #: of the node of the other tree it aimed at); None after an iteration without one. A single step
        #: that advanced without joining (``connection_threshold``) is progress, not a failure.
        self.failed_connect: tuple[int, int] | None = None

    # ----------------------------------------------------------------- hooks
    def _prepare(self, query: Query) -> None:
        """Called once per solve after the trees exist."""
        assert self.checker is not None
        self._uniform = UniformSampler(self.checker.lower, self.checker.upper, self._rng)

    def _target(self, grow: int) -> FloatArray:
        """The configuration tree ``grow`` (0 = start, 1 = goal) extends toward this iteration."""
        self.counters.uniform_samples += 1
        return self._uniform.sample()

    def _advance(self, q_near: FloatArray, q_new: FloatArray, extending: bool) -> FloatArray | None:
        """The state actually added when stepping q_near -> q_new (None: trapped); ``extending`` is True for
        the EXTEND step and False inside CONNECT. Plain RRT-Connect adds ``q_new`` if the edge is valid."""
        assert self.checker is not None
        return q_new if self.checker.check_motion(q_near, q_new) else None

    def _after_iteration(self, extended: GrowState, connect_steps: int) -> None:
        """Called after every iteration that did not connect the trees."""

    def _postprocess(self, path: FloatArray) -> FloatArray:
        """Transform the joined path (every new edge must be checked)."""
        return path

    # ----------------------------------------------------------------- EXTEND / CONNECT
    def _step(self, tree: Tree, i_near: int, target: FloatArray, extending: bool) -> tuple[GrowState, int]:
        q_near = tree.q[i_near]
        delta = target - q_near
        d = math.sqrt(float(delta @ delta))
        if d <= 1e-12:
            return GrowState.TRAPPED, i_near
        if d > self._range:
            q_new = q_near + delta * (self._range / d)
            reached = False
        else:
            q_new = target
            reached = True
        q_add = self._advance(q_near, q_new, extending)
        if q_add is None:
            return GrowState.TRAPPED, i_near
        if q_add is not q_new:  # a corrected (shortened) step
            reached = False
        seg = q_add - q_near
        i_new = tree.add(q_add, i_near, float(tree.cost[i_near]) + math.sqrt(float(seg @ seg)))
        return (GrowState.REACHED if reached else GrowState.ADVANCED), i_new

    def _extend(self, tree: Tree, target: FloatArray) -> tuple[GrowState, int]:
        self.counters.extends += 1
        state, i = self._step(tree, tree.nearest(target), target, True)
        if state is GrowState.TRAPPED:
            self.counters.extends_trapped += 1
        return state, i

    def _connect(self, tree: Tree, target: FloatArray) -> tuple[GrowState, int, int]:
        """Greedy CONNECT; returns (state, last node index, number of nodes added). A target that already
        is a node of ``tree`` (an EXTEND that landed exactly on the other tree's node) is REACHED with no
        step. After the first step the newest node is the nearest one to ``target``, so no further
        nearest-neighbour query is needed."""
        self.counters.connects += 1
        i_near = tree.nearest(target)
        gap = tree.q[i_near] - target
        if float(gap @ gap) <= 1e-24:
            return GrowState.REACHED, i_near, 0
        threshold = self.settings.connection_threshold
        if threshold is not None:
            return self._connect_within(tree, i_near, target, threshold)
        state, i = self._step(tree, i_near, target, False)
        steps = 0
        while state is GrowState.ADVANCED:
            steps += 1
            state, i = self._step(tree, i, target, False)
        if state is GrowState.REACHED:
            steps += 1
        self.counters.connect_nodes += steps
        return state, i, steps

    def _connect_within(
        self, tree: Tree, i_near: int, target: FloatArray, threshold: float
    ) -> tuple[GrowState, int, int]:
        """The source project's rule (``connection_threshold``): a single step of at most ``range`` toward
        ``target`` (RRT-ExtExt in Kuffner & LaValle's terms), and the trees join only if that step ends
        within ``threshold`` of it; the remaining gap is collision-checked and added as an edge."""
        assert self.checker is not None
        state, i = self._step(tree, i_near, target, False)
        steps = 0 if state is GrowState.TRAPPED else 1
        if state is GrowState.ADVANCED:
            rest = target - tree.q[i]
            gap = math.sqrt(float(rest @ rest))
            if gap <= threshold and self.checker.check_motion(tree.q[i], target):
                i = tree.add(target, i, float(tree.cost[i]) + gap)
                state, steps = GrowState.REACHED, steps + 1
        self.counters.connect_nodes += steps
        return state, i, steps

    # ----------------------------------------------------------------- search
    def _search(self, query: Query, pdef: Any) -> Outcome:
        dof = self._dof
        trees = [Tree(dof), Tree(dof)]
        for q in query.starts:
            trees[0].add(q, -1)
        for q in query.goals:
            trees[1].add(q, -1)
        self.trees = trees
        self._prepare(query)
        budget = self._budget()
        ptc = query.ptc
        grow = 0
        self.failed_connect = None
        while self._iterations < budget and not ptc():
            self._iterations += 1
            for q in query.more_goals(len(trees[1])):
                trees[1].add(q, -1)
            tree, other = trees[grow], trees[1 - grow]
            state, i_new = self._extend(tree, self._target(grow))
            steps = 0
            failed = None
            if state is not GrowState.TRAPPED:
                q_new = tree.q[i_new].copy()
                c_state, j, steps = self._connect(other, q_new)
                failed = (1 - grow, i_new) if c_state is GrowState.TRAPPED else None
                if c_state is GrowState.REACHED:
                    if grow == 0:
                        path = join_trees(tree, i_new, other, j, shared=True)
                    else:
                        path = join_trees(other, j, tree, i_new, shared=True)
                    path = self._postprocess(path)
                    self._record_cost(path_length(path))
                    return Outcome(path, exact=True, difference=0.0)
            self.failed_connect = failed
            self._after_iteration(state, steps)
            if self._alternate:
                grow = 1 - grow
        return closest_branch(self.trees[0], np.asarray(query.goals))
