"""Name registry of every planner the tool can run: tamp's own numpy planners and OMPL's built-ins.

Planner modules (and OMPL) are imported only when a planner is described or built, so ``import planners``
stays fast.

OMPL parameters: the ompl 2.0.1 wheel cannot return ``Planner.params()`` to Python (``ParamSet`` is not
bound), so each built-in's parameters are applied through its typed setters, listed in ``_OMPL`` below
with the ranges of OMPL's ``declareParam`` hints.
"""

from __future__ import annotations

import importlib
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

from planners.errors import PlannerSettingsError, UnknownPlannerError
from planners.plugins import plugins
from planners.settings import ParamInfo, ParamValue, PlannerSettings, Range, parse_bool

if TYPE_CHECKING:
    from planners.base import NumpyPlanner

__all__ = [
    "REGISTRY",
    "PlannerInfo",
    "list_planners",
    "make_planner",
    "planner_class",
    "planner_names",
    "planner_settings",
    "set_ompl_seed",
]

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PlannerInfo:
    """A registered planner: ``kind`` is ``"tamp"`` (numpy planners), ``"ompl"`` (C++ built-ins) or
    ``"plugin"`` (added by :func:`planners.plugins.register` or an entry point)."""

    name: str
    kind: str
    description: str
    params: tuple[ParamInfo, ...]


@dataclass(frozen=True)
class _Param:
    name: str
    setter: str
    kind: type
    low: float | None
    high: float | None
    doc: str
    default: ParamValue = None


def _p(
    name: str, setter: str, kind: type, low: float | None = None, high: float | None = None, doc: str = ""
) -> _Param:
    return _Param(name, setter, kind, low, high, doc)


_RANGE = _p("range", "setRange", float, 0.0, 10000.0, "maximum motion length [rad]; 0 = 0.2 x extent")
_GOAL_BIAS = _p("goal_bias", "setGoalBias", float, 0.0, 1.0, "probability of sampling the goal")
_INTERMEDIATE = _p("intermediate_states", "setIntermediateStates", bool, doc="keep intermediate states")
_RRTSTAR = (
    _RANGE,
    _GOAL_BIAS,
    _p("rewire_factor", "setRewireFactor", float, 1.0, 2.0, "rewiring radius/k multiplier"),
    _p("use_k_nearest", "setKNearest", bool, doc="k-nearest instead of radius neighbourhood"),
    _p("delay_collision_checking", "setDelayCC", bool, doc="check parents lazily in cost order"),
    _p("tree_pruning", "setTreePruning", bool, doc="prune states that cannot improve the solution"),
    _p("prune_threshold", "setPruneThreshold", float, 0.0, 1.0, "fractional cost change to prune"),
    _p("pruned_measure", "setPrunedMeasure", bool, doc="use the pruned measure for the radius"),
    _p("informed_sampling", "setInformedSampling", bool, doc="direct informed sampling"),
    _p("sample_rejection", "setSampleRejection", bool, doc="reject samples that cannot improve"),
    _p("new_state_rejection", "setNewStateRejection", bool, doc="reject new states that cannot improve"),
    _p("use_admissible_heuristic", "setAdmissibleCostToCome", bool, doc="admissible cost-to-come"),
    _p("focus_search", "setFocusSearch", bool, doc="focus the search (informed + pruning)"),
    _p("number_sampling_attempts", "setNumSamplingAttempts", int, 10, 100000, "informed sampling attempts"),
    _p("ordered_sampling", "setOrderedSampling", bool, doc="order samples by heuristic cost"),
    _p("ordering_batch_size", "setBatchSize", int, 1, 1000000, "batch size of ordered sampling"),
)
_KPIECE_BORDER = _p("border_fraction", "setBorderFraction", float, 0.0, 1.0, "share of border expansions")
_KPIECE_FAIL = _p(
    "failed_expansion_score_factor",
    "setFailedExpansionCellScoreFactor",
    float,
    0.0,
    1.0,
    "cell score factor after a failed expansion",
)
_KPIECE_VALID = _p(
    "min_valid_path_fraction",
    "setMinValidPathFraction",
    float,
    0.0,
    1.0,
    "minimum valid fraction of a motion to keep it",
)
_FMT = (
    _p("num_samples", "setNumSamples", int, 10, 1000000, "number of samples"),
    _p("radius_multiplier", "setRadiusMultiplier", float, 0.1, 50.0, "connection radius multiplier"),
    _p("nearest_k", "setNearestK", bool, doc="k-nearest instead of radius"),
    _p("cache_cc", "setCacheCC", bool, doc="cache collision checks"),
    _p("heuristics", "setHeuristics", bool, doc="use cost-to-go heuristics"),
    _p("extended_fmt", "setExtendedFMT", bool, doc="add samples if no solution"),
    _p("free_space_volume", "setFreeSpaceVolume", float, 1.0, 1000000.0, "free-space volume estimate"),
)

#: Built-ins that cannot honour a time limit, and why (shown by ``tamp planners``). The watchdog of
#: :func:`tamp_cli.motion.ompl_query.plan_motion` and of the benchmark still ends their runs and records any
#: run past 1.5x its limit as a timeout.
LIMIT_OVERRUNS: dict[str, str] = {
    "ompl.SORRTstar": "may overrun its time limit by up to about 2x: its ordered sampling draws and sorts "
    "batches without looking at the clock",
}

# Built-ins whose setters and destructor segfault until setup() ran (ompl 2.0.1): make_planner calls setup()
# right after construction (it needs no problem definition; SimpleSetup later completes it).
_SETUP_FIRST = frozenset({"ompl.AORRTC"})

# registry name -> (ompl.geometric class, description, parameters)
_OMPL: dict[str, tuple[str, str, tuple[_Param, ...]]] = {
    "ompl.RRTConnect": ("RRTConnect", "OMPL RRT-Connect (Kuffner & LaValle 2000)", (_RANGE, _INTERMEDIATE)),
    "ompl.RRTstar": ("RRTstar", "OMPL RRT* (Karaman & Frazzoli 2011)", _RRTSTAR),
    "ompl.InformedRRTstar": ("InformedRRTstar", "OMPL Informed RRT* (Gammell et al. 2014)", _RRTSTAR),
    "ompl.SORRTstar": ("SORRTstar", "OMPL Sorted RRT* (Gammell et al. 2018)", _RRTSTAR),
    "ompl.BITstar": (
        "BITstar",
        "OMPL Batch Informed Trees (Gammell et al. 2015)",
        (
            _p("rewire_factor", "setRewireFactor", float, 1.0, 3.0, "rewiring radius/k multiplier"),
            _p("samples_per_batch", "setSamplesPerBatch", int, 1, 1000000, "samples per batch"),
            _p("use_k_nearest", "setUseKNearest", bool, doc="k-nearest instead of radius"),
            _p("use_graph_pruning", "setPruning", bool, doc="prune the graph on new solutions"),
            _p(
                "prune_threshold_as_fractional_cost_change",
                "setPruneThresholdFraction",
                float,
                0.0,
                1.0,
                "fractional cost change that triggers pruning",
            ),
            _p("drop_unconnected_samples_on_prune", "setDropSamplesOnPrune", bool, doc="drop samples on prune"),
            _p("stop_on_each_solution_improvement", "setStopOnSolnImprovement", bool, doc="return on improvement"),
            _p("use_just_in_time_sampling", "setJustInTimeSampling", bool, doc="just-in-time sampling"),
            _p("find_approximate_solutions", "setConsiderApproximateSolutions", bool, doc="approximate solutions"),
        ),
    ),
    "ompl.PRM": (
        "PRM",
        "OMPL Probabilistic RoadMap (Kavraki et al. 1996)",
        (_p("max_nearest_neighbors", "setMaxNearestNeighbors", int, 1, 1000, "neighbours per milestone"),),
    ),
    "ompl.PRMstar": ("PRMstar", "OMPL PRM* (Karaman & Frazzoli 2011)", ()),
    "ompl.RRT": ("RRT", "OMPL RRT (LaValle 1998)", (_RANGE, _GOAL_BIAS, _INTERMEDIATE)),
    "ompl.KPIECE1": (
        "KPIECE1",
        "OMPL KPIECE (Sucan & Kavraki 2009)",
        (_RANGE, _GOAL_BIAS, _KPIECE_BORDER, _KPIECE_FAIL, _KPIECE_VALID),
    ),
    "ompl.BKPIECE1": ("BKPIECE1", "OMPL bidirectional KPIECE", (_RANGE, _KPIECE_BORDER, _KPIECE_FAIL, _KPIECE_VALID)),
    "ompl.LBKPIECE1": ("LBKPIECE1", "OMPL lazy bidirectional KPIECE", (_RANGE, _KPIECE_BORDER, _KPIECE_VALID)),
    "ompl.FMT": ("FMT", "OMPL Fast Marching Tree (Janson et al. 2015)", _FMT),
    "ompl.BFMT": ("BFMT", "OMPL bidirectional FMT* (Starek et al. 2015)", _FMT),
    "ompl.AORRTC": (
        "AORRTC",
        "OMPL Asymptotically Optimal RRT-Connect (Wilson et al. 2025); UNSUPPORTED: in the ompl 2.0.1 wheel every "
        "query fails with 'Zero-length path found', so it never returns a path",
        (_RANGE,),
    ),
}

_TAMP: dict[str, tuple[str, str, str]] = {
    "birrt": ("planners.birrt", "BiRRT", "Bi-RRT / RRT-Connect (Kuffner & LaValle, ICRA 2000)"),
    "rrtstar": ("planners.rrtstar", "RRTstar", "RRT*, anytime (Karaman & Frazzoli, IJRR 2011)"),
    "birrtstar": (
        "planners.birrtstar",
        "BiRRTstar",
        "Bi-RRT*, anytime, informed (Jordan & Perez 2013; Akgun & Stilman 2011)",
    ),
    "psbirrt": (
        "planners.psbirrt",
        "PSBiRRT",
        "PSBi-RRT: dual-target bias, smoothed bias, ellipse, node correction, θ-cut (interpretation)",
    ),
}

REGISTRY: dict[str, str] = {
    **{name: f"{module}:{cls}" for name, (module, cls, _) in _TAMP.items()},
    **{name: f"ompl.geometric:{cls}" for name, (cls, _, _) in _OMPL.items()},
}
"""Built-in name -> ``"module:Class"`` (plugins: :func:`planners.plugins.plugins`)."""


def planner_names() -> list[str]:
    """Every registered name (built-ins and plugins), sorted."""
    return sorted({*REGISTRY, *plugins()})


def _unknown(name: str) -> UnknownPlannerError:
    return UnknownPlannerError(name, planner_names())


def planner_class(name: str) -> Any:
    """The class registered under ``name`` (imports its module); a plugin's factory."""
    if name not in REGISTRY:
        plugin = plugins().get(name)
        if plugin is None:
            raise _unknown(name)
        return plugin.factory
    module, cls = REGISTRY[name].split(":")
    return getattr(importlib.import_module(module), cls)


def planner_settings(name: str) -> type[PlannerSettings] | None:
    """The settings class of a tamp or plugin planner; None for OMPL's built-ins (typed setters instead)."""
    if name in _TAMP:
        return _tamp_class(name).Settings
    if name in _OMPL:
        return None
    plugin = plugins().get(name)
    if plugin is None:
        raise _unknown(name)
    return plugin.settings


def _tamp_class(name: str) -> type[NumpyPlanner]:
    return cast("type[NumpyPlanner]", planner_class(name))


def _ompl_param_info(p: _Param) -> ParamInfo:
    rng = None if p.low is None and p.high is None else Range(p.low, p.high)
    return ParamInfo(p.name, p.kind.__name__, p.default, rng, p.doc)


def list_planners() -> list[PlannerInfo]:
    """Every registered planner with its parameters (tamp's, then OMPL's, then plugins; each group sorted by
    name)."""
    out = []
    for name in sorted(_TAMP):
        settings_cls: type[PlannerSettings] = _tamp_class(name).Settings
        out.append(PlannerInfo(name, "tamp", _TAMP[name][2], tuple(settings_cls.describe())))
    for name in sorted(_OMPL):
        _, desc, params = _OMPL[name]
        if name in LIMIT_OVERRUNS:
            desc = f"{desc}; {LIMIT_OVERRUNS[name]}"
        out.append(PlannerInfo(name, "ompl", desc, tuple(_ompl_param_info(p) for p in params)))
    for name, plugin in sorted(plugins().items()):
        desc = f"{plugin.description} ({plugin.source})" if plugin.description else f"({plugin.source})"
        out.append(PlannerInfo(name, "plugin", desc, tuple(plugin.settings.describe())))
    return out


def _parse_ompl_value(planner: str, p: _Param, raw: ParamValue) -> Any:
    if raw is None:
        raise PlannerSettingsError(f"`{p.name}` of {planner} must not be None")
    try:
        if p.kind is bool:
            value: Any = parse_bool(p.name, raw) if isinstance(raw, str) else raw
            if not isinstance(value, bool):
                raise ValueError
            return value
        number = float(raw)
    except ValueError:
        raise PlannerSettingsError(f"`{p.name}` of {planner} must be a {p.kind.__name__}, got {raw!r}") from None
    if not math.isfinite(number) or (p.kind is int and not number.is_integer()):
        raise PlannerSettingsError(f"`{p.name}` of {planner} must be a {p.kind.__name__}, got {raw!r}")
    rng = Range(p.low, p.high)
    if not rng.contains(number):
        raise PlannerSettingsError(f"`{p.name}` must be within {rng}, got {raw!r}")
    return int(number) if p.kind is int else number


def set_ompl_seed(seed: int) -> None:
    """Seed OMPL's global RNG (process-wide; affects OMPL samplers created afterwards). OMPL reserves 0
    for "random", so ``seed + 1`` is passed."""
    from ompl import util as ou

    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)  # OMPL logs an error when reseeding after the first RNG; it still reseeds
    try:
        ou.RNG.setSeed(seed + 1)
    finally:
        ou.setLogLevel(level)


def make_planner(
    name: str, si: Any, params: Mapping[str, ParamValue] | None = None, checker: Any = None, seed: int | None = None
) -> Any:
    """Build the planner registered under ``name`` for the OMPL ``SpaceInformation`` ``si``.

    Args:
        name: a registered name (see :func:`planner_names`).
        si: the OMPL ``SpaceInformation``.
        params: ``name -> value`` (strings such as ``"0.3"``/``"true"`` or numbers); unknown names are
            rejected with the list of valid ones.
        checker: a :class:`~planners.checker.MotionChecker` for tamp and plugin planners; ignored by OMPL built-ins,
            which use ``si``'s validity checker.
        seed: random seed (tamp planners: their own generator; OMPL: the global RNG, see
            :func:`set_ompl_seed`).

    Raises:
        UnknownPlannerError: ``name`` is not registered.
        PlannerSettingsError: an unknown parameter name or an invalid value.
    """
    if name in _TAMP:
        cls = _tamp_class(name)
        overrides = {} if seed is None else {"seed": seed}
        settings = cls.Settings.from_params(params, **overrides)
        return cls(si, settings, checker)
    if name not in _OMPL:
        plugin = plugins().get(name)
        if plugin is None:
            raise _unknown(name)
        overrides = {} if seed is None else {"seed": seed}
        return plugin.factory(si, plugin.settings.from_params(params, **overrides), checker)
    cls_name, _, declared = _OMPL[name]
    by_name = {p.name: p for p in declared}
    values = {}
    for key, raw in (params or {}).items():
        if key not in by_name:
            valid = ", ".join(sorted(by_name)) or "none"
            raise PlannerSettingsError(f"unknown parameter {key!r} for {name}; valid: {valid}")
        values[key] = _parse_ompl_value(name, by_name[key], raw)
    if checker is not None:
        _log.debug("%s uses the SpaceInformation's validity checker; the checker argument is ignored", name)
    if seed is not None:
        if seed < 0:
            raise PlannerSettingsError(f"`seed` must be >= 0, got {seed!r}")
        set_ompl_seed(seed)
    from ompl import geometric as og

    planner = getattr(og, cls_name)(si)
    if name in _SETUP_FIRST:
        planner.setup()
    for key, value in values.items():
        getattr(planner, by_name[key].setter)(value)
    return planner
