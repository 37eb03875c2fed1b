"""Unplanned-contact monitoring during physics execution, by the same allowed-collision matrix as planning.

Rules (checked every ``contact_every_steps`` physics steps, default every step):

* Only contacts of the robot's links and of the held object are considered. Objects resting on the
  table, on a bin or on each other are not robot contacts and never count.
* A contact point counts when Bullet's reported distance is below ``touch_distance_m`` (0.1 mm):
  touching or penetrating. Its penetration depth is ``max(0, -distance)``.
* Robot–robot contacts (self-collision) are not environment contacts and are ignored here (the audit,
  :mod:`.audit`, measures them).
* A contact is allowed exactly when the world's ACM (:mod:`tamp_cli.world.acm`) exempts its pair under
  the segment's entries (:attr:`Segment.allowances`, the same entries its path was planned and
  re-checked with) plus the grasp of the held object. The floor can never be allowed.
* During a CLOSE segment the object being grasped still rests on its support: its own contacts are
  not monitored until the next segment (a lift must allow the held object on its support).

Contacts are aggregated into :class:`ContactEvent` records, one per (segment, robot part, other
body), holding the deepest penetration, the largest normal force, the first and last sim time.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import pybullet

from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.world import pb
from tamp_cli.world.acm import PairKey, grasp
from tamp_cli.world.world import World

_NORMAL_FORCE = 9


@dataclass
class ContactEvent:
    """One unplanned contact between a robot part and another body during one segment.

    Attributes:
        segment_index: position of the segment in the executed sequence.
        action_index / action / label / kind: the segment's task step, its label and kind.
        robot_part: robot link name (``panda_link5``) or the held object's name.
        other: the other body's name (``table1``, ``floor``, ``bin1``, an object).
        max_penetration_m: deepest penetration seen [m] (0 when only touching).
        max_normal_force_n: largest normal force of one contact point [N].
        first_time_s / last_time_s: simulated time of the first and last step it was seen [s].
        n_checks: number of contact checks in which it was seen.
    """

    segment_index: int
    action_index: int
    action: str
    label: str
    kind: SegmentKind
    robot_part: str
    other: str
    max_penetration_m: float
    max_normal_force_n: float
    first_time_s: float
    last_time_s: float
    n_checks: int = 1

    def describe(self) -> str:
        """One line, e.g. ``panda_leftfinger touched table1 during pick(box)/approach at t=3.21 s ...``."""
        return (
            f"{self.robot_part} touched {self.other} during {self.action}/{self.label} "
            f"at t={self.first_time_s:.2f}-{self.last_time_s:.2f} s "
            f"(penetration {self.max_penetration_m * 1000:.1f} mm, force {self.max_normal_force_n:.1f} N)"
        )


class ContactMonitor:
    """Collects :class:`ContactEvent` records for the robot and the held object of one world.

    Call :meth:`begin_segment` before a segment's first step, :meth:`set_held` whenever the held object
    changes, and :meth:`check` after physics steps.
    """

    def __init__(self, world: World, *, touch_distance_m: float = 1e-4) -> None:
        self.world = world
        self.touch_distance_m = touch_distance_m
        self.events: list[ContactEvent] = []
        self._open: dict[tuple[str, str], ContactEvent] = {}
        self._segment: Segment | None = None
        self._segment_index = -1
        self._held: int | None = None
        self._held_name: str | None = None
        self._watch_held = True
        self._exempt: frozenset[PairKey] = frozenset()

    def begin_segment(self, index: int, segment: Segment) -> None:
        """Start applying ``segment``'s rules; ``index`` is its position in the executed sequence."""
        self._segment = segment
        self._segment_index = index
        self._open = {}
        self._watch_held = segment.kind is not SegmentKind.CLOSE
        self._update_exempt()

    def set_held(self, name: str | None) -> None:
        """The object now held by the gripper (None when nothing is held)."""
        self._held = self.world.body_id(name) if name is not None else None
        self._held_name = name
        self._update_exempt()

    def _update_exempt(self) -> None:
        entries = self._segment.allowances if self._segment is not None else ()
        if self._held_name is not None:
            entries = (*entries, grasp(self._held_name))
        self._exempt = self.world.acm.exempt_pairs_for(entries, self._held_name, model=False)

    def check(self, sim_time_s: float) -> int:
        """Record the unplanned contacts present now; returns how many (part, body) pairs there are."""
        seg = self._segment
        if seg is None:
            return 0
        w, c = self.world, self.world.client
        robot = w.robot
        found: dict[tuple[str, str], tuple[float, float]] = {}
        exempt = self._exempt
        for pt in pybullet.getContactPoints(bodyA=robot, physicsClientId=c):
            other = pt[pb.CONTACT_BODY_B]
            if other == robot or pt[pb.CONTACT_DISTANCE] >= self.touch_distance_m:
                continue
            link = pt[pb.CONTACT_LINK_A]
            if (robot, link, other, pt[pb.CONTACT_LINK_B]) in exempt:
                continue
            self._merge(found, (w.name_of(robot, link), w.name_of(other)), pt)
        if self._held is not None and self._watch_held:
            held = self._held
            held_name = w.name_of(held)
            for pt in pybullet.getContactPoints(bodyA=held, physicsClientId=c):
                other = pt[pb.CONTACT_BODY_B]
                if other == robot or pt[pb.CONTACT_DISTANCE] >= self.touch_distance_m:
                    continue
                if (held, pt[pb.CONTACT_LINK_A], other, pt[pb.CONTACT_LINK_B]) in exempt:
                    continue
                self._merge(found, (held_name, w.name_of(other)), pt)
        for key, (depth, force) in found.items():
            event = self._open.get(key)
            if event is None:
                event = ContactEvent(
                    segment_index=self._segment_index,
                    action_index=seg.action_index,
                    action=seg.action,
                    label=seg.label,
                    kind=seg.kind,
                    robot_part=key[0],
                    other=key[1],
                    max_penetration_m=depth,
                    max_normal_force_n=force,
                    first_time_s=sim_time_s,
                    last_time_s=sim_time_s,
                )
                self._open[key] = event
                self.events.append(event)
            else:
                event.max_penetration_m = max(event.max_penetration_m, depth)
                event.max_normal_force_n = max(event.max_normal_force_n, force)
                event.last_time_s = sim_time_s
                event.n_checks += 1
        return len(found)

    @staticmethod
    def _merge(found: dict[tuple[str, str], tuple[float, float]], key: tuple[str, str], pt: tuple[object, ...]) -> None:
        depth = max(0.0, -float(pt[pb.CONTACT_DISTANCE]))  # type: ignore[arg-type]
        force = float(pt[_NORMAL_FORCE])  # type: ignore[arg-type]
        old = found.get(key)
        found[key] = (depth, force) if old is None else (max(old[0], depth), max(old[1], force))

    def events_of_segment(self, index: int) -> list[ContactEvent]:
        """The events recorded during the segment at position ``index``."""
        return [e for e in self.events if e.segment_index == index]

    def counts_per_action(self) -> dict[str, int]:
        """Number of unplanned-contact events per task step (``action``), in first-seen order."""
        return dict(Counter(e.action for e in self.events))
