"""coverage.png's figure: metres on both axes, the wipe area outlined, a legend and the covered percentage."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import pytest
from matplotlib.patches import Rectangle

from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.execution.coverage_plot import COVERAGE_DPI, COVERAGE_SIZE_IN, coverage_figure, pyplot, write_coverage_png


def half_wiped() -> CoverageGrid:
    grid = CoverageGrid((0.5, -0.05), (0.24, 0.3), 0.6)
    grid.update_box((0.44, -0.05, 0.61), (0.0, 0.0, 0.0, 1.0), (0.12, 0.3, 0.02))  # the -x half, pressed on
    return grid


def test_the_figure_is_in_metres_with_the_wipe_area_outlined_and_the_percentage() -> None:
    grid = half_wiped()
    assert 0.45 < grid.fraction() < 0.55
    fig = coverage_figure(grid, table_lo_xy_m=(-0.2, -0.7), table_hi_xy_m=(1.1, 0.7), required_fraction=0.95)
    try:
        overview, zoom = fig.axes[:2]
        for ax in (overview, zoom):
            assert ax.get_xlabel().startswith("x [m]") and ax.get_ylabel().startswith("y [m]")
            outlines = [
                p for p in ax.patches if isinstance(p, Rectangle) and not p.get_fill() and p.get_linestyle() == "--"
            ]
            assert len(outlines) == 1
            (x0, y0), w, h = outlines[0].get_xy(), outlines[0].get_width(), outlines[0].get_height()
            assert (x0, y0, x0 + w, y0 + h) == pytest.approx((*grid.lo_xy, *grid.hi_xy))
        x_lo, x_hi = overview.get_xlim()
        assert x_lo < -0.2 and x_hi > 1.1  # the overview shows the whole table top
        title = fig._suptitle.get_text()
        assert f"covered {100 * grid.fraction():.1f}%" in title and "needs 95%" in title
        labels = [t.get_text() for t in fig.legends[0].get_texts()]
        assert labels == ["table top", "wipe area", "wiped (once)", "wiped (most often)", "not wiped"]
    finally:
        pyplot().close(fig)


def test_the_png_has_the_documented_size(tmp_path: Path) -> None:
    path = write_coverage_png(half_wiped(), tmp_path / "coverage.png")
    w, h = COVERAGE_SIZE_IN
    assert iio.imread(path).shape[:2] == (round(h * COVERAGE_DPI), round(w * COVERAGE_DPI))
