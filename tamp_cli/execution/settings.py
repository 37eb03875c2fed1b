"""Settings of physics execution: control rates, speed scaling, gains, gripper and settling limits."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from tamp_cli.motion.trajectory import SegmentKind


@dataclass(frozen=True)
class ExecutionSettings:
    """How :class:`~tamp_cli.execution.executor.PhysicsExecutor` runs segments.

    Speeds are fractions of the Panda datasheet limits
    (:data:`~tamp_cli.execution.profile.PANDA_MAX_VELOCITY_RAD_S` and ``..._ACCELERATION_RAD_S2``).

    Attributes:
        time_step_s: physics step [s] (240 Hz, PyBullet's default).
        gravity_mps2: gravity along world z [m/s²].
        free_speed_scale / cartesian_speed_scale / wipe_speed_scale: velocity-limit fraction for
            FREE, CARTESIAN and WIPE segments (also used for CLOSE/OPEN pre-moves: cartesian).
        accel_scale: acceleration-limit fraction (all kinds).
        corner_blend_s: time in which a waypoint's velocity jump is absorbed [s] (see ``profile``).
        position_gain / velocity_gain: PyBullet POSITION_CONTROL gains (``positionGains``, ``velocityGains``).
        settle_tolerance_rad: a segment has settled when every arm joint is this close to its end [rad]
            and moves slower than ``settle_speed_rad_s``.
        settle_speed_rad_s: see ``settle_tolerance_rad`` [rad/s].
        settle_max_steps: bound on settling steps after a segment (0.5 s at 240 Hz).
        start_tolerance_rad: a segment whose first waypoint is further than this from the arm's actual
            configuration gets the actual configuration prepended (a smooth move, never a jump) [rad].
        finger_speed_m_s: finger joint speed when opening or closing [m/s] (URDF limit 0.2).
        finger_force_n: finger motor force while closing or opening [N] (URDF effort 20).
        grip_force_n: finger force that holds a grasped object [N].
        grip_squeeze_m: the holding target is this far inside the finger position at first contact [m].
        min_finger_opening_m: closing stops here when a finger has touched nothing [m].
        grasp_max_steps: bound on closing steps (2 s).
        grasp_settle_steps: steps held after the constraint is made, before the next segment (0.1 s).
        release_max_steps: bound on steps waiting for a released object to come to rest (3 s).
        rest_speed_m_s / rest_angular_speed_rad_s: an object is at rest below both speeds, for
            ``rest_steps`` consecutive steps.
        rest_steps: see above.
        constraint_max_force_n: force limit of the hand–object fixed constraint [N].
        object_friction: lateral friction of movable objects and fingers (Bullet's default is 0.5).
        object_spinning_friction / object_rolling_friction: torsional and rolling friction [m].
        object_damping: linear and angular damping of movable objects (Bullet's default 0.04).
        touch_distance_m: a contact point counts when Bullet's distance is below this [m] (touching).
        contact_every_steps: contacts are checked every k physics steps.
        audit_every_steps: the audit (:mod:`.audit`) replays every k-th physics step (1: the physics rate).
        coverage_cell_m: wipe coverage grid cell size [m].
        coverage_tolerance_m: a cell is wiped when the sponge's bottom is at most this far above the table
            top over it [m].
    """

    time_step_s: float = 1.0 / 240.0
    gravity_mps2: float = -9.81
    free_speed_scale: float = 0.5
    cartesian_speed_scale: float = 0.2
    wipe_speed_scale: float = 0.15
    accel_scale: float = 0.5
    corner_blend_s: float = 0.02
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    settle_tolerance_rad: float = 1e-3
    settle_speed_rad_s: float = 0.02
    settle_max_steps: int = 120
    start_tolerance_rad: float = 1e-3
    finger_speed_m_s: float = 0.05
    finger_force_n: float = 20.0
    grip_force_n: float = 10.0
    grip_squeeze_m: float = 0.002
    min_finger_opening_m: float = 0.001
    grasp_max_steps: int = 480
    grasp_settle_steps: int = 24
    release_max_steps: int = 720
    rest_speed_m_s: float = 0.005
    rest_angular_speed_rad_s: float = 0.05
    rest_steps: int = 12
    constraint_max_force_n: float = 200.0
    object_friction: float = 0.8
    object_spinning_friction: float = 0.001
    object_rolling_friction: float = 0.0001
    object_damping: float = 0.04
    touch_distance_m: float = 1e-4
    contact_every_steps: int = 1
    audit_every_steps: int = 1
    coverage_cell_m: float = 0.005
    coverage_tolerance_m: float = 0.003

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "gravity_mps2":
                if not math.isfinite(value):
                    raise ValueError("`gravity_mps2` must be finite")
                continue
            if f.name in ("object_spinning_friction", "object_rolling_friction", "object_damping", "grip_squeeze_m"):
                if not value >= 0:
                    raise ValueError(f"`{f.name}` must be >= 0; got {value}")
                continue
            if not value > 0:
                raise ValueError(f"`{f.name}` must be > 0; got {value}")
        for name in ("free_speed_scale", "cartesian_speed_scale", "wipe_speed_scale", "accel_scale", "position_gain"):
            if getattr(self, name) > 1.0:
                raise ValueError(f"`{name}` must be within (0, 1]; got {getattr(self, name)}")

    def speed_scale(self, kind: SegmentKind) -> float:
        """Velocity-limit fraction for a segment kind (gripper pre-moves count as Cartesian)."""
        if kind is SegmentKind.FREE:
            return self.free_speed_scale
        if kind is SegmentKind.WIPE:
            return self.wipe_speed_scale
        return self.cartesian_speed_scale
