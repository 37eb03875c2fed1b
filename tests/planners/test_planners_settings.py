"""Settings validation (one case per validated field, generated from the declared metadata), parsing of
``--param`` style values, and the registry's error messages."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest
from planner_toyworlds import wall_2d

from planners import (
    BiRRTSettings,
    BiRRTstarSettings,
    PlannerSettingsError,
    PSBiRRTSettings,
    RRTstarSettings,
    UnknownPlannerError,
    list_planners,
    make_planner,
    planner_names,
)
from planners.settings import PlannerSettings

CLASSES = [BiRRTSettings, RRTstarSettings, BiRRTstarSettings, PSBiRRTSettings]


def _bad_values(cls: type[PlannerSettings]) -> list[tuple[str, str, object, str]]:
    """(class, field, bad value, expected message fragment) for every field of every settings class."""
    cases = []
    for info in cls.describe():
        rng = info.range
        if info.type.startswith("bool"):
            cases.append((cls.__name__, info.name, 1, "must be a boolean"))
            continue
        if rng is not None and rng.high is not None and math.isfinite(rng.high):
            cases.append((cls.__name__, info.name, rng.high + 1, f"must be within {rng}"))
        elif rng is not None and rng.low is not None:
            cases.append((cls.__name__, info.name, rng.low - 1, f"must be within {rng}"))
        kind = info.type.split(" ")[0]
        cases.append((cls.__name__, info.name, "text", "must be " + ("an integer" if kind == "int" else "a number")))
        if not info.type.endswith("None"):
            cases.append((cls.__name__, info.name, None, "must not be None"))
    return cases


CASES = [case for cls in CLASSES for case in _bad_values(cls)]
BY_NAME = {cls.__name__: cls for cls in CLASSES}


@pytest.mark.parametrize(
    ("cls_name", "field", "value", "message"), CASES, ids=[f"{c}.{f}={v!r}" for c, f, v, _ in CASES]
)
def test_each_validator_raises(cls_name: str, field: str, value: object, message: str) -> None:
    with pytest.raises(PlannerSettingsError, match=f"`{field}` {message.split(' ', 1)[0]}") as err:
        BY_NAME[cls_name](**{field: value})
    assert message in str(err.value)


def test_every_field_has_a_case() -> None:
    covered = {(c, f) for c, f, _, _ in CASES}
    for cls in CLASSES:
        for f in dataclasses.fields(cls):
            assert (cls.__name__, f.name) in covered


def test_message_format() -> None:
    with pytest.raises(PlannerSettingsError) as err:
        RRTstarSettings(goal_bias=1.5)
    assert str(err.value) == "`goal_bias` must be within [0, 1], got 1.5"
    with pytest.raises(PlannerSettingsError, match=r"`range` must be within \(0, inf\), got 0"):
        BiRRTSettings(range=0)
    with pytest.raises(PlannerSettingsError, match="must be finite"):
        RRTstarSettings(rewire_factor=math.nan)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"bias_min": 0.6, "bias_max": 0.5, "ellipse_probability": 0.1}, "`bias_min` must be <= `bias_max`"),
        ({"bias_max": 0.6, "ellipse_probability": 0.4}, "must be < 1 so uniform samples"),
    ],
)
def test_cross_field_validators(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(PlannerSettingsError, match=message):
        PSBiRRTSettings(**kwargs)


def test_from_params_parses_strings_and_numbers() -> None:
    s = PSBiRRTSettings.from_params(
        {
            "range": "0.3",
            "max_iterations": "1000",
            "theta_cut": "off",
            "seed": 4.0,
            "dual_target": "TRUE",
            "correction_depth": 2,
        }
    )
    assert s.range == 0.3 and s.max_iterations == 1000 and s.theta_cut is False and s.seed == 4
    assert s.dual_target is True and s.correction_depth == 2
    assert PSBiRRTSettings.from_params({"range": "none"}).range is None
    assert RRTstarSettings.from_params(None, seed=3).seed == 3


@pytest.mark.parametrize(
    ("params", "message"),
    [
        (
            {"ranged": "1"},
            "unknown parameter 'ranged' for BiRRTSettings; valid: connection_threshold, max_iterations, range, seed",
        ),
        ({"max_iterations": "1.5"}, "`max_iterations` must be an integer"),
        ({"max_iterations": 2.5}, "`max_iterations` must be an integer"),
        ({"range": "fast"}, "`range` must be a number"),
        ({"seed": "-1"}, "`seed` must be within"),
    ],
)
def test_from_params_rejects(params: dict[str, object], message: str) -> None:
    with pytest.raises(PlannerSettingsError, match=message.replace("(", r"\(")):
        BiRRTSettings.from_params(params)  # type: ignore[arg-type]


def test_bool_parsing_rejects_garbage() -> None:
    with pytest.raises(PlannerSettingsError, match="`theta_cut` must be a boolean"):
        PSBiRRTSettings.from_params({"theta_cut": "maybe"})


def test_unknown_planner_lists_valid_names() -> None:
    _, si = wall_2d().simple_setup()
    with pytest.raises(UnknownPlannerError) as err:
        make_planner("rrt-connect", si)
    assert str(err.value) == f"unknown planner 'rrt-connect'; valid: {', '.join(planner_names())}"
    assert isinstance(err.value, KeyError) and isinstance(err.value, ValueError)


def test_ompl_params_are_applied_and_checked() -> None:
    _, si = wall_2d().simple_setup()
    planner = make_planner("ompl.RRTstar", si, {"range": "0.3", "goal_bias": 0.1, "use_k_nearest": "false"}, seed=1)
    assert planner.getRange() == 0.3 and planner.getGoalBias() == 0.1 and planner.getKNearest() is False
    with pytest.raises(
        PlannerSettingsError,
        match=re.escape("unknown parameter 'foo' for ompl.RRTConnect; valid: intermediate_states, range"),
    ):
        make_planner("ompl.RRTConnect", si, {"foo": "1"})
    with pytest.raises(PlannerSettingsError, match=r"`goal_bias` must be within \[0, 1\], got '2'"):
        make_planner("ompl.RRT", si, {"goal_bias": "2"})
    with pytest.raises(PlannerSettingsError, match="must be a bool"):
        make_planner("ompl.RRTConnect", si, {"intermediate_states": "sometimes"})
    with pytest.raises(
        PlannerSettingsError, match=re.escape("unknown parameter 'range' for ompl.PRMstar; valid: none")
    ):
        make_planner("ompl.PRMstar", si, {"range": "1"})


def test_every_ompl_param_setter_exists() -> None:
    _, si = wall_2d().simple_setup()
    for info in list_planners():
        if info.kind != "ompl":
            continue
        planner = make_planner(info.name, si)
        for p in info.params:
            value: object
            if p.type == "bool":
                value = "true"
            else:
                lo = p.range.low if p.range and p.range.low is not None else 0
                value = str(int(lo) + 1 if p.type == "int" else lo + 0.5 * ((p.range.high or 1) - lo))  # type: ignore[union-attr]
            make_planner(info.name, si, {p.name: value})
        assert planner is not None


def test_list_planners_documents_settings() -> None:
    infos = {i.name: i for i in list_planners()}
    psbi = {p.name: p for p in infos["psbirrt"].params}
    assert psbi["ellipse_factor"].default == 1.2 and str(psbi["ellipse_factor"].range) == "[1, 100]"
    assert psbi["theta_threshold"].default == pytest.approx(math.pi / 4)
    for flag in ("dual_target", "bias_smoothing", "elliptical_sampling", "node_correction", "theta_cut", "alternate"):
        assert psbi[flag].type == "bool" and psbi[flag].default is True
    assert all(p.doc for i in infos.values() for p in i.params)
