"""Geometry and reference checks reject impossible scenarios at load time, naming the key path."""

from __future__ import annotations

from pathlib import Path

import pytest

from tamp_cli.errors import DependencyCycleError, ScenarioError, UnknownNameError
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.scenario.relations import stacked_pairs
from tests.conftest import PAPER_SCENARIO


def load_variant(tmp_path: Path, old: str, new: str) -> Scenario:
    text = PAPER_SCENARIO.read_text()
    assert old in text, old
    path = tmp_path / "variant.yaml"
    path.write_text(text.replace(old, new, 1))
    return load_scenario(path)


CASES = [
    # (old, new, error type, message fragment)
    (
        "[0.55, -0.15, 0.6]",
        "[1.2, -0.15, 0.6]",
        ScenarioError,
        "objects -> 0 (tray1) -> pose -> position_m: 'tray1' is outside the table top",
    ),
    ("[0.55, 0.07, 0.6]", "[0.56, -0.1, 0.6]", ScenarioError, "'tray1' is inside 'tray2'"),
    (
        "pose: {position_m: [0.1, 0.5, 0.6]}",
        "pose: {position_m: [0.1, 0.5, 0.9]}",
        ScenarioError,
        "bins -> 0 (bin1) -> pose -> position_m: bin 'bin1' is off the floor",
    ),
    (
        "size_m: [0.3, 0.3, 0.14]",
        "size_m: [0.3, -0.3, 0.14]",
        ScenarioError,
        "bins -> 0 (bin1) -> size_m -> 1: Input should be greater than or equal to 0.001 (got -0.3)",
    ),
    ("[0.4, 0.2, 0.6]}", "[0.4, 0.2, 0.7]}", ScenarioError, "'mug' is not resting on anything"),
    (
        "base_pose: {position_m: [0.0, 0.0, 0.6]}",
        "base_pose: {position_m: [0.0, 0.0, 0.6], quat_xyzw: [0, 0, 0, 2]}",
        ScenarioError,
        "robot -> base_pose -> quat_xyzw: must be a unit quaternion",
    ),
    (
        "  - name: tray2",
        "  - name: tray1",
        ScenarioError,
        "name 'tray1' is already used at objects -> 0 -> name",
    ),
    (
        "size_xy_m: [0.24, 0.3]",
        "size_xy_m: [2.0, 0.3]",
        ScenarioError,
        "table -> wipe_area: the wipe area extends beyond the table top",
    ),
    ("schema: 1", "schema: 2", ScenarioError, "schema: invalid value 2; expected 1"),
    (
        "clean: {table: table1, after: all}",
        "clean: {table: table2, after: all}",
        UnknownNameError,
        "unknown table 'table2'; valid: table1",
    ),
    ("    after: [tray2]", "    after: [mug]", DependencyCycleError, "'mug' cannot come after itself"),
    (
        "kind: urdf, path: objects/mug.urdf",
        "kind: mesh, path: objects/mug.urdf",
        ScenarioError,
        "unknown shape kind 'mesh'",
    ),
]


@pytest.mark.parametrize(("old", "new", "error", "fragment"), CASES, ids=[c[3][:40] for c in CASES])
def test_impossible_input_is_rejected(tmp_path: Path, old: str, new: str, error: type, fragment: str) -> None:
    with pytest.raises(error) as info:
        load_variant(tmp_path, old, new)
    assert fragment in str(info.value)
    assert str(tmp_path / "variant.yaml") in str(info.value)


def test_the_line_number_points_at_the_offending_key(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_variant(tmp_path, "pose: {position_m: [0.1, 0.5, 0.6]}", "pose: {position_m: [0.1, 0.5, 0.9]}")
    line = next(i for i, ln in enumerate(PAPER_SCENARIO.read_text().splitlines(), 1) if "[0.1, 0.5, 0.6]" in ln)
    assert f"variant.yaml:{line}:" in str(info.value)


def test_duplicate_keys_are_rejected(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="duplicate key 'mass_kg'"):
        load_variant(tmp_path, "    mass_kg: 0.15\n", "    mass_kg: 0.15\n    mass_kg: 0.3\n")


def test_an_object_stacked_on_a_tray_is_accepted_and_recorded(tmp_path: Path) -> None:
    path = tmp_path / "variant.yaml"
    text = PAPER_SCENARIO.read_text().replace("[0.4, 0.2, 0.6]}", "[0.55, 0.07, 0.64]}")
    path.write_text(text.replace("    after: [tray2]\n", ""))  # the mug on tray2 cannot also come after it
    assert stacked_pairs(load_scenario(path)) == {("tray2", "mug")}


def test_a_stacked_object_that_must_come_after_what_it_stands_on_is_a_deadlock(tmp_path: Path) -> None:
    with pytest.raises(DependencyCycleError) as info:
        load_variant(tmp_path, "[0.4, 0.2, 0.6]}", "[0.55, 0.07, 0.64]}")
    assert (
        "no order can pick these objects (tray2 -> mug -> tray2, read 'waits for': mug rests on tray2; mug comes after tray2)"
        in str(info.value)
    )


def test_a_top_level_list_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "list.yaml"
    path.write_text("- a\n- b\n")
    with pytest.raises(ScenarioError, match="expected a mapping"):
        load_scenario(path)


def test_quaternions_are_normalised() -> None:
    scenario = load_scenario(PAPER_SCENARIO)
    assert scenario.robot.base_pose.quat_xyzw == (0.0, 0.0, 0.0, 1.0)
