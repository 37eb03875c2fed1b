"""Coverage-grid geometry: known footprints cover the expected cells."""

from __future__ import annotations

import math
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from tamp_cli.execution.coverage import CoverageGrid

TOP = 0.6
SPONGE = (0.04, 0.02, 0.03)  # 8 x 4 cells of 5 mm


def grid() -> CoverageGrid:
    """A 10 cm x 10 cm area, 20 x 20 cells of 5 mm, on a table top at z = 0.6."""
    return CoverageGrid((0.5, 0.0), (0.1, 0.1), TOP, cell_m=0.005, tolerance_m=0.003)


def yaw(angle: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def test_cells_divide_the_area() -> None:
    g = CoverageGrid((0.0, 0.0), (0.1, 0.052), TOP, cell_m=0.005)
    assert (g.nx, g.ny) == (20, 11)  # 52 mm -> 11 cells of 4.7 mm
    xs, ys = g.cell_centers()
    assert xs[0] == pytest.approx(-0.0475) and ys[-1] == pytest.approx(0.026 - 0.052 / 22)


def test_a_flat_box_on_the_table_covers_its_footprint() -> None:
    g = grid()
    # centred on a cell corner: exactly 8 x 4 cells lie under it
    new = g.update_box((0.5, 0.0, TOP + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE)
    assert new == 32 and g.fraction() == pytest.approx(32 / 400)
    covered = np.argwhere(g.covered)
    assert covered[:, 0].min() == 6 and covered[:, 0].max() == 13  # x cells 6..13
    assert covered[:, 1].min() == 8 and covered[:, 1].max() == 11  # y cells 8..11
    assert g.update_box((0.5, 0.0, TOP + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE) == 0  # nothing new
    assert g.hits.max() == 2


def test_a_yawed_box_covers_the_rotated_footprint() -> None:
    g = grid()
    assert g.update_box((0.5, 0.0, TOP + SPONGE[2] / 2), yaw(math.pi / 2), SPONGE) == 32
    covered = np.argwhere(g.covered)
    assert np.ptp(covered[:, 0]) == 3 and np.ptp(covered[:, 1]) == 7  # 4 x 8 now


def test_height_tolerance() -> None:
    g = grid()
    assert g.update_box((0.5, 0.0, TOP + 0.0035 + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE) == 0  # hovering 3.5 mm
    assert g.update_box((0.5, 0.0, TOP + 0.0025 + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE) == 32  # within 3 mm
    g.reset()
    assert g.update_box((0.5, 0.0, TOP - 0.002 + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE) == 32  # pressed in


def test_an_upside_down_box_uses_its_lowest_face() -> None:
    g = grid()
    flipped = (1.0, 0.0, 0.0, 0.0)  # 180 degrees about x: the top face is now the bottom
    assert g.update_box((0.5, 0.0, TOP + SPONGE[2] / 2), flipped, SPONGE) == 32


def test_a_tilted_box_covers_only_the_strip_that_is_down() -> None:
    g = grid()
    tilt = math.atan(0.006 / 0.04)  # about y: the +x edge 6 mm higher than the -x edge
    quat = (0.0, -math.sin(tilt / 2), 0.0, math.cos(tilt / 2))
    # the -x edge rests on the table; the face rises 1.5 mm per 1 cm of x
    centre_z = TOP + 0.003 + SPONGE[2] / 2 * math.cos(tilt)
    g.update_box((0.5, 0.0, centre_z), quat, SPONGE)
    covered = np.argwhere(g.covered)
    assert set(covered[:, 1]) == {8, 9, 10, 11}
    assert covered[:, 0].min() == 6 and covered[:, 0].max() == 9  # the lower half of the face only


def test_boxes_outside_the_area_or_on_their_side_cover_nothing() -> None:
    g = grid()
    assert g.update_box((0.7, 0.0, TOP + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE) == 0
    partly = g.update_box((0.45, 0.0, TOP + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE)  # half outside
    assert partly == 16
    assert g.update_box((0.5, 0.0, 0.9), (0, 0, 0, 1), SPONGE) == 0  # far above


def test_invalid_grids_raise() -> None:
    with pytest.raises(ValueError, match="size_xy_m"):
        CoverageGrid((0, 0), (0.0, 0.1), TOP)
    with pytest.raises(ValueError, match="cell_m"):
        CoverageGrid((0, 0), (0.1, 0.1), TOP, cell_m=0.0)


def test_heatmap_png(tmp_path: Path) -> None:
    g = grid()
    g.update_box((0.5, 0.0, TOP + SPONGE[2] / 2), (0, 0, 0, 1), SPONGE)
    path = g.write_png(tmp_path / "coverage.png", scale=3)
    image = iio.imread(path)
    assert image.shape == (60, 60, 3)
    assert len(np.unique(image.reshape(-1, 3), axis=0)) == 2  # wiped and unwiped
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
