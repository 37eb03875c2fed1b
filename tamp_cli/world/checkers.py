"""The collision checkers ``tamp plan`` and ``tamp bench`` can plan with, by name (``--checker``).

* ``bound``: :class:`~tamp_cli.world.boundcheck.BoundChecker`, PyBullet asked only where proven bounds
  do not clear a state;
* ``pybullet``: :class:`~tamp_cli.world.collision.CollisionChecker`, PyBullet's contact pass at every
  state.

Both give PyBullet's verdicts (see docs/planners.md, "The collision checker").
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from tamp_cli.errors import InputError, did_you_mean

if TYPE_CHECKING:  # PyBullet is imported only when a checker is made
    from tamp_cli.world.collision import CollisionChecker
    from tamp_cli.world.world import World

#: Names accepted by ``--checker``.
CHECKER_NAMES: tuple[str, ...] = ("bound", "pybullet")
#: The checker used when none is named.
DEFAULT_CHECKER = "bound"


def check_checker_name(name: str) -> str:
    """``name`` if it names a checker; raises :class:`InputError` listing the valid names otherwise."""
    if name not in CHECKER_NAMES:
        raise InputError(f"unknown checker {name!r}; {did_you_mean(name, list(CHECKER_NAMES))}")
    return name


def make_checker(world: World, name: str = DEFAULT_CHECKER, **kwargs: Any) -> CollisionChecker:
    """The checker ``name`` for ``world`` (keyword arguments as for :class:`CollisionChecker`)."""
    check_checker_name(name)
    if name == "bound":
        from tamp_cli.world.boundcheck import BoundChecker

        return BoundChecker(world, **kwargs)
    from tamp_cli.world.collision import CollisionChecker

    return CollisionChecker(world, **kwargs)
