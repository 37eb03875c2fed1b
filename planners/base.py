"""Common OMPL life cycle for planners whose search runs on numpy arrays.

:class:`NumpyPlanner` is an ``ompl.base.Planner`` subclass. ``solve(ptc)`` converts the OMPL start and goal
states to numpy once, runs the subclass's :meth:`NumpyPlanner._search` (which touches only numpy arrays and
the :class:`~planners.checker.MotionChecker`), and converts the result back to an ``og.PathGeometric``.
No OMPL state is allocated inside the search loop.

OMPL nanobind facts this relies on (ompl 2.0.1 wheel):

* ``solve``, ``setup`` and ``clear`` can be overridden from Python and are called by ``SimpleSetup`` and
  ``ompl.tools.Benchmark``.
* ``getPlannerData`` must NOT be overridden: the trampoline aborts the interpreter ("Critical nanobind
  error") when C++ (``SimpleSetup.getPlannerData``, ``Benchmark``) calls it. Use :meth:`planner_data`.
* ``Planner.params()`` and progress properties are not usable from Python (``ParamSet`` is unbound and
  there is no ``addPlannerProgressProperty``). Statistics are in :attr:`NumpyPlanner.last_stats`; see
  :mod:`planners.ompl_bench` for writing them into Benchmark logs.
"""

from __future__ import annotations

import logging
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray
from ompl import base as ob
from ompl import geometric as og

from planners.checker import MotionChecker, SpaceInformationChecker
from planners.errors import PlannerSettingsError, UnsupportedProblemError
from planners.settings import PlannerSettings
from planners.tree import Tree, path_length

__all__ = ["Counters", "NumpyPlanner", "Outcome", "Query", "SolveStats", "closest_branch"]

FloatArray = NDArray[np.float64]
_log = logging.getLogger(__name__)


@dataclass
class Counters:
    """How often each mechanism acted during one ``solve()``; 0 where a planner lacks the mechanism.

    Every field is a count of events. The names are the column names ``tamp bench`` writes.
    """

    #: EXTEND steps toward a target (every planner), and how many of them added no node.
    extends: int = 0
    extends_trapped: int = 0
    #: CONNECT attempts of the other tree (RRT-Connect planners) and the nodes they added.
    connects: int = 0
    connect_nodes: int = 0
    #: Targets drawn uniformly from the joint box.
    uniform_samples: int = 0
    #: RRT*: targets that were a goal state (goal bias).
    goal_samples: int = 0
    #: PSBi-RRT: biased draws, aimed at the other tree's newest node (dual-target bias) ...
    biased_targets: int = 0
    #: ... of which the CONNECT of the previous iteration had just failed to reach that very node (with
    #: ``skip_failed_target`` these are redrawn from the unbiased share, so the node is not targeted).
    biased_repeats: int = 0
    #: PSBi-RRT: targets drawn from the start-goal prolate hyperspheroid (restricted elliptical sampling).
    elliptical_samples: int = 0
    #: PSBi-RRT: colliding EXTEND steps that node correction shortened into a kept node.
    corrections: int = 0
    #: PSBi-RRT: waypoints the θ-cut removed from the joined path.
    waypoints_cut: int = 0
    #: Star planners: new nodes whose cheapest collision-free parent was not their nearest node.
    parent_changes: int = 0
    #: Star planners: existing nodes re-parented through a new node (rewiring).
    rewires: int = 0
    #: Bi-RRT*: samples drawn from the informed set once a solution existed ...
    informed_samples: int = 0
    #: ... and candidate samples the informed sampler drew and rejected (outside the box or the set).
    informed_rejections: int = 0
    #: Bi-RRT*: connection edges between the trees that were stored (each beat the best cost then).
    connections: int = 0
    #: Times the best cost fell after the first solution (anytime planners).
    cost_improvements: int = 0

    def as_dict(self) -> dict[str, int]:
        """``{name: count}`` in declaration order."""
        return {f.name: int(getattr(self, f.name)) for f in fields(self)}


@dataclass
class SolveStats:
    """Statistics of the last ``solve()`` call. Times are wall-clock seconds from the start of ``solve``.

    ``unsmoothed_cost`` is the length [rad] of the path before the planner's own post-processing (PSBi-RRT's
    θ-cut); for planners without post-processing it equals the returned path's length. ``counters`` says
    how often each mechanism acted.
    """

    status: str
    iterations: int
    n_checks: int
    time_in_checks_s: float
    solve_time_s: float
    first_solution_time_s: float | None
    best_cost: float | None
    best_cost_history: list[tuple[float, float]] = field(default_factory=list)
    tree_sizes: tuple[int, ...] = ()
    n_waypoints: int = 0
    unsmoothed_cost: float | None = None
    counters: Counters = field(default_factory=Counters)

    @property
    def time_outside_checks_fraction(self) -> float:
        """Share of the solve time spent outside the collision checker (0 when nothing was timed)."""
        if self.solve_time_s <= 0.0:
            return 0.0
        return max(0.0, 1.0 - self.time_in_checks_s / self.solve_time_s)


@dataclass
class Query:
    """One planning query in numpy form. ``goals`` may grow while searching (goal regions)."""

    starts: FloatArray  # (k, dof)
    goals: list[FloatArray]
    goal_threshold: float
    pis: Any
    ptc: Any
    is_valid: Callable[[FloatArray], bool] = lambda q: True

    def more_goals(self, goal_tree_size: int) -> list[FloatArray]:
        """Newly sampled goal states that the planner's checker accepts, following OMPL RRTConnect's rule
        (sample while fewer goals than half the goal tree). Returns [] for a single goal state."""
        if not self.pis.haveMoreGoalStates() or self.pis.getSampledGoalsCount() >= max(1, goal_tree_size // 2):
            return []
        state = self.pis.nextGoal()
        if state is None:
            return []
        q = _state_to_array(state, self.starts.shape[1])
        if not self.is_valid(q):
            return []
        self.goals.append(q)
        return [q]


@dataclass
class Outcome:
    """What a search returns: a waypoint array (exact or approximate) or nothing."""

    path: FloatArray | None = None
    exact: bool = False
    difference: float = math.inf


def closest_branch(tree: Tree, goals: FloatArray) -> Outcome:
    """Approximate solution (OMPL style): the branch of ``tree`` ending closest to any of ``goals``
    ((g, dof)). Empty if that node is a root (no motion at all)."""
    diff = tree.q[: len(tree), None, :] - goals[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)).min(axis=1)
    i = int(np.argmin(dist))
    if tree.parent[i] < 0:
        return Outcome()
    return Outcome(tree.q[tree.branch(i)[::-1]].copy(), exact=False, difference=float(dist[i]))


def _state_to_array(state: Any, dof: int) -> FloatArray:
    return np.fromiter((state[i] for i in range(dof)), dtype=np.float64, count=dof)


class NumpyPlanner(ob.Planner):  # type: ignore[misc]  # ompl ships no type stubs
    """Base class: OMPL life cycle, state conversion, statistics. Subclasses implement :meth:`_search`.

    Args:
        si: the OMPL ``SpaceInformation`` (a real-vector state space).
        settings: validated settings (default: ``Settings()``).
        checker: the collision checker used by the search; default: a :class:`SpaceInformationChecker`
            built from ``si`` at ``setup()``. Its bounds must match the state space's dimension.
    """

    NAME: ClassVar[str] = "numpy_planner"
    Settings: ClassVar[type[PlannerSettings]] = PlannerSettings

    def __init__(self, si: Any, settings: PlannerSettings | None = None, checker: MotionChecker | None = None) -> None:
        super().__init__(si, self.NAME)
        settings = self.Settings() if settings is None else settings
        if not isinstance(settings, self.Settings):
            raise PlannerSettingsError(
                f"{type(self).__name__} needs {self.Settings.__name__}, got {type(settings).__name__}"
            )
        self.settings = settings
        self._si = si
        self._user_checker = checker
        self.checker: MotionChecker | None = checker
        self._rng = np.random.default_rng(settings.seed)
        self._configured = False
        self._range = 0.0
        self._dof = 0
        self.trees: list[Tree] = []
        self.goal_nodes: list[tuple[int, int]] = []  # (tree index, node index) of goal states for export
        self._stats: SolveStats | None = None
        self._iterations = 0
        self._t0 = 0.0
        self._history: list[tuple[float, float]] = []
        self._first_solution_t: float | None = None
        self.counters = Counters()
        #: The joined path before post-processing (PSBi-RRT's θ-cut), of the last solve; None otherwise.
        self.unsmoothed_path: FloatArray | None = None

    # ----------------------------------------------------------------- OMPL life cycle
    def setup(self) -> None:
        super().setup()
        self._configure()

    def clear(self) -> None:
        """Drop the trees and statistics (the random stream continues; see :meth:`reseed`)."""
        super().clear()
        self.trees = []
        self.goal_nodes = []
        self._stats = None

    def reseed(self, seed: int | None) -> None:
        """Restart the planner's random stream from ``seed``."""
        self._rng = np.random.default_rng(seed)

    def _configure(self) -> None:
        si = self._si
        space = si.getStateSpace()
        if self.checker is None:
            self.checker = SpaceInformationChecker(si)
        dof = int(si.getStateDimension())
        if self.checker.lower.shape != (dof,):
            raise UnsupportedProblemError(
                f"checker has {self.checker.lower.shape[0]} joints but the state space has {dof} dimensions"
            )
        if not hasattr(space, "copyFromReals") or not hasattr(space, "getBounds"):
            raise UnsupportedProblemError(f"numpy planners need a RealVectorStateSpace, got {type(space).__name__}")
        self._space = space
        self._dof = dof
        extent = float(np.linalg.norm(self.checker.upper - self.checker.lower))
        self._range = self.settings.resolve_range(extent, float(self.checker.resolution))
        self._configured = True

    # ----------------------------------------------------------------- statistics
    @property
    def last_stats(self) -> SolveStats | None:
        """Statistics of the last ``solve()``, or None before the first one."""
        return self._stats

    @property
    def iterations(self) -> int:
        return self._stats.iterations if self._stats else 0

    @property
    def n_checks(self) -> int:
        return self._stats.n_checks if self._stats else 0

    @property
    def time_in_checks_s(self) -> float:
        return self._stats.time_in_checks_s if self._stats else 0.0

    @property
    def best_cost(self) -> float | None:
        return self._stats.best_cost if self._stats else None

    @property
    def range(self) -> float:
        """The edge length in use [rad] (resolved at ``setup()``)."""
        return self._range

    def _record_cost(self, cost: float) -> None:
        """Append to the best-cost history if ``cost`` improves it (anytime planners)."""
        now = time.perf_counter() - self._t0
        if self._first_solution_t is None:
            self._first_solution_t = now
        if not self._history or cost < self._history[-1][1]:
            if self._history:
                self.counters.cost_improvements += 1
            self._history.append((now, cost))

    def _budget(self) -> int:
        return self.settings.max_iterations if self.settings.max_iterations is not None else sys.maxsize

    def _cost_target(self, pdef: Any) -> float:
        """Stop an anytime search once the best cost is <= this (from settings or the OMPL objective)."""
        threshold = getattr(self.settings, "cost_threshold", None)
        target = -math.inf if threshold is None else float(threshold)
        if pdef.hasOptimizationObjective():
            opt = pdef.getOptimizationObjective()
            if isinstance(opt, ob.PathLengthOptimizationObjective):
                target = max(target, float(opt.getCostThreshold().value()))
            else:
                _log.warning("%s optimizes path length only; ignoring objective %s", self.NAME, type(opt).__name__)
        return target

    # ----------------------------------------------------------------- solve boundary
    def solve(self, ptc: Any) -> Any:
        """OMPL entry point: read starts/goals, search, add the path to the problem definition."""
        self._t0 = time.perf_counter()
        if not self._configured:
            self.setup()
        checker = self.checker
        assert checker is not None
        pdef = self.getProblemDefinition()
        goal = pdef.getGoal()
        if goal is None or not goal.hasType(ob.GOAL_SAMPLEABLE_REGION):
            raise UnsupportedProblemError(
                f"{self.NAME} needs a goal it can sample states from (GoalState, GoalStates or a "
                f"GoalSampleableRegion), got {type(goal).__name__}"
            )
        pis = self.getPlannerInputStates()
        pis.restart()
        starts = []
        while (state := pis.nextStart()) is not None:
            q = _state_to_array(state, self._dof)
            if checker.is_valid(q):
                starts.append(q)
        self.trees = []
        self.goal_nodes = []
        self._history = []
        self._first_solution_t = None
        self._iterations = 0
        self.counters = Counters()
        self.unsmoothed_path = None
        n0, t_check0 = checker.n_state_checks, checker.time_in_checks_s
        if not starts:
            _log.error("%s: no valid start state", self.NAME)
            return self._finish(ob.PlannerStatus.INVALID_START, n0, t_check0, None)
        # Goals are checked with the planner's own checker too, as starts are (OMPL checks both with the
        # space information's validity checker, which need not be this one): the first valid one is used.
        goals: list[FloatArray] = []
        while not goals and (state := pis.nextGoal(ptc)) is not None:
            q = _state_to_array(state, self._dof)
            if checker.is_valid(q):
                goals.append(q)
        if not goals:
            _log.error("%s: no valid goal state", self.NAME)
            return self._finish(ob.PlannerStatus.INVALID_GOAL, n0, t_check0, None)
        threshold = float(goal.getThreshold()) if hasattr(goal, "getThreshold") else 0.0
        query = Query(np.asarray(starts), goals, threshold, pis, ptc, checker.is_valid)
        same = np.flatnonzero(np.linalg.norm(query.starts - goals[0], axis=1) <= 1e-12)
        if same.size:  # a start is the goal: the zero-length path is valid (the start was checked)
            self._record_cost(0.0)
            outcome = Outcome(np.vstack([query.starts[same[0]], goals[0]]), exact=True, difference=0.0)
        else:
            outcome = self._search(query, pdef)
        if outcome.path is None:
            return self._finish(ob.PlannerStatus.TIMEOUT, n0, t_check0, None)
        path = og.PathGeometric(self._si)
        for row in outcome.path:
            path.append(self._to_state(row))
        pdef.addSolutionPath(path, not outcome.exact, outcome.difference if not outcome.exact else -1.0, self.getName())
        status = ob.PlannerStatus.EXACT_SOLUTION if outcome.exact else ob.PlannerStatus.APPROXIMATE_SOLUTION
        return self._finish(status, n0, t_check0, outcome.path)

    def _finish(self, status: Any, n0: int, t_check0: float, path: FloatArray | None) -> Any:
        checker = self.checker
        assert checker is not None
        best = self._history[-1][1] if self._history else None
        if best is None and path is not None and status == ob.PlannerStatus.EXACT_SOLUTION:
            best = path_length(path)
        unsmoothed = self.unsmoothed_path if self.unsmoothed_path is not None else path
        result = ob.PlannerStatus(status)
        self._stats = SolveStats(
            status=str(result.asString()),
            iterations=self._iterations,
            n_checks=checker.n_state_checks - n0,
            time_in_checks_s=checker.time_in_checks_s - t_check0,
            solve_time_s=time.perf_counter() - self._t0,
            first_solution_time_s=self._first_solution_t,
            best_cost=best,
            best_cost_history=list(self._history),
            tree_sizes=tuple(len(t) for t in self.trees),
            n_waypoints=0 if path is None else len(path),
            unsmoothed_cost=None if unsmoothed is None else path_length(unsmoothed),
            counters=self.counters,
        )
        _log.debug(
            "%s: %s after %d iterations, %d checks, %.3f s",
            self.NAME,
            self._stats.status,
            self._stats.iterations,
            self._stats.n_checks,
            self._stats.solve_time_s,
        )
        return result

    def _search(self, query: Query, pdef: Any) -> Outcome:
        """Run the search; every edge of a returned path must have passed ``check_motion``."""
        raise NotImplementedError

    # ----------------------------------------------------------------- conversions and export
    def _to_state(self, q: FloatArray) -> Any:
        state = self._si.allocState()
        self._space.copyFromReals(state, q.tolist())
        return state

    def planner_data(self) -> Any:
        """The trees as an ``ob.PlannerData`` (vertices tagged with their tree index, edges parent->child;
        start-tree roots are start vertices, goal-tree roots and goal nodes are goal vertices). Replaces
        ``getPlannerData``, which cannot be overridden from Python (see the module docs)."""
        data = ob.PlannerData(self._si)
        keep = []
        goal_set = set(self.goal_nodes)
        for t, tree in enumerate(self.trees):
            offset = data.numVertices()
            for i in range(len(tree)):
                state = self._to_state(tree.q[i])
                keep.append(state)
                vertex = ob.PlannerDataVertex(state, t)
                if tree.parent[i] < 0 and t == 0:
                    data.addStartVertex(vertex)
                elif (tree.parent[i] < 0 and t == 1) or (t, i) in goal_set:
                    data.addGoalVertex(vertex)
                else:
                    data.addVertex(vertex)
            parents, children = tree.edges()
            for p, c in zip(parents.tolist(), children.tolist(), strict=True):
                data.addEdge(offset + p, offset + c)
        data.decoupleFromPlanner()  # deep-copies the states, so ours may be freed
        return data
