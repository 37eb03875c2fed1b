"""Wipe coverage: which cells of the wipe area the sponge's bottom face has pressed on.

The wipe area (an axis-aligned rectangle of the table top) is cut into square-ish cells
(``cell_m``, default 5 mm; the area is divided into a whole number of cells, so cells are at most
``cell_m`` wide). A cell is *covered* once, at some update, its centre lies under the sponge's
bottom face and that face, directly above the centre, is at most ``tolerance_m`` (default 3 mm)
above the table top (or below it: pressed in). The bottom face is the sponge box's face whose
outward normal points most downward, taken at the sponge's simulated pose, so a tilted sponge
only covers the strip of its face that is actually down on the table.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from tamp_cli.atomic import write_with

if TYPE_CHECKING:
    from tamp_cli.scenario.model import Scenario

FloatArray = NDArray[np.float64]

#: Faces steeper than this (|normal z| below it) cannot press on the table.
_MIN_NORMAL_Z = 1e-3


def rotation_matrix(quat_xyzw: tuple[float, float, float, float] | FloatArray) -> FloatArray:
    """3x3 rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


class CoverageGrid:
    """Boolean coverage of an axis-aligned rectangle of the table top.

    Attributes:
        lo_xy / hi_xy: corners of the area [m], world x y.
        surface_z: height of the table top [m].
        tolerance_m: contact tolerance [m] (see the module docstring).
        nx / ny: number of cells along x and y; cells are ``cell_xy`` [m] wide.
        hits: (nx, ny) number of updates that covered each cell.
    """

    def __init__(
        self,
        center_xy_m: tuple[float, float],
        size_xy_m: tuple[float, float],
        surface_z_m: float,
        *,
        cell_m: float = 0.005,
        tolerance_m: float = 0.003,
    ) -> None:
        if not (size_xy_m[0] > 0 and size_xy_m[1] > 0):
            raise ValueError(f"`size_xy_m` must be positive; got {size_xy_m}")
        if not cell_m > 0 or not tolerance_m >= 0:
            raise ValueError("`cell_m` must be > 0 and `tolerance_m` >= 0")
        self.lo_xy = np.array([center_xy_m[0] - size_xy_m[0] / 2, center_xy_m[1] - size_xy_m[1] / 2])
        self.hi_xy = np.array([center_xy_m[0] + size_xy_m[0] / 2, center_xy_m[1] + size_xy_m[1] / 2])
        self.surface_z = float(surface_z_m)
        self.tolerance_m = float(tolerance_m)
        self.nx = max(1, math.ceil(size_xy_m[0] / cell_m - 1e-9))
        self.ny = max(1, math.ceil(size_xy_m[1] / cell_m - 1e-9))
        self.cell_xy = np.array([size_xy_m[0] / self.nx, size_xy_m[1] / self.ny])
        self.hits = np.zeros((self.nx, self.ny), dtype=np.int64)

    @classmethod
    def for_scenario(cls, scenario: Scenario, *, cell_m: float = 0.005, tolerance_m: float = 0.003) -> CoverageGrid:
        """The grid over the scenario's wipe area (the whole top's bounding rectangle when omitted)."""
        table = scenario.table
        if table.wipe_area is not None:
            center, size = table.wipe_area.center_xy_m, table.wipe_area.size_xy_m
        else:
            from tamp_cli.scenario.checks import table_top_box

            top = table_top_box(scenario)
            center = ((top.lo[0] + top.hi[0]) / 2, (top.lo[1] + top.hi[1]) / 2)
            size = (top.hi[0] - top.lo[0], top.hi[1] - top.lo[1])
        return cls(center, size, table.pose.position_m[2], cell_m=cell_m, tolerance_m=tolerance_m)

    # ----------------------------------------------------------------------------------- queries
    @property
    def covered(self) -> NDArray[np.bool_]:
        """(nx, ny) True where the cell has been wiped."""
        return self.hits > 0

    def fraction(self) -> float:
        """Fraction of the area's cells covered, in [0, 1]."""
        return float(np.count_nonzero(self.hits)) / self.hits.size

    def cell_centers(self) -> tuple[FloatArray, FloatArray]:
        """Cell-centre x (nx,) and y (ny,) coordinates [m]."""
        xs = self.lo_xy[0] + (np.arange(self.nx) + 0.5) * self.cell_xy[0]
        ys = self.lo_xy[1] + (np.arange(self.ny) + 0.5) * self.cell_xy[1]
        return xs, ys

    def reset(self) -> None:
        """Forget all coverage."""
        self.hits[:] = 0

    # ----------------------------------------------------------------------------------- updates
    def update_box(
        self,
        position_m: tuple[float, float, float] | FloatArray,
        quat_xyzw: tuple[float, float, float, float] | FloatArray,
        size_m: tuple[float, float, float] | FloatArray,
    ) -> int:
        """Cover the cells under the bottom face of a box (centre ``position_m``, extents ``size_m``).

        Returns the number of newly covered cells.
        """
        rot = rotation_matrix(quat_xyzw)
        size = np.asarray(size_m, dtype=float)
        k = int(np.argmax(np.abs(rot[2])))  # local axis closest to vertical
        sign = -1.0 if rot[2, k] > 0 else 1.0  # outward normal of the bottom face points down
        center = np.asarray(position_m, dtype=float) + sign * rot[:, k] * size[k] / 2
        a, b = [i for i in range(3) if i != k]
        return self.update_face(center, rot[:, a] * size[a] / 2, rot[:, b] * size[b] / 2)

    def update_face(self, center_m: FloatArray, half_a_m: FloatArray, half_b_m: FloatArray) -> int:
        """Cover the cells under the rectangle ``center ± s·half_a ± t·half_b`` (s, t in [-1, 1]) [m].

        Returns the number of newly covered cells.
        """
        c = np.asarray(center_m, dtype=float)
        ha = np.asarray(half_a_m, dtype=float)
        hb = np.asarray(half_b_m, dtype=float)
        normal_z = ha[0] * hb[1] - ha[1] * hb[0]
        if abs(normal_z) < _MIN_NORMAL_Z * np.linalg.norm(ha) * np.linalg.norm(hb):
            return 0
        if c[2] - abs(ha[2]) - abs(hb[2]) > self.surface_z + self.tolerance_m:
            return 0  # the whole face is too high
        reach = np.abs(ha[:2]) + np.abs(hb[:2])
        lo = np.floor((c[:2] - reach - self.lo_xy) / self.cell_xy).astype(int)
        hi = np.ceil((c[:2] + reach - self.lo_xy) / self.cell_xy).astype(int)
        i0, j0 = max(lo[0], 0), max(lo[1], 0)
        i1, j1 = min(hi[0], self.nx), min(hi[1], self.ny)
        if i0 >= i1 or j0 >= j1:
            return 0
        xs, ys = self.cell_centers()
        gx, gy = np.meshgrid(xs[i0:i1] - c[0], ys[j0:j1] - c[1], indexing="ij")
        # Solve [ha_xy hb_xy] [s t]^T = (x, y) - c_xy for the face point vertically above each cell centre.
        det = normal_z
        s = (gx * hb[1] - gy * hb[0]) / det
        t = (ha[0] * gy - ha[1] * gx) / det
        z = c[2] + s * ha[2] + t * hb[2]
        under = (np.abs(s) <= 1.0) & (np.abs(t) <= 1.0) & (z <= self.surface_z + self.tolerance_m)
        window = self.hits[i0:i1, j0:j1]
        new = int(np.count_nonzero(under & (window == 0)))
        window[under] += 1
        return new

    # ----------------------------------------------------------------------------------- export
    def to_image(self, scale: int = 4) -> NDArray[np.uint8]:
        """RGB heatmap (rows = y from top = +y, columns = x): grey unwiped, green to yellow by hits."""
        if scale < 1:
            raise ValueError(f"`scale` must be >= 1; got {scale}")
        hits = self.hits.T[::-1].astype(float)  # (ny, nx), +y at the top row
        img = np.empty((*hits.shape, 3), dtype=np.uint8)
        img[:] = (90, 90, 90)
        if hits.max() > 0:
            level = np.clip(np.log1p(hits) / np.log1p(hits.max()), 0.0, 1.0)
            wiped = hits > 0
            img[wiped, 0] = (60 + 195 * level[wiped]).astype(np.uint8)
            img[wiped, 1] = 200
            img[wiped, 2] = 60
        return np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)

    def write_png(self, path: Path | str, scale: int = 4) -> Path:
        """Write the heatmap as a PNG, atomically (see :mod:`tamp_cli.atomic`)."""
        import imageio.v3 as iio

        image = self.to_image(scale)
        return write_with(Path(path), lambda tmp: iio.imwrite(tmp, image, extension=".png"))
