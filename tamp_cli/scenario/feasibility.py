"""Scenes that cannot work, refused at load: what the robot, its gripper and the bins make impossible.

These checks run after the geometric ones (:mod:`.checks`), so every body already stands upright on the
floor, the table or another object. Each failure names the key path of the body at fault and the sizes
involved. The rules, each generous (a scene is refused only when no plan could succeed):

* the robot's base stands upright on the floor or on the table top (not floating, sunk or tilted), and no
  bin, object or sponge stands on its footprint;
* every body lies within :data:`~tamp_cli.scenario.limits.MAX_DISTANCE_FROM_BASE_M` of the base, and the
  table top is at most :data:`~tamp_cli.scenario.limits.MAX_TABLE_HEIGHT_M` high;
* no floor bin stands under the table top (its centre under the slab), none intersects a leg;
* the home configuration is within the Panda's joint limits;
* a box or cylinder object, and the sponge, is narrow enough for the gripper in some direction;
* each object fits into its goal bin in some orientation (Carver's rectangle-in-rectangle condition)
  and is not so tall that its centre would stay above the rim;
* an object without a bin goal does not stand in the area to wipe.

Whether the home configuration collides is checked in :mod:`.startcheck`, which needs the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tamp_cli.errors import ScenarioError
from tamp_cli.scenario import limits
from tamp_cli.scenario.checks import (
    OVERLAP_TOLERANCE_M,
    SUPPORT_TOLERANCE_M,
    Box,
    bottom_box,
    table_top_box,
    yaw_of,
    yaw_only,
)
from tamp_cli.scenario.model import BoxShape, CylinderShape, Pose, Scenario, shape_size

Locator = Callable[[Sequence[int | str]], str]

#: Footprint of ``panda_link0`` in its own frame [m]: x from, x to, y half-width, height. Measured as
#: the link's collision AABB in PyBullet (x -0.158..0.076, y ±0.099, z -0.004..0.144), rounded outwards.
BASE_FOOTPRINT_M = (-0.16, 0.08, 0.10, 0.145)
#: A body stands on the base when its footprint overlaps the base's by more than this [m] (the base's
#: rectangle already encloses its rounded shape).
BASE_CONTACT_M = 0.005
#: A base counts as mounted on the table when its footprint overlaps the top by at least this [m].
BASE_ON_TABLE_OVERLAP_M = 0.01
#: Table legs: square section [m] and inset of their outer faces from the slab's edges [m]
#: (as :mod:`tamp_cli.world.scene` builds them).
LEG_SIZE_M = 0.05
LEG_INSET_M = 0.03


def check_feasibility(scenario: Scenario, locate: Locator) -> None:
    """Run the checks of the module docstring; raise :class:`ScenarioError` on the first failure."""
    _check_base(scenario, locate)
    _check_reach_and_height(scenario, locate)
    _check_floor_bins(scenario, locate)
    _check_home_limits(scenario, locate)
    _check_grasp_widths(scenario, locate)
    _check_bin_fits(scenario, locate)
    _check_wipe_area(scenario, locate)


@dataclass(frozen=True)
class Footprint:
    """An oriented rectangle on the floor plan: centre [m], half extents [m], yaw [rad]."""

    centre: tuple[float, float]
    half: tuple[float, float]
    yaw: float

    def axes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return (c, s), (-s, c)

    def extent_along(self, axis: tuple[float, float]) -> tuple[float, float]:
        """The interval this rectangle covers when projected on the unit vector ``axis``."""
        (ux, uy), (vx, vy) = self.axes()
        centre = self.centre[0] * axis[0] + self.centre[1] * axis[1]
        reach = self.half[0] * abs(ux * axis[0] + uy * axis[1]) + self.half[1] * abs(vx * axis[0] + vy * axis[1])
        return centre - reach, centre + reach

    def overlap(self, other: Footprint) -> float:
        """Penetration depth [m] of the two rectangles (<= 0 when apart), by the separating axis theorem."""
        depth = math.inf
        for axis in (*self.axes(), *other.axes()):
            lo_a, hi_a = self.extent_along(axis)
            lo_b, hi_b = other.extent_along(axis)
            depth = min(depth, min(hi_a, hi_b) - max(lo_a, lo_b))
        return depth


def footprint(pose: Pose, size: tuple[float, float, float]) -> Footprint:
    """The floor-plan rectangle of an upright body whose ``pose`` is the centre of its bottom face."""
    return Footprint((pose.position_m[0], pose.position_m[1]), (size[0] / 2, size[1] / 2), yaw_of(pose))


def base_footprint(scenario: Scenario) -> Footprint:
    """The floor-plan rectangle of the robot's base (``panda_link0``)."""
    pose = scenario.robot.base_pose
    x0, x1, half_y, _ = BASE_FOOTPRINT_M
    yaw = yaw_of(pose)
    mid = 0.5 * (x0 + x1)
    centre = (pose.position_m[0] + math.cos(yaw) * mid, pose.position_m[1] + math.sin(yaw) * mid)
    return Footprint(centre, (0.5 * (x1 - x0), half_y), yaw)


def base_box(scenario: Scenario) -> Box:
    """World AABB of the robot base's footprint (``panda_link0``) [m]."""
    pose = scenario.robot.base_pose
    x0, x1, half_y, height = BASE_FOOTPRINT_M
    yaw = yaw_of(pose)
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(x, y) for x in (x0, x1) for y in (-half_y, half_y)]
    xs = [pose.position_m[0] + c * x - s * y for x, y in corners]
    ys = [pose.position_m[1] + s * x + c * y for x, y in corners]
    z = pose.position_m[2]
    return Box((min(xs), min(ys), z), (max(xs), max(ys), z + height))


def _bodies(scenario: Scenario) -> list[tuple[str, list[int | str], Box, Footprint]]:
    """Every bin, object and the sponge with its key path, world AABB and floor-plan rectangle."""
    sponge = scenario.tools.sponge
    placed: list[tuple[str, list[int | str], Pose, tuple[float, float, float]]] = [
        (b.name, ["bins", i], b.pose, b.size_m) for i, b in enumerate(scenario.bins)
    ]
    placed += [(o.name, ["objects", i], o.pose, shape_size(o.shape)) for i, o in enumerate(scenario.objects)]
    placed.append((sponge.name, ["tools", "sponge"], sponge.pose, sponge.size_m))
    return [(name, loc, bottom_box(pose, size), footprint(pose, size)) for name, loc, pose, size in placed]


def _xy_overlap(a: Box, b: Box) -> tuple[float, float]:
    return (min(a.hi[0], b.hi[0]) - max(a.lo[0], b.lo[0]), min(a.hi[1], b.hi[1]) - max(a.lo[1], b.lo[1]))


def _check_base(scenario: Scenario, locate: Locator) -> None:
    pose = scenario.robot.base_pose
    loc: list[int | str] = ["robot", "base_pose"]
    if not yaw_only(pose):
        raise ScenarioError(f"{locate([*loc, 'quat_xyzw'])}: the robot's base must stand upright (rotate about z)")
    z = pose.position_m[2]
    top = table_top_box(scenario)
    base = base_box(scenario)
    overlap = _xy_overlap(base, top)
    on_table = abs(z - top.hi[2]) <= SUPPORT_TOLERANCE_M and min(overlap) >= BASE_ON_TABLE_OVERLAP_M
    on_floor = abs(z) <= SUPPORT_TOLERANCE_M
    if not (on_table or on_floor):
        where = "over the table top" if min(overlap) > 0 else "beside the table"
        raise ScenarioError(
            f"{locate([*loc, 'position_m'])}: the robot's base at z={z:.3f} m ({where}) stands neither on the "
            f"table top (z={top.hi[2]:.3f}, its footprint overlapping the top) nor on the floor (z=0): "
            "it would float or be sunk"
        )
    if on_floor and min(overlap) > 0 and base.hi[2] > top.lo[2]:
        raise ScenarioError(
            f"{locate([*loc, 'position_m'])}: the robot's base stands under the table top "
            f"(its {BASE_FOOTPRINT_M[3]} m tall base reaches into the slab at z={top.lo[2]:.3f} m)"
        )
    plan = base_footprint(scenario)
    for name, body_loc, box, body_plan in _bodies(scenario):
        if plan.overlap(body_plan) > BASE_CONTACT_M and box.lo[2] < base.hi[2] and box.hi[2] > base.lo[2]:
            raise ScenarioError(
                f"{locate([*body_loc, 'pose', 'position_m'])}: {name!r} stands on the robot's base "
                f"(the base's footprint x {base.lo[0]:.3f}..{base.hi[0]:.3f}, y {base.lo[1]:.3f}..{base.hi[1]:.3f} m)"
            )


def _check_reach_and_height(scenario: Scenario, locate: Locator) -> None:
    top_z = scenario.table.pose.position_m[2]
    if top_z > limits.MAX_TABLE_HEIGHT_M:
        raise ScenarioError(
            f"{locate(['table', 'pose', 'position_m'])}: the table top at z={top_z:.3f} m is higher than "
            f"{limits.MAX_TABLE_HEIGHT_M} m"
        )
    bx, by, _ = scenario.robot.base_pose.position_m
    for name, loc, box, _ in _bodies(scenario):
        cx, cy = 0.5 * (box.lo[0] + box.hi[0]), 0.5 * (box.lo[1] + box.hi[1])
        distance = math.hypot(cx - bx, cy - by)
        if distance > limits.MAX_DISTANCE_FROM_BASE_M:
            raise ScenarioError(
                f"{locate([*loc, 'pose', 'position_m'])}: {name!r} is {distance:.1f} m from the robot's base; "
                f"bodies lie within {limits.MAX_DISTANCE_FROM_BASE_M} m of it"
            )


def _leg_footprints(scenario: Scenario) -> list[Footprint]:
    """Floor-plan rectangles of the four legs."""
    t = scenario.table
    sx, sy, _ = t.size_m
    x, y, _ = t.pose.position_m
    yaw = yaw_of(t.pose)
    c, s = math.cos(yaw), math.sin(yaw)
    dx = sx / 2 - LEG_INSET_M - LEG_SIZE_M / 2
    dy = sy / 2 - LEG_INSET_M - LEG_SIZE_M / 2
    half = (LEG_SIZE_M / 2, LEG_SIZE_M / 2)
    return [
        Footprint((x + c * fx * dx - s * fy * dy, y + s * fx * dx + c * fy * dy), half, yaw)
        for fx, fy in ((1, 1), (1, -1), (-1, 1), (-1, -1))
    ]


def _check_floor_bins(scenario: Scenario, locate: Locator) -> None:
    top = table_top_box(scenario)
    legs = _leg_footprints(scenario)
    for i, b in enumerate(scenario.bins):
        if abs(b.pose.position_m[2]) > SUPPORT_TOLERANCE_M:
            continue  # on the table: checked with the table top
        plan = footprint(b.pose, b.size_m)
        x, y, _ = b.pose.position_m
        loc: list[int | str] = ["bins", i, "pose", "position_m"]
        if top.lo[0] < x < top.hi[0] and top.lo[1] < y < top.hi[1]:
            raise ScenarioError(
                f"{locate(loc)}: bin {b.name!r} stands under the table top (its centre at x {x:.3f}, y {y:.3f} m "
                f"is below the slab); nothing can be dropped into it from above"
            )
        if any(plan.overlap(leg) > OVERLAP_TOLERANCE_M for leg in legs):
            raise ScenarioError(f"{locate(loc)}: bin {b.name!r} intersects a leg of the table")


def _check_home_limits(scenario: Scenario, locate: Locator) -> None:
    from tamp_cli.world.robot import ARM_JOINT_NAMES, arm_bounds

    lower, upper = arm_bounds()
    for j, value in enumerate(scenario.robot.home_joints_rad):
        if not lower[j] - 1e-9 <= value <= upper[j] + 1e-9:
            raise ScenarioError(
                f"{locate(['robot', 'home_joints_rad', j])}: {ARM_JOINT_NAMES[j]} at {value:.4f} rad is outside "
                f"its limits {lower[j]:.4f}..{upper[j]:.4f} rad (Franka datasheet)"
            )


def gripper_limit_m() -> float:
    """The widest body the gripper straddles [m]: its opening less the clearance on both sides."""
    from tamp_cli.motion.grasps import FINGER_CLEARANCE_M, MAX_OPENING_M

    return 2 * (MAX_OPENING_M - FINGER_CLEARANCE_M)


def _check_grasp_widths(scenario: Scenario, locate: Locator) -> None:
    limit = gripper_limit_m()
    solids: list[tuple[str, list[int | str], float, str]] = []
    for i, o in enumerate(scenario.objects):
        if isinstance(o.shape, BoxShape):
            solids.append((o.name, ["objects", i, "shape", "size_m"], min(o.shape.size_m[:2]), "box"))
        elif isinstance(o.shape, CylinderShape):
            solids.append((o.name, ["objects", i, "shape", "radius_m"], 2 * o.shape.radius_m, "cylinder"))
    sponge = scenario.tools.sponge
    solids.append((sponge.name, ["tools", "sponge", "size_m"], min(sponge.size_m[:2]), "sponge"))
    for name, loc, width, kind in solids:
        if width > limit + 1e-9:
            raise ScenarioError(
                f"{locate(loc)}: {name!r} is too wide to grasp: the {kind} is {width * 100:.1f} cm across at its "
                f"narrowest, the gripper takes at most {limit * 100:.1f} cm"
            )


def rectangle_fits(p: float, q: float, a: float, b: float) -> bool:
    """Whether a p x q rectangle fits in an a x b rectangle in some orientation (Carver's condition).

    W. Carver, "Solution to problem E1225", Amer. Math. Monthly 63, 1956 (see also E. Wetzel, "Fits and
    covers", Math. Magazine 76(5), 2003, doi:10.1080/0025570X.2003.11953207).
    """
    p, q = max(p, q), min(p, q)
    a, b = max(a, b), min(a, b)
    if p <= a and q <= b:
        return True
    if p > a and q <= b:
        # The diagonal placement: b >= (2pqa + (p^2 - q^2) sqrt(p^2 + q^2 - a^2)) / (p^2 + q^2).
        d = p * p + q * q - a * a
        return d >= 0 and b >= (2 * p * q * a + (p * p - q * q) * math.sqrt(d)) / (p * p + q * q)
    return False


def _check_bin_fits(scenario: Scenario, locate: Locator) -> None:
    bins = {b.name: b for b in scenario.bins}
    objects = {o.name: o for o in scenario.objects}
    for obj_name, bin_name in scenario.goals.in_bin.items():
        obj, spec = objects[obj_name], bins[bin_name]
        sx, sy, sz = shape_size(obj.shape)
        t = spec.wall_thickness_m
        inside = (spec.size_m[0] - 2 * t, spec.size_m[1] - 2 * t)
        loc: list[int | str] = ["goals", "in_bin", obj_name]
        if not rectangle_fits(sx, sy, *inside):
            raise ScenarioError(
                f"{locate(loc)}: {obj_name} ({sx:.3f} x {sy:.3f} m) does not fit {bin_name} "
                f"({inside[0]:.3f} x {inside[1]:.3f} m inside) in any orientation"
            )
        depth = spec.size_m[2] - t
        if sz / 2 > depth + SUPPORT_TOLERANCE_M:
            raise ScenarioError(
                f"{locate(loc)}: {obj_name} ({sz:.3f} m tall) cannot count as in {bin_name}: standing on its floor, "
                f"its centre would be above the rim ({depth:.3f} m deep inside)"
            )


def _check_wipe_area(scenario: Scenario, locate: Locator) -> None:
    if scenario.goals.clean is None:
        return
    table = scenario.table
    if table.wipe_area is not None:
        (cx, cy), (dx, dy) = table.wipe_area.center_xy_m, table.wipe_area.size_xy_m
        area = Footprint((cx, cy), (dx / 2, dy / 2), 0.0)
    else:
        area = footprint(table.pose, table.size_m)
    for i, o in enumerate(scenario.objects):
        if o.name in scenario.goals.in_bin:
            continue
        if footprint(o.pose, shape_size(o.shape)).overlap(area) > 0:
            raise ScenarioError(
                f"{locate(['objects', i, 'pose', 'position_m'])}: {o.name!r} stands in the area to wipe but has no "
                f"bin goal; give it one under `goals: in_bin:` or move it out of the area"
            )
