"""Plane geometry of a generated table: footprints as oriented rectangles, gaps, and the arm's reach.

Everything here is 2-D (x y in the world frame) and free of PyBullet, so the generator stays fast and
its rules can be tested on their own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec2 = tuple[float, float]

#: Horizontal distance from the robot's base axis to a top-down grasp point on the table [m]. The Panda
#: reaches 0.855 m from its shoulder; measured with our IK, top-down poses 1-15 cm above the base's
#: height are reachable from about 0.3 m to 0.75 m. Grasp points stay inside [0.32, 0.66] m so every
#: object is within reach with a margin for the approach and lift lines.
GRASP_REACH_M = (0.32, 0.66)
#: Nothing the arm must reach into (wipe area, bin interiors) comes closer to the base axis than this [m].
MIN_BASE_CLEARANCE_M = 0.26
#: Farthest point of a wipe area from the base axis [m] (the sponge is pressed on the table there).
WIPE_REACH_M = 0.68
#: The robot's base (panda_link0) occupies this radius around its axis [m], plus a margin.
BASE_RADIUS_M = 0.14


@dataclass(frozen=True)
class Footprint:
    """An oriented rectangle: centre, half extents along its own axes, and yaw [rad]."""

    center: Vec2
    half: Vec2
    yaw: float

    def corners(self) -> list[Vec2]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        out = []
        for u, v in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
            dx, dy = u * self.half[0], v * self.half[1]
            out.append((self.center[0] + c * dx - s * dy, self.center[1] + s * dx + c * dy))
        return out

    def aabb(self) -> tuple[Vec2, Vec2]:
        """Axis-aligned bounds ((xmin, ymin), (xmax, ymax))."""
        xs, ys = zip(*self.corners(), strict=True)
        return (min(xs), min(ys)), (max(xs), max(ys))

    def inflated(self, margin: float) -> Footprint:
        return Footprint(self.center, (self.half[0] + margin, self.half[1] + margin), self.yaw)


def _axes(f: Footprint) -> list[Vec2]:
    c, s = math.cos(f.yaw), math.sin(f.yaw)
    return [(c, s), (-s, c)]


def overlaps(a: Footprint, b: Footprint) -> bool:
    """Whether two oriented rectangles intersect (separating-axis test)."""
    ca, cb = a.corners(), b.corners()
    for ax in _axes(a) + _axes(b):
        pa = [p[0] * ax[0] + p[1] * ax[1] for p in ca]
        pb = [p[0] * ax[0] + p[1] * ax[1] for p in cb]
        if max(pa) < min(pb) or max(pb) < min(pa):
            return False
    return True


def separated(a: Footprint, b: Footprint, gap: float) -> bool:
    """At least ``gap`` [m] between the two rectangles (each inflated by half of it), and their axis-aligned
    boxes disjoint too (the scenario check compares bounding boxes)."""
    if overlaps(a.inflated(gap / 2), b.inflated(gap / 2)):
        return False
    (alo, ahi), (blo, bhi) = a.aabb(), b.aabb()
    return any(ahi[i] <= blo[i] or bhi[i] <= alo[i] for i in range(2))


def inside(f: Footprint, lo: Vec2, hi: Vec2, margin: float = 0.0) -> bool:
    """Every corner lies in the axis-aligned rectangle ``lo..hi`` shrunk by ``margin``."""
    return all(lo[0] + margin <= x <= hi[0] - margin and lo[1] + margin <= y <= hi[1] - margin for x, y in f.corners())


def distance_range(f: Footprint, point: Vec2) -> tuple[float, float]:
    """Smallest and largest distance from ``point`` to the rectangle ``f`` [m] (0 when inside)."""
    c, s = math.cos(f.yaw), math.sin(f.yaw)
    dx, dy = point[0] - f.center[0], point[1] - f.center[1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    ex, ey = max(0.0, abs(lx) - f.half[0]), max(0.0, abs(ly) - f.half[1])
    far = max(math.dist(point, p) for p in f.corners())
    return math.hypot(ex, ey), far


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion (x, y, z, w) of a rotation by ``yaw`` [rad] about z, rounded to 7 digits."""
    return (0.0, 0.0, round(math.sin(yaw / 2), 7), round(math.cos(yaw / 2), 7))
