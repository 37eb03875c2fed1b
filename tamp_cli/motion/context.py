"""The motion layer's working state: the planning world, its checker, the settings and the query log.

:class:`MotionContext` plans the joint-space pieces (OMPL) and the straight tool lines (IK) that the action
primitives in :mod:`tamp_cli.motion.actions` assemble, and records every motion query for the report.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.cartesian import CartesianResult, follow_line
from tamp_cli.motion.ompl_query import MotionResult, MotionStatus, path_length, plan_motion
from tamp_cli.world.acm import Allowance
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKResult, IKStatus, solve_ik
from tamp_cli.world.recheck.verifier import PathVerifier
from tamp_cli.world.robot import HOME_Q
from tamp_cli.world.world import World

FloatArray = NDArray[np.float64]

#: Arm links whose place depends on the posture, not on the tool pose alone (the hand and fingers do not).
_POSTURE_LINKS = frozenset(f"panda_link{i}" for i in range(1, 7))
_IK_RANK = {IKStatus.OK: 0, IKStatus.IN_COLLISION: 1, IKStatus.JOINT_LIMITS: 2, IKStatus.NO_CONVERGENCE: 3}

#: Resolution of the independent re-check of every path before execution [rad].
RECHECK_RESOLUTION_RAD = 0.005
#: A joint-space path that fails the independent check is planned again with the next seed, at most this many
#: times (docs/safety.md, "Seed retry"): a rejection is usually one edge that clipped an obstacle between the
#: planner's samples, and another seed gives another path; a query whose every attempt is rejected fails.
RECHECK_RETRIES = 2


@dataclass(frozen=True)
class MotionSettings:
    """How motion queries are solved.

    Attributes:
        planner: registry name (see ``tamp planners``).
        time_limit_s: budget per joint-space query [s].
        seed: base seed; query k uses ``seed * 1000 + k``.
        params: planner settings (``--param``).
        ik_seeds: IK seeds per key pose (grasp, release).
        ik_posture_seeds: further IK seeds for a key pose whose solutions so far all put an arm link into a
            static body (a bin wall, the table): the pose is reached, the posture is wrong, and another
            branch of the arm's redundancy often clears it.
        max_candidates: grasp or placement candidates tried per action before it is declared infeasible.
    """

    planner: str = "psbirrt"
    time_limit_s: float = 5.0
    seed: int = 0
    params: Mapping[str, Any] = field(default_factory=dict)
    ik_seeds: int = 8
    ik_posture_seeds: int = 24
    max_candidates: int = 12


class FailureKind(enum.Enum):
    """Why an action has no motion."""

    UNREACHABLE = "unreachable"
    BLOCKED = "blocked"
    START_IN_COLLISION = "start_in_collision"
    TIMEOUT = "timeout"
    FAILED_CHECK = "failed_independent_check"
    NO_CANDIDATE = "no_candidate"


class Stage(enum.Enum):
    """Which part of a primitive failed (with :class:`FailureKind`, the failure's class in benchmarks)."""

    GRASP = "grasp"  # no grasp candidate, or none with a collision-free grasp pose
    APPROACH = "approach"  # moving to a grasp: the free move, the approach or the lift
    RELEASE = "release"  # no release pose above the bin, or no transfer to one
    WIPE = "wipe"  # reaching, lowering onto, stroking or leaving the wipe area
    PUT_BACK = "put_back"  # putting the sponge back where it was
    RECOVER = "recover"  # backing off from a contact before the next motion
    HOME = "home"  # the final return home


@dataclass
class MotionFailure:
    """An action that could not be turned into motion.

    Attributes:
        kind: the category.
        message: one line for the terminal, naming the object, the action and what was tried.
        blockers: movable bodies found in the way (IK or paths collided with them), most frequent first.
        stage: which part of the primitive failed.
    """

    kind: FailureKind
    message: str
    blockers: list[str] = field(default_factory=list)
    stage: Stage = Stage.APPROACH

    @property
    def cause(self) -> str:
        """``stage:kind``, e.g. ``release:unreachable`` (how benchmarks group failures)."""
        return f"{self.stage.value}:{self.kind.value}"


class QueryKind(enum.Enum):
    """What a motion query planned."""

    JOINT = "joint"  # a joint-space path (OMPL)
    CARTESIAN = "cartesian"  # a straight tool line (IK waypoints)


@dataclass(frozen=True)
class QueryRecord:
    """One solved or failed motion query, for the report."""

    action_index: int
    label: str
    kind: QueryKind
    status: str
    planner: str
    planning_time_s: float
    length_rad: float
    collision_checks: int
    message: str = ""
    #: 0 for the first try of a query, k for its k-th new seed after the independent check rejected a path.
    attempt: int = 0
    seed: int | None = None

    def as_dict(self) -> dict[str, Any]:
        return {**self.__dict__, "kind": self.kind.value}


class MotionContext:
    """Plans motion pieces in the planning world and logs each query."""

    def __init__(self, world: World, checker: CollisionChecker, settings: MotionSettings) -> None:
        self.world = world
        self.checker = checker
        self.settings = settings
        self.records: list[QueryRecord] = []
        #: The independent check of every path; remembers the verdicts of the paths that passed.
        self.verifier = PathVerifier(world, RECHECK_RESOLUTION_RAD)
        self._n_queries = 0
        self.rng = np.random.default_rng(settings.seed)

    # ----------------------------------------------------------------------------- allowances
    @contextmanager
    def allowing(self, *entries: Allowance) -> Iterator[tuple[Allowance, ...]]:
        """Within the block the planning world's allowed-collision matrix holds ``entries`` too: the planner's
        checker, IK and the independent re-check all see them. The segments planned inside must carry the
        same entries (:attr:`Segment.allowances`), for the execution monitor."""
        with self.world.acm.allowing(*entries) as pushed:
            yield pushed

    # ------------------------------------------------------------------------------- queries
    def next_seed(self) -> int:
        self._n_queries += 1
        return self.settings.seed * 1000 + self._n_queries

    def ik(self, position: Vec3, quat: Quat, q_hint: FloatArray | None, *, aimed_first: bool = False) -> IKResult:
        """IK for a key pose: from ``q_hint`` (e.g. where the arm is), then from :meth:`aimed` (the home
        posture turned towards the target), then from random seeds. ``aimed_first`` swaps the first two:
        the canonical posture first, for poses that long straight lines start from (wipe strokes)."""
        hints = [q_hint, self.aimed(position)] if q_hint is not None else [self.aimed(position)]
        if aimed_first:
            hints.reverse()
        best: IKResult | None = None
        for k, hint in enumerate(hints):
            last = k == len(hints) - 1
            seeds = max(1, self.settings.ik_seeds - 2 * (len(hints) - 1)) if last else 2
            result = solve_ik(self.world, self.checker, position, quat, seeds=seeds, rng=self.rng, q_hint=hint)
            if result.status is IKStatus.OK:
                return result
            if best is None or _IK_RANK[result.status] < _IK_RANK[best.status]:
                best = result
        assert best is not None
        if self.settings.ik_posture_seeds > 0 and self._posture_collision(best):
            # Only the posture collides: the random seeds of a longer search reach the arm's other branches.
            more = solve_ik(
                self.world, self.checker, position, quat, seeds=self.settings.ik_posture_seeds, rng=self.rng
            )
            if more.status is IKStatus.OK:
                return more
        return best

    def _posture_collision(self, result: IKResult) -> bool:
        """Whether an IK answer failed only because an arm link (not the hand, which the pose places) is in
        a static body: one that is neither movable nor held."""
        if result.status is not IKStatus.IN_COLLISION or result.colliding_pair is None:
            return False
        names = set(result.colliding_pair)
        arm = {n for n in names if n in _POSTURE_LINKS}
        others = names - arm
        return bool(arm) and not any(n in self.world.movable for n in others)

    def aimed(self, target: Vec3) -> FloatArray:
        """The home posture with joint 1 turned so the arm faces ``target`` (within joint 1's range)."""
        base_pos, base_quat = self.world.spec.base_position_m, self.world.spec.base_quat_xyzw
        inv_pos, inv_quat = pybullet.invertTransform(base_pos, base_quat)
        local, _ = pybullet.multiplyTransforms(inv_pos, inv_quat, target, (0.0, 0.0, 0.0, 1.0))
        q = np.array(HOME_Q, dtype=float)
        q[0] = float(np.clip(math.atan2(local[1], local[0]), self.checker.lower[0], self.checker.upper[0]))
        return q

    def line(
        self, action_index: int, label: str, q_start: FloatArray, points: list[Vec3], quat: Quat
    ) -> CartesianResult:
        """Follow a tool polyline from ``q_start`` (see :func:`follow_line`) and re-check it independently.

        Like every query of the context, it leaves the planning world's arm where it was.
        """
        before = self.checker.n_state_checks
        q_before = self.world.joints()
        try:
            result = follow_line(self.world, self.checker, q_start, points, quat, rng=self.rng)
        finally:
            self.world.set_joints(q_before)
        if result.ok and result.path is not None:
            ok, why = self.recheck(result.path)
            if not ok:
                result = CartesianResult(False, None, f"independent check: {why}")
        self.records.append(
            QueryRecord(
                action_index,
                label,
                QueryKind.CARTESIAN,
                "solved" if result.ok else "failed",
                "ik",
                0.0,
                path_length(result.path) if result.path is not None else 0.0,
                self.checker.n_state_checks - before,
                result.reason,
            )
        )
        return result

    def free(self, action_index: int, label: str, q_start: FloatArray, q_goal: FloatArray) -> MotionResult:
        """Plan a joint-space path with the configured planner; the result is re-checked independently.

        A path that the independent check rejects is planned again with the next seed, at most
        :data:`RECHECK_RETRIES` times; every attempt is recorded. The planning world's arm is left where it was.
        """
        q_before = self.world.joints()
        for attempt in range(1 + RECHECK_RETRIES):
            seed = self.next_seed()
            try:
                result = self._plan_once(q_start, q_goal, seed)
            finally:
                self.world.set_joints(q_before)
            self.records.append(
                QueryRecord(
                    action_index,
                    label if attempt == 0 else f"{label} (again)",
                    QueryKind.JOINT,
                    result.status.value,
                    result.planner,
                    result.planning_time_s,
                    result.length_rad,
                    result.collision_checks,
                    result.message,
                    attempt=attempt,
                    seed=seed,
                )
            )
            if result.status is not MotionStatus.FAILED_CHECK:
                break
        return result

    def _plan_once(self, q_start: FloatArray, q_goal: FloatArray, seed: int) -> MotionResult:
        return plan_motion(
            self.checker,
            q_start,
            q_goal,
            planner=self.settings.planner,
            time_limit_s=self.settings.time_limit_s,
            seed=seed,
            params=self.settings.params,
            independent_check=self.recheck,
            describe_collision=self.describe,
        )

    def recheck(self, path: FloatArray) -> tuple[bool, str]:
        """The independent check of a path: the finer sampled re-check (a different code path from the
        planner's checker), then the edge certificate (:mod:`tamp_cli.world.recheck`)."""
        q = self.world.joints()
        try:
            verdict = self.verifier.check(path)
        finally:
            self.world.set_joints(q)
        return verdict.ok, verdict.reason

    def describe(self, q: FloatArray) -> str:
        """``link vs body`` for the first colliding pair at ``q``."""
        pairs = self.checker.colliding_pairs(q)
        if pairs:
            return f"{pairs[0][0]} vs {pairs[0][1]}"
        if np.any(q < self.checker.lower) or np.any(q > self.checker.upper):
            return "outside the joint limits"
        return "in collision"


def motion_failure_from(result: MotionResult, what: str) -> MotionFailure:
    """Turn a failed joint-space query into a :class:`MotionFailure` naming ``what`` was planned."""
    kind = {
        MotionStatus.INVALID_START: FailureKind.START_IN_COLLISION,
        MotionStatus.INVALID_GOAL: FailureKind.UNREACHABLE,
        MotionStatus.FAILED_CHECK: FailureKind.FAILED_CHECK,
    }.get(result.status, FailureKind.TIMEOUT)
    return MotionFailure(kind, f"{what}: {result.message} (planner {result.planner})")
