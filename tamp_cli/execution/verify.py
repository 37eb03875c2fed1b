"""Where objects are after execution, and whether the scenario's goals hold.

An object's place is judged from its simulated axis-aligned bounding box (AABB): its *reference
point* is the AABB's centre in x y and its bottom in z (the scenario's bottom-face convention).
Messages report the body frame's x y (the scenario's pose x y, e.g. a mug's axis rather than the
centre of its box including the handle) and the AABB bottom z.

* **in a bin**: the reference point lies inside the bin's inner rectangle (its outer size minus the
  walls, in the bin's own frame) and the AABB's centre is between the bin's floor (``wall_thickness_m``
  above the bin's pose; ``SUPPORT_TOLERANCE_M`` = 5 mm of slack) and its rim.
* **on another object**: the bottom is within ``RESTING_TOLERANCE_M`` (1 cm) of the other's AABB top
  and the reference point is inside the other's AABB in x y.
* **on the table**: the bottom is within ``RESTING_TOLERANCE_M`` of the top surface and the
  reference point is over the top slab.
* **on the floor**: the bottom is below ``RESTING_TOLERANCE_M``.
* otherwise **in the air** (e.g. leaning against a bin wall).

Goals: ``in_bin`` holds when the object is in its bin (checked first, so an object stacked inside a
bin counts as in it). ``clean`` holds when the wipe coverage is at least ``min_coverage`` (0.95) and no
object is left on the table top: none of the objects that must be cleared before wiping
(``Scenario.wipe_after``) rests on the table (directly or on other objects), and no other object stands
in the wipe area. Tools (the sponge) may be put back on the table.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import pybullet

from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.scenario.checks import SUPPORT_TOLERANCE_M, yaw_of
from tamp_cli.scenario.model import BinSpec, Scenario
from tamp_cli.world.world import World

#: An object rests on a surface when its bottom is this close to it [m].
RESTING_TOLERANCE_M = 0.01
#: Wipe coverage needed for ``clean`` [fraction of the wipe area].
MIN_COVERAGE = 0.95


class Relation(enum.Enum):
    """Where an object is."""

    IN_HAND = "in_hand"
    IN_BIN = "in_bin"
    ON_OBJECT = "on_object"
    ON_TABLE = "on_table"
    ON_FLOOR = "on_floor"
    IN_AIR = "in_air"


@dataclass(frozen=True)
class Placement:
    """An object's place.

    Attributes:
        name: the object.
        relation: see :class:`Relation`.
        support: the bin, object or table it is in or on (None in the hand, on the floor, in the air).
        position_m: where it is [m]: its body frame's x y and its AABB's bottom z.
    """

    name: str
    relation: Relation
    support: str | None
    position_m: tuple[float, float, float]

    def describe(self) -> str:
        """E.g. ``tray2 is on table1 at (0.55, 0.07, 0.60)``, ``mug is in bin1``."""
        at = "({:.2f}, {:.2f}, {:.2f})".format(*(round(v, 2) + 0.0 for v in self.position_m))  # no "-0.00"
        if self.relation is Relation.IN_HAND:
            return f"{self.name} is in the hand"
        if self.relation is Relation.IN_BIN:
            return f"{self.name} is in {self.support}"
        if self.relation in (Relation.ON_OBJECT, Relation.ON_TABLE):
            return f"{self.name} is on {self.support} at {at}"
        if self.relation is Relation.ON_FLOOR:
            return f"{self.name} is on the floor at {at}"
        return f"{self.name} is in the air at {at}"


class GoalKind(enum.Enum):
    """The scenario goal a check is about."""

    IN_BIN = "in_bin"
    CLEAN = "clean"


@dataclass(frozen=True)
class GoalCheck:
    """One verified goal.

    Attributes:
        goal: e.g. ``in_bin(mug, bin1)`` or ``clean(table1)``.
        kind: see :class:`GoalKind`.
        passed: whether it holds in the simulated world.
        message: one line saying what was found.
        placement: where the object is (IN_BIN goals).
        coverage: wiped fraction of the wipe area (CLEAN goals).
        left_on_table: objects still on the table top (CLEAN goals).
    """

    goal: str
    kind: GoalKind
    passed: bool
    message: str
    placement: Placement | None = None
    coverage: float | None = None
    left_on_table: tuple[str, ...] = ()


def _aabb(world: World, name: str) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = pybullet.getAABB(world.body_id(name), -1, physicsClientId=world.client)
    return np.array(lo), np.array(hi)


def _in_bin(spec: BinSpec, ref: tuple[float, float, float], centre_z: float) -> bool:
    """The reference point is inside the bin's inner rectangle and the AABB's centre between floor and rim.

    The centre rather than the bottom: Bullet's AABB of a rotated convex shape is the box around its
    rotated local box, whose bottom can lie a centimetre below the true lowest point (a can lying on its
    side and rolling), which would make an object on the bin's floor look as if it were under it.
    """
    yaw = yaw_of(spec.pose)
    dx, dy = ref[0] - spec.pose.position_m[0], ref[1] - spec.pose.position_m[1]
    lx, ly = math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy
    t = spec.wall_thickness_m
    inside = abs(lx) <= spec.size_m[0] / 2 - t and abs(ly) <= spec.size_m[1] / 2 - t
    floor_z = spec.pose.position_m[2] + t
    return inside and floor_z - SUPPORT_TOLERANCE_M <= centre_z <= spec.pose.position_m[2] + spec.size_m[2]


def _over_table(scenario: Scenario, ref: tuple[float, float, float]) -> bool:
    table = scenario.table
    yaw = yaw_of(table.pose)
    dx, dy = ref[0] - table.pose.position_m[0], ref[1] - table.pose.position_m[1]
    lx, ly = math.cos(yaw) * dx + math.sin(yaw) * dy, -math.sin(yaw) * dx + math.cos(yaw) * dy
    return abs(lx) <= table.size_m[0] / 2 and abs(ly) <= table.size_m[1] / 2


def locate(world: World, scenario: Scenario, name: str, *, held: str | None = None) -> Placement:
    """Where object ``name`` is (see the module docstring).

    Args:
        held: the object in the hand; ``world.attached`` when None.
    """
    if held is None and world.attached is not None:
        held = world.attached.name
    lo, hi = _aabb(world, name)
    ref = ((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, float(lo[2]))
    frame = world.object_pose(name)[0]
    pos = (float(frame[0]), float(frame[1]), ref[2])
    if name == held:
        return Placement(name, Relation.IN_HAND, None, pos)
    centre_z = float((lo[2] + hi[2]) / 2)
    for spec in scenario.bins:
        if _in_bin(spec, ref, centre_z):
            return Placement(name, Relation.IN_BIN, spec.name, pos)
    others = [o.name for o in scenario.objects] + [scenario.tools.sponge.name]
    for other in others:
        if other in (name, held):
            continue
        olo, ohi = _aabb(world, other)
        if abs(ref[2] - ohi[2]) <= RESTING_TOLERANCE_M and olo[0] <= ref[0] <= ohi[0] and olo[1] <= ref[1] <= ohi[1]:
            return Placement(name, Relation.ON_OBJECT, other, pos)
    top_z = scenario.table.pose.position_m[2]
    if abs(ref[2] - top_z) <= RESTING_TOLERANCE_M and _over_table(scenario, ref):
        return Placement(name, Relation.ON_TABLE, scenario.table.name, pos)
    if ref[2] <= RESTING_TOLERANCE_M:
        return Placement(name, Relation.ON_FLOOR, None, pos)
    return Placement(name, Relation.IN_AIR, None, pos)


def where_is(world: World, scenario: Scenario, name: str, *, held: str | None = None) -> str:
    """One phrase for messages and monitoring, e.g. ``tray2 is on table1 at (0.55, 0.07, 0.60)``."""
    return locate(world, scenario, name, held=held).describe()


def _on_table(world: World, scenario: Scenario, name: str, held: str | None, depth: int = 0) -> bool:
    """True when ``name`` rests on the table, directly or on a stack of objects."""
    place = locate(world, scenario, name, held=held)
    if place.relation is Relation.ON_TABLE:
        return True
    if place.relation is Relation.ON_OBJECT and place.support is not None and depth < 8:
        return _on_table(world, scenario, place.support, held, depth + 1)
    return False


def _in_wipe_area(scenario: Scenario, place: Placement) -> bool:
    area = scenario.table.wipe_area
    if area is None:
        return True
    return all(abs(place.position_m[i] - area.center_xy_m[i]) <= area.size_xy_m[i] / 2 for i in range(2))


def verify_goals(
    world: World,
    scenario: Scenario,
    coverage: CoverageGrid | None,
    *,
    held: str | None = None,
    min_coverage: float = MIN_COVERAGE,
) -> list[GoalCheck]:
    """Check every goal of ``scenario`` in the (simulated) ``world``: ``in_bin`` goals, then ``clean``.

    Args:
        coverage: the wipe coverage recorded during execution (None counts as nothing wiped).
        held: the object in the hand; ``world.attached`` when None.
        min_coverage: coverage needed for ``clean``, in [0, 1].
    """
    checks: list[GoalCheck] = []
    for obj, bin_name in scenario.goals.in_bin.items():
        place = locate(world, scenario, obj, held=held)
        passed = place.relation is Relation.IN_BIN and place.support == bin_name
        message = place.describe() if passed else f"{obj} should be in {bin_name}, but {place.describe()}"
        checks.append(GoalCheck(f"in_bin({obj}, {bin_name})", GoalKind.IN_BIN, passed, message, placement=place))
    clean = scenario.goals.clean
    if clean is not None:
        fraction = coverage.fraction() if coverage is not None else 0.0
        must_clear = set(scenario.wipe_after())
        left = []
        for o in scenario.objects:
            if o.name in must_clear:
                if _on_table(world, scenario, o.name, held):
                    left.append(o.name)
            else:
                place = locate(world, scenario, o.name, held=held)
                if place.relation in (Relation.ON_TABLE, Relation.ON_OBJECT) and _in_wipe_area(scenario, place):
                    left.append(o.name)
        passed = fraction >= min_coverage and not left
        parts = [
            f"{fraction * 100:.1f}% of the wipe area wiped"
            + ("" if fraction >= min_coverage else f" (needs {min_coverage * 100:.0f}%)")
        ]
        parts += [where_is(world, scenario, n, held=held) for n in left]
        state = "clean" if passed else "not clean"
        message = f"{clean.table} is {state}: " + "; ".join(parts) + ("" if left else "; no object left on it")
        checks.append(
            GoalCheck(
                f"clean({clean.table})", GoalKind.CLEAN, passed, message, coverage=fraction, left_on_table=tuple(left)
            )
        )
    return checks
