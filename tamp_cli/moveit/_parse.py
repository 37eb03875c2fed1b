"""Field-by-field parsing of MoveIt messages from YAML, with located errors.

Both YAML spellings of vectors are accepted: lists (``position: [x, y, z]``, ``orientation: [x, y, z, w]``,
as MotionBenchMaker and robowflex write them) and mappings (``{x: .., y: .., z: .., w: ..}``, as
``ros2 topic echo`` writes them). Fields that would change the geometry or the problem but that this loader
does not model (meshes, planes, octomaps, attached objects, padding, path constraints, ...) are errors
when non-empty; purely informational fields (headers, colours, velocities, workspace bounds) are ignored;
fields that no MoveIt message has are errors (they are usually typos).
"""

from __future__ import annotations

import math
from collections.abc import Collection

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.moveit._fields import Field
from tamp_cli.moveit.messages import (
    DIMENSION_COUNT,
    CollisionObject,
    JointConstraint,
    Pose,
    PrimitiveType,
    SolidPrimitive,
)

#: A quaternion whose norm is within this of 1 is normalized; any other is an error.
QUAT_NORM_TOLERANCE = 1e-3

# shape_msgs/SolidPrimitive type constants, for files that store the integer.
_PRIMITIVE_CODES: dict[int, str] = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone", 5: "prism"}
_KINDS: dict[str, PrimitiveType] = {"box": "box", "cylinder": "cylinder", "sphere": "sphere"}
_SUPPORTED = "supported: box, cylinder, sphere"

_COLLISION_OBJECT_KEYS = {
    "header", "pose", "id", "type", "primitives", "primitive_poses", "meshes", "mesh_poses", "planes",
    "plane_poses", "subframe_names", "subframe_poses", "operation",
}  # fmt: skip
_ROBOT_STATE_KEYS = {"joint_state", "multi_dof_joint_state", "attached_collision_objects", "is_diff"}
_JOINT_STATE_KEYS = {"header", "name", "position", "velocity", "effort"}
_MULTI_DOF_KEYS = {"header", "joint_names", "transforms", "twist", "wrench"}
_CONSTRAINTS_KEYS = {
    "name", "joint_constraints", "position_constraints", "orientation_constraints", "visibility_constraints",
}  # fmt: skip
_JOINT_CONSTRAINT_KEYS = {"joint_name", "position", "tolerance_above", "tolerance_below", "weight"}


def nonempty(field: Field | None) -> bool:
    """True if ``field`` is present and a non-empty list."""
    return field is not None and field.length() > 0


def vec3(field: Field) -> Vec3:
    """A ``geometry_msgs/Point`` or ``Vector3`` [m]: ``[x, y, z]`` or ``{x, y, z}``."""
    if isinstance(field.value, dict):
        field.check_keys({"x", "y", "z"}, "a 3-vector")
        x, y, z = (field.get(k).number() for k in ("x", "y", "z"))
    else:
        x, y, z = field.numbers(3, "x, y, z")
    return (x, y, z)


def quat(field: Field) -> Quat:
    """A ``geometry_msgs/Quaternion``: ``[x, y, z, w]`` or ``{x, y, z, w}``, normalized."""
    if isinstance(field.value, dict):
        field.check_keys({"x", "y", "z", "w"}, "a quaternion")
        q = tuple(field.get(k).number() for k in ("x", "y", "z", "w"))
    else:
        q = field.numbers(4, "quaternion x, y, z, w")
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) > QUAT_NORM_TOLERANCE:
        field.fail(f"quaternion norm is {norm:.6g}, expected 1 (within {QUAT_NORM_TOLERANCE:g})")
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def pose(field: Field) -> Pose:
    """A ``geometry_msgs/Pose`` (``position`` [m], ``orientation``)."""
    field.check_keys({"position", "orientation"}, "geometry_msgs/Pose")
    return Pose(vec3(field.get("position")), quat(field.get("orientation")))


def transform(field: Field) -> Pose:
    """A ``geometry_msgs/Transform`` (``translation`` [m], ``rotation``)."""
    field.check_keys({"translation", "rotation"}, "geometry_msgs/Transform")
    return Pose(vec3(field.get("translation")), quat(field.get("rotation")))


def require_identity(field: Field, what: str) -> None:
    """Reject a non-identity transform: tamp assumes the robot base at the world origin."""
    if not transform(field).is_identity():
        field.fail(f"non-identity {what} is not supported (the robot base must be at the world origin)")


def joint_name(field: Field, joint_names: Collection[str] | None) -> str:
    """A joint name, checked against ``joint_names`` if given."""
    name = field.string()
    if joint_names is not None and name not in joint_names:
        field.fail(f"unknown joint {name!r} (valid: {', '.join(joint_names)})")
    return name


def robot_state(field: Field, joint_names: Collection[str] | None) -> dict[str, float]:
    """A ``moveit_msgs/RobotState``: joint positions by name [rad or m], in file order."""
    field.check_keys(_ROBOT_STATE_KEYS, "moveit_msgs/RobotState")
    attached = field.opt("attached_collision_objects")
    if attached is not None and nonempty(attached):
        attached.fail("attached collision objects are not supported")
    multi = field.opt("multi_dof_joint_state")
    if multi is not None:
        multi.check_keys(_MULTI_DOF_KEYS, "sensor_msgs/MultiDOFJointState")
        names = multi.opt("joint_names")
        transforms = multi.opt("transforms")
        n_names = names.length() if names is not None else 0
        n_transforms = transforms.length() if transforms is not None else 0
        if n_names != n_transforms and transforms is not None:
            transforms.fail(f"expected {n_names} transforms (one per joint name), got {n_transforms}")
        for item in transforms.items() if transforms is not None else ():
            require_identity(item, "multi-DOF joint transform")
    positions: dict[str, float] = {}
    joints = field.opt("joint_state")
    if joints is None:
        return positions
    joints.check_keys(_JOINT_STATE_KEYS, "sensor_msgs/JointState")
    name_field = joints.opt("name")
    names_list = [joint_name(f, joint_names) for f in name_field.items()] if name_field is not None else []
    position_field = joints.opt("position")
    values = position_field.numbers() if position_field is not None else ()
    if len(values) != len(names_list):
        (position_field or joints).fail(f"expected {len(names_list)} positions (one per name), got {len(values)}")
    for i, (name, value) in enumerate(zip(names_list, values, strict=True)):
        if name in positions:
            Field(joints.doc, name, (*joints.loc, "name", i)).fail(f"joint {name!r} is listed twice")
        positions[name] = value
    return positions


def primitive(field: Field, pose_field: Field) -> SolidPrimitive:
    """A ``shape_msgs/SolidPrimitive`` with its pose from ``primitive_poses``."""
    field.check_keys({"type", "dimensions", "polygon"}, "shape_msgs/SolidPrimitive")
    type_field = field.get("type")
    raw = type_field.value
    name = _PRIMITIVE_CODES.get(raw, str(raw)) if isinstance(raw, int) and not isinstance(raw, bool) else raw
    kind = _KINDS.get(name.lower()) if isinstance(name, str) else None
    if kind is None:
        type_field.fail(f"unsupported primitive type {name!r} ({_SUPPORTED})")
    meaning = {"box": "full edge lengths x, y, z", "cylinder": "height, radius", "sphere": "radius"}[kind]
    dims_field = field.get("dimensions")
    dims = dims_field.numbers(DIMENSION_COUNT[kind], f"{kind}: {meaning}")
    for i, d in enumerate(dims):
        if d <= 0:
            Field(field.doc, d, (*dims_field.loc, i)).fail(f"{kind} dimension must be > 0 m, got {d}")
    return SolidPrimitive(kind, dims, pose(pose_field))


def collision_object(field: Field) -> CollisionObject:
    """A ``moveit_msgs/CollisionObject`` that ADDs primitives."""
    field.check_keys(_COLLISION_OBJECT_KEYS, "moveit_msgs/CollisionObject")
    object_id = field.get("id").string()
    if not object_id:
        field.get("id").fail("expected a non-empty object id")
    operation = field.opt("operation")
    if operation is not None and operation.value not in (0, "ADD", "add"):
        operation.fail(f"operation {operation.value!r} is not supported (only ADD = 0 in a full scene)")
    for key, what in (("meshes", "mesh"), ("planes", "plane")):
        shapes = field.opt(key)
        if shapes is not None and nonempty(shapes):
            shapes.fail(f"{what} geometry is not supported ({_SUPPORTED} primitives)")
    frame_id = ""
    header = field.opt("header")
    if header is not None:
        frame = header.opt("frame_id")
        frame_id = frame.string() if frame is not None else ""
    prims = field.get("primitives")
    poses = field.get("primitive_poses")
    if prims.length() == 0:
        prims.fail("collision object has no primitives")
    if poses.length() != prims.length():
        poses.fail(f"expected {prims.length()} poses (one per primitive), got {poses.length()}")
    shapes_out = tuple(primitive(p, q) for p, q in zip(prims.items(), poses.items(), strict=True))
    pose_field = field.opt("pose")
    return CollisionObject(object_id, shapes_out, pose(pose_field) if pose_field else None, frame_id)


def allowed_collisions(field: Field) -> frozenset[tuple[str, str]]:
    """A ``moveit_msgs/AllowedCollisionMatrix``: the sorted name pairs whose entry is true."""
    field.check_keys(
        {"entry_names", "entry_values", "default_entry_names", "default_entry_values"},
        "moveit_msgs/AllowedCollisionMatrix",
    )
    defaults = field.opt("default_entry_values")
    for item in defaults.items() if defaults is not None else ():
        if item.boolean():
            item.fail("default entries that allow collisions with everything are not supported")
    names_field = field.opt("entry_names")
    names = names_field.strings() if names_field is not None else ()
    for i, name in enumerate(names):
        if name in names[:i]:
            Field(field.doc, name, (*field.loc, "entry_names", i)).fail(f"name {name!r} is listed twice")
    n = len(names)
    rows_field = field.opt("entry_values")
    if rows_field is None:
        if n:
            field.get("entry_values")  # raises: required field is missing
        return frozenset()
    if rows_field.length() != n:
        rows_field.fail(f"expected {n} rows (one per entry name), got {rows_field.length()}")
    rows_out: list[tuple[bool, ...]] = []
    for row in rows_field.items():
        if isinstance(row.value, dict):  # the message form: {enabled: [...]}
            row.check_keys({"enabled"}, "moveit_msgs/AllowedCollisionEntry")
            row = row.get("enabled")
        if row.length() != n:
            row.fail(f"expected {n} values (one per entry name), got {row.length()}")
        rows_out.append(tuple(cell.boolean() for cell in row.items()))
    pairs: set[tuple[str, str]] = set()
    for i in range(n):
        for j in range(i + 1, n):
            if rows_out[i][j] != rows_out[j][i]:
                Field(field.doc, None, (*rows_field.loc, j, i)).fail(
                    f"matrix is not symmetric: ({names[i]}, {names[j]}) is {rows_out[i][j]} "
                    f"but ({names[j]}, {names[i]}) is {rows_out[j][i]}"
                )
            if rows_out[i][j]:
                a, b = sorted((names[i], names[j]))
                pairs.add((a, b))
    return frozenset(pairs)


def goal(field: Field, joint_names: Collection[str] | None) -> dict[str, JointConstraint]:
    """``goal_constraints`` of a request: exactly one set with joint constraints only."""
    count = field.length()
    if count == 0:
        field.fail("no goal: expected one set of joint constraints")
    if count > 1:
        field.fail(f"{count} alternative goals; only one goal is supported")
    constraints = next(field.items())
    constraints.check_keys(_CONSTRAINTS_KEYS, "moveit_msgs/Constraints")
    for key in ("position_constraints", "orientation_constraints", "visibility_constraints"):
        other = constraints.opt(key)
        if other is not None and nonempty(other):
            other.fail("only joint-space goals are supported")
    joints = constraints.opt("joint_constraints")
    if joints is None or joints.length() == 0:
        (joints or constraints).fail("no joint goal: expected joint_constraints")
    out: dict[str, JointConstraint] = {}
    for item in joints.items():
        item.check_keys(_JOINT_CONSTRAINT_KEYS, "moveit_msgs/JointConstraint")
        name = joint_name(item.get("joint_name"), joint_names)
        if name in out:
            item.get("joint_name").fail(f"joint {name!r} is constrained twice")
        tolerances = []
        for key in ("tolerance_above", "tolerance_below"):
            tol = item.opt(key)
            value = tol.number() if tol is not None else 0.0
            if tol is not None and value < 0:
                tol.fail(f"tolerance must be >= 0, got {value}")
            tolerances.append(value)
        weight = item.opt("weight")
        out[name] = JointConstraint(
            name, item.get("position").number(), tolerances[0], tolerances[1],
            weight.number() if weight is not None else 1.0,
        )  # fmt: skip
    return out


def no_path_constraints(field: Field | None) -> None:
    """Reject ``path_constraints`` (a ``Constraints``) or ``trajectory_constraints`` with any content."""
    if field is None or not isinstance(field.value, dict):
        return
    for key in ("joint_constraints", "position_constraints", "orientation_constraints",
                "visibility_constraints", "constraints"):  # fmt: skip
        inner = field.opt(key)
        if inner is not None and nonempty(inner):
            inner.fail("path and trajectory constraints are not supported")
