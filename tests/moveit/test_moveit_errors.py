"""Bad MoveIt files: each raises one InputError line naming the file and the field path."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from tamp_cli.errors import InputError
from tamp_cli.moveit import (
    PANDA_JOINTS,
    list_problems,
    load_mbm_problem,
    load_motion_plan_request,
    load_planning_scene,
)

BOX = {
    "id": "crate",
    "primitives": [{"type": "box", "dimensions": [0.2, 0.3, 0.4]}],
    "primitive_poses": [{"position": [0.5, 0.0, 0.2], "orientation": [0, 0, 0, 1]}],
}
SCENE: dict[str, Any] = {
    "name": "",
    "robot_model_name": "panda",
    "robot_state": {"joint_state": {"name": ["panda_joint1"], "position": [0.0]}},
    "allowed_collision_matrix": {
        "entry_names": ["panda_hand", "panda_link7"],
        "entry_values": [[False, True], [True, False]],
    },
    "world": {"collision_objects": [BOX]},
}
ARM = [f"panda_joint{i}" for i in range(1, 8)]
REQUEST: dict[str, Any] = {
    "group_name": "panda_arm",
    "start_state": {"joint_state": {"name": ARM, "position": [0.1] * 7}},
    "goal_constraints": [{"joint_constraints": [{"joint_name": j, "position": 0.2} for j in ARM]}],
}


def _write(path: Path, data: Any) -> Path:
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data), encoding="utf-8")
    return path


def _scene(tmp_path: Path, **changes: Any) -> Path:
    data = copy.deepcopy(SCENE)
    data.update(changes)
    return _write(tmp_path / "scene0001.yaml", data)


def _scene_object(tmp_path: Path, **changes: Any) -> Path:
    obj = copy.deepcopy(BOX)
    obj.update(changes)
    return _scene(tmp_path, world={"collision_objects": [obj]})


def _request(tmp_path: Path, **changes: Any) -> Path:
    data = copy.deepcopy(REQUEST)
    data.update(changes)
    return _write(tmp_path / "request0001.yaml", data)


def _error(load: Any, path: Path, field: str, **kwargs: Any) -> str:
    """Assert that loading ``path`` raises one line naming the file and ``field``; return the message."""
    with pytest.raises(InputError) as info:
        load(path, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path)), message
    assert field in message, message
    return message


OBJ = "world -> collision_objects -> 0"
PRIM = f"{OBJ} -> primitives -> 0"
POSE = f"{OBJ} -> primitive_poses -> 0"


def test_valid_minimal_files_load(tmp_path: Path) -> None:
    scene = load_planning_scene(_scene(tmp_path), joint_names=PANDA_JOINTS)
    assert scene.allowed_collisions == {("panda_hand", "panda_link7")}
    assert scene.joint_positions == {"panda_joint1": 0.0}
    request = load_motion_plan_request(_request(tmp_path), joint_names=PANDA_JOINTS)
    assert request.goal_constraints["panda_joint3"].position == 0.2


def test_unsupported_primitive_type(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, primitives=[{"type": "mesh", "dimensions": [1.0]}])
    message = _error(load_planning_scene, path, f"{PRIM} -> type")
    assert message.endswith("unsupported primitive type 'mesh' (supported: box, cylinder, sphere)")
    path = _scene_object(tmp_path, primitives=[{"type": 4, "dimensions": [1.0, 1.0]}])  # CONE
    assert "'cone'" in _error(load_planning_scene, path, f"{PRIM} -> type")


def test_missing_fields(tmp_path: Path) -> None:
    obj = {k: v for k, v in BOX.items() if k != "primitive_poses"}
    path = _scene(tmp_path, world={"collision_objects": [obj]})
    _error(load_planning_scene, path, f"{OBJ} -> primitive_poses: required field is missing")
    data = {k: v for k, v in SCENE.items() if k != "world"}
    _error(load_planning_scene, _write(tmp_path / "s.yaml", data), "world: required field is missing")
    pose = {"position": [0, 0, 0]}
    path = _scene_object(tmp_path, primitive_poses=[pose])
    _error(load_planning_scene, path, f"{POSE} -> orientation: required field is missing")
    data = {k: v for k, v in REQUEST.items() if k != "group_name"}
    _error(load_motion_plan_request, _write(tmp_path / "r.yaml", data), "group_name: required field")


def test_wrong_lengths(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0, 0], "orientation": [0, 0, 1]}])
    _error(load_planning_scene, path, f"{POSE} -> orientation: expected 4 values")
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0], "orientation": [0, 0, 0, 1]}])
    _error(load_planning_scene, path, f"{POSE} -> position: expected 3 values")
    path = _scene_object(tmp_path, primitives=[{"type": "box", "dimensions": [0.1, 0.2]}])
    _error(load_planning_scene, path, f"{PRIM} -> dimensions: expected 3 values (box: full edge lengths")
    path = _scene_object(tmp_path, primitives=[{"type": "cylinder", "dimensions": [0.1, 0.2, 0.3]}])
    _error(load_planning_scene, path, f"{PRIM} -> dimensions: expected 2 values (cylinder: height, radius)")
    path = _scene_object(tmp_path, primitives=[{"type": "sphere", "dimensions": []}])
    _error(load_planning_scene, path, f"{PRIM} -> dimensions: expected 1 values (sphere: radius)")
    path = _scene_object(tmp_path, primitive_poses=[])
    _error(load_planning_scene, path, f"{OBJ} -> primitive_poses: expected 1 poses")
    path = _scene_object(tmp_path, primitives=[{"type": "box", "dimensions": [0.1, 0.0, 0.3]}])
    _error(load_planning_scene, path, f"{PRIM} -> dimensions -> 1: box dimension must be > 0 m")
    state = {"joint_state": {"name": ["panda_joint1", "panda_joint2"], "position": [0.0]}}
    path = _scene(tmp_path, robot_state=state)
    _error(load_planning_scene, path, "robot_state -> joint_state -> position: expected 2 positions")


def test_quaternion_normalized_within_tolerance_else_rejected(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0, 0], "orientation": [0, 0, 0, 1.0005]}])
    (prim,) = load_planning_scene(path).collision_objects[0].primitives
    assert prim.pose.quat_xyzw == (0.0, 0.0, 0.0, 1.0)
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0, 0], "orientation": [0, 0, 0, 2]}])
    _error(load_planning_scene, path, f"{POSE} -> orientation: quaternion norm is 2, expected 1")
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0, 0], "orientation": [0, 0, 0, 0]}])
    _error(load_planning_scene, path, f"{POSE} -> orientation: quaternion norm is 0")


def test_bad_numbers(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, "x", 0], "orientation": [0, 0, 0, 1]}])
    _error(load_planning_scene, path, f"{POSE} -> position -> 1: expected a number, got the text 'x'")
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, 0, ".nan"], "orientation": [0, 0, 0, 1]}])
    _error(load_planning_scene, path, f"{POSE} -> position -> 2: expected a number")
    path = _scene_object(tmp_path, primitive_poses=[{"position": [0, True, 0], "orientation": [0, 0, 0, 1]}])
    _error(load_planning_scene, path, f"{POSE} -> position -> 1: expected a number, got a boolean")


def test_yaml_1_1_exponent_strings_are_numbers(tmp_path: Path) -> None:
    text = yaml.safe_dump(SCENE).replace("0.5", "5e-01")
    assert "5e-01" in text
    scene = load_planning_scene(_write(tmp_path / "scene.yaml", text))
    assert scene.collision_objects[0].primitives[0].pose.position_m == (0.5, 0.0, 0.2)


def test_unknown_joint_names(tmp_path: Path) -> None:
    names = ["panda_joint1", "panda_joint2", "elbow", *ARM[3:]]
    path = _request(tmp_path, start_state={"joint_state": {"name": names, "position": [0.0] * 7}})
    message = _error(
        load_motion_plan_request, path, "start_state -> joint_state -> name -> 2", joint_names=PANDA_JOINTS
    )
    assert "unknown joint 'elbow'" in message
    goal = [
        {"joint_constraints": [{"joint_name": "panda_joint1", "position": 0}, {"joint_name": "wrist", "position": 0}]}
    ]
    path = _request(tmp_path, goal_constraints=goal)
    _error(
        load_motion_plan_request,
        path,
        "goal_constraints -> 0 -> joint_constraints -> 1 -> joint_name: unknown joint 'wrist'",
        joint_names=PANDA_JOINTS,
    )
    state = {"joint_state": {"name": ["gripper"], "position": [0.0]}}
    _error(
        load_planning_scene,
        _scene(tmp_path, robot_state=state),
        "robot_state -> joint_state -> name -> 0",
        joint_names=PANDA_JOINTS,
    )
    # Without a joint list the MoveIt layer accepts any name.
    assert "wrist" in load_motion_plan_request(path).goal_constraints


def test_request_without_joint_goal(tmp_path: Path) -> None:
    _error(load_motion_plan_request, _request(tmp_path, goal_constraints=[]), "goal_constraints: no goal")
    path = _request(tmp_path, goal_constraints=[{"joint_constraints": []}])
    _error(load_motion_plan_request, path, "goal_constraints -> 0 -> joint_constraints: no joint goal")
    pose_goal = [{"position_constraints": [{"link_name": "panda_hand"}]}]
    path = _request(tmp_path, goal_constraints=pose_goal)
    _error(load_motion_plan_request, path, "goal_constraints -> 0 -> position_constraints: only joint-space goals")
    two = REQUEST["goal_constraints"] * 2
    _error(load_motion_plan_request, _request(tmp_path, goal_constraints=two), "goal_constraints: 2 alternative goals")
    path = _request(tmp_path, path_constraints={"joint_constraints": [{"joint_name": "panda_joint1"}]})
    _error(load_motion_plan_request, path, "path_constraints -> joint_constraints: path and trajectory constraints")


def test_yaml_syntax_error_names_the_line(tmp_path: Path) -> None:
    path = _write(tmp_path / "scene.yaml", "name: ''\nworld:\n  collision_objects: [\n    {id: a\n")
    message = _error(load_planning_scene, path, "YAML syntax error")
    assert message.startswith(f"{path}:5:"), message
    path = _write(tmp_path / "request.yaml", "group_name: panda_arm\n  bad: indent\n")
    assert _error(load_motion_plan_request, path, "YAML syntax error").startswith(f"{path}:2:")


def test_duplicate_keys(tmp_path: Path) -> None:
    text = yaml.safe_dump(SCENE).replace("  - id: crate\n", "  - id: crate\n    id: crate2\n")
    path = _write(tmp_path / "scene.yaml", text)
    message = _error(load_planning_scene, path, "world -> collision_objects -> 0 -> id: duplicate key")
    assert message.startswith(f"{path}:{text.splitlines().index('    id: crate2') + 1}:")


def test_unreadable_files(tmp_path: Path) -> None:
    _error(load_planning_scene, tmp_path / "missing.yaml", "no such file")
    _error(load_planning_scene, tmp_path, "is a folder")
    _error(load_planning_scene, _write(tmp_path / "empty.yaml", ""), "(top level): expected a mapping")
    _error(load_motion_plan_request, _write(tmp_path / "list.yaml", "[1, 2]"), "(top level): expected a mapping")
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00")
    _error(load_planning_scene, tmp_path / "binary.yaml", "cannot read")


def test_geometry_fields_that_are_not_supported(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, meshes=[{"triangles": [], "vertices": []}])
    _error(load_planning_scene, path, f"{OBJ} -> meshes: mesh geometry is not supported")
    path = _scene_object(tmp_path, planes=[{"coef": [0, 0, 1, 0]}])
    _error(load_planning_scene, path, f"{OBJ} -> planes: plane geometry is not supported")
    assert load_planning_scene(_scene_object(tmp_path, meshes=[], planes=[], mesh_poses=[]))
    _error(load_planning_scene, _scene_object(tmp_path, operation=1), f"{OBJ} -> operation: operation 1")
    _error(load_planning_scene, _scene(tmp_path, is_diff=True), "is_diff: diff scenes are not supported")
    world = {"collision_objects": [], "octomap": {"octomap": {"data": [1, 2]}}}
    _error(load_planning_scene, _scene(tmp_path, world=world), "world -> octomap -> octomap -> data")
    state = {"attached_collision_objects": [{"link_name": "panda_hand"}]}
    _error(load_planning_scene, _scene(tmp_path, robot_state=state), "robot_state -> attached_collision_objects")
    moved = {"multi_dof_joint_state": {"joint_names": ["virtual_joint"],
                                       "transforms": [{"translation": [1, 0, 0], "rotation": [0, 0, 0, 1]}]}}  # fmt: skip
    path = _scene(tmp_path, robot_state=moved)
    _error(load_planning_scene, path, "robot_state -> multi_dof_joint_state -> transforms -> 0: non-identity")
    path = _scene(tmp_path, link_padding=[{"link_name": "panda_hand", "padding": 0.01}])
    _error(load_planning_scene, path, "link_padding -> 0 -> padding: link_padding other than 0")


def test_unknown_fields_are_rejected_informational_ones_ignored(tmp_path: Path) -> None:
    path = _scene_object(tmp_path, primitve_poses=[])
    _error(load_planning_scene, path, f"{OBJ} -> primitve_poses: unknown field of moveit_msgs/CollisionObject")
    path = _scene(tmp_path, object_colors=[{"id": "crate", "color": {"r": 1}}], fixed_frame_transforms=[])
    assert load_planning_scene(path).collision_objects[0].id == "crate"
    path = _request(tmp_path, workspace_parameters={"min_corner": [-1, -1, -1]}, max_velocity_scaling_factor=0)
    assert load_motion_plan_request(path).group_name == "panda_arm"


def test_allowed_collision_matrix_errors(tmp_path: Path) -> None:
    acm = {"entry_names": ["a", "b"], "entry_values": [[False, "False"], [False, False]]}
    path = _scene(tmp_path, allowed_collision_matrix=acm)
    _error(load_planning_scene, path, "allowed_collision_matrix -> entry_values -> 0 -> 1: expected true or false")
    acm = {"entry_names": ["a", "b"], "entry_values": [[False, True], [False, False]]}
    path = _scene(tmp_path, allowed_collision_matrix=acm)
    _error(load_planning_scene, path, "allowed_collision_matrix -> entry_values -> 1 -> 0: matrix is not symmetric")
    acm = {"entry_names": ["a", "b"], "entry_values": [[False, True]]}
    path = _scene(tmp_path, allowed_collision_matrix=acm)
    _error(load_planning_scene, path, "allowed_collision_matrix -> entry_values: expected 2 rows")
    acm = {"entry_names": ["a", "b"], "entry_values": [{"enabled": [False, True]}, {"enabled": [True, False]}]}
    assert load_planning_scene(_scene(tmp_path, allowed_collision_matrix=acm)).allowed_collisions == {("a", "b")}


def test_duplicate_object_ids(tmp_path: Path) -> None:
    path = _scene(tmp_path, world={"collision_objects": [BOX, BOX]})
    _error(load_planning_scene, path, "world -> collision_objects -> 1 -> id: object id 'crate' is used twice")


def test_mbm_problem_errors(tmp_path: Path) -> None:
    _scene(tmp_path)
    start = {"joint_state": {"name": ARM[:6], "position": [0.0] * 6}}
    path = _request(tmp_path, start_state=start)
    with pytest.raises(
        InputError, match=r"request0001\.yaml: start_state -> joint_state -> name: missing panda_joint7"
    ):
        load_mbm_problem(tmp_path, 1)
    goal = [{"joint_constraints": REQUEST["goal_constraints"][0]["joint_constraints"][1:]}]
    _request(tmp_path, goal_constraints=goal)
    with pytest.raises(InputError, match="goal_constraints -> 0 -> joint_constraints: missing panda_joint1 "):
        load_mbm_problem(tmp_path, 1)
    with pytest.raises(InputError, match=r"scene0002\.yaml: no such file \(problems in this set: 1\.\.1\)"):
        load_mbm_problem(tmp_path, 2)
    assert path.exists()
    _write(tmp_path / "scene0003.yaml", SCENE)
    with pytest.raises(InputError, match=r"request0003\.yaml: no such file \(its scene file exists\)"):
        list_problems(tmp_path)
    with pytest.raises(InputError, match="no such folder"):
        list_problems(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no MotionBenchMaker problems"):
        list_problems(tmp_path / "empty")
