"""Load MoveIt planning scenes and motion plan requests from YAML, and MotionBenchMaker problem sets.

Two layers:

* the MoveIt layer, robot-agnostic: :func:`load_planning_scene` and :func:`load_motion_plan_request` read
  ``moveit_msgs/PlanningScene`` and ``moveit_msgs/MotionPlanRequest`` YAML files into the dataclasses of
  :mod:`tamp_cli.moveit.messages`; :func:`to_world_spec` turns a scene into a :class:`WorldSpec` for the
  Panda with MotionBenchMaker's robot conventions;
* the MotionBenchMaker layer (C. Chamzas et al., "MotionBenchMaker: A Tool to Generate and Benchmark
  Motion Planning Datasets", IEEE RA-L 7(2):882–889, 2022, doi:10.1109/LRA.2021.3133603): a set folder
  holds ``sceneNNNN.yaml`` + ``requestNNNN.yaml`` pairs; :func:`list_problems`, :func:`load_mbm_problem`
  and :func:`load_mbm_set` read them into :class:`MbmProblem` values with start and goal vectors.

Every failure is an :class:`~tamp_cli.errors.InputError` with one line ``FILE[:LINE]: key -> path: what``.
"""

from __future__ import annotations

import re
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from tamp_cli.errors import InputError
from tamp_cli.geometry import Primitive, WorldSpec
from tamp_cli.moveit import _parse
from tamp_cli.moveit._fields import Field, read_document
from tamp_cli.moveit.messages import MotionPlanRequest, PlanningScene

#: The Panda's arm joints, in the order of :attr:`MbmProblem.start` and :attr:`MbmProblem.goal`.
PANDA_ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
#: Every joint of the Panda model MotionBenchMaker uses (arm, then fingers).
PANDA_JOINTS: tuple[str, ...] = (*PANDA_ARM_JOINTS, "panda_finger_joint1", "panda_finger_joint2")
#: Width of each finger joint in MotionBenchMaker problems [m] (beyond pybullet_data's 0.04 limit).
MBM_FINGER_OPENING_M = 0.065
#: Upper bound of joint 4 in the model the problems were generated with [rad] (datasheet: -0.0698).
MBM_JOINT4_UPPER_RAD = 0.0873
#: ``header.frame_id`` values that mean the robot base frame (the loader checks that world = base).
BASE_FRAMES = frozenset({"", "world", "/world", "panda_link0", "/panda_link0"})

_SCENE_KEYS = {
    "name", "robot_state", "robot_model_name", "fixed_frame_transforms", "allowed_collision_matrix",
    "link_padding", "link_scale", "object_colors", "world", "is_diff",
}  # fmt: skip
_REQUEST_KEYS = {
    "workspace_parameters", "start_state", "goal_constraints", "path_constraints", "trajectory_constraints",
    "reference_trajectories", "pipeline_id", "planner_id", "group_name", "num_planning_attempts",
    "allowed_planning_time", "max_velocity_scaling_factor", "max_acceleration_scaling_factor",
    "cartesian_speed_end_effector_link", "cartesian_speed_limited_link", "max_cartesian_speed",
}  # fmt: skip
_PROBLEM_FILE = re.compile(r"(scene|request)(\d{4,})\.yaml")


def load_planning_scene(path: Path | str, *, joint_names: Collection[str] | None = None) -> PlanningScene:
    """Read a ``moveit_msgs/PlanningScene`` YAML file.

    Args:
        path: the file.
        joint_names: the robot's joints; if given, ``robot_state`` naming any other joint is an error.

    Raises:
        InputError: the file is unreadable or not YAML, a field is missing or malformed, or the scene uses
            something unsupported (a diff scene, meshes, planes, an octomap, attached objects, link padding
            or scaling, a moved robot base, non-primitive shapes).
    """
    doc = read_document(path, "a moveit_msgs/PlanningScene")
    top = Field(doc, doc.data, ())
    top.check_keys(_SCENE_KEYS, "moveit_msgs/PlanningScene")
    is_diff = top.opt("is_diff")
    if is_diff is not None and is_diff.boolean():
        is_diff.fail("diff scenes are not supported (a diff lists only changes; expected a full scene)")
    state = top.opt("robot_state")
    positions = _parse.robot_state(state, joint_names) if state is not None else {}
    fixed = top.opt("fixed_frame_transforms")
    for item in fixed.items() if fixed is not None else ():
        item.check_keys({"header", "child_frame_id", "transform"}, "geometry_msgs/TransformStamped")
        _parse.require_identity(item.get("transform"), "fixed frame transform")
    _check_link_modifiers(top)
    acm = top.opt("allowed_collision_matrix")
    world = top.get("world")
    world.check_keys({"collision_objects", "octomap"}, "moveit_msgs/PlanningSceneWorld")
    octomap = world.opt("octomap")
    if octomap is not None:
        data = octomap.opt("octomap")
        payload = data.opt("data") if data is not None and isinstance(data.value, dict) else None
        if payload is not None and _parse.nonempty(payload):
            payload.fail("octomaps are not supported")
    objects_field = world.opt("collision_objects")
    objects = tuple(_parse.collision_object(f) for f in objects_field.items()) if objects_field else ()
    for i, obj in enumerate(objects):
        if any(other.id == obj.id for other in objects[:i]):
            loc = ("world", "collision_objects", i, "id")
            Field(doc, obj.id, loc).fail(f"object id {obj.id!r} is used twice")
    name = top.opt("name")
    model = top.opt("robot_model_name")
    return PlanningScene(
        name=name.string() if name is not None else "",
        robot_model_name=model.string() if model is not None else "",
        collision_objects=objects,
        allowed_collisions=_parse.allowed_collisions(acm) if acm is not None else frozenset(),
        joint_positions=MappingProxyType(positions),
        source=str(doc.path),
    )


def _check_link_modifiers(top: Field) -> None:
    """Reject link padding or scaling other than the defaults (0 m and 1): they change the robot's shape."""
    for key, attr, default in (("link_padding", "padding", 0.0), ("link_scale", "scale", 1.0)):
        entries = top.opt(key)
        for item in entries.items() if entries is not None else ():
            value = item.get(attr)
            if value.number() != default:
                value.fail(f"{key} other than {default:g} is not supported")


def load_motion_plan_request(path: Path | str, *, joint_names: Collection[str] | None = None) -> MotionPlanRequest:
    """Read a joint-space ``moveit_msgs/MotionPlanRequest`` YAML file.

    Args:
        path: the file.
        joint_names: the robot's joints; if given, a start state or goal naming any other joint is an error.

    Raises:
        InputError: the file is unreadable or not YAML, a field is missing or malformed, a joint is unknown,
            the request has no joint goal, or it uses something unsupported (several alternative goals,
            pose goals, path constraints, a moved robot base).
    """
    doc = read_document(path, "a moveit_msgs/MotionPlanRequest")
    top = Field(doc, doc.data, ())
    top.check_keys(_REQUEST_KEYS, "moveit_msgs/MotionPlanRequest")
    _parse.no_path_constraints(top.opt("path_constraints"))
    _parse.no_path_constraints(top.opt("trajectory_constraints"))
    start = top.opt("start_state")
    goal = _parse.goal(top.get("goal_constraints"), joint_names)
    planner = top.opt("planner_id")
    time_s = top.opt("allowed_planning_time")
    attempts = top.opt("num_planning_attempts")
    return MotionPlanRequest(
        group_name=top.get("group_name").string(),
        start_positions=MappingProxyType(_parse.robot_state(start, joint_names) if start is not None else {}),
        goal_constraints=MappingProxyType(goal),
        planner_id=planner.string() if planner is not None else "",
        allowed_planning_time_s=time_s.number() if time_s is not None else 0.0,
        num_planning_attempts=attempts.integer() if attempts is not None else 0,
        source=str(doc.path),
    )


def to_world_spec(scene: PlanningScene) -> WorldSpec:
    """Turn a scene into a :class:`WorldSpec` with MotionBenchMaker's robot conventions.

    The robot base is at the origin, fingers at :data:`MBM_FINGER_OPENING_M`, joint 4's upper bound
    :data:`MBM_JOINT4_UPPER_RAD`, no floor (the scenes have none; some objects lie below z = 0), and the
    scene's allowed collision pairs exempt from self-collision checks. Each primitive becomes one static
    :class:`Primitive` named after its object (``Can1``), or ``id#k`` for the k-th primitive of an object
    with several; its pose is composed with the object's ``pose`` when the message has one.

    Raises:
        InputError: a pose is in a frame other than the robot base, a primitive is a sphere (a WorldSpec
            has no sphere kind), two primitives would get the same name, or the allowed collision matrix
            exempts a pair involving a world object (only robot self-collision pairs are supported).
    """
    where = scene.source or "(planning scene)"
    bodies: list[Primitive] = []
    for i, obj in enumerate(scene.collision_objects):
        loc = f"{where}: world -> collision_objects -> {i}"
        if obj.frame_id not in BASE_FRAMES:
            raise InputError(
                f"{loc} -> header -> frame_id: frame {obj.frame_id!r} is not supported "
                f"(expected the robot base frame: {', '.join(repr(f) for f in sorted(BASE_FRAMES))})"
            )
        for k, prim in enumerate(obj.resolved_primitives()):
            name = obj.id if len(obj.primitives) == 1 else f"{obj.id}#{k}"
            if any(body.name == name for body in bodies):
                raise InputError(f"{loc} -> id: primitive name {name!r} is already used by another object")
            position, quat = prim.pose.position_m, prim.pose.quat_xyzw
            if prim.type == "box":
                bodies.append(Primitive(name, "box", position, quat, size_m=prim.size_m))
            elif prim.type == "cylinder":
                bodies.append(
                    Primitive(name, "cylinder", position, quat, radius_m=prim.radius_m, height_m=prim.height_m)
                )
            else:
                raise InputError(
                    f"{loc} -> primitives -> {k} -> type: sphere primitives cannot be converted to a "
                    "WorldSpec (its kinds are box, cylinder, urdf)"
                )
    object_ids = {obj.id for obj in scene.collision_objects}
    for pair in sorted(scene.allowed_collisions):
        if object_ids.intersection(pair):
            raise InputError(
                f"{where}: allowed_collision_matrix: allowed collisions with world objects are not supported "
                f"({pair[0]}, {pair[1]}); only robot link pairs"
            )
    return WorldSpec(
        base_position_m=(0.0, 0.0, 0.0),
        base_quat_xyzw=(0.0, 0.0, 0.0, 1.0),
        bodies=tuple(bodies),
        finger_opening_m=MBM_FINGER_OPENING_M,
        joint4_upper_rad=MBM_JOINT4_UPPER_RAD,
        allowed_pairs=tuple(sorted(scene.allowed_collisions)),
        floor=False,
    )


@dataclass(frozen=True, eq=False)
class MbmProblem:
    """One MotionBenchMaker problem: a scene and a joint-space query for the Panda arm.

    Attributes:
        set_name: the set folder's name, e.g. ``box_panda``.
        index: the problem number NNNN (1-based in the shipped sets).
        scene: ``sceneNNNN.yaml``.
        request: ``requestNNNN.yaml``.
        start: start configuration [rad], shape (7,), ``panda_joint1..7`` order, read-only.
        goal: goal configuration [rad], shape (7,), ``panda_joint1..7`` order, read-only.

    Problems compare by identity (they hold arrays).
    """

    set_name: str
    index: int
    scene: PlanningScene
    request: MotionPlanRequest
    start: npt.NDArray[np.float64]
    goal: npt.NDArray[np.float64]


def _problem_paths(set_dir: Path, index: int) -> tuple[Path, Path]:
    return set_dir / f"scene{index:04d}.yaml", set_dir / f"request{index:04d}.yaml"


def list_problems(set_dir: Path | str) -> list[int]:
    """The problem numbers in a MotionBenchMaker set folder, ascending.

    Raises:
        InputError: the folder does not exist, holds no problems, or a scene lacks its request (or back).
    """
    set_dir = Path(set_dir)
    if not set_dir.is_dir():
        raise InputError(f"{set_dir}: no such folder (expected a MotionBenchMaker set)")
    found: dict[str, set[int]] = {"scene": set(), "request": set()}
    for entry in set_dir.iterdir():
        match = _PROBLEM_FILE.fullmatch(entry.name)
        if match and f"{int(match[2]):04d}" == match[2]:
            found[match[1]].add(int(match[2]))
    for have, lack in (("scene", "request"), ("request", "scene")):
        orphans = sorted(found[have] - found[lack])
        if orphans:
            missing = set_dir / f"{lack}{orphans[0]:04d}.yaml"
            raise InputError(f"{missing}: no such file (its {have} file exists)")
    if not found["scene"]:
        raise InputError(f"{set_dir}: no MotionBenchMaker problems (sceneNNNN.yaml + requestNNNN.yaml)")
    return sorted(found["scene"])


def load_mbm_problem(set_dir: Path | str, index: int) -> MbmProblem:
    """Load problem ``index`` of a MotionBenchMaker set folder.

    Raises:
        InputError: a file is missing or invalid (see :func:`load_planning_scene` and
            :func:`load_motion_plan_request`), or the start or goal does not give every arm joint.
    """
    set_dir = Path(set_dir)
    scene_path, request_path = _problem_paths(set_dir, index)
    if not scene_path.exists() and set_dir.is_dir():
        problems = list_problems(set_dir)
        raise InputError(f"{scene_path}: no such file (problems in this set: {problems[0]}..{problems[-1]})")
    scene = load_planning_scene(scene_path, joint_names=PANDA_JOINTS)
    request = load_motion_plan_request(request_path, joint_names=PANDA_JOINTS)
    start_missing = [j for j in PANDA_ARM_JOINTS if j not in request.start_positions]
    if start_missing:
        raise InputError(
            f"{request_path}: start_state -> joint_state -> name: missing {', '.join(start_missing)} "
            "(a MotionBenchMaker start gives every arm joint)"
        )
    goal_missing = [j for j in PANDA_ARM_JOINTS if j not in request.goal_constraints]
    if goal_missing:
        raise InputError(
            f"{request_path}: goal_constraints -> 0 -> joint_constraints: missing {', '.join(goal_missing)} "
            "(a MotionBenchMaker goal gives every arm joint)"
        )
    start = np.array([request.start_positions[j] for j in PANDA_ARM_JOINTS], dtype=np.float64)
    goal = np.array([request.goal_constraints[j].position for j in PANDA_ARM_JOINTS], dtype=np.float64)
    start.flags.writeable = False
    goal.flags.writeable = False
    return MbmProblem(set_dir.resolve().name, index, scene, request, start, goal)


def load_mbm_set(set_dir: Path | str) -> list[MbmProblem]:
    """Load every problem of a MotionBenchMaker set folder, in problem order.

    Raises:
        InputError: as :func:`list_problems` and :func:`load_mbm_problem`; the first bad file stops loading.
    """
    return [load_mbm_problem(set_dir, index) for index in list_problems(set_dir)]
