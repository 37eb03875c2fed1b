"""A weak reference to a world, for caches keyed by the world that must let it be garbage-collected."""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tamp_cli.world.world import World


class HoldsWorld:
    """Mixin: ``self.world`` through a weak reference set by :meth:`_hold`."""

    _world_ref: weakref.ref[World]

    def _hold(self, world: World) -> None:
        self._world_ref = weakref.ref(world)

    @property
    def world(self) -> World:
        """The world (held by a weak reference, so that caches keyed by the world can let it go)."""
        world = self._world_ref()
        if world is None:
            raise RuntimeError("the world of this object has been garbage-collected")
        return world
