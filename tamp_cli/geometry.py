"""Plain geometric descriptions shared by the scenario builder, the MoveIt loader and the world.

These are data only (no PyBullet): a :class:`WorldSpec` says what static obstacles exist and where the
robot stands; :class:`tamp_cli.world` turns it into PyBullet bodies.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
IDENTITY_QUAT: Quat = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Primitive:
    """One collision body.

    Attributes:
        name: unique identifier (used in collision reports).
        kind: ``box`` (``size_m`` = full extents x y z), ``cylinder`` (``radius_m``, ``height_m``, axis
            along local z) or ``urdf`` (``urdf_path`` relative to pybullet_data, ``scale``).
        position_m: centre of the body [m] for box and cylinder (geometric centre); the URDF base frame
            origin for urdf.
        quat_xyzw: orientation, x y z w.
        movable: True for objects the robot may grasp (they get mass in physics).
        mass_kg: mass used in physics [kg]; 0 for static bodies.
    """

    name: str
    kind: Literal["box", "cylinder", "urdf"]
    position_m: Vec3
    quat_xyzw: Quat = IDENTITY_QUAT
    size_m: Vec3 | None = None
    radius_m: float | None = None
    height_m: float | None = None
    urdf_path: str | None = None
    scale: float = 1.0
    movable: bool = False
    mass_kg: float = 0.0
    rgba: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)


@dataclass(frozen=True)
class WorldSpec:
    """Everything a world needs: the robot's base pose and the bodies around it.

    Attributes:
        base_position_m / base_quat_xyzw: pose of ``panda_link0`` in the world.
        bodies: obstacles and objects.
        finger_opening_m: width of each finger joint [m] (pybullet_data limits it to 0.04; MotionBenchMaker
            problems assume 0.065).
        joint4_upper_rad: upper bound of joint 4 [rad] (datasheet -0.0698; MotionBenchMaker uses 0.0873).
        allowed_pairs: extra robot link-name pairs exempt from self-collision checks.
        floor: add a floor plane at z = 0.
    """

    base_position_m: Vec3 = (0.0, 0.0, 0.0)
    base_quat_xyzw: Quat = IDENTITY_QUAT
    bodies: tuple[Primitive, ...] = ()
    finger_opening_m: float = 0.04
    joint4_upper_rad: float = -0.0698
    allowed_pairs: tuple[tuple[str, str], ...] = field(default_factory=tuple)
    floor: bool = True
