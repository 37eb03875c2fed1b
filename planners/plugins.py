"""Planners from outside the package: :func:`register` calls and the ``tamp.planners`` entry-point group.

A plugin planner is a *factory* ``factory(si, settings, checker) -> ompl.base.Planner`` (typically an
``ompl.base.Planner`` subclass, e.g. a :class:`~planners.base.NumpyPlanner`) and a *settings* class, a
:class:`~planners.settings.PlannerSettings` subclass that parses its ``--param`` values. The registry
(:mod:`planners.registry`) builds it exactly as it builds tamp's own planners.

Two ways to add one:

* ``register("myplanner", MyPlanner, MySettings)`` in the running process;
* an entry point in the distribution that ships it (``pyproject.toml``)::

      [project.entry-points."tamp.planners"]
      myplanner = "mypkg.planner:MyPlanner"

  The entry point names the planner and loads either a :class:`PlannerPlugin` or a factory with a
  ``Settings`` attribute. Entry points are read once per process, on the first lookup.

Worker processes (``--workers``, Dask) are spawned: they read the entry points themselves, and the
benchmark hands them :func:`registrations` to :func:`install`. Registered factories and settings classes
travel by reference (module and name), so they must be importable: defined at the top level of a module.
"""

from __future__ import annotations

import logging
import pickle
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from planners.errors import PlannerError
from planners.settings import PlannerSettings

__all__ = [
    "ENTRY_POINT_GROUP",
    "PlannerPlugin",
    "install",
    "plugins",
    "register",
    "registrations",
    "reload_entry_points",
    "unregister",
]

#: The entry-point group the registry loads.
ENTRY_POINT_GROUP = "tamp.planners"

_log = logging.getLogger(__name__)

Factory = Callable[..., Any]


@dataclass(frozen=True)
class PlannerPlugin:
    """A planner added from outside the package.

    Attributes:
        name: the registry name (``--planner NAME``).
        factory: ``factory(si, settings, checker)`` returns the ``ompl.base.Planner``; ``si`` is the OMPL
            ``SpaceInformation``, ``checker`` a :class:`~planners.checker.MotionChecker`.
        settings: the settings class (its fields are the planner's parameters, with ranges and docs).
        description: one line for ``tamp planners`` (default: the first line of the factory's docstring).
        source: where it came from: ``register`` or ``entry point <dist>``.
    """

    name: str
    factory: Factory
    settings: type[PlannerSettings] = PlannerSettings
    description: str = ""
    source: str = "register"


_registered: dict[str, PlannerPlugin] = {}
_from_entry_points: dict[str, PlannerPlugin] | None = None


def _builtin_names() -> set[str]:
    from planners.registry import REGISTRY

    return set(REGISTRY)


def _first_line(obj: Any) -> str:
    doc = (getattr(obj, "__doc__", None) or "").strip()
    return doc.splitlines()[0] if doc else ""


def _check(plugin: PlannerPlugin) -> None:
    if not plugin.name or plugin.name != plugin.name.strip() or any(c in plugin.name for c in " ,:="):
        raise PlannerError(f"planner name {plugin.name!r}: use a non-empty name without spaces, ',', ':' or '='")
    if not callable(plugin.factory):
        raise PlannerError(f"planner {plugin.name!r}: the factory must be callable, got {plugin.factory!r}")
    if not (isinstance(plugin.settings, type) and issubclass(plugin.settings, PlannerSettings)):
        raise PlannerError(f"planner {plugin.name!r}: settings must be a PlannerSettings subclass")


def register(
    name: str,
    factory: Factory,
    settings: type[PlannerSettings] | None = None,
    *,
    description: str | None = None,
    replace: bool = False,
) -> PlannerPlugin:
    """Add a planner to the registry of this process (and of the benchmark's worker processes).

    Args:
        name: the registry name; it must not be a built-in planner's.
        factory: ``factory(si, settings, checker) -> ompl.base.Planner``, importable by reference.
        settings: its :class:`PlannerSettings` subclass (default: ``factory.Settings``, else the base class,
            whose fields are ``range``, ``max_iterations``, ``seed`` and ``connection_threshold``).
        description: one line for ``tamp planners`` (default: the factory's docstring's first line).
        replace: replace a planner registered earlier under ``name``.

    Raises:
        PlannerError: a built-in or already registered name (without ``replace``), a factory that is not
            callable or not importable by reference, or settings that are not a PlannerSettings subclass.
    """
    if settings is None:
        settings = getattr(factory, "Settings", PlannerSettings)
    plugin = PlannerPlugin(name, factory, settings, description or _first_line(factory), "register")
    _check(plugin)
    if name in _builtin_names():
        raise PlannerError(f"planner {name!r} is built in; choose another name")
    if name in _registered and not replace:
        raise PlannerError(f"planner {name!r} is already registered; pass replace=True to replace it")
    try:
        pickle.dumps((plugin.factory, plugin.settings))
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise PlannerError(
            f"planner {name!r}: the factory and settings must be importable (defined at the top level of a "
            f"module) so that worker processes can build them ({exc})"
        ) from None
    _registered[name] = plugin
    return plugin


def unregister(name: str) -> None:
    """Remove a planner added by :func:`register` (entry points stay); unknown names are ignored."""
    _registered.pop(name, None)


def registrations() -> tuple[PlannerPlugin, ...]:
    """The planners added by :func:`register` in this process, for :func:`install` in a worker."""
    return tuple(_registered.values())


def install(items: Iterable[PlannerPlugin]) -> None:
    """Register ``items`` (from :func:`registrations` of the parent process) in this worker process."""
    for plugin in items:
        _registered[plugin.name] = plugin


def _load_entry_point(ep: metadata.EntryPoint) -> PlannerPlugin:
    obj = ep.load()
    dist = getattr(getattr(ep, "dist", None), "name", None) or ep.value
    if isinstance(obj, PlannerPlugin):
        plugin = PlannerPlugin(ep.name, obj.factory, obj.settings, obj.description, f"entry point {dist}")
    else:
        settings = getattr(obj, "Settings", PlannerSettings)
        plugin = PlannerPlugin(ep.name, obj, settings, _first_line(obj), f"entry point {dist}")
    _check(plugin)
    return plugin


def _entry_point_plugins() -> dict[str, PlannerPlugin]:
    global _from_entry_points
    if _from_entry_points is None:
        found: dict[str, PlannerPlugin] = {}
        builtins = _builtin_names()
        for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
            if ep.name in builtins:
                _log.warning("entry point %s = %s: %r is built in; ignored", ENTRY_POINT_GROUP, ep.value, ep.name)
                continue
            try:
                found[ep.name] = _load_entry_point(ep)
            except Exception as exc:  # a broken plugin must not break the built-in planners
                _log.warning("entry point %s = %s: cannot load it (%s); ignored", ENTRY_POINT_GROUP, ep.value, exc)
        _from_entry_points = found
    return _from_entry_points


def reload_entry_points() -> None:
    """Read the entry points again on the next lookup (after installing a distribution at run time)."""
    global _from_entry_points
    _from_entry_points = None


def plugins() -> dict[str, PlannerPlugin]:
    """Every plugin planner by name: entry points, then :func:`register` calls (which take precedence)."""
    return {**_entry_point_plugins(), **_registered}
