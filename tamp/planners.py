"""The motion planners tamp can run, and how to add your own (see docs/api.md, "Your own planner").

>>> import tamp
>>> "psbirrt" in tamp.planners.available()
True

A planner is a factory ``factory(si, settings, checker) -> ompl.base.Planner`` and a settings class
(:class:`PlannerSettings` subclass, fields declared with :func:`setting`). Subclassing one of tamp's
planners (``from planners import BiRRT``) or :class:`planners.base.NumpyPlanner` gives both. Add it with
:func:`register` in your process, or with an entry point of the group :data:`ENTRY_POINT_GROUP` in your
distribution; either works in ``--workers`` and Dask worker processes.
"""

from __future__ import annotations

from planners.errors import PlannerError, PlannerSettingsError, UnknownPlannerError
from planners.plugins import (
    ENTRY_POINT_GROUP,
    PlannerPlugin,
    register,
    registrations,
    reload_entry_points,
    unregister,
)
from planners.registry import PlannerInfo, list_planners, planner_names
from planners.settings import ParamInfo, PlannerSettings, Range, setting

__all__ = [
    "ENTRY_POINT_GROUP",
    "ParamInfo",
    "PlannerError",
    "PlannerInfo",
    "PlannerPlugin",
    "PlannerSettings",
    "PlannerSettingsError",
    "Range",
    "UnknownPlannerError",
    "available",
    "describe",
    "info",
    "register",
    "registrations",
    "reload_entry_points",
    "setting",
    "unregister",
]


def available() -> list[str]:
    """Every planner name ``planner=`` accepts (tamp's, OMPL's built-ins and plugins), sorted."""
    return planner_names()


def describe() -> list[PlannerInfo]:
    """Every planner with its kind (``tamp``, ``ompl`` or ``plugin``), description and settings."""
    return list_planners()


def info(name: str) -> PlannerInfo:
    """One planner's :class:`PlannerInfo`.

    Raises:
        UnknownPlannerError: no planner has that name (the message lists them).
    """
    for item in list_planners():
        if item.name == name:
            return item
    raise UnknownPlannerError(name, planner_names())
