"""Pose composition and the WorldSpec conversion of hand-made scenes."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from tamp_cli.errors import InputError
from tamp_cli.moveit import PlanningScene, Pose, load_planning_scene, to_world_spec

Z90 = (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))  # +90 deg about z


def test_pose_compose() -> None:
    parent = Pose((1.0, 2.0, 3.0), Z90)
    child = Pose((1.0, 0.0, 0.0), Z90)
    out = parent.compose(child)
    assert out.position_m == pytest.approx((1.0, 3.0, 3.0))
    assert out.quat_xyzw == pytest.approx((0.0, 0.0, 1.0, 0.0))  # 180 deg about z
    assert Pose().compose(child) == child
    assert parent.compose(Pose()).position_m == parent.position_m


def _scene_file(tmp_path: Path, objects: list[dict[str, Any]], **extra: Any) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump({"world": {"collision_objects": objects}, **extra}), encoding="utf-8")
    return path


def test_multi_primitive_object_with_pose(tmp_path: Path) -> None:
    obj = {
        "id": "shelf",
        "header": {"frame_id": "world"},
        "pose": {"position": {"x": 1.0, "y": 0.0, "z": 0.5}, "orientation": {"x": 0, "y": 0, "z": Z90[2], "w": Z90[3]}},
        "primitives": [{"type": 1, "dimensions": [0.1, 0.2, 0.3]}, {"type": "cylinder", "dimensions": [0.4, 0.05]}],
        "primitive_poses": [
            {"position": [0.0, 0.0, 0.0], "orientation": [0, 0, 0, 1]},
            {"position": [0.2, 0.0, 0.0], "orientation": [0, 0, 0, 1]},
        ],
    }
    scene = load_planning_scene(_scene_file(tmp_path, [obj]))
    world = to_world_spec(scene)
    assert [b.name for b in world.bodies] == ["shelf#0", "shelf#1"]
    box, cyl = world.bodies
    assert (box.kind, box.size_m) == ("box", (0.1, 0.2, 0.3))
    assert box.position_m == pytest.approx((1.0, 0.0, 0.5))
    assert box.quat_xyzw == pytest.approx(Z90)
    assert (cyl.kind, cyl.height_m, cyl.radius_m) == ("cylinder", 0.4, 0.05)
    assert cyl.position_m == pytest.approx((1.0, 0.2, 0.5))  # local +x turned to world +y
    assert world.floor is False and world.allowed_pairs == ()


def test_sphere_loads_but_has_no_world_spec_kind(tmp_path: Path) -> None:
    obj = {"id": "ball", "primitives": [{"type": "sphere", "dimensions": [0.1]}],
           "primitive_poses": [{"position": [0, 0, 1], "orientation": [0, 0, 0, 1]}]}  # fmt: skip
    path = _scene_file(tmp_path, [obj])
    scene = load_planning_scene(path)
    assert scene.collision_objects[0].primitives[0].radius_m == 0.1
    with pytest.raises(
        InputError, match=r"scene\.yaml: world -> collision_objects -> 0 -> primitives -> 0 -> type: sphere"
    ):
        to_world_spec(scene)


def test_world_spec_rejects_other_frames_and_object_acm_pairs(tmp_path: Path) -> None:
    obj = {"id": "crate", "header": {"frame_id": "camera"}, "primitives": [{"type": "box", "dimensions": [1, 1, 1]}],
           "primitive_poses": [{"position": [0, 0, 0], "orientation": [0, 0, 0, 1]}]}  # fmt: skip
    scene = load_planning_scene(_scene_file(tmp_path, [obj]))
    with pytest.raises(InputError, match="collision_objects -> 0 -> header -> frame_id: frame 'camera'"):
        to_world_spec(scene)
    del obj["header"]
    acm = {"entry_names": ["crate", "panda_hand"], "entry_values": [[False, True], [True, False]]}
    scene = load_planning_scene(_scene_file(tmp_path, [obj], allowed_collision_matrix=acm))
    with pytest.raises(InputError, match=r"allowed_collision_matrix: .*world objects.*\(crate, panda_hand\)"):
        to_world_spec(scene)


def test_name_clash_between_objects() -> None:
    from tamp_cli.moveit import CollisionObject, SolidPrimitive

    box = SolidPrimitive("box", (1.0, 1.0, 1.0))
    scene = PlanningScene("", "panda", (CollisionObject("a#0", (box,)), CollisionObject("a", (box, box))),
                          frozenset(), {})  # fmt: skip
    with pytest.raises(
        InputError, match=r"\(planning scene\): world -> collision_objects -> 1 -> id: primitive name 'a#0'"
    ):
        to_world_spec(scene)
