"""Scenes that cannot work are refused at load (exit 2, one line naming file, line and key); ordinary ones pass."""

from __future__ import annotations

import copy
import math
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from tamp_cli.errors import ScenarioError
from tamp_cli.main import app
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.feasibility import rectangle_fits
from tamp_cli.scenario.urdf import pybullet_data_dir
from tests.conftest import PAPER_SCENARIO

PAPER_DATA = yaml.safe_load(PAPER_SCENARIO.read_text())
Edit = Callable[[dict[str, Any]], None]


def _yaw(deg: float) -> list[float]:
    return [0.0, 0.0, math.sin(math.radians(deg) / 2), math.cos(math.radians(deg) / 2)]


def _set(*path: Any, value: Any) -> Edit:
    def edit(data: dict[str, Any]) -> None:
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return edit


def _write(tmp_path: Path, *edits: Edit) -> Path:
    data = copy.deepcopy(PAPER_DATA)
    for edit in edits:
        edit(data)
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _wide_box(data: dict[str, Any]) -> None:
    data["objects"][2]["shape"] = {"kind": "box", "size_m": [0.1, 0.12, 0.05]}


def _tall_can(data: dict[str, Any]) -> None:
    data["objects"][2]["shape"] = {"kind": "cylinder", "radius_m": 0.03, "height_m": 0.35}


def _no_goal_in_wipe_area(data: dict[str, Any]) -> None:
    del data["goals"]["in_bin"]["tray1"]
    data["goals"]["clean"]["after"] = ["tray2", "mug"]


REFUSED = [
    (
        "floating base",
        [_set("robot", "base_pose", "position_m", value=[0.0, 0.0, 0.7])],
        "robot -> base_pose -> position_m: the robot's base at z=0.700 m (over the table top) stands neither on",
    ),
    ("sunk base", [_set("robot", "base_pose", "position_m", value=[0.0, 0.0, 0.55])], "it would float or be sunk"),
    (
        "tilted base",
        [_set("robot", "base_pose", "quat_xyzw", value=[0.2, 0.0, 0.0, math.sqrt(1 - 0.04)])],
        "robot -> base_pose -> quat_xyzw: the robot's base must stand upright",
    ),
    (
        "sponge on the base",
        [_set("tools", "sponge", "pose", "position_m", value=[0.0, 0.05, 0.6])],
        "tools -> sponge -> pose -> position_m: 'sponge' stands on the robot's base",
    ),
    (
        "object on the base",
        [_set("objects", 2, "pose", "position_m", value=[-0.05, 0.0, 0.6])],
        "objects -> 2 (mug) -> pose -> position_m: 'mug' stands on the robot's base",
    ),
    (
        "home in collision",
        [_set("robot", "home_joints_rad", value=[0, 1.7, 0, -0.1, 0, 1.5, 0.785])],
        "robot -> home_joints_rad: the robot collides at its home configuration: panda_leftfinger with table1",
    ),
    (
        "home out of limits",
        [_set("robot", "home_joints_rad", value=[0, -0.785, 0, -2.356, 0, 3.9, 0.785])],
        "robot -> home_joints_rad -> 5: panda_joint6 at 3.9000 rad is outside its limits -0.0175..3.7525 rad",
    ),
    (
        "bin under the table top",
        [_set("bins", 0, "pose", "position_m", value=[0.45, 0.0, 0.0])],
        "bins -> 0 (bin1) -> pose -> position_m: bin 'bin1' stands under the table top",
    ),
    (
        "bin in a leg",
        [_set("bins", 0, "pose", "position_m", value=[1.0, 0.75, 0.0])],
        "bin 'bin1' intersects a leg of the table",
    ),
    (
        "bin too small",
        [_set("bins", 0, "size_m", value=[0.15, 0.15, 0.14])],
        "goals -> in_bin -> tray1: tray1 (0.182 x 0.182 m) does not fit bin1 (0.130 x 0.130 m inside) in any orientation",
    ),
    ("object too tall for its bin", [_tall_can], "mug (0.350 m tall) cannot count as in bin1"),
    (
        "object too wide to grasp",
        [_wide_box],
        "objects -> 2 (mug) -> shape -> size_m: 'mug' is too wide to grasp: the box is 10.0 cm across at its "
        "narrowest, the gripper takes at most 6.8 cm",
    ),
    (
        "sponge too wide to grasp",
        [_set("tools", "sponge", "size_m", value=[0.1, 0.09, 0.03])],
        "'sponge' is too wide to grasp",
    ),
    (
        "object without a bin goal in the wipe area",
        [_no_goal_in_wipe_area],
        "objects -> 0 (tray1) -> pose -> position_m: 'tray1' stands in the area to wipe but has no bin goal",
    ),
    (
        "bin far away",
        [_set("bins", 0, "pose", "position_m", value=[12.0, 0.0, 0.0])],
        "'bin1' is 12.0 m from the robot's base; bodies lie within 10.0 m of it",
    ),
    (
        "rests_on cycle",
        [_set("objects", 0, "rests_on", value="tray2"), _set("objects", 1, "rests_on", value="tray1")],
        "`rests_on:` forms a cycle (tray1 -> tray2 -> tray1, read 'rests on')",
    ),
]


@pytest.mark.parametrize(("edits", "fragment"), [c[1:] for c in REFUSED], ids=[c[0] for c in REFUSED])
def test_a_scene_that_cannot_work_is_refused_at_load(tmp_path: Path, edits: list[Edit], fragment: str) -> None:
    path = _write(tmp_path, *edits)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert fragment in str(info.value)
    assert str(info.value).startswith(f"{path}:")


def test_validate_refuses_them_too_with_exit_2(runner: CliRunner, tmp_path: Path) -> None:
    path = _write(tmp_path, _wide_box)
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"error: {path}:") and result.stderr.count("\n") == 1


ACCEPTED = [
    *(
        (
            f"base at the table edge, yaw {deg}",
            [_set("robot", "base_pose", value={"position_m": [-0.15, -0.3, 0.6], "quat_xyzw": _yaw(deg)})],
        )
        for deg in (0, 45, 90, 135, 180, -90, -135)
    ),
    ("base on the floor", [_set("robot", "base_pose", value={"position_m": [-0.8, 0.0, 0.0]})]),
    ("turned sponge", [_set("tools", "sponge", "pose", "quat_xyzw", value=_yaw(45))]),
    ("bin on the floor", [_set("bins", 0, "pose", "position_m", value=[0.1, 0.9, 0.0])]),
    (
        "turned bin on the table",
        [_set("bins", 0, "pose", value={"position_m": [0.1, 0.45, 0.6], "quat_xyzw": _yaw(30)})],
    ),
]


@pytest.mark.parametrize("edits", [c[1] for c in ACCEPTED], ids=[c[0] for c in ACCEPTED])
def test_an_ordinary_scene_validates(tmp_path: Path, edits: list[Edit]) -> None:
    load_scenario(_write(tmp_path, *edits))


def test_a_urdf_next_to_the_scenario_is_found_and_loaded(tmp_path: Path) -> None:
    source = pybullet_data_dir() / "tray"
    shutil.copy(source / "traybox.urdf", tmp_path / "my_tray.urdf")
    for mesh in ("tray_textured.obj", "tray_textured.mtl", "tray.jpg"):
        shutil.copy(source / mesh, tmp_path / mesh)
    path = _write(tmp_path, _set("objects", 0, "shape", "path", value="my_tray.urdf"))
    scenario = load_scenario(path)
    assert scenario.objects[0].shape.path == str(tmp_path / "my_tray.urdf")  # type: ignore[union-attr]


@pytest.mark.parametrize(
    ("urdf", "fragment"),
    [
        ("tray/missing.urdf", "names no file in pybullet_data"),
        ("", "the URDF path is empty"),
        ("/etc/hosts.urdf", "must be relative"),
        ("../../x.urdf", "may not climb out of its folder"),
        ("tray/traybox.obj", "does not end in .urdf"),
        ("not_xml.urdf", "is not URDF (XML)"),
        ("wrong_root.urdf", "is XML whose root is <sdf>, not <robot>"),
        ("folder.urdf", "is a folder, not a URDF file"),
    ],
)
def test_a_urdf_path_must_name_a_readable_urdf(tmp_path: Path, urdf: str, fragment: str) -> None:
    (tmp_path / "not_xml.urdf").write_text("hello")
    (tmp_path / "wrong_root.urdf").write_text("<sdf version='1.6'/>")
    (tmp_path / "folder.urdf").mkdir()
    with pytest.raises(ScenarioError) as info:
        load_scenario(_write(tmp_path, _set("objects", 0, "shape", "path", value=urdf)))
    assert "objects -> 0 (tray1) -> shape -> path: " in str(info.value)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    ("p", "q", "a", "b", "fits"),
    [
        (0.18, 0.18, 0.28, 0.28, True),
        (0.18, 0.18, 0.13, 0.13, False),
        (0.3, 0.02, 0.25, 0.25, True),  # only diagonally
        (0.4, 0.02, 0.25, 0.25, False),  # longer than the diagonal
        (0.2, 0.1, 0.1, 0.2, True),  # turned a quarter
    ],
)
def test_rectangle_fits(p: float, q: float, a: float, b: float, fits: bool) -> None:
    assert rectangle_fits(p, q, a, b) is fits
