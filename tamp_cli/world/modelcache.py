"""The bound models of each world, kept by what they are built from.

:func:`model_for` rebuilds a world's :class:`~tamp_cli.world.boundmodel.BoundModel` when any of its inputs
changes (``World.env_version``, the exempt pairs, the finger opening, the attachment), and keeps the last
few per world, since planning returns to the same allowances again and again.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

from tamp_cli.world.boundmodel import COVER_CELL_M, BoundModel, build_model
from tamp_cli.world.world import World

#: Models kept per world, by what they were built from (:func:`content_key`): planning pushes and pops
#: the same few allowed-collision entries around every approach and lift, so the same models recur.
MODEL_CACHE_SIZE = 8


@dataclass
class _Models:
    """One world's models: the current one by :func:`model_key` (the cheap check), the recent ones by
    :func:`content_key`, least recently used first."""

    current: tuple[tuple[object, ...], BoundModel] | None = None
    recent: dict[tuple[object, ...], BoundModel] = field(default_factory=dict)


_MODELS: weakref.WeakKeyDictionary[World, _Models] = weakref.WeakKeyDictionary()


def model_key(world: World) -> tuple[object, ...]:
    """When a model may have to change: obstacle poses and attachments, the ACM, the finger opening."""
    return (world.env_version, world.acm.version, world.finger_opening_m, world.attached)


def content_key(world: World) -> tuple[object, ...]:
    """What a model is built from: the obstacles as they are (``env_version`` changes whenever one moves,
    is added or removed, or an object is attached or detached), the exempt pairs themselves (not the
    ACM's version counter), the finger opening and the attachment."""
    return (world.env_version, world.acm.exempt_pairs(), world.finger_opening_m, world.attached)


def model_for(world: World, cell_m: float = COVER_CELL_M) -> BoundModel:
    """The world's current :class:`BoundModel`: the last one while :func:`model_key` is unchanged, else a
    recent one built from the same :func:`content_key`, else a new one."""
    models = _MODELS.get(world)
    if models is None:
        models = _MODELS[world] = _Models()
    key = (*model_key(world), cell_m)
    if models.current is not None and models.current[0] == key:
        return models.current[1]
    content = (*content_key(world), cell_m)
    model = models.recent.pop(content, None)
    if model is None:
        model = build_model(world, cell_m)
    models.recent[content] = model  # most recent last
    while len(models.recent) > MODEL_CACHE_SIZE:
        del models.recent[next(iter(models.recent))]
    models.current = (key, model)
    return model
