"""One joint-space motion query solved in OMPL: SimpleSetup, a registry planner, PathSimplifier, re-check.

The state space is ``RealVectorStateSpace(7)`` with the checker's joint limits. OMPL's own edge checks
(``DiscreteMotionValidator``, used by its built-in planners and by ``PathSimplifier``) run at the same
resolution as our planners' ``check_motion``, so every planner is judged by the same collision checker.
Every returned path is re-checked by an independent validator at a finer resolution before anyone may
execute it.
"""

from __future__ import annotations

import contextlib
import enum
import functools
import logging
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ParamSpec

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
log = logging.getLogger(__name__)
P = ParamSpec("P")


class MotionStatus(enum.Enum):
    """Outcome of a motion query."""

    SOLVED = "solved"
    TIMEOUT = "timeout"
    APPROXIMATE = "approximate"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    FAILED_CHECK = "failed_independent_check"


@dataclass
class MotionResult:
    """A solved or failed motion query.

    Attributes:
        status: the outcome; ``path`` is set exactly when it is SOLVED.
        path: (N, 7) joint waypoints [rad], simplified and independently checked.
        planner: registry name of the planner.
        planning_time_s: time inside the planner's ``solve`` [s].
        simplify_time_s: time inside OMPL's PathSimplifier [s].
        length_rad: L2 length of ``path`` in joint space [rad].
        raw_length_rad: length before simplification [rad].
        collision_checks: state checks spent on this query (planner + simplifier + re-check).
        message: a one-line explanation for failures.
    """

    status: MotionStatus
    planner: str
    path: FloatArray | None = None
    planning_time_s: float = 0.0
    simplify_time_s: float = 0.0
    length_rad: float = 0.0
    raw_length_rad: float = 0.0
    collision_checks: int = 0
    message: str = ""
    details: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if (self.status is MotionStatus.SOLVED) != (self.path is not None):
            raise ValueError("a motion result has a path exactly when it is SOLVED")

    @property
    def ok(self) -> bool:
        return self.status is MotionStatus.SOLVED


def path_length(path: FloatArray) -> float:
    """Sum of the L2 joint-space lengths of the path's edges [rad]."""
    if len(path) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def build_setup(checker: Any) -> Any:
    """An ``og.SimpleSetup`` over the checker's joint box whose validity checker is ``checker.is_valid`` and
    whose motion validator (if the checker has ``check_motion``) is ``checker.check_motion``."""
    from ompl import base as ob
    from ompl import geometric as og

    dof = len(checker.lower)
    space = ob.RealVectorStateSpace(dof)
    bounds = ob.RealVectorBounds(dof)
    for i in range(dof):
        bounds.setLow(i, float(checker.lower[i]))
        bounds.setHigh(i, float(checker.upper[i]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    from planners.checker import Watchdog

    watchdog = Watchdog()

    def is_valid(state: Any) -> bool:
        if watchdog.expired():
            return True  # the run overran its limit and will be discarded (see planners.checker.Watchdog)
        return bool(checker.is_valid(np.fromiter((state[i] for i in range(dof)), dtype=np.float64, count=dof)))

    setup.setStateValidityChecker(is_valid)
    si = setup.getSpaceInformation()
    si.setStateValidityCheckingResolution(checker.resolution / space.getMaximumExtent())
    if hasattr(checker, "check_motion"):
        # OMPL's planners and PathSimplifier check each edge with one check_motion call (the same states,
        # in bisection order) instead of one Python isValid call per state.
        from planners.checker import motion_validator

        validator = motion_validator(si, checker)
        validator.watchdog = watchdog
        si.setMotionValidator(validator)
        setup._tamp_validator = validator  # the Python object must outlive the C++ reference
    setup._tamp_watchdog = watchdog
    return setup


def watchdog_of(setup: Any) -> Any:
    """The :class:`planners.checker.Watchdog` of a setup made by :func:`build_setup`."""
    return setup._tamp_watchdog


def check_planner_params(planner: str, params: Mapping[str, Any] | None) -> None:
    """Raise now if ``planner`` rejects ``params`` (unknown name or value out of range).

    The planner is built once on a throwaway 7-D space, exactly as a motion query would build it.
    """

    from planners import FunctionChecker, make_planner
    from tamp_cli.world.robot import arm_bounds

    lower, upper = arm_bounds()
    checker = FunctionChecker(lambda q: True, np.asarray(lower), np.asarray(upper))
    setup = build_setup(checker)
    make_planner(planner, setup.getSpaceInformation(), params, checker=checker, seed=0)


def _logs_result(solve: Callable[P, MotionResult]) -> Callable[P, MotionResult]:
    """Log each query's outcome at INFO (``tamp -v`` shows it)."""

    @functools.wraps(solve)
    def logged(*args: P.args, **kwargs: P.kwargs) -> MotionResult:
        result = solve(*args, **kwargs)
        log.info(
            "motion query with %s: %s in %.2f s, %.2f rad, %d collision checks%s",
            result.planner, result.status.value, result.planning_time_s, result.length_rad,
            result.collision_checks, f" ({result.message})" if result.message else "",
        )  # fmt: skip
        return result

    return logged


@_logs_result
def plan_motion(
    checker: Any,
    start: FloatArray,
    goal: FloatArray,
    *,
    planner: str,
    time_limit_s: float,
    seed: int,
    params: Mapping[str, Any] | None = None,
    simplify: bool = True,
    independent_check: Callable[[FloatArray], tuple[bool, str]] | None = None,
    describe_collision: Callable[[FloatArray], str] | None = None,
) -> MotionResult:
    """Plan from ``start`` to ``goal`` (both (7,) [rad]) with the registry planner ``planner``.

    Args:
        checker: a :class:`planners.checker.MotionChecker` (the PyBullet one in a run).
        time_limit_s: wall-time budget of the planner [s] (iteration budgets come from ``params``).
        seed: seeds OMPL's RNG and our planners' generators, so a query is reproducible.
        independent_check: ``path -> (ok, reason)``; a path that fails it is a FAILED_CHECK.
        describe_collision: ``q -> "link vs body"`` for start/goal error messages.
    """

    from tamp_cli.motion.ompl_log import apply_ompl_log_level

    apply_ompl_log_level()
    # Inside the query the planning clearance holds (tamp_cli/world/clearance.py): start and goal set it.
    motion = checker.motion(start, goal) if hasattr(checker, "motion") else contextlib.nullcontext()
    with motion:
        return _plan(checker, start, goal, planner, time_limit_s, seed, params, simplify, independent_check,
                     describe_collision)  # fmt: skip


def _plan(
    checker: Any,
    start: FloatArray,
    goal: FloatArray,
    planner: str,
    time_limit_s: float,
    seed: int,
    params: Mapping[str, Any] | None,
    simplify: bool,
    independent_check: Callable[[FloatArray], tuple[bool, str]] | None,
    describe_collision: Callable[[FloatArray], str] | None,
) -> MotionResult:
    from planners import make_planner
    from planners.registry import set_ompl_seed

    checks_before = int(checker.n_state_checks)
    name = planner
    for label, q, status in (("start", start, MotionStatus.INVALID_START), ("goal", goal, MotionStatus.INVALID_GOAL)):
        if not checker.is_valid(q):
            why = describe_collision(q) if describe_collision else "in collision or out of joint limits"
            return MotionResult(status, name, message=f"{label} configuration is invalid: {why}")

    # OMPL's PathSimplifier draws from OMPL's process-wide generator; seed it for every planner (the
    # registry does so for OMPL's built-ins), or the simplified path would depend on the clock.
    set_ompl_seed(seed)
    setup = build_setup(checker)
    si = setup.getSpaceInformation()
    space = setup.getStateSpace()
    start_state, goal_state = space.allocState(), space.allocState()
    for i in range(len(start)):
        start_state[i] = float(start[i])
        goal_state[i] = float(goal[i])
    setup.setStartAndGoalStates(start_state, goal_state)
    setup.setPlanner(make_planner(name, si, params, checker=checker, seed=seed))

    watchdog = watchdog_of(setup)
    t0 = time.perf_counter()
    watchdog.arm(time_limit_s)
    try:
        solved = setup.solve(float(time_limit_s))
    finally:
        watchdog.disarm()
    planning_time = time.perf_counter() - t0
    if watchdog.fired:
        return MotionResult(
            MotionStatus.TIMEOUT,
            name,
            planning_time_s=planning_time,
            collision_checks=int(checker.n_state_checks) - checks_before,
            message=f"{name} overran its {time_limit_s:g} s limit; stopped by the watchdog at {planning_time:.2f} s",
        )
    exact = bool(solved) and setup.haveExactSolutionPath()
    if not exact:
        status = MotionStatus.APPROXIMATE if bool(solved) else MotionStatus.TIMEOUT
        return MotionResult(
            status,
            name,
            planning_time_s=planning_time,
            collision_checks=int(checker.n_state_checks) - checks_before,
            message=f"no exact path within {time_limit_s:g} s" + (" (approximate only)" if bool(solved) else ""),
        )
    raw = _path_array(setup.getSolutionPath(), len(start))
    simplify_time = 0.0
    if simplify:
        t1 = time.perf_counter()
        simplify_path(si, setup.getSolutionPath())
        simplify_time = time.perf_counter() - t1
    path = _path_array(setup.getSolutionPath(), len(start))
    # Keep the exact query endpoints (simplification never moves them, but guard the float round trip).
    path[0], path[-1] = start, goal
    if independent_check is not None:
        ok, reason = independent_check(path)
        if not ok:
            return MotionResult(
                MotionStatus.FAILED_CHECK,
                name,
                planning_time_s=planning_time,
                simplify_time_s=simplify_time,
                collision_checks=int(checker.n_state_checks) - checks_before,
                message=f"path failed the independent check: {reason}",
            )
    return MotionResult(
        MotionStatus.SOLVED,
        name,
        path=path,
        planning_time_s=planning_time,
        simplify_time_s=simplify_time,
        length_rad=path_length(path),
        raw_length_rad=path_length(raw),
        collision_checks=int(checker.n_state_checks) - checks_before,
    )


def simplify_path(si: Any, path: Any) -> None:
    """Shorten ``path`` in place with OMPL's ``PathSimplifier``: remove vertices, shortcut, remove again.

    A fixed sequence of steps rather than ``SimpleSetup.simplifySolution(seconds)``, whose result depends on
    how much the machine could do in those seconds; this one depends only on the seed.
    """
    from ompl import geometric as og

    simplifier = og.PathSimplifier(si)
    simplifier.reduceVertices(path)
    simplifier.partialShortcutPath(path)
    simplifier.reduceVertices(path)


def _path_array(path: Any, dof: int) -> FloatArray:
    n = path.getStateCount()
    out = np.empty((n, dof))
    for k in range(n):
        state = path.getState(k)
        for i in range(dof):
            out[k, i] = state[i]
    return out
