"""The values OMPL's built-in planners use when a setting is not given, read from the planners themselves.

Each built-in is constructed on a 7-D joint box, given an empty problem definition and ``setup()`` (where
OMPL fills the settings it derives from the space, such as ``range`` = 0.2 x the space's extent), and each
declared setting is read back through its getter (``setRange`` -> ``getRange``). Every OMPL object is
released before returning.
"""

from __future__ import annotations

import gc
from collections.abc import Sequence

from planners.registry import _OMPL
from planners.settings import ParamValue

__all__ = ["ompl_defaults"]


def ompl_defaults(lower: Sequence[float], upper: Sequence[float]) -> dict[str, dict[str, ParamValue]]:
    """``{registry name: {setting: default}}`` of every OMPL built-in, on the joint box ``[lower, upper]`` [rad].

    A setting whose getter is missing or fails is left out.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_ERROR)  # setup() reports what it derives at Info and Debug
    space = ob.RealVectorStateSpace(len(lower))
    bounds = ob.RealVectorBounds(len(lower))
    for i, (lo, hi) in enumerate(zip(lower, upper, strict=True)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda _state: True)
    si.setup()
    out: dict[str, dict[str, ParamValue]] = {}
    for name, (cls_name, _, params) in _OMPL.items():
        planner = getattr(og, cls_name)(si)
        pdef = ob.ProblemDefinition(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        values: dict[str, ParamValue] = {}
        for p in params:
            getter = getattr(planner, "get" + p.setter.removeprefix("set"), None)
            if getter is None:
                continue
            try:
                value = getter()
            except Exception:
                continue
            values[p.name] = p.kind(value)
        out[name] = values
        del planner, pdef
    del si, space, bounds
    gc.collect()
    return out
