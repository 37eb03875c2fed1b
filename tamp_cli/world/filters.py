"""Which body/link pairs Bullet computes contacts for: Bullet's filters, kept in step with the ACM.

:meth:`CollisionFilters.refresh` sets collision groups (``setCollisionFilterGroupMask``), so that
obstacles are not tested against each other and the robot's fixed base not against obstacles, and
per-pair filters (``setCollisionFilterPair``) for every pair that the world's allowed-collision matrix
(:mod:`.acm`) exempts, so that those cost nothing. The ACM stays the authority: the checker drops any
contact of an exempt pair that Bullet still reports after a filter change.

In physics mode every pair collides except the robot model's exempt self pairs and the fixed base
versus static obstacles (its mount: neither can move): the ACM's other entries are for checkers, not
physics. Movable objects do meet the base, or a can that falls onto it would sink through it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pybullet

from tamp_cli.world import pb
from tamp_cli.world.acm import PairKey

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


def _links(body: int, client: int) -> range:
    return range(pb.BASE_LINK, pybullet.getNumJoints(body, physicsClientId=client))


class CollisionFilters:
    """The Bullet collision filter state of one :class:`~tamp_cli.world.world.World`.

    Attributes:
        version: incremented on every change, so that checkers can cache derived data.
    """

    def __init__(self, world: World) -> None:
        self._world = world
        self._physics = False
        self._pair_state: dict[PairKey, bool] = {}  # pair filters we have set (False: disabled)
        self._masks: dict[tuple[int, int], tuple[int, int]] = {}
        self.version = 0
        self.refresh()

    def set_physics(self, enabled: bool) -> None:
        """Switch between checking filters (False) and physics filters (True)."""
        self._physics = enabled
        self.refresh()

    @property
    def physics(self) -> bool:
        """True in physics mode."""
        return self._physics

    def refresh(self) -> None:
        """Recompute and apply every filter from the world's current state and ACM."""
        w = self._world
        c, r = w.client, w.robot
        held = w.attached.body if w.attached is not None else None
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
                    # What can move also meets the fixed base (it would fall through it otherwise); the
                    # static bodies the base is mounted on do not.
                    base = GROUP_BASE if w.name_of(body) in w.movable else 0
                    masks[(body, link)] = (GROUP_OBSTACLE, GROUP_ROBOT | GROUP_OBSTACLE | GROUP_HELD | base)
                elif body == held:
                    masks[(body, link)] = (GROUP_HELD, GROUP_ROBOT | GROUP_OBSTACLE | GROUP_BASE)
                else:
                    masks[(body, link)] = (GROUP_OBSTACLE, GROUP_ROBOT | GROUP_HELD)
        for (body, link), (group, mask) in masks.items():
            if self._masks.get((body, link)) != (group, mask):
                pybullet.setCollisionFilterGroupMask(body, link, group, mask, physicsClientId=c)
        self._masks = masks

        acm = w.acm
        exempt = acm.exempt_pairs_for((), None) if self._physics else acm.exempt_pairs()
        disabled = {k for k in exempt if (k[0], k[1]) <= (k[2], k[3])}  # one order is enough for Bullet
        for key in disabled:
            if self._pair_state.get(key) is not False:
                pybullet.setCollisionFilterPair(key[0], key[2], key[1], key[3], 0, physicsClientId=c)
                self._pair_state[key] = False
        for key, enabled in list(self._pair_state.items()):
            if not enabled and key not in disabled:
                pybullet.setCollisionFilterPair(key[0], key[2], key[1], key[3], 1, physicsClientId=c)
                self._pair_state[key] = True
        self.version += 1
