"""Typed, immutable versions of the subset of ``moveit_msgs`` that tamp reads.

Only what changes the planning problem is kept. Units follow ROS: positions in metres, joint values in
radians (revolute) or metres (prismatic, e.g. the Panda fingers), durations in seconds, and quaternions in
x y z w order. Every quaternion held here has unit norm (the loader normalizes or rejects).

Dimension conventions are MoveIt's (``shape_msgs/SolidPrimitive``):

* ``box``: ``dimensions = [x, y, z]``, the full edge lengths [m];
* ``cylinder``: ``dimensions = [height, radius]`` [m], axis along the local z axis, centred on its pose;
* ``sphere``: ``dimensions = [radius]`` [m].
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from tamp_cli.geometry import IDENTITY_QUAT, Quat, Vec3

PrimitiveType = Literal["box", "cylinder", "sphere"]

#: Number of ``dimensions`` each supported primitive type takes.
DIMENSION_COUNT: Mapping[PrimitiveType, int] = {"box": 3, "cylinder": 2, "sphere": 1}


def quat_multiply(a: Quat, b: Quat) -> Quat:
    """Hamilton product ``a * b`` of two x y z w quaternions (rotation ``b`` first, then ``a``)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_rotate(q: Quat, v: Vec3) -> Vec3:
    """Rotate vector ``v`` by the unit x y z w quaternion ``q``."""
    x, y, z, w = q
    # v' = v + 2 w (u x v) + 2 u x (u x v), with u the vector part of q.
    tx = 2.0 * (y * v[2] - z * v[1])
    ty = 2.0 * (z * v[0] - x * v[2])
    tz = 2.0 * (x * v[1] - y * v[0])
    return (
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    )


@dataclass(frozen=True)
class Pose:
    """A rigid transform (``geometry_msgs/Pose``).

    Attributes:
        position_m: translation [m].
        quat_xyzw: unit quaternion, x y z w.
    """

    position_m: Vec3 = (0.0, 0.0, 0.0)
    quat_xyzw: Quat = IDENTITY_QUAT

    def compose(self, child: Pose) -> Pose:
        """Return ``self * child``: ``child`` expressed in the frame that ``self`` is expressed in."""
        offset = quat_rotate(self.quat_xyzw, child.position_m)
        position = (
            self.position_m[0] + offset[0],
            self.position_m[1] + offset[1],
            self.position_m[2] + offset[2],
        )
        quat = quat_multiply(self.quat_xyzw, child.quat_xyzw)
        norm = math.sqrt(sum(c * c for c in quat))
        return Pose(position, (quat[0] / norm, quat[1] / norm, quat[2] / norm, quat[3] / norm))

    def is_identity(self, tolerance: float = 1e-9) -> bool:
        """True if the translation is zero and the rotation is the identity, within ``tolerance``."""
        # q and -q are the same rotation.
        return all(abs(c) <= tolerance for c in self.position_m) and all(
            abs(c) <= tolerance for c in self.quat_xyzw[:3]
        )


@dataclass(frozen=True)
class SolidPrimitive:
    """One primitive shape of a collision object, with its pose.

    Attributes:
        type: ``box``, ``cylinder`` or ``sphere``.
        dimensions: MoveIt's positional dimensions [m] (see the module docstring), all > 0.
        pose: pose of the shape's centre, in the frame given by :attr:`CollisionObject.pose` if that is set,
            else in the object's header frame.
    """

    type: PrimitiveType
    dimensions: tuple[float, ...]
    pose: Pose = Pose()

    @property
    def size_m(self) -> Vec3:
        """Full edge lengths x y z of a box [m]."""
        if self.type != "box":
            raise ValueError(f"size_m is defined for boxes, not {self.type}")
        return (self.dimensions[0], self.dimensions[1], self.dimensions[2])

    @property
    def height_m(self) -> float:
        """Height of a cylinder along its local z axis [m]."""
        if self.type != "cylinder":
            raise ValueError(f"height_m is defined for cylinders, not {self.type}")
        return self.dimensions[0]

    @property
    def radius_m(self) -> float:
        """Radius of a cylinder or sphere [m]."""
        if self.type == "cylinder":
            return self.dimensions[1]
        if self.type == "sphere":
            return self.dimensions[0]
        raise ValueError("radius_m is defined for cylinders and spheres, not boxes")


@dataclass(frozen=True)
class CollisionObject:
    """A world object made of primitives (``moveit_msgs/CollisionObject`` with operation ADD).

    Attributes:
        id: the object's name, unique in its scene.
        primitives: its shapes, each with the pose from ``primitive_poses``.
        pose: the object's own pose (``pose`` field), or None if the message has none; when set, each
            primitive's pose is relative to it.
        frame_id: ``header.frame_id`` the poses are expressed in (``""`` means the planning frame).
    """

    id: str
    primitives: tuple[SolidPrimitive, ...]
    pose: Pose | None = None
    frame_id: str = ""

    def resolved_primitives(self) -> tuple[SolidPrimitive, ...]:
        """The primitives with poses in the header frame: each composed with :attr:`pose` if it is set."""
        if self.pose is None:
            return self.primitives
        base = self.pose
        return tuple(SolidPrimitive(p.type, p.dimensions, base.compose(p.pose)) for p in self.primitives)


@dataclass(frozen=True)
class PlanningScene:
    """A complete (non-diff) ``moveit_msgs/PlanningScene``.

    Attributes:
        name: the scene's name (often empty).
        robot_model_name: e.g. ``panda``.
        collision_objects: the world's objects, in file order.
        allowed_collisions: exempt name pairs from the allowed collision matrix (entries that are true),
            each pair sorted alphabetically; a link's entry with itself is left out.
        joint_positions: ``robot_state.joint_state`` by joint name [rad or m].
        source: the file the scene was read from ("" if built in code); used in error messages.
    """

    name: str
    robot_model_name: str
    collision_objects: tuple[CollisionObject, ...]
    allowed_collisions: frozenset[tuple[str, str]]
    joint_positions: Mapping[str, float]
    source: str = ""

    def object(self, object_id: str) -> CollisionObject:
        """Return the collision object named ``object_id``.

        Raises:
            KeyError: no such object.
        """
        for obj in self.collision_objects:
            if obj.id == object_id:
                return obj
        raise KeyError(object_id)


@dataclass(frozen=True)
class JointConstraint:
    """A joint goal (``moveit_msgs/JointConstraint``): ``position - tolerance_below <= q <= position +
    tolerance_above``.

    Attributes:
        joint_name: the joint.
        position: target value [rad or m].
        tolerance_above / tolerance_below: allowed deviation [rad or m], >= 0.
        weight: MoveIt's importance weight (informational).
    """

    joint_name: str
    position: float
    tolerance_above: float = 0.0
    tolerance_below: float = 0.0
    weight: float = 1.0


@dataclass(frozen=True)
class MotionPlanRequest:
    """A joint-space ``moveit_msgs/MotionPlanRequest``.

    Attributes:
        group_name: the planning group, e.g. ``panda_arm``.
        start_positions: ``start_state.joint_state`` by joint name [rad or m]; may be empty (MoveIt then
            starts from the current state).
        goal_constraints: the single goal's joint constraints by joint name, in file order.
        planner_id / allowed_planning_time_s / num_planning_attempts: the settings the file's author used
            with MoveIt [s for the time]; informational, not requirements.
        source: the file the request was read from ("" if built in code); used in error messages.
    """

    group_name: str
    start_positions: Mapping[str, float]
    goal_constraints: Mapping[str, JointConstraint]
    planner_id: str = ""
    allowed_planning_time_s: float = 0.0
    num_planning_attempts: int = 0
    source: str = ""
