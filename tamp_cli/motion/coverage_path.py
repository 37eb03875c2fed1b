"""Boustrophedon coverage of a rectangle by a rectangular footprint at any yaw (the sponge on the table).

A footprint (half extents ``a``, ``b``, turned by ``yaw``) that moves along y sweeps every x of its
projection onto the x axis, so lanes may be spaced by up to that projection's width. Its ends are the
catch: a turned footprint covers the row at a stroke's end only near one corner. For a lane that must
cover the band ``x +- L/2``, the stroke has to go on until the footprint's lower boundary has passed the
far edge everywhere over the band: with ``top(u)`` the footprint's upper boundary at lateral offset
``u``, the centre must reach ``edge - min(top(-L/2), top(L/2))`` (``top`` is concave, so its minimum over
the band is at an end). :func:`stroke_pattern` chooses the widest band whose strokes stay within the room
given, so a footprint turned by 45 degrees covers the rectangle as fully as an aligned one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec2 = tuple[float, float]

#: Neighbouring lanes overlap by this fraction of their band.
LANE_OVERLAP = 0.25


@dataclass(frozen=True)
class StrokePattern:
    """Corner points of a coverage path of the footprint's centre, and how it was laid out.

    Attributes:
        points: the corners, in order (world x y [m]).
        along: ``y`` (strokes along y, lanes stepping along x) or ``x``.
        start: which corner it starts from, ``(sx, sy)`` with -1 for the low side and +1 for the high side.
        band_m: lateral extent each lane is responsible for [m].
    """

    points: list[Vec2]
    along: str
    start: tuple[int, int]
    band_m: float


def boustrophedon(center_xy: Vec2, size_xy: Vec2, footprint_xy: Vec2, overlap: float = LANE_OVERLAP) -> list[Vec2]:
    """Corner points of a back-and-forth path of an axis-aligned footprint's centre that covers the rectangle.

    Strokes run along y; lanes step along x by ``(1 - overlap)`` footprint widths. The first and last lanes
    touch the rectangle's x edges and every stroke reaches its y edges.
    """
    half = (footprint_xy[0] / 2, footprint_xy[1] / 2)
    room = (math.inf, math.inf)
    return stroke_pattern(center_xy, size_xy, half, 0.0, room, along="y", start=(-1, -1), overlap=overlap).points


def top_boundary(half: Vec2, yaw: float, u: float) -> float:
    """Highest y of the footprint (centred at the origin, half extents ``half``, turned by ``yaw``) at
    x = ``u``; -inf where the footprint does not reach ``u``."""
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(c * p * half[0] - s * q * half[1], s * p * half[0] + c * q * half[1]) for p, q in _SIGNS]
    best = -math.inf
    for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1], strict=True):
        lo, hi = min(x0, x1), max(x0, x1)
        if lo - 1e-12 <= u <= hi + 1e-12:
            y = y0 if abs(x1 - x0) < 1e-12 else y0 + (u - x0) * (y1 - y0) / (x1 - x0)
            best = max(best, y, y1 if abs(x1 - x0) < 1e-12 else y)
    return best


_SIGNS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def stroke_pattern(
    center_xy: Vec2,
    size_xy: Vec2,
    half: Vec2,
    yaw: float,
    room_xy: Vec2,
    *,
    along: str = "y",
    start: tuple[int, int] = (-1, -1),
    overlap: float = LANE_OVERLAP,
) -> StrokePattern:
    """A coverage path of the rectangle (``center_xy``, ``size_xy``) by the footprint (``half``, ``yaw``).

    Args:
        room_xy: how far the footprint's centre may go beyond the rectangle's edges in x and y [m] (the free
            table around it); strokes that would need more use a narrower band.
        along: the stroke direction, ``x`` or ``y``.
        start: the corner the path starts from (see :class:`StrokePattern`).
    """
    if not 0.0 <= overlap < 1.0:
        raise ValueError(f"`overlap` must be within [0, 1); got {overlap}")
    if along not in ("x", "y"):
        raise ValueError(f"`along` must be 'x' or 'y'; got {along!r}")
    swap = along == "x"
    # Work in a frame where strokes run along y: swap the axes (a reflection turns the yaw to pi/2 - yaw).
    cx, cy = (center_xy[1], center_xy[0]) if swap else center_xy
    wx, wy = (size_xy[1], size_xy[0]) if swap else size_xy
    ry = room_xy[0] if swap else room_xy[1]
    y_yaw = math.pi / 2 - yaw if swap else yaw
    c, s = abs(math.cos(y_yaw)), abs(math.sin(y_yaw))
    width = 2 * (c * half[0] + s * half[1])  # the footprint's x projection: what one stroke sweeps
    band, reach = _band(half, y_yaw, width * (1 - overlap), wy, ry)
    x0, x1 = cx - wx / 2 + band / 2, cx + wx / 2 - band / 2
    if x1 < x0:
        x0 = x1 = cx
    lanes = 1 if x1 - x0 < 1e-9 else math.ceil((x1 - x0) / band - 1e-9) + 1
    y_lo, y_hi = cy - wy / 2 + reach, cy + wy / 2 - reach
    if y_hi < y_lo:
        y_lo = y_hi = cy
    xs = [x0] if lanes == 1 else [x0 + (x1 - x0) * i / (lanes - 1) for i in range(lanes)]
    if start[0] > 0:
        xs.reverse()
    first = (y_lo, y_hi) if start[1] < 0 else (y_hi, y_lo)
    points: list[Vec2] = []
    for i, x in enumerate(xs):
        ys = first if i % 2 == 0 else (first[1], first[0])
        points += [(x, ys[0]), (x, ys[1])]
    if swap:
        points = [(y, x) for x, y in points]
    return StrokePattern(points, along, start, band)


def _band(half: Vec2, yaw: float, widest: float, length: float, room: float) -> tuple[float, float]:
    """The widest band (at most ``widest``) whose stroke ends stay within ``room`` beyond the edges, and the
    distance ``reach`` the centre keeps inside each end edge (negative: beyond it) [m]."""
    band = widest
    for _ in range(12):
        top = min(top_boundary(half, yaw, -band / 2), top_boundary(half, yaw, band / 2))
        if -top <= room or band < 0.2 * widest:
            return band, top
        band *= 0.8
    top = min(top_boundary(half, yaw, -band / 2), top_boundary(half, yaw, band / 2))
    return band, max(top, -room)
