"""Semantic checks of a parsed scenario: names, references, ``after:`` cycles and geometry.

These run after the schema has accepted the file. Each failure raises a
:class:`~tamp_cli.errors.ScenarioError` that names the key path (and line) of the offending entry.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tamp_cli.errors import DependencyCycleError, ScenarioError, UnknownReferenceError, did_you_mean
from tamp_cli.scenario.model import Pose, Scenario, shape_size
from tamp_cli.scenario.order import check_after_cycles, check_deadlocks, check_rests_on_cycles
from tamp_cli.scenario.reserved import ENCODING_NAMES, reserved_reason

Locator = Callable[[Sequence[int | str]], str]

#: Objects resting on a surface may sit this far above or below it [m].
SUPPORT_TOLERANCE_M = 0.005
#: Two bodies whose bounding boxes overlap by more than this in every axis intersect [m].
OVERLAP_TOLERANCE_M = 0.002


@dataclass(frozen=True)
class Box:
    """Axis-aligned bounding box in the world frame [m]."""

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    def overlaps(self, other: Box, tol: float = OVERLAP_TOLERANCE_M) -> bool:
        return all(self.lo[i] < other.hi[i] - tol and other.lo[i] < self.hi[i] - tol for i in range(3))

    def inside_xy(self, other: Box, tol: float = 1e-6) -> bool:
        return all(self.lo[i] >= other.lo[i] - tol and self.hi[i] <= other.hi[i] + tol for i in range(2))


def check_scenario(scenario: Scenario, locate: Locator) -> None:
    """Run every semantic check; raise on the first failure."""
    from tamp_cli.scenario.feasibility import check_feasibility
    from tamp_cli.scenario.relations import stacked_pairs

    _check_unique_names(scenario, locate)
    _check_references(scenario, locate)
    find_dependency_cycle(scenario, locate)
    _check_geometry(scenario, locate)
    index = {o.name: i for i, o in enumerate(scenario.objects)}
    check_deadlocks({o.name: list(o.after) for o in scenario.objects}, stacked_pairs(scenario), index, locate)
    check_feasibility(scenario, locate)


def yaw_only(pose: Pose) -> bool:
    """True when the pose's rotation is about the world z axis only (the body stands upright)."""
    x, y, _z, _w = pose.quat_xyzw
    return math.hypot(x, y) < 1e-3


def yaw_of(pose: Pose) -> float:
    """Rotation about z [rad] of an upright pose."""
    _x, _y, z, w = pose.quat_xyzw
    return 2.0 * math.atan2(z, w)


def bottom_box(pose: Pose, size: tuple[float, float, float]) -> Box:
    """World AABB of an upright body whose ``pose`` is the centre of its bottom face."""
    yaw = yaw_of(pose)
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    half_x = 0.5 * (c * size[0] + s * size[1])
    half_y = 0.5 * (s * size[0] + c * size[1])
    x, y, z = pose.position_m
    return Box((x - half_x, y - half_y, z), (x + half_x, y + half_y, z + size[2]))


def table_top_box(scenario: Scenario) -> Box:
    """World AABB of the table's top slab."""
    t = scenario.table
    top = bottom_box(t.pose, t.size_m)
    thickness = t.size_m[2]
    return Box((top.lo[0], top.lo[1], top.lo[2] - thickness), (top.hi[0], top.hi[1], top.lo[2]))


def _check_unique_names(scenario: Scenario, locate: Locator) -> None:
    seen: dict[str, list[int | str]] = {}
    entries: list[tuple[str, list[int | str]]] = [(scenario.table.name, ["table", "name"])]
    entries += [(b.name, ["bins", i, "name"]) for i, b in enumerate(scenario.bins)]
    entries += [(o.name, ["objects", i, "name"]) for i, o in enumerate(scenario.objects)]
    entries += [(scenario.tools.sponge.name, ["tools", "sponge", "name"])]
    entries += [(scenario.tools.gripper, ["tools", "gripper"])]
    for name, loc in entries:
        reason = reserved_reason(name)
        if reason is not None:
            raise ScenarioError(
                f"{locate(loc)}: the name {name!r} is taken by {reason}; choose another name "
                f"(reserved: {', '.join(sorted(ENCODING_NAMES))})"
            )
        if name in seen:
            raise ScenarioError(f"{locate(loc)}: name {name!r} is already used at {_path(seen[name])}")
        seen[name] = loc


def _path(loc: Sequence[int | str]) -> str:
    return " -> ".join(str(p) for p in loc)


def _check_references(scenario: Scenario, locate: Locator) -> None:
    objects = set(scenario.object_names())
    bins = set(scenario.bin_names())
    for i, obj in enumerate(scenario.objects):
        for j, dep in enumerate(obj.after):
            if dep not in objects:
                raise UnknownReferenceError(
                    f"{locate(['objects', i, 'after', j])}: unknown object {dep!r}; {did_you_mean(dep, objects)}"
                )
            if dep == obj.name:
                raise DependencyCycleError(
                    f"{locate(['objects', i, 'after', j])}: {obj.name!r} cannot come after itself"
                )
    for i, obj in enumerate(scenario.objects):
        if obj.rests_on is not None and (obj.rests_on not in objects or obj.rests_on == obj.name):
            raise UnknownReferenceError(
                f"{locate(['objects', i, 'rests_on'])}: {obj.rests_on!r} is not another object; "
                f"{did_you_mean(obj.rests_on, objects - {obj.name})}"
            )
    check_rests_on_cycles(
        {o.name: o.rests_on for o in scenario.objects if o.rests_on is not None},
        {o.name: i for i, o in enumerate(scenario.objects)},
        locate,
    )
    for obj_name, bin_name in scenario.goals.in_bin.items():
        if obj_name not in objects:
            raise UnknownReferenceError(
                f"{locate(['goals', 'in_bin', obj_name])}: unknown object {obj_name!r}; "
                f"{did_you_mean(obj_name, objects)}"
            )
        if bin_name not in bins:
            raise UnknownReferenceError(
                f"{locate(['goals', 'in_bin', obj_name])}: unknown bin {bin_name!r}; {did_you_mean(bin_name, bins)}"
            )
    for i, fault in enumerate(scenario.faults):
        if fault.object not in objects:
            raise UnknownReferenceError(
                f"{locate(['faults', i, 'object'])}: unknown object {fault.object!r}; "
                f"{did_you_mean(fault.object, objects)}"
            )
    clean = scenario.goals.clean
    if clean is not None:
        if clean.table != scenario.table.name:
            raise UnknownReferenceError(
                f"{locate(['goals', 'clean', 'table'])}: unknown table {clean.table!r}; valid: {scenario.table.name}"
            )
        if clean.after != "all":
            for j, dep in enumerate(clean.after):
                if dep not in objects:
                    raise UnknownReferenceError(
                        f"{locate(['goals', 'clean', 'after', j])}: unknown object {dep!r}; "
                        f"{did_you_mean(dep, objects)}"
                    )
        for name in scenario.wipe_after():
            if name not in scenario.goals.in_bin:
                raise ScenarioError(
                    f"{locate(['goals', 'in_bin'])}: object {name!r} must be cleared before wiping "
                    f"but has no bin; add `{name}: <bin>` ({did_you_mean(name, bins)})"
                )


def find_dependency_cycle(scenario: Scenario, locate: Locator) -> None:
    """Raise :class:`DependencyCycleError` naming the cycle if ``after:`` lists form one."""
    index = {o.name: i for i, o in enumerate(scenario.objects)}
    check_after_cycles({o.name: list(o.after) for o in scenario.objects}, index, locate)


def _check_geometry(scenario: Scenario, locate: Locator) -> None:
    table = scenario.table
    if not yaw_only(table.pose):
        raise ScenarioError(f"{locate(['table', 'pose', 'quat_xyzw'])}: the table must stand upright (rotate about z)")
    top_z = table.pose.position_m[2]
    if top_z <= table.size_m[2]:
        raise ScenarioError(
            f"{locate(['table', 'pose', 'position_m'])}: table top at z={top_z:.3f} m is not above the floor "
            f"by more than its thickness {table.size_m[2]:.3f} m"
        )
    top = table_top_box(scenario)
    if table.wipe_area is not None:
        a = table.wipe_area
        area = Box(
            (a.center_xy_m[0] - a.size_xy_m[0] / 2, a.center_xy_m[1] - a.size_xy_m[1] / 2, top_z),
            (a.center_xy_m[0] + a.size_xy_m[0] / 2, a.center_xy_m[1] + a.size_xy_m[1] / 2, top_z),
        )
        if not area.inside_xy(top):
            raise ScenarioError(f"{locate(['table', 'wipe_area'])}: the wipe area extends beyond the table top")

    bodies: list[tuple[str, list[int | str], Box]] = []
    for i, b in enumerate(scenario.bins):
        loc: list[int | str] = ["bins", i, "pose"]
        if not yaw_only(b.pose):
            raise ScenarioError(f"{locate([*loc, 'quat_xyzw'])}: bin {b.name!r} must stand upright (rotate about z)")
        box = bottom_box(b.pose, b.size_m)
        z = b.pose.position_m[2]
        on_floor = abs(z) <= SUPPORT_TOLERANCE_M
        on_table = abs(z - top_z) <= SUPPORT_TOLERANCE_M and box.inside_xy(top)
        if not (on_floor or on_table):
            raise ScenarioError(
                f"{locate([*loc, 'position_m'])}: bin {b.name!r} is off the floor: its bottom at z={z:.3f} m "
                f"rests neither on the floor (z=0) nor inside the table top (z={top_z:.3f})"
            )
        if box.overlaps(top) and not on_table:
            raise ScenarioError(f"{locate([*loc, 'position_m'])}: bin {b.name!r} intersects the table")
        bodies.append((b.name, ["bins", i], box))

    resting: list[tuple[str, list[int | str], Pose, tuple[float, float, float]]] = [
        (o.name, ["objects", i], o.pose, shape_size(o.shape)) for i, o in enumerate(scenario.objects)
    ]
    sponge = scenario.tools.sponge
    resting.append((sponge.name, ["tools", "sponge"], sponge.pose, sponge.size_m))
    placed: list[tuple[str, list[int | str], Box]] = []
    for name, loc, pose, size in resting:
        if not yaw_only(pose):
            raise ScenarioError(f"{locate([*loc, 'pose', 'quat_xyzw'])}: {name!r} must stand upright (rotate about z)")
        box = bottom_box(pose, size)
        if not box.inside_xy(top):
            raise ScenarioError(
                f"{locate([*loc, 'pose', 'position_m'])}: {name!r} is outside the table top "
                f"(x {top.lo[0]:.3f}..{top.hi[0]:.3f}, y {top.lo[1]:.3f}..{top.hi[1]:.3f} m)"
            )
        placed.append((name, loc, box))
    declared_on = {o.name: o.rests_on for o in scenario.objects if o.rests_on is not None}
    boxes = {name: box for name, _, box in placed}
    touching: dict[str, list[int]] = {name: [] for name, _, _ in placed}
    for i, j in xy_overlapping_pairs([box for _, _, box in placed]):
        touching[placed[i][0]].append(j)
        touching[placed[j][0]].append(i)
    for name, loc, box in placed:
        z = box.lo[2]
        below = declared_on.get(name)
        if below is not None:
            holder = boxes[below]
            cx, cy = 0.5 * (box.lo[0] + box.hi[0]), 0.5 * (box.lo[1] + box.hi[1])
            inside = holder.lo[0] <= cx <= holder.hi[0] and holder.lo[1] <= cy <= holder.hi[1]
            if not (inside and holder.lo[2] - SUPPORT_TOLERANCE_M <= z <= holder.hi[2] + SUPPORT_TOLERANCE_M):
                raise ScenarioError(
                    f"{locate([*loc, 'pose', 'position_m'])}: {name!r} is declared `rests_on: {below}` but does "
                    f"not stand on or in it (its bottom centre must lie within {below!r}'s bounding box)"
                )
            continue
        on_table = abs(z - top_z) <= SUPPORT_TOLERANCE_M
        if not on_table and not any(abs(z - placed[j][2].hi[2]) <= SUPPORT_TOLERANCE_M for j in touching[name]):
            raise ScenarioError(
                f"{locate([*loc, 'pose', 'position_m'])}: {name!r} is not resting on anything: its bottom at "
                f"z={z:.3f} m is neither on the table top (z={top_z:.3f}) nor on another object"
            )
    everything = bodies + placed
    clashes = [
        (i, j)
        for i, j in xy_overlapping_pairs([box for _, _, box in everything])
        if everything[i][2].overlaps(everything[j][2])
        and declared_on.get(everything[i][0]) != everything[j][0]
        and declared_on.get(everything[j][0]) != everything[i][0]
    ]
    if clashes:
        i, j = min(clashes)
        (name_a, loc_a, _), (name_b, _, _) = everything[i], everything[j]
        raise ScenarioError(
            f"{locate([*loc_a, 'pose', 'position_m'])}: {name_a!r} is inside {name_b!r} "
            f"(their bounding boxes intersect)"
        )


def xy_overlapping_pairs(boxes: Sequence[Box]) -> list[tuple[int, int]]:
    """Index pairs ``(i, j)``, ``i < j``, of boxes whose x-y extents overlap (open intervals).

    Sweep and prune along x: near-linear for scenes whose bodies are spread over a table, where the
    naive double loop over 1,000 objects took seconds.
    """
    order = sorted(range(len(boxes)), key=lambda k: boxes[k].lo[0])
    active: list[int] = []
    pairs: list[tuple[int, int]] = []
    for k in order:
        box = boxes[k]
        active = [a for a in active if boxes[a].hi[0] > box.lo[0]]
        for a in active:
            other = boxes[a]
            if other.lo[1] < box.hi[1] and box.lo[1] < other.hi[1]:
                pairs.append((min(a, k), max(a, k)))
        active.append(k)
    return pairs


def _xy_overlap(a: Box, b: Box) -> bool:
    return all(a.lo[i] < b.hi[i] and b.lo[i] < a.hi[i] for i in range(2))
