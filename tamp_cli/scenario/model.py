"""The scenario format, declared once as typed pydantic models.

Conventions (see docs/scenario-format.md):

* lengths in metres (keys end in ``_m``), angles in radians (``_rad``), masses in kilograms (``_kg``),
  times in seconds (``_s``);
* orientations are unit quaternions in x, y, z, w order (key ``quat_xyzw``);
* the world frame has z up and the floor at z = 0;
* unknown keys are rejected everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from tamp_cli.scenario import limits
from tamp_cli.scenario.types import (
    BodyLength,
    BodySize3,
    Clearance,
    Coordinate,
    Count,
    FaultOffset,
    Fraction,
    JointValue,
    Mass,
    Name,
    ParamName,
    ParamValue,
    QuatComponent,
    Seed,
    TableLength,
    TableSize3,
    Text,
    TimeLimit,
    UrdfScale,
    Vec3,
)
from tamp_cli.scenario.urdf import resolve_urdf

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class ValidationContext:
    """What validation needs to know besides the data: the folder of the scenario file (for URDFs)."""

    scenario_dir: Path | None = None


class StrictModel(BaseModel):
    """Base for every scenario model: unknown keys are an error, values are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class Pose(StrictModel):
    """A rigid pose in the world frame."""

    position_m: Vec3 = Field(description="position [m], x y z")
    quat_xyzw: tuple[QuatComponent, QuatComponent, QuatComponent, QuatComponent] = Field(
        default=(0.0, 0.0, 0.0, 1.0), description="orientation as a unit quaternion, x y z w order"
    )

    @field_validator("quat_xyzw")
    @classmethod
    def _unit_quaternion(cls, q: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        norm = math.sqrt(sum(c * c for c in q))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"must be a unit quaternion (x, y, z, w); its norm is {norm:.4g}")
        x, y, z, w = (c / norm for c in q)
        return (x, y, z, w)


class RobotSpec(StrictModel):
    """The arm. Only the Franka Panda of pybullet_data (``franka_panda/panda.urdf``) is supported."""

    model: Literal["franka_panda"] = Field(description="robot model; resolved to pybullet_data's URDF")
    base_pose: Pose = Field(description="pose of panda_link0 [m]")
    home_joints_rad: tuple[JointValue, JointValue, JointValue, JointValue, JointValue, JointValue, JointValue] = Field(
        default=(0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785),
        description="home configuration of the 7 arm joints [rad]; every motion starts here",
    )


class WipeArea(StrictModel):
    """The rectangle of the table top that the sponge must cover (axis-aligned in the world frame)."""

    center_xy_m: tuple[Coordinate, Coordinate] = Field(description="centre of the area [m], world x y")
    size_xy_m: tuple[TableLength, TableLength] = Field(description="extent of the area [m], x y")


class TableSpec(StrictModel):
    """A table: a top slab on legs that stand on the floor."""

    name: Name
    size_m: TableSize3 = Field(description="top slab extents [m]: length x, width y, thickness z")
    pose: Pose = Field(description="centre of the top surface [m]; its z is the table height")
    wipe_area: WipeArea | None = Field(default=None, description="area to wipe; the whole top surface when omitted")


class BinSpec(StrictModel):
    """An open box with walls, standing on the floor or on the table."""

    name: Name
    size_m: BodySize3 = Field(description="outer extents [m]: x, y, height z")
    wall_thickness_m: BodyLength = Field(default=0.01, description="wall and bottom thickness [m]")
    pose: Pose = Field(description="centre of the bin's bottom face [m]; must rest on the floor or table")

    @model_validator(mode="after")
    def _walls_fit(self) -> BinSpec:
        if 2 * self.wall_thickness_m >= min(self.size_m[0], self.size_m[1]):
            raise ValueError("wall_thickness_m: two walls must be thinner than the bin's x and y size")
        return self


class BoxShape(StrictModel):
    """A solid box."""

    kind: Literal["box"]
    size_m: BodySize3 = Field(description="extents [m]: x, y, z")


class CylinderShape(StrictModel):
    """A solid upright cylinder (axis along the object's z)."""

    kind: Literal["cylinder"]
    radius_m: BodyLength
    height_m: BodyLength


class UrdfShape(StrictModel):
    """A URDF model: one shipped with pybullet_data (``tray/traybox.urdf``) or one next to the scenario file."""

    kind: Literal["urdf"]
    path: Text = Field(
        description="path relative to pybullet_data (looked up first) or to the scenario file's folder, "
        "e.g. tray/traybox.urdf; resolved on load (an absolute path when the file is next to the scenario)"
    )
    scale: UrdfScale = Field(default=1.0, description="global scaling factor")
    size_m: BodySize3 = Field(description="bounding box of the scaled model [m], used for placement and grasps")

    @field_validator("path")
    @classmethod
    def _readable_urdf(cls, path: str, info: ValidationInfo) -> str:
        context = info.context
        scenario_dir = context.scenario_dir if isinstance(context, ValidationContext) else None
        return resolve_urdf(path, scenario_dir)


Shape = Annotated[BoxShape | CylinderShape | UrdfShape, Field(discriminator="kind")]


def shape_size(shape: BoxShape | CylinderShape | UrdfShape) -> Vec3:
    """Axis-aligned extents [m] of a shape in its own frame."""
    if isinstance(shape, CylinderShape):
        return (2 * shape.radius_m, 2 * shape.radius_m, shape.height_m)
    return shape.size_m


class ObjectSpec(StrictModel):
    """A movable object that the gripper picks and places into a bin."""

    name: Name
    shape: Shape
    pose: Pose = Field(description="centre of the object's bottom face [m]")
    mass_kg: Mass = Field(description="mass [kg]")
    after: tuple[Name, ...] = Field(
        default=(),
        max_length=limits.MAX_OBJECTS,
        description="objects that must be in their bins before this one may be picked",
    )
    rests_on: Name | None = Field(
        default=None,
        description="the object this one rests on or in (a mug inside a tray); its pose may then lie within "
        "that object's bounding box, e.g. on a tray's floor below the rim",
    )


class SpongeSpec(StrictModel):
    """The wiping tool: a box the robot picks up, wipes with, and puts back."""

    name: Name = "sponge"
    size_m: BodySize3 = Field(default=(0.08, 0.05, 0.03), description="extents [m]: x, y, z")
    pose: Pose = Field(description="centre of the sponge's bottom face [m] where it waits")
    mass_kg: Mass = 0.05


class ToolsSpec(StrictModel):
    """The tools: the gripper grasps objects, the sponge wipes."""

    gripper: Name = Field(default="l_gripper", description="name of the Panda hand in the task plan")
    sponge: SpongeSpec


class WipeGoal(StrictModel):
    """Goal: the table is clean, which needs a wipe with the sponge."""

    table: Name
    after: Annotated[tuple[Name, ...], Field(max_length=limits.MAX_OBJECTS)] | Literal["all"] = Field(
        default="all", description="objects that must be in bins before wiping; 'all' = every object"
    )


class GoalsSpec(StrictModel):
    """What must hold at the end."""

    in_bin: dict[Name, Name] = Field(
        default_factory=dict, max_length=limits.MAX_OBJECTS, description="object name -> bin name"
    )
    clean: WipeGoal | None = Field(default=None, description="wipe this table (omit for no wiping)")


class PlanningSpec(StrictModel):
    """Planning settings; the CLI options of the same name override them."""

    planner: Annotated[str, Field(max_length=limits.MAX_NAME_CHARS)] = Field(
        default="psbirrt", description="motion planner name (see `tamp planners`)"
    )
    time_limit_s: TimeLimit = Field(default=5.0, description="time limit per motion query [s]")
    seed: Seed = Field(default=0, description=f"seed of every random generator, 0 to {limits.MAX_SEED}")
    params: dict[ParamName, ParamValue] = Field(
        default_factory=dict,
        max_length=limits.MAX_PARAMS,
        description="planner settings, as for `--param NAME=VALUE`",
    )
    clearance_m: Clearance = Field(
        default=limits.DEFAULT_CLEARANCE_M,
        description="planning clearance [m]: the distance every unallowed pair keeps in a motion query, less "
        "where an endpoint is closer (docs/safety.md); 0 = the tolerance only",
    )


class SlipFault(StrictModel):
    """Injected fault: ``object`` slips out of the gripper during its first transfer to a bin."""

    kind: Literal["slip"]
    object: Name
    at_fraction: Fraction = Field(
        default=0.3, description="fraction of the transfer path (by joint-space length) at which it slips"
    )


class ReleaseOffsetFault(StrictModel):
    """Injected fault: the first release of ``object`` happens ``offset_m`` away from the planned spot."""

    kind: Literal["release_offset"]
    object: Name
    offset_m: tuple[FaultOffset, FaultOffset, FaultOffset] = Field(
        description=f"displacement of the release point [m], world x y z, each within ±{limits.MAX_FAULT_OFFSET_M:g}"
    )


Fault = Annotated[SlipFault | ReleaseOffsetFault, Field(discriminator="kind")]


class ExpectSpec(StrictModel):
    """What the shipped test catalogue expects of this scenario (ignored by `tamp plan`)."""

    outcome: Literal["success", "bad_input", "no_plan"] = "success"
    plan_length: Count | None = None
    replans: Count | None = Field(default=None, description="how many times the run must go back to the task planner")
    message_contains: Text | None = None


class Scenario(StrictModel):
    """A complete table-cleaning scenario (format version 1)."""

    schema_: Literal[1] = Field(alias="schema", description="format version; must be 1")
    name: Name
    description: Text = ""
    robot: RobotSpec
    table: TableSpec
    bins: tuple[BinSpec, ...] = Field(min_length=1, max_length=limits.MAX_BINS)
    objects: tuple[ObjectSpec, ...] = Field(default=(), max_length=limits.MAX_OBJECTS)
    tools: ToolsSpec
    goals: GoalsSpec
    planning: PlanningSpec = Field(default_factory=PlanningSpec)
    faults: tuple[Fault, ...] = Field(
        default=(),
        max_length=limits.MAX_FAULTS,
        description="faults injected during execution, each once (for testing the replanning)",
    )
    expect: ExpectSpec = Field(default_factory=ExpectSpec)

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    @field_validator("schema_", mode="before")
    @classmethod
    def _schema_is_the_integer_one(cls, value: Any) -> Any:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected the integer 1, got {value!r}"[:120])
        return value

    def object_names(self) -> list[str]:
        """Names of the movable objects, in file order."""
        return [o.name for o in self.objects]

    def bin_names(self) -> list[str]:
        """Names of the bins, in file order."""
        return [b.name for b in self.bins]

    def wipe_after(self) -> tuple[str, ...]:
        """Objects that must be in bins before wiping (resolves ``after: all``)."""
        if self.goals.clean is None:
            return ()
        after = self.goals.clean.after
        return tuple(self.object_names()) if after == "all" else after
