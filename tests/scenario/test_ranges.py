"""Numbers are strict, finite and within their documented ranges; seeds and time limits where they enter."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tamp_cli.errors import InputError, ScenarioError
from tamp_cli.scenario import limits, load_scenario
from tamp_cli.scenario.limits import check_seed, check_time_limit
from tests.conftest import PAPER_SCENARIO

PAPER_DATA = yaml.safe_load(PAPER_SCENARIO.read_text())
PAPER_DATA["faults"] = [{"kind": "release_offset", "object": "tray2", "offset_m": [0.1, 0.0, 0.0]}]

#: (key path into the data, lowest and highest accepted value, integer only)
RANGES: list[tuple[tuple[Any, ...], float, float, bool]] = [
    (("table", "size_m", 2), limits.MIN_LENGTH_M, limits.MAX_TABLE_SIZE_M, False),
    (("bins", 0, "size_m", 2), limits.MIN_LENGTH_M, limits.MAX_BODY_SIZE_M, False),
    (("bins", 0, "wall_thickness_m"), limits.MIN_LENGTH_M, limits.MAX_BODY_SIZE_M, False),
    (("objects", 2, "mass_kg"), limits.MIN_MASS_KG, limits.MAX_MASS_KG, False),
    (("objects", 0, "shape", "scale"), limits.MIN_URDF_SCALE, limits.MAX_URDF_SCALE, False),
    (("tools", "sponge", "mass_kg"), limits.MIN_MASS_KG, limits.MAX_MASS_KG, False),
    (("planning", "time_limit_s"), 0.0, limits.MAX_TIME_LIMIT_S, False),
    (("planning", "seed"), 0, limits.MAX_SEED, True),
    (("faults", 0, "offset_m", 0), -limits.MAX_FAULT_OFFSET_M, limits.MAX_FAULT_OFFSET_M, False),
    (("robot", "home_joints_rad", 3), -3.0718, -0.0698, False),
    (("objects", 1, "pose", "position_m", 0), -limits.MAX_COORDINATE_M, limits.MAX_COORDINATE_M, False),
]


def _with(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    data = copy.deepcopy(PAPER_DATA)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


def _load(tmp_path: Path, data: dict[str, Any]) -> Any:
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return load_scenario(path)


ODD_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**25), max_value=10**25),
    st.booleans(),
    st.sampled_from(["0.5", "", "1e308", ".inf"]),
    st.none(),
)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(field=st.sampled_from(RANGES), value=ODD_VALUES)
def test_an_accepted_number_is_always_in_its_documented_range(tmp_path: Path, field: Any, value: Any) -> None:
    path, lo, hi, integer = field
    try:
        _load(tmp_path, _with(path, value))
    except ScenarioError as exc:
        assert "\n" not in str(exc)
        return
    assert not isinstance(value, bool | str) and value is not None
    assert isinstance(value, int) if integer else isinstance(value, int | float)
    assert math.isfinite(value) and lo <= value <= hi, f"{path} accepted {value!r}"


@pytest.mark.parametrize(
    ("path", "value", "fragment"),
    [
        (("objects", 2, "mass_kg"), False, "mass_kg: Input should be a valid number (got False)"),
        (("bins", 0, "size_m", 0), True, "size_m -> 0: Input should be a valid number (got True)"),
        (("objects", 2, "mass_kg"), "0.15", "Input should be a valid number (got '0.15'"),
        (("planning", "time_limit_s"), math.inf, "time_limit_s: Input should be a finite number"),
        (("robot", "base_pose", "position_m", 0), math.nan, "position_m -> 0: Input should be a finite number"),
        (("robot", "base_pose", "quat_xyzw"), [0, 0, 0, math.nan], "quat_xyzw -> 3: Input should be a finite number"),
        (("tools", "sponge", "size_m", 0), math.inf, "Input should be a finite number"),
        (("planning", "seed"), 1e30, "seed: Input should be a valid integer"),
        (("planning", "seed"), 2**32, "seed: Input should be less than or equal to 4294967295"),
        (("planning", "seed"), True, "seed: Input should be a valid integer"),
        (("faults", 0, "offset_m", 0), 1e308, "offset_m -> 0: Input should be less than or equal to 1"),
        (("schema",), True, "schema: expected the integer 1, got True"),
        (("planning", "params"), {"range": math.nan}, "a planner setting must be a finite number"),
        (("name",), "a" * 65, "String should have at most 64 characters"),
        (("robot", "home_joints_rad", 3), 0.5, "panda_joint4 at 0.5000 rad is outside its limits -3.0718..-0.0698"),
    ],
)
def test_meaningless_numbers_are_refused(tmp_path: Path, path: tuple[Any, ...], value: Any, fragment: str) -> None:
    with pytest.raises(ScenarioError) as info:
        _load(tmp_path, _with(path, value))
    assert fragment in str(info.value)


def test_every_count_has_a_limit(tmp_path: Path) -> None:
    data = copy.deepcopy(PAPER_DATA)
    data["bins"] = [dict(data["bins"][0], name=f"b{i}") for i in range(limits.MAX_BINS + 1)]
    with pytest.raises(ScenarioError, match=f"bins: Tuple should have at most {limits.MAX_BINS} items"):
        _load(tmp_path, data)


@pytest.mark.parametrize("seed", [-5, 2**32, 10**20, True, 1.5])
def test_a_seed_outside_32_bits_is_refused_where_it_enters(seed: Any) -> None:
    with pytest.raises(InputError, match="expected an integer from 0 to 4294967295"):
        check_seed(seed)


@pytest.mark.parametrize("seconds", [math.nan, math.inf, -1.0, 0.0, 1e308, 3601.0])
def test_a_time_limit_outside_an_hour_is_refused(seconds: float) -> None:
    with pytest.raises(InputError, match="expected seconds, more than 0 and at most 3600"):
        check_time_limit(seconds)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["plan", str(PAPER_SCENARIO), "--seed", "100000000000000000000"], "--seed 100000000000000000000"),
        (["plan", str(PAPER_SCENARIO), "--time-limit", "1e308"], "--time-limit 1e+308: expected seconds"),
        (["bench", "--seed", "-5"], "--seed -5: expected an integer from 0 to 4294967295"),
    ],
)
def test_the_cli_refuses_seeds_and_time_limits_in_one_line(args: list[str], fragment: str) -> None:
    from typer.testing import CliRunner

    from tamp_cli.main import app

    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.stderr
    assert fragment in result.stderr
    assert result.stderr.strip().count("\n") == 0, result.stderr


def test_the_format_documentation_lists_every_limit() -> None:
    doc = (PAPER_SCENARIO.parents[1] / "docs" / "scenario-format.md").read_text()
    table = doc[doc.index("## Numbers, limits and ranges") : doc.index("## What is refused at load time")]
    for name in dir(limits):
        value = getattr(limits, name)
        if name.isupper() and isinstance(value, int | float):
            assert f"{value:g}" in table or str(value) in table, f"{name} = {value} is not in the ranges table"
