"""tamp's motion planners: Bi-RRT, RRT*, Bi-RRT* and PSBi-RRT as ``ompl.base.Planner`` subclasses that
search in numpy, plus a registry that also builds OMPL's built-in planners.

Quick start::

    from planners import FunctionChecker, make_planner
    planner = make_planner("psbirrt", si, {"range": "0.5"}, checker=my_checker, seed=1)
    ss.setPlanner(planner)

``import planners`` loads only the registry, settings, errors and checker (numpy); planner classes and OMPL
are imported on first use. See docs/planners.md.
"""

from __future__ import annotations

import importlib
import logging as _logging
from typing import TYPE_CHECKING, Any

from planners.checker import FunctionChecker, MotionChecker, SpaceInformationChecker
from planners.errors import PlannerError, PlannerSettingsError, UnknownPlannerError, UnsupportedProblemError
from planners.registry import REGISTRY, PlannerInfo, list_planners, make_planner, planner_class, planner_names
from planners.settings import ParamInfo, PlannerSettings, Range

# Libraries log, the CLI decides what is shown: without this, warnings would reach stderr unasked.
_logging.getLogger(__name__).addHandler(_logging.NullHandler())

if TYPE_CHECKING:
    from planners.base import NumpyPlanner, SolveStats
    from planners.birrt import BiRRT, BiRRTSettings, GrowState
    from planners.birrtstar import BiRRTstar, BiRRTstarSettings
    from planners.ompl_bench import BenchmarkRecorder
    from planners.psbirrt import PSBiRRT, PSBiRRTSettings
    from planners.rrtstar import RRTstar, RRTstarSettings

__all__ = [
    "REGISTRY",
    "BenchmarkRecorder",
    "BiRRT",
    "BiRRTSettings",
    "BiRRTstar",
    "BiRRTstarSettings",
    "FunctionChecker",
    "GrowState",
    "MotionChecker",
    "NumpyPlanner",
    "PSBiRRT",
    "PSBiRRTSettings",
    "ParamInfo",
    "PlannerError",
    "PlannerInfo",
    "PlannerSettings",
    "PlannerSettingsError",
    "RRTstar",
    "RRTstarSettings",
    "Range",
    "SolveStats",
    "SpaceInformationChecker",
    "UnknownPlannerError",
    "UnsupportedProblemError",
    "list_planners",
    "make_planner",
    "planner_class",
    "planner_names",
]

_LAZY = {
    "NumpyPlanner": "planners.base",
    "SolveStats": "planners.base",
    "BiRRT": "planners.birrt",
    "BiRRTSettings": "planners.birrt",
    "GrowState": "planners.birrt",
    "BiRRTstar": "planners.birrtstar",
    "BiRRTstarSettings": "planners.birrtstar",
    "BenchmarkRecorder": "planners.ompl_bench",
    "PSBiRRT": "planners.psbirrt",
    "PSBiRRTSettings": "planners.psbirrt",
    "RRTstar": "planners.rrtstar",
    "RRTstarSettings": "planners.rrtstar",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'planners' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
