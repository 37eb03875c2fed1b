"""report.html of ``tamp bench --suite scenes``: the success rate, the failures by class and one row per
scene, linked to that run's own report.html (docs/scenes.md)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tamp_cli import __version__
from tamp_cli.report_html.page import write_page

if TYPE_CHECKING:
    from tamp_cli.bench.scene_suite.spec import SceneRecord

__all__ = ["write_scenes_html"]


def write_scenes_html(path: Path, summary: dict[str, Any], records: Sequence[SceneRecord]) -> Path:
    """Write the scene benchmark's report.html at ``path``, atomically; returns the path.

    Raises:
        OutputError: the page cannot be written.
    """
    rows = []
    for record in records:
        run_page = path.parent / "runs" / record.key / "report.html"
        row = asdict(record)
        row["href"] = f"runs/{record.key}/report.html" if run_page.is_file() else None
        rows.append(row)
    return write_page(path, "scenes.html.j2", s=summary, rows=rows, tamp_version=__version__)
