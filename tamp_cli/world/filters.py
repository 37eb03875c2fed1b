"""Which body/link pairs Bullet computes contacts for, and which contacts the checker ignores.

Two layers, kept in step by :meth:`CollisionFilters.refresh`:

* Bullet's own filters, so that pairs that cannot matter cost nothing: collision groups
  (``setCollisionFilterGroupMask``) keep obstacles from being tested against each other and the
  robot's fixed base against obstacles; per-pair filters (``setCollisionFilterPair``) exempt the
  adjacent robot links, the held object versus the gripper links holding it, and allowed contacts
  (gripper links and held object versus an allowed body).
* :attr:`CollisionFilters.skip`, the same exemptions as a set of ``(body_a, link_a, body_b, link_b)``
  keys (both orders), which the fast checker applies to every reported contact. It is the authority:
  a pair that Bullet still reports after a filter change is dropped here.

In physics mode every pair collides except the exempt robot self pairs and the fixed base versus
obstacles (a fixed base cannot be pushed).
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import pybullet

from tamp_cli.errors import UnknownNameError, did_you_mean
from tamp_cli.world import pb

if TYPE_CHECKING:
    from tamp_cli.world.world import World

# PyBullet's default filter mode is OR: a pair collides when (group_a & mask_b) OR (group_b & mask_a)
# is non-zero (Bullet's own default is AND). So a pair is excluded only when *both* tests are zero.
# Setting any group explicitly also drops Bullet's default "static bodies never meet static bodies".
GROUP_ROBOT = 1
GROUP_OBSTACLE = 2
GROUP_HELD = 4
GROUP_BASE = 8
GROUP_ALL = GROUP_ROBOT | GROUP_OBSTACLE | GROUP_HELD | GROUP_BASE

PairKey = tuple[int, int, int, int]


def _links(body: int, client: int) -> range:
    return range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=client))


class CollisionFilters:
    """The collision filter state of one :class:`~tamp_cli.world.world.World`.

    Attributes:
        skip: pair keys whose contacts never count (see the module docstring).
        ignored_bodies: body ids whose contacts never count (:meth:`set_ignored`).
        version: incremented on every change, so that checkers can cache derived data.
    """

    def __init__(self, world: World) -> None:
        self._world = world
        self._physics = False
        self._ignored: frozenset[str] = frozenset()
        self._allowed: dict[str, int] = {}  # object name -> nesting depth of allow_contacts_with
        self._pair_state: dict[PairKey, bool] = {}  # dynamic pair filters we have set
        self._masks: dict[tuple[int, int], tuple[int, int]] = {}
        self.skip: set[PairKey] = set()
        self.ignored_bodies: frozenset[int] = frozenset()
        self.version = 0
        c, r = world.client, world.robot
        checked = {frozenset(p) for p in world.self_pairs}
        self.self_exempt: tuple[tuple[int, int], ...] = tuple(
            (a, b)
            for a, b in itertools.combinations(world.geometric_links, 2)
            if frozenset((world.link_names[a], world.link_names[b])) not in checked
        )
        for a, b in self.self_exempt:
            pybullet.setCollisionFilterPair(r, r, a, b, 0, physicsClientId=c)
        self.refresh()

    # ----------------------------------------------------------------------------------- settings
    def set_ignored(self, names: set[str] | frozenset[str] | tuple[str, ...] | list[str]) -> None:
        """Ignore every contact of these bodies (replaces the previous set; empty to clear)."""
        for n in names:
            self._world.body_id(n)
        self._ignored = frozenset(names)
        self.refresh()

    @property
    def ignored(self) -> frozenset[str]:
        """Names of the ignored bodies."""
        return self._ignored

    def allow(self, object_name: str) -> None:
        """Let the gripper links and the held object touch ``object_name`` (nestable; see :meth:`disallow`)."""
        self._world.body_id(object_name)
        self._allowed[object_name] = self._allowed.get(object_name, 0) + 1
        self.refresh()

    def disallow(self, object_name: str) -> None:
        """Undo one :meth:`allow`."""
        depth = self._allowed.get(object_name, 0)
        if depth == 0:
            raise UnknownNameError(
                f"contacts with {object_name!r} are not allowed; {did_you_mean(object_name, list(self._allowed))}"
            )
        if depth == 1:
            del self._allowed[object_name]
        else:
            self._allowed[object_name] = depth - 1
        self.refresh()

    @property
    def allowed(self) -> frozenset[str]:
        """Bodies that the gripper links and the held object may currently touch."""
        return frozenset(self._allowed)

    def set_physics(self, enabled: bool) -> None:
        """Switch between checking filters (False) and physics filters (True)."""
        self._physics = enabled
        self.refresh()

    # ------------------------------------------------------------------------------------- apply
    def refresh(self) -> None:
        """Recompute and apply every filter from the world's current state."""
        w = self._world
        c, r = w.client, w.robot
        held = w.attached.body if w.attached is not None else None
        ignored = frozenset(w.body_id(n) for n in self._ignored) if not self._physics else frozenset()
        masks: dict[tuple[int, int], tuple[int, int]] = {}
        for link in w.geometric_links:
            if link == pb.BASE_LINK:
                # The fixed base never moves: it is checked against obstacles once per world instead.
                masks[(r, link)] = (GROUP_BASE, GROUP_ROBOT | GROUP_HELD)
            else:
                masks[(r, link)] = (GROUP_ROBOT, GROUP_ALL)
        for body in w.environment_bodies() + ((held,) if held is not None else ()):
            for link in _links(body, c):
                if self._physics:
                    # Objects rest on the table and on each other; a held object sits between the fingers.
                    masks[(body, link)] = (GROUP_OBSTACLE, GROUP_ROBOT | GROUP_OBSTACLE | GROUP_HELD)
                elif body in ignored:
                    masks[(body, link)] = (0, 0)
                elif body == held:
                    masks[(body, link)] = (GROUP_HELD, GROUP_ROBOT | GROUP_OBSTACLE | GROUP_BASE)
                else:
                    masks[(body, link)] = (GROUP_OBSTACLE, GROUP_ROBOT | GROUP_HELD)
        for (body, link), (group, mask) in masks.items():
            if self._masks.get((body, link)) != (group, mask):
                pybullet.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=c)
        self._masks = masks

        disabled: set[PairKey] = set()
        if not self._physics:
            allowed = {w.body_id(n) for n in self._allowed}
            # The gripper links may touch the held object and every allowed body; the held object
            # may touch every allowed body (e.g. the table it is lifted from).
            for body in allowed | ({held} if held is not None else set()):
                for obj_link in _links(body, c):
                    for link in w.gripper_links:
                        disabled.add((r, link, body, obj_link))
            if held is not None:
                for body in allowed - {held}:
                    for held_link in _links(held, c):
                        for obj_link in _links(body, c):
                            disabled.add((held, held_link, body, obj_link))
        for key in disabled:
            if self._pair_state.get(key) is not False:
                pybullet.setCollisionFilterPair(key[0], key[2], key[1], key[3], 0, physicsClientId=c)
                self._pair_state[key] = False
        for key, enabled in list(self._pair_state.items()):
            if not enabled and key not in disabled:
                pybullet.setCollisionFilterPair(key[0], key[2], key[1], key[3], 1, physicsClientId=c)
                self._pair_state[key] = True

        skip: set[PairKey] = set()
        for a, b in self.self_exempt:
            skip.add((r, a, r, b))
        skip |= disabled
        skip |= {(k[2], k[3], k[0], k[1]) for k in skip}
        self.skip = skip
        self.ignored_bodies = ignored
        self.version += 1
