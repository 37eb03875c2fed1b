"""Boustrophedon coverage of a rectangle by a rectangular footprint (the sponge on the table)."""

from __future__ import annotations

import math

Vec2 = tuple[float, float]

#: Neighbouring lanes overlap by this fraction of the footprint's width.
LANE_OVERLAP = 0.25


def boustrophedon(center_xy: Vec2, size_xy: Vec2, footprint_xy: Vec2, overlap: float = LANE_OVERLAP) -> list[Vec2]:
    """Corner points of a back-and-forth path of the footprint's centre that covers the rectangle.

    Strokes run along y; lanes step along x by ``(1 - overlap)`` footprint widths. The footprint's x
    extent is ``footprint_xy[0]``. The first and last lanes touch the rectangle's x edges and every stroke
    reaches its y edges, so the union of footprints covers the whole rectangle.
    """
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"`overlap` must be within [0, 1); got {overlap}")
    (cx, cy), (wx, wy), (fx, fy) = center_xy, size_xy, footprint_xy
    x0, x1 = cx - wx / 2 + fx / 2, cx + wx / 2 - fx / 2
    y0, y1 = cy - wy / 2 + fy / 2, cy + wy / 2 - fy / 2
    if x1 < x0:
        x0 = x1 = cx
    if y1 < y0:
        y0 = y1 = cy
    lanes = 1 if x1 == x0 else math.ceil((x1 - x0) / ((1 - overlap) * fx)) + 1
    points: list[Vec2] = []
    for i in range(lanes):
        x = x0 if lanes == 1 else x0 + (x1 - x0) * i / (lanes - 1)
        ys = (y0, y1) if i % 2 == 0 else (y1, y0)
        points += [(x, ys[0]), (x, ys[1])]
    return points
