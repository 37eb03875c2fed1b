"""The audit: what physics actually did, measured again after execution in a world of its own.

During execution the executor records the simulated state (:class:`StateLog`: every robot joint, every
movable body's pose, the segment and the held object) every ``audit_every_steps`` physics steps (default
1: the physics rate, 240 Hz). :func:`audit_execution` replays those states in a fresh PyBullet client built
from the scenario and measures, at every state, the signed distance (``getClosestPoints``) of

* every robot link against every other body (the held object included),
* the held object against every other body (not during a CLOSE segment, while it still rests on its
  support, as the contact monitor),
* every robot self-collision pair that the robot model checks.

A pair deeper than the tolerance (0.1 mm; 2 mm for the fixed base ``panda_link0`` on its mount, as for the
planners and the re-check) that the world's allowed-collision matrix does not exempt under the segment's
entries plus the grasp of the held object is an *unallowed penetration*. Contacts the plan allowed (fingers
on the held object, the sponge on the table) are listed apart. See docs/safety.md, "The audit".
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.model import Scenario
from tamp_cli.world import pb
from tamp_cli.world.acm import Allowance, PairKey, grasp
from tamp_cli.world.collision import DEFAULT_BASE_TOLERANCE_M, DEFAULT_TOLERANCE_M
from tamp_cli.world.world import World

#: Contact points closer than this are measured [m]; a contact within it and not deeper than the tolerance
#: is touching (allowed pairs are listed from here, unallowed ones only count deeper than the tolerance).
TOUCH_M = 1e-4


class StateLog:
    """The simulated states of one execution, recorded every ``every_steps`` physics steps.

    Args:
        world: the execution world (read only: joint states and base poses).
        every_steps: record every k-th physics step (1: the physics rate).
    """

    def __init__(self, world: World, every_steps: int = 1) -> None:
        if every_steps < 1:
            raise ValueError(f"`every_steps` must be >= 1; got {every_steps}")
        self.every_steps = every_steps
        self._world = world
        self.joints = tuple(range(pybullet.getNumJoints(world.robot, physicsClientId=world.client)))
        self.movable: tuple[str, ...] = tuple(sorted(world.movable))
        self._bodies = tuple(world.body_id(n) for n in self.movable)
        self.times_s: list[float] = []
        self.segments: list[int] = []
        self.held: list[str | None] = []
        self._q: list[NDArray[np.float64]] = []
        self._poses: list[NDArray[np.float64]] = []

    def __len__(self) -> int:
        return len(self.times_s)

    def record(self, step: int, sim_time_s: float, segment_index: int, held: str | None) -> None:
        """Record the state after physics step ``step`` (only every ``every_steps``-th step is kept)."""
        if step % self.every_steps:
            return
        w, c = self._world, self._world.client
        self.times_s.append(sim_time_s)
        self.segments.append(segment_index)
        self.held.append(held)
        states = pybullet.getJointStates(w.robot, self.joints, physicsClientId=c)
        self._q.append(np.array([s[0] for s in states], dtype=float))
        pose: list[float] = []
        for body in self._bodies:
            pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)
            pose.extend(pos)
            pose.extend(quat)
        self._poses.append(np.array(pose, dtype=float).reshape(len(self._bodies), 7))

    def joint_positions(self, k: int) -> NDArray[np.float64]:
        """Every robot joint's position at state ``k`` [rad or m], shape (n_joints,)."""
        return self._q[k]

    def base_poses(self, k: int) -> NDArray[np.float64]:
        """The movable bodies' base (inertial-frame) poses at state ``k``: position, quaternion xyzw, shape
        (len(movable), 7)."""
        return self._poses[k]


@dataclass
class AuditPair:
    """One (segment, robot part or held object, other body) pair that penetrated, over the states seen.

    Attributes:
        segment_index: the segment's position in the executed sequence.
        action / label: its task step and label.
        part: a robot link name, or the held object's name.
        other: the other body (or robot link, for self-collision).
        deepest_m: deepest penetration [m] (positive), at ``at_time_s`` [s] of simulated time.
        first_time_s / last_time_s: the first and last state it penetrated [s].
        n_states: how many recorded states it penetrated in.
    """

    segment_index: int
    action: str
    label: str
    part: str
    other: str
    deepest_m: float
    at_time_s: float
    first_time_s: float
    last_time_s: float
    n_states: int = 1

    def describe(self) -> str:
        return (
            f"{self.part} into {self.other} by {self.deepest_m * 1000:.3f} mm at t={self.at_time_s:.3f} s "
            f"during {self.action}/{self.label} (segment {self.segment_index})"
        )


@dataclass
class AuditResult:
    """What the audit found (report.json's ``audit``).

    Attributes:
        unallowed: pairs deeper than their tolerance that the ACM did not exempt (should be empty).
        shallow: pairs the ACM did not exempt that penetrated, never deeper than the tolerance, during a
            segment (physics keeps a link pressed on a static body within a fraction of a millimetre: such
            a contact shows here, and in the contact monitor's events).
        allowed: contacts the plan allowed, touching or penetrating (listed, not counted).
        deepest_unallowed_m: the deepest penetration of any pair the ACM did not exempt, at any depth [m]
            (0 when nothing unallowed even touched); ``deepest_unallowed`` describes it. The fixed base is
            apart: ``deepest_base_m``, its deepest penetration into anything (its mount) [m].
        n_states: replayed states; ``rate_hz`` their rate; ``wall_time_s`` the audit's time.
    """

    tolerance_m: float
    base_tolerance_m: float
    every_steps: int
    rate_hz: float
    n_states: int = 0
    n_queries: int = 0
    unallowed: list[AuditPair] = field(default_factory=list)
    shallow: list[AuditPair] = field(default_factory=list)
    allowed: list[AuditPair] = field(default_factory=list)
    deepest_unallowed_m: float = 0.0
    deepest_unallowed: str = ""
    deepest_base_m: float = 0.0
    wall_time_s: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.unallowed

    def summary(self) -> str:
        """A few words for the summary line, e.g. ``audit: 0 penetrations > 0.1 mm, 0 shallower, deepest 0.000 mm``."""
        return (
            f"audit: {len(self.unallowed)} penetrations > {self.tolerance_m * 1000:g} mm, "
            f"{len(self.shallow)} shallower, deepest {self.deepest_unallowed_m * 1000:.3f} mm"
        )

    def as_dict(self) -> dict[str, Any]:
        return {
            "tolerance_m": self.tolerance_m,
            "base_tolerance_m": self.base_tolerance_m,
            "every_steps": self.every_steps,
            "rate_hz": self.rate_hz,
            "n_states": self.n_states,
            "n_queries": self.n_queries,
            "unallowed": [p.__dict__ for p in self.unallowed],
            "shallow": [p.__dict__ for p in self.shallow],
            "allowed": [p.__dict__ for p in self.allowed],
            "deepest_unallowed_m": self.deepest_unallowed_m,
            "deepest_unallowed": self.deepest_unallowed,
            "deepest_base_m": self.deepest_base_m,
            "wall_time_s": round(self.wall_time_s, 3),
        }


def audit_execution(
    scenario: Scenario,
    log: StateLog,
    segments: list[Segment],
    *,
    time_step_s: float,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    base_tolerance_m: float = DEFAULT_BASE_TOLERANCE_M,
    prefilter: bool = True,
) -> AuditResult:
    """Replay ``log`` (recorded while executing ``segments``, in order) in a new world and measure it.

    ``prefilter`` skips the pairs whose AABBs are farther apart than :data:`TOUCH_M` (the same result with a
    fifth of the queries; ``tests/safety/test_audit.py`` compares the two).
    """
    t0 = time.perf_counter()
    result = AuditResult(tolerance_m, base_tolerance_m, log.every_steps, 1.0 / (time_step_s * log.every_steps))
    with World.from_scenario(scenario) as world:
        _Replay(world, log, segments, result, prefilter).run()
    result.wall_time_s = time.perf_counter() - t0
    return result


class _Replay:
    """Sets each recorded state in ``world`` and measures it."""

    def __init__(
        self, world: World, log: StateLog, segments: list[Segment], result: AuditResult, prefilter: bool
    ) -> None:
        self.w, self.log, self.segments, self.result = world, log, segments, result
        c = world.client
        self.bodies = {name: world.body_id(name) for name in world.body_names}
        self.movable = tuple(self.bodies[n] for n in log.movable)
        self.self_pairs = tuple((world.link_index[a], world.link_index[b]) for a, b in world.self_pairs)
        self.links = tuple(range(pybullet.getNumJoints(world.robot, physicsClientId=c)))
        self._exempt: dict[tuple[int, str | None], frozenset[PairKey]] = {}
        self._unallowed: dict[tuple[int, str, str], AuditPair] = {}
        self._allowed: dict[tuple[int, str, str], AuditPair] = {}
        self._shallow: dict[tuple[int, str, str], AuditPair] = {}
        self.prefilter = prefilter
        self.geometric = tuple(world.geometric_links)
        self._boxes = {b: _aabb(b, pb.BASE_LINK, c) for b in self.bodies.values()}  # static ones never move
        row = {link: i for i, link in enumerate(self.geometric)}
        self._rows_a = np.array([row[a] for a, _ in self.self_pairs], dtype=int)
        self._rows_b = np.array([row[b] for _, b in self.self_pairs], dtype=int)

    def run(self) -> None:
        w, c, log = self.w, self.w.client, self.log
        for k in range(len(log)):
            pybullet.resetJointStatesMultiDof(
                w.robot, self.links, targetValues=[[v] for v in log.joint_positions(k).tolist()], physicsClientId=c
            )
            for body, pose in zip(self.movable, log.base_poses(k), strict=True):
                pybullet.resetBasePositionAndOrientation(body, pose[:3].tolist(), pose[3:].tolist(), physicsClientId=c)
            self._measure(k)
        self.result.n_states = len(log)
        self.result.unallowed = _ordered(self._unallowed.values())
        self.result.shallow = _ordered(p for key, p in self._shallow.items() if key not in self._unallowed)
        self.result.allowed = _ordered(self._allowed.values())

    def _queries(self, held_body: int | None) -> list[tuple[int, int, int | None, int | None]]:
        """(body A, body B, link A or None: all, link B or None: all) to measure at the current state: the robot
        and the watched held object against every body, and the robot's self pairs. With the prefilter, only
        the pairs whose AABBs (which contain the geometry) come within :data:`TOUCH_M` of each other: farther
        pairs cannot have a point closer than it, so ``getClosestPoints`` would return nothing for them."""
        c, robot = self.w.client, self.w.robot
        bodies = list(self.bodies.values())
        if not self.prefilter:
            out: list[tuple[int, int, int | None, int | None]] = [(robot, b, None, None) for b in bodies]
            out += [(held_body, b, None, None) for b in bodies if held_body is not None and b != held_body]
            return out + [(robot, robot, a, b) for a, b in self.self_pairs]
        for b in self.movable:
            self._boxes[b] = _aabb(b, pb.BASE_LINK, c)
        body_boxes = np.stack([self._boxes[b] for b in bodies])
        link_boxes = np.stack([_aabb(robot, link, c) for link in self.geometric])
        near = _overlaps(link_boxes, body_boxes)
        out = [(robot, bodies[j], self.geometric[i], None) for i, j in zip(*np.nonzero(near), strict=True)]
        if held_body is not None:
            held_near = _overlaps(self._boxes[held_body][None], body_boxes)[0]
            out += [(held_body, bodies[j], None, None) for j in np.nonzero(held_near)[0] if bodies[j] != held_body]
        close = _overlaps(link_boxes, link_boxes)[self._rows_a, self._rows_b]
        out += [(robot, robot, a, b) for (a, b), hit in zip(self.self_pairs, close.tolist(), strict=True) if hit]
        return out

    def exempt(self, index: int, held: str | None) -> frozenset[PairKey]:
        key = (index, held)
        if key not in self._exempt:
            entries: tuple[Allowance, ...] = self.segments[index].allowances if 0 <= index < len(self.segments) else ()
            if held is not None:
                entries = (*entries, grasp(held))
            self._exempt[key] = self.w.acm.exempt_pairs_for(entries, held, model=True)
        return self._exempt[key]

    def _measure(self, k: int) -> None:
        w, c, log = self.w, self.w.client, self.log
        index, held, t = log.segments[k], log.held[k], log.times_s[k]
        exempt = self.exempt(index, held)
        robot = w.robot
        held_body = self.bodies[held] if held is not None else None
        watch_held = held_body is not None and not (
            0 <= index < len(self.segments) and self.segments[index].kind is SegmentKind.CLOSE
        )
        queries = self._queries(held_body if watch_held else None)
        self.result.n_queries += len(queries)
        for body_a, body_b, link_a, link_b in queries:
            kwargs = {}
            if link_a is not None:
                kwargs["linkIndexA"] = link_a
            if link_b is not None:
                kwargs["linkIndexB"] = link_b
            for pt in pybullet.getClosestPoints(body_a, body_b, TOUCH_M, physicsClientId=c, **kwargs):
                d = float(pt[pb.CONTACT_DISTANCE])
                la, lb = int(pt[pb.CONTACT_LINK_A]), int(pt[pb.CONTACT_LINK_B])
                part, other = w.name_of(body_a, la), w.name_of(body_b, lb)
                if (body_a, la, body_b, lb) in exempt:
                    self._note(self._allowed, index, part, other, max(0.0, -d), t)
                    continue
                if d >= 0.0:
                    continue
                r = self.result
                if body_a == robot and la == pb.BASE_LINK:  # the fixed base on its mount: its own tolerance
                    r.deepest_base_m = max(r.deepest_base_m, -d)
                    if -d > r.base_tolerance_m:
                        self._note(self._unallowed, index, part, other, -d, t)
                    continue
                if -d > r.deepest_unallowed_m:
                    r.deepest_unallowed_m = -d
                    r.deepest_unallowed = f"{part} into {other} at t={t:.3f} s during {self._where(index)}"
                self._note(self._unallowed if -d > r.tolerance_m else self._shallow, index, part, other, -d, t)

    def _where(self, index: int) -> str:
        seg = self.segments[index] if 0 <= index < len(self.segments) else None
        return f"{seg.action}/{seg.label}" if seg is not None else "no segment"

    def _note(
        self, into: dict[tuple[int, str, str], AuditPair], index: int, part: str, other: str, depth: float, t: float
    ) -> None:
        pair = into.get((index, part, other))
        if pair is None:
            seg = self.segments[index] if 0 <= index < len(self.segments) else None
            into[(index, part, other)] = AuditPair(
                index, seg.action if seg else "", seg.label if seg else "", part, other, depth, t, t, t
            )
            return
        if depth > pair.deepest_m:
            pair.deepest_m, pair.at_time_s = depth, t
        if pair.last_time_s != t:
            pair.n_states += 1
        pair.last_time_s = t


def _aabb(body: int, link: int, client: int) -> NDArray[np.float64]:
    """PyBullet's AABB of one link (it contains the link's collision geometry), shape (2, 3) [m]."""
    lo, hi = pybullet.getAABB(body, link, physicsClientId=client)
    return np.array((lo, hi), dtype=float)


def _overlaps(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(len(a), len(b)): whether boxes ``a[i]`` and ``b[j]`` (each (2, 3)) come within :data:`TOUCH_M`."""
    lo_a, hi_a = a[:, None, 0, :], a[:, None, 1, :]
    lo_b, hi_b = b[None, :, 0, :], b[None, :, 1, :]
    near: NDArray[np.bool_] = np.all((lo_a <= hi_b + TOUCH_M) & (lo_b <= hi_a + TOUCH_M), axis=2)
    return near


def _ordered(pairs: Iterable[AuditPair]) -> list[AuditPair]:
    """In execution order: by segment, first time seen, then names."""
    return sorted(pairs, key=lambda p: (p.segment_index, p.first_time_s, p.part, p.other))
