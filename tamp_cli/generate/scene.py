"""One random table-cleaning scenario, drawn from a seeded generator and valid by construction.

The draw, in order (each element by rejection sampling against what is already placed):

1. a table (0.9-1.6 m square-ish top, 0.6-0.8 m high) centred on the world origin;
2. the robot on the table top, 10-20 cm inside one edge, anywhere along it, with any yaw;
3. 1-3 bins, each on the table within reach or on the floor next to the robot's edge (then its rim is
   12-28 cm below the table top, so releases stay within reach), sized for the objects assigned to it;
4. a wipe area (12-35 cm a side) within the sponge's reach, clear of table bins;
5. the sponge, of random size and yaw;
6. the objects: boxes, cylinders, trays and mugs, random sizes and yaws, at least 3.5 cm apart (a
   finger's lane), with their grasp points within reach; sometimes one stands in a tray or on a box;
7. a random ``after:`` DAG consistent with the stacking, the wipe goal (``after: all`` or the objects
   it must wait for), and sometimes one fault (a slip or a missed release).

Nothing is placed where the arm cannot reach it, and no element is made easy: objects may stand behind
the robot, in the wipe area, beside bins, rotated; bins may be on the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tamp_cli.generate.layout import (
    BASE_RADIUS_M,
    GRASP_REACH_M,
    MIN_BASE_CLEARANCE_M,
    WIPE_REACH_M,
    Footprint,
    Vec2,
    distance_range,
    inside,
    separated,
    yaw_quat,
)
from tamp_cli.generate.shapes import GRASPABLE_WIDTH_M, TRAY_FLOOR_PER_SCALE, ObjectShape, fits_in_tray

#: Clearance between objects (and between objects and the sponge) [m]: one finger's lane.
OBJECT_GAP_M = 0.035
#: Clearance between a bin and anything else on the table [m].
BIN_GAP_M = 0.04
#: Tries per element before the scene is drawn again from scratch.
_TRIES = 400
_HOME = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


class DrawFailed(Exception):
    """An element found no free place; the caller draws the scene again."""


@dataclass
class _Placed:
    name: str
    footprint: Footprint
    kind: str  # "object", "bin", "sponge", "base"


@dataclass
class SceneDraw:
    """The state of one draw (see the module docstring)."""

    rng: np.random.Generator
    n_objects: int
    name: str
    table_size: tuple[float, float, float] = (1.3, 1.3, 0.05)
    top_z: float = 0.6
    base: Vec2 = (0.0, 0.0)
    base_yaw: float = 0.0
    edge_normal: Vec2 = (1.0, 0.0)
    placed: list[_Placed] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    area: Footprint | None = None

    # ------------------------------------------------------------------------------ helpers
    def _u(self, lo: float, hi: float, digits: int = 3) -> float:
        return round(float(self.rng.uniform(lo, hi)), digits)

    @property
    def top_lo(self) -> Vec2:
        return (-self.table_size[0] / 2, -self.table_size[1] / 2)

    @property
    def top_hi(self) -> Vec2:
        return (self.table_size[0] / 2, self.table_size[1] / 2)

    def free(self, f: Footprint, gap_objects: float, gap_bins: float) -> bool:
        """Whether ``f`` keeps ``gap_objects`` from objects and the sponge, ``gap_bins`` from bins [m]."""
        for p in self.placed:
            gap = {"bin": gap_bins, "base": 0.04}.get(p.kind, gap_objects)
            if not separated(f, p.footprint, gap):
                return False
        return True

    def point_in_reach(self, r_lo: float, r_hi: float) -> Vec2:
        """A uniform point of the table top's annulus ``r_lo..r_hi`` around the base axis."""
        for _ in range(_TRIES):
            r = math.sqrt(self.rng.uniform(r_lo**2, r_hi**2))
            a = self.rng.uniform(-math.pi, math.pi)
            p = (self.base[0] + r * math.cos(a), self.base[1] + r * math.sin(a))
            if all(self.top_lo[i] < p[i] < self.top_hi[i] for i in range(2)):
                return (round(p[0], 3), round(p[1], 3))
        raise DrawFailed("no point of the table within reach")

    # ------------------------------------------------------------------------------ elements
    def table_and_robot(self) -> tuple[dict[str, Any], dict[str, Any]]:
        sx, sy = self._u(0.9, 1.6, 2), self._u(0.9, 1.6, 2)
        self.table_size = (sx, sy, self._u(0.04, 0.06))
        self.top_z = self._u(0.6, 0.8)
        edge = int(self.rng.integers(4))
        axis, sign = edge % 2, (1.0 if edge < 2 else -1.0)
        half = (sx / 2, sy / 2)
        inset = self._u(0.10, 0.20)
        along = self._u(-(half[1 - axis] - 0.15), half[1 - axis] - 0.15)
        pos = [0.0, 0.0]
        pos[axis] = sign * (half[axis] - inset)
        pos[1 - axis] = along
        self.base = (round(pos[0], 3), round(pos[1], 3))
        normal = [0.0, 0.0]
        normal[axis] = sign
        self.edge_normal = (normal[0], normal[1])
        self.base_yaw = round(float(self.rng.uniform(-math.pi, math.pi)), 4)
        self.placed.append(_Placed("robot", Footprint(self.base, (BASE_RADIUS_M, BASE_RADIUS_M), 0.0), "base"))
        table = {"name": "table1", "size_m": list(self.table_size), "pose": {"position_m": [0.0, 0.0, self.top_z]}}
        robot = {
            "model": "franka_panda",
            "base_pose": {
                "position_m": [self.base[0], self.base[1], self.top_z],
                "quat_xyzw": list(yaw_quat(self.base_yaw)),
            },
            "home_joints_rad": _HOME,
        }
        return table, robot

    def bins(self, assigned: list[list[ObjectShape]]) -> list[dict[str, Any]]:
        out = []
        for i, items in enumerate(assigned):
            name = f"bin{i + 1}"
            inner_x = max(max(max(o.size_m[:2]) for o in items) + 0.05, 0.14)
            area = sum(o.size_m[0] * o.size_m[1] for o in items)
            inner = max(inner_x, math.sqrt(1.8 * area))
            if inner > 0.42:
                raise DrawFailed("the objects of one bin need more than 42 cm")
            on_floor = self.rng.random() < 0.4
            out.append(self._floor_bin(name, inner, items) if on_floor else self._table_bin(name, inner, items))
        return out

    def _bin_sizes(self, inner: float, wall: float) -> tuple[float, float]:
        ex, ey = self._u(inner, inner + 0.08) + 2 * wall, self._u(inner, inner + 0.08) + 2 * wall
        return round(ex, 3), round(ey, 3)

    def _table_bin(self, name: str, inner: float, items: list[ObjectShape]) -> dict[str, Any]:
        wall = 0.01
        tallest = max(o.size_m[2] for o in items)
        height = self._u(max(0.08, 0.6 * tallest + 0.03), 0.2)
        for _ in range(_TRIES):
            ex, ey = self._bin_sizes(inner, wall)
            center = self.point_in_reach(0.36, 0.6)
            yaw = round(float(self.rng.uniform(-math.pi, math.pi)), 3) if self.rng.random() < 0.4 else 0.0
            f = Footprint(center, (ex / 2, ey / 2), yaw)
            near, far = distance_range(f, self.base)
            if near < MIN_BASE_CLEARANCE_M or far > 0.82 or not inside(f, self.top_lo, self.top_hi, 0.01):
                continue
            if not self.free(f, BIN_GAP_M, BIN_GAP_M):
                continue
            self.placed.append(_Placed(name, f, "bin"))
            return _bin_dict(name, (ex, ey, height), (center[0], center[1], self.top_z), yaw)
        raise DrawFailed(f"no room on the table for {name}")

    def _floor_bin(self, name: str, inner: float, items: list[ObjectShape]) -> dict[str, Any]:
        wall = 0.01
        rim = self.top_z - self._u(0.12, 0.28)
        for _ in range(_TRIES):
            ex, ey = self._bin_sizes(inner, wall)
            a = self.rng.uniform(-1.2, 1.2)  # around the outward normal of the robot's edge
            nx, ny = self.edge_normal
            d = (nx * math.cos(a) - ny * math.sin(a), nx * math.sin(a) + ny * math.cos(a))
            r = self.rng.uniform(0.34, 0.56)
            center = (round(self.base[0] + r * d[0], 3), round(self.base[1] + r * d[1], 3))
            f = Footprint(center, (ex / 2, ey / 2), 0.0)
            lo, hi = f.aabb()
            clear = any(hi[i] < self.top_lo[i] - 0.02 or lo[i] > self.top_hi[i] + 0.02 for i in range(2))
            if not clear or distance_range(f, self.base)[1] > 0.8:
                continue
            if not self.free(f, BIN_GAP_M, BIN_GAP_M):
                continue
            self.placed.append(_Placed(name, f, "bin"))
            self.notes.append(f"{name} on the floor")
            return _bin_dict(name, (ex, ey, round(rim, 3)), (center[0], center[1], 0.0), 0.0)
        raise DrawFailed(f"no room on the floor for {name}")

    def wipe_area(self) -> dict[str, Any]:
        for _ in range(_TRIES):
            size = (self._u(0.12, 0.35), self._u(0.12, 0.35))
            center = self.point_in_reach(0.36, 0.58)
            f = Footprint(center, (size[0] / 2, size[1] / 2), 0.0)
            near, far = distance_range(f, self.base)
            if (
                near < MIN_BASE_CLEARANCE_M + 0.04
                or far > WIPE_REACH_M
                or not inside(f, self.top_lo, self.top_hi, 0.02)
            ):
                continue
            if any(p.kind in ("bin", "base") and not separated(f, p.footprint, 0.06) for p in self.placed):
                continue
            self.area = f
            return {"center_xy_m": list(center), "size_xy_m": list(size)}
        raise DrawFailed("no wipe area within reach")

    def sponge(self) -> dict[str, Any]:
        size = (self._u(0.06, 0.10), self._u(0.04, 0.06), self._u(0.02, 0.04))
        for _ in range(_TRIES):
            center = self.point_in_reach(GRASP_REACH_M[0], 0.62)
            yaw = round(float(self.rng.uniform(-math.pi, math.pi)), 3)
            f = Footprint(center, (size[0] / 2, size[1] / 2), yaw)
            if not inside(f, self.top_lo, self.top_hi, 0.01) or not self.free(f, OBJECT_GAP_M, BIN_GAP_M):
                continue
            if not self.hand_fits("box", (size[0], size[1]), center, yaw):
                continue
            self.placed.append(_Placed("sponge", f, "sponge"))
            if abs(math.remainder(yaw, math.pi / 2)) > 0.3:
                self.notes.append("turned sponge")
            return {
                "name": "sponge",
                "size_m": list(size),
                "pose": {"position_m": [center[0], center[1], self.top_z], "quat_xyzw": list(yaw_quat(yaw))},
                "mass_kg": self._u(0.03, 0.08),
            }
        raise DrawFailed("no room for the sponge")

    def place_object(self, name: str, shape: ObjectShape) -> dict[str, Any]:
        for _ in range(_TRIES):
            center = self.point_in_reach(*GRASP_REACH_M)
            yaw = round(float(self.rng.uniform(-math.pi, math.pi)), 3)
            f = shape.footprint(center, yaw)
            if distance_range(f, self.base)[0] < MIN_BASE_CLEARANCE_M - 0.04:
                continue
            if not inside(f, self.top_lo, self.top_hi, 0.01) or not self.free(f, OBJECT_GAP_M, BIN_GAP_M):
                continue
            if not self.hand_fits(shape.kind, (shape.size_m[0], shape.size_m[1]), center, yaw):
                continue
            self.placed.append(_Placed(name, f, "object"))
            return _object_dict(name, shape, (center[0], center[1], self.top_z), yaw)
        raise DrawFailed(f"no room for {name}")

    def hand_fits(self, kind: str, size: tuple[float, float], center: Vec2, yaw: float) -> bool:
        """Whether some top-down grasp of the object leaves the hand clear of every bin and the robot's base.

        The Panda hand is 21 cm long along the fingers' closing direction: an object whose every grasp
        direction points the hand into a bin wall cannot be taken from above, whatever the planner does.
        Other objects are not counted: they can be moved first.
        """
        for hand in _hand_footprints(kind, size, center, yaw):
            if all(separated(hand, p.footprint, 0.005) for p in self.placed if p.kind in ("bin", "base")):
                return True
        return False

    def stack_on(
        self, name: str, shape: ObjectShape, below: dict[str, Any], below_shape: ObjectShape
    ) -> dict[str, Any]:
        """``shape`` standing in the tray or on the box ``below`` (its centre, a random yaw)."""
        x, y, z = below["pose"]["position_m"]
        yaw = round(float(self.rng.uniform(-math.pi, math.pi)), 3)
        if below_shape.kind == "tray":
            z_on = z + TRAY_FLOOR_PER_SCALE * float(below_shape.shape["scale"])
            item = _object_dict(name, shape, (x, y, round(z_on, 4)), yaw)
            item["rests_on"] = below["name"]
        else:
            item = _object_dict(name, shape, (x, y, round(z + below_shape.size_m[2], 4)), yaw)
        self.notes.append(f"{name} stands on {below['name']}")
        return item


#: Half extents of the Panda hand's footprint [m]: along the fingers' closing direction and across it.
HAND_HALF_M = (0.11, 0.04)


def _hand_footprints(kind: str, size: tuple[float, float], center: Vec2, yaw: float) -> list[Footprint]:
    """The hand's footprint for each top-down grasp direction the object offers (see :mod:`tamp_cli.motion.grasps`)."""
    limit = GRASPABLE_WIDTH_M
    if kind == "cylinder":
        return [Footprint(center, HAND_HALF_M, yaw + k * math.pi / 4) for k in range(4)]
    if kind == "tray":
        out = []
        for k in range(4):
            normal = yaw + k * math.pi / 2
            r = (size[0] if k % 2 == 0 else size[1]) / 2 - 0.012
            rim = (center[0] + r * math.cos(normal), center[1] + r * math.sin(normal))
            out.append(Footprint(rim, HAND_HALF_M, normal))
        return out
    return [
        Footprint(center, HAND_HALF_M, yaw + axis * math.pi / 2) for axis, width in enumerate(size) if width <= limit
    ]


def _bin_dict(
    name: str, size: tuple[float, float, float], pos: tuple[float, float, float], yaw: float
) -> dict[str, Any]:
    pose: dict[str, Any] = {"position_m": [round(v, 3) for v in pos]}
    if yaw:
        pose["quat_xyzw"] = list(yaw_quat(yaw))
    return {"name": name, "size_m": [round(v, 3) for v in size], "wall_thickness_m": 0.01, "pose": pose}


def _object_dict(name: str, shape: ObjectShape, pos: tuple[float, float, float], yaw: float) -> dict[str, Any]:
    return {
        "name": name,
        "shape": shape.shape,
        "pose": {"position_m": [round(v, 4) for v in pos], "quat_xyzw": list(yaw_quat(yaw))},
        "mass_kg": shape.mass_kg,
    }


def can_carry(below: ObjectShape, above: ObjectShape) -> bool:
    """Whether ``above`` may stand in or on ``below`` in a generated scene."""
    if below.kind == "tray":
        return fits_in_tray(above, below)
    if below.kind == "box" and above.kind == "box":
        return min(below.size_m[:2]) >= max(above.size_m[:2]) and below.size_m[2] + above.size_m[2] <= 0.16
    return False
