"""The allowed-collision matrix (ACM): the one place that says which contacts do not count.

An entry (:class:`Allowance`) lets a set of robot links, and possibly the held object, touch one body,
for a scope (one segment, one primitive, or while an object is held) and a reason. The planners' checker
(:meth:`AllowedCollisionMatrix.exempt_pairs`), the independent re-check
(:func:`~tamp_cli.world.recheck.validate.validate_path`) and the execution contact monitor
(:mod:`tamp_cli.execution.contacts`) all read it; nothing else can switch a pair off. Besides the entries
pushed with :meth:`AllowedCollisionMatrix.allowing`, two layers are always in force: the robot model's
exempt self pairs (adjacent links and pairs proven apart: :mod:`tamp_cli.world.robot`) and, while an
object is held, :func:`grasp` (the gripper links may touch it). See ``docs/safety.md``.
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import pybullet

from tamp_cli.errors import UnknownNameError, did_you_mean
from tamp_cli.world import pb, robot
from tamp_cli.world.weak import HoldsWorld

if TYPE_CHECKING:
    from tamp_cli.world.world import World

#: (body_a, link_a, body_b, link_b) of one link pair; a body's base is link -1.
PairKey = tuple[int, int, int, int]

#: The links that hold a grasped object.
GRIPPER_LINKS: frozenset[str] = frozenset(robot.GRIPPER_LINK_NAMES)
#: The floor can never be allowed: an arm or an object on the floor is always a failure.
FLOOR_NAME = "floor"


class Scope(enum.Enum):
    """How long an :class:`Allowance` holds."""

    SEGMENT = "segment"  # one segment of motion (an approach, a lift)
    PRIMITIVE = "primitive"  # several segments of one primitive (lowering, wiping and raising the sponge)
    GRASP = "grasp"  # while the object is held


@dataclass(frozen=True)
class Allowance:
    """One entry of the ACM: ``links`` (robot link names) and the held object ``held`` may touch ``body``.

    Attributes:
        body: the body that may be touched (every link of it).
        links: robot link names that may touch it (may be empty).
        held: the name of a held object that may touch it too, or None. The entry covers that object only
            while it is the one held.
        scope: how long the entry holds.
        where: which segment or primitive, e.g. ``pick(tray1, table1, l_gripper)/lift``.
        reason: why the contact is part of the plan, in a few words.
    """

    body: str
    links: frozenset[str]
    held: str | None
    scope: Scope
    where: str
    reason: str

    def __post_init__(self) -> None:
        if self.body == FLOOR_NAME:
            raise ValueError(f"contacts with the {FLOOR_NAME} cannot be allowed ({self.where}: {self.reason})")
        if not self.links and self.held is None:
            raise ValueError(f"an allowance for {self.body!r} must name robot links or a held object")
        if self.held == self.body:
            raise ValueError(f"{self.body!r} cannot be allowed to touch itself")

    def parts(self) -> list[str]:
        """The robot links (sorted), then the held object."""
        return sorted(self.links) + ([self.held] if self.held is not None else [])

    def describe(self) -> str:
        """One line, e.g. ``sponge may touch table1 during wipe(...)/wipe strokes: it is pressed onto it``."""
        return f"{', '.join(self.parts())} may touch {self.body} ({self.scope.value} {self.where}: {self.reason})"

    def as_dict(self) -> dict[str, Any]:
        """The entry for report.json."""
        return {
            "links": sorted(self.links),
            "held": self.held,
            "body": self.body,
            "scope": self.scope.value,
            "where": self.where,
            "reason": self.reason,
        }


def gripper_touch(body: str, where: str, reason: str, scope: Scope = Scope.SEGMENT) -> Allowance:
    """The hand and the fingers may touch ``body`` (e.g. the object being grasped or released)."""
    return Allowance(body, GRIPPER_LINKS, None, scope, where, reason)


def held_touch(held: str, body: str, where: str, reason: str, scope: Scope = Scope.SEGMENT) -> Allowance:
    """The held object ``held`` may touch ``body`` (e.g. the table it is lifted from)."""
    return Allowance(body, frozenset(), held, scope, where, reason)


def grasp(held: str) -> Allowance:
    """The entry in force while ``held`` is held: the gripper links may touch it."""
    return Allowance(held, GRIPPER_LINKS, None, Scope.GRASP, "while held", "the gripper holds it")


class AllowedCollisionMatrix(HoldsWorld):
    """The ACM of one :class:`~tamp_cli.world.world.World` (``world.acm``).

    Attributes:
        model_pairs: robot link-name pairs with geometry that are never checked (adjacent, always touching
            or proven apart); the complement of ``world.self_pairs``.
        version: incremented whenever :meth:`exempt_pairs` may change (an entry pushed or popped, an object
            attached or detached), so that checkers can cache what they derive from it.
    """

    def __init__(self, world: World, on_change: Callable[[], None] | None = None) -> None:
        self._hold(world)
        self._on_change = on_change
        self._stack: list[Allowance] = []
        #: Every entry ever pushed, in first-use order (for the report: what was allowed while planning).
        self.history: dict[Allowance, None] = {}
        self.version = 0
        self._cache: tuple[int, frozenset[PairKey]] | None = None
        checked = {frozenset(p) for p in world.self_pairs}
        names = world.link_names
        self._model_links: tuple[tuple[int, int], ...] = tuple(
            (a, b)
            for a, b in itertools.combinations(world.geometric_links, 2)
            if frozenset((names[a], names[b])) not in checked
        )
        self.model_pairs: tuple[tuple[str, str], ...] = tuple((names[a], names[b]) for a, b in self._model_links)

    # ------------------------------------------------------------------------------------ entries
    @contextmanager
    def allowing(self, *entries: Allowance) -> Iterator[tuple[Allowance, ...]]:
        """Within the block, ``entries`` are in force too (nestable). Yields them.

        Raises:
            UnknownNameError: an entry names a body or a robot link that the world does not have.
        """
        for entry in entries:
            self._validate(entry)
        self._stack.extend(entries)
        self.history.update(dict.fromkeys(entries))
        self.changed()
        try:
            yield entries
        finally:
            del self._stack[len(self._stack) - len(entries) :]
            self.changed()

    @property
    def entries(self) -> tuple[Allowance, ...]:
        """Every entry in force now: the pushed ones, then :func:`grasp` of the held object, if any."""
        held = self.world.attached
        return tuple(self._stack) + ((grasp(held.name),) if held is not None else ())

    def changed(self) -> None:
        """Note a change of what the ACM exempts (called by the world on attach and detach)."""
        self.version += 1
        if self._on_change is not None:
            self._on_change()

    # ------------------------------------------------------------------------------- for checkers
    def exempt_pairs(self) -> frozenset[PairKey]:
        """Every exempt (body, link, body, link) key now, in both orders: the robot model's pairs and the
        pairs of :attr:`entries`. Cached per :attr:`version`."""
        if self._cache is None or self._cache[0] != self.version:
            held = self.world.attached
            self._cache = (self.version, self.exempt_pairs_for(self.entries, held.name if held else None))
        return self._cache[1]

    def exempt_pairs_for(
        self, entries: Iterable[Allowance], held: str | None, *, model: bool = True
    ) -> frozenset[PairKey]:
        """The exempt keys (both orders) of ``entries`` when ``held`` is the held object (None: nothing
        held), plus the robot model's pairs if ``model``. An entry's ``held`` part applies only to ``held``.
        """
        w = self.world
        r = w.robot
        keys: set[PairKey] = set()
        if model:
            keys |= {(r, a, r, b) for a, b in self._model_links}
        held_body = w.body_id(held) if held is not None else None
        for entry in entries:
            body = w.body_id(entry.body)
            body_links = _links(w, body)
            for name in entry.links:
                link = w.link_index[name]
                keys |= {(r, link, body, other) for other in body_links}
            if held_body is not None and entry.held == held:
                keys |= {(held_body, a, body, b) for a in _links(w, held_body) for b in body_links}
        keys |= {(k[2], k[3], k[0], k[1]) for k in keys}
        return frozenset(keys)

    def robot_links_allowed(self, body: str, entries: Iterable[Allowance] | None = None) -> frozenset[int]:
        """Robot link indices that may touch every link of ``body`` under ``entries`` (default: in force)."""
        w = self.world
        return frozenset(
            w.link_index[n] for e in (self.entries if entries is None else entries) if e.body == body for n in e.links
        )

    def held_allowed(self, body: str, entries: Iterable[Allowance] | None = None) -> bool:
        """True when the held object may touch ``body`` under ``entries`` (default: in force)."""
        held = self.world.attached
        if held is None:
            return False
        return any(e.body == body and e.held == held.name for e in (self.entries if entries is None else entries))

    # ----------------------------------------------------------------------------------- internals
    def _validate(self, entry: Allowance) -> None:
        w = self.world
        w.body_id(entry.body)  # raises UnknownNameError with the valid names
        for name in entry.links:
            if name not in w.link_index:
                raise UnknownNameError(
                    f"unknown robot link {name!r} in an allowance for {entry.body!r}; "
                    f"{did_you_mean(name, list(w.link_index))}"
                )
        if entry.held is not None:
            w.body_id(entry.held)


def _links(world: World, body: int) -> range:
    return range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=world.client))
