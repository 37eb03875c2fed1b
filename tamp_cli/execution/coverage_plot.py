"""coverage.png: the wipe coverage seen from above, drawn with matplotlib (Agg backend).

The picture shows the table top in world x / y [m], the wipe area outlined, each cell of the wipe area
coloured by how often the sponge's bottom face pressed on it (grey: never), a legend, and the covered
percentage against the ``clean`` goal's threshold. Written atomically (:mod:`tamp_cli.atomic`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tamp_cli.atomic import write_with
from tamp_cli.execution.coverage import CoverageGrid

__all__ = ["COVERAGE_DPI", "COVERAGE_SIZE_IN", "coverage_figure", "write_coverage_png"]

#: Figure size [in] and resolution [dots per inch] of coverage.png (1100 x 550 px).
COVERAGE_SIZE_IN = (10.0, 5.0)
COVERAGE_DPI = 110
_UNWIPED = "#8c8c8c"
_WIPED = ("#3cc83c", "#ffd700")
_TABLE = "#e9e2d0"
_TABLE_EDGE = "#7a6a48"
_OUTLINE = "#1f3a93"


def pyplot() -> Any:
    """matplotlib's pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def coverage_figure(
    grid: CoverageGrid,
    *,
    table_lo_xy_m: tuple[float, float] | None = None,
    table_hi_xy_m: tuple[float, float] | None = None,
    required_fraction: float | None = None,
    title: str = "",
) -> Any:
    """The coverage figure (a matplotlib Figure; close it with ``pyplot().close(fig)``).

    With the table's corners, a small left panel shows the wipe area on the whole table top and the right
    panel zooms on the wipe area; without them, only the zoom is drawn.

    Args:
        grid: the coverage grid of the run.
        table_lo_xy_m / table_hi_xy_m: corners of the table top [m].
        required_fraction: the ``clean`` goal's threshold in [0, 1], printed beside the covered percentage.
        title: first title line (e.g. the scenario name).
    """
    plt = pyplot()
    from matplotlib.patches import Patch

    table = table_lo_xy_m is not None and table_hi_xy_m is not None
    if table:
        fig, (overview, ax) = plt.subplots(
            1, 2, figsize=COVERAGE_SIZE_IN, gridspec_kw={"width_ratios": [1.0, 2.0]}, layout="constrained"
        )
        assert table_lo_xy_m is not None and table_hi_xy_m is not None
        _draw(overview, grid, table_lo_xy_m, table_hi_xy_m)
        overview.set_title("on the table top", fontsize="medium")
    else:
        fig, ax = plt.subplots(figsize=COVERAGE_SIZE_IN, layout="constrained")
    image = _draw(ax, grid, None, None)
    ax.set_title("wipe area", fontsize="medium")
    if image is not None:
        bar = fig.colorbar(image, ax=ax, fraction=0.05, pad=0.02)
        bar.set_label("times pressed on (log scale)")
        from matplotlib.ticker import LogLocator, NullFormatter, StrMethodFormatter

        bar.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        bar.ax.yaxis.set_major_formatter(StrMethodFormatter("{x:.0f}"))
        bar.ax.yaxis.set_minor_formatter(NullFormatter())
    handles = [
        Patch(facecolor="none", edgecolor=_OUTLINE, linestyle="--", linewidth=2.0, label="wipe area"),
        Patch(facecolor=_WIPED[0], label="wiped (once)"),
        Patch(facecolor=_WIPED[1], label="wiped (most often)"),
        Patch(facecolor=_UNWIPED, label="not wiped"),
    ]
    if table:
        handles.insert(0, Patch(facecolor=_TABLE, edgecolor=_TABLE_EDGE, label="table top"))
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), frameon=False)
    covered = f"covered {100.0 * grid.fraction():.1f}% of {grid.hits.size} cells of {grid.cell_xy[0] * 1000:.1f} mm"
    if required_fraction is not None:
        covered += f" (the clean goal needs {100.0 * required_fraction:.0f}%)"
    fig.suptitle("\n".join(t for t in (title, covered) if t))
    return fig


def _draw(
    ax: Any, grid: CoverageGrid, table_lo: tuple[float, float] | None, table_hi: tuple[float, float] | None
) -> Any:
    """Draw the table top (when given), the cells and the wipe area's outline on ``ax``, in metres; returns
    the image of the wiped cells (None when nothing was wiped)."""
    from matplotlib.colors import LinearSegmentedColormap, ListedColormap, LogNorm
    from matplotlib.patches import Rectangle

    (x0, y0), (x1, y1) = grid.lo_xy, grid.hi_xy
    lo_x, lo_y, hi_x, hi_y = float(x0), float(y0), float(x1), float(y1)
    if table_lo is not None and table_hi is not None:
        (tx0, ty0), (tx1, ty1) = table_lo, table_hi
        ax.add_patch(Rectangle((tx0, ty0), tx1 - tx0, ty1 - ty0, facecolor=_TABLE, edgecolor=_TABLE_EDGE, zorder=0))
        lo_x, lo_y, hi_x, hi_y = min(lo_x, tx0), min(lo_y, ty0), max(hi_x, tx1), max(hi_y, ty1)
    extent = (float(x0), float(x1), float(y0), float(y1))
    hits = grid.hits.T.astype(float)  # (ny, nx), origin lower: row 0 is the lowest y
    ax.imshow(
        np.zeros_like(hits),
        extent=extent,
        origin="lower",
        cmap=ListedColormap([_UNWIPED]),
        interpolation="nearest",
        zorder=1,
    )
    wiped = np.ma.masked_less_equal(hits, 0.0)
    image = None
    if wiped.count():
        cmap = LinearSegmentedColormap.from_list("wiped", list(_WIPED))
        top = max(float(hits.max()), 2.0)
        image = ax.imshow(
            wiped, extent=extent, origin="lower", cmap=cmap, norm=LogNorm(1.0, top), interpolation="nearest", zorder=2
        )
    ax.add_patch(
        Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor=_OUTLINE, linewidth=2.0, linestyle="--", zorder=3)
    )
    margin = 0.05 * max(hi_x - lo_x, hi_y - lo_y)
    ax.set_xlim(lo_x - margin, hi_x + margin)
    ax.set_ylim(lo_y - margin, hi_y + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (world)")
    ax.set_ylabel("y [m] (world)")
    ax.grid(True, alpha=0.25, zorder=4)
    return image


def write_coverage_png(grid: CoverageGrid, path: Path | str, **figure: Any) -> Path:
    """Write :func:`coverage_figure` (same keyword arguments) as a PNG at ``path``, atomically."""
    plt = pyplot()
    fig = coverage_figure(grid, **figure)
    try:
        return write_with(Path(path), lambda tmp: fig.savefig(tmp, format="png", dpi=COVERAGE_DPI))
    finally:
        plt.close(fig)
