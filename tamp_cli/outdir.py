"""Output folders that already hold a previous run's outputs: refused, or cleared with ``force``.

Writing a run into a folder of an earlier one would mix the two (a stale ``execution.gif`` next to a new
report, OMPL logs of experiments that did not run again). The commands refuse such a folder unless
``--force``, which first removes the earlier outputs, so that what the folder holds is one run's.
"""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

from tamp_cli.errors import OutputError

log = logging.getLogger(__name__)

#: What ``tamp plan`` leaves in its ``--out`` folder (docs/outputs.md).
PLAN_OUTPUTS = (
    "report.json", "report.html", "trajectory.json", "domain.pddl", "problem.pddl", "final.png", "coverage.png",
    "execution.gif", "execution.mp4",
)  # fmt: skip
#: What ``tamp bench`` leaves in its ``--out`` folder (docs/benchmark.md), the scene suite's included.
BENCH_OUTPUTS = (
    "results.csv", "summary.json", "report.html", "benchmark.db", "logs", "success.png", "path_length.png",
    "planning_time.png", "progress.csv", "anytime.png", "runs", "scenes",
)  # fmt: skip


def previous_outputs(folder: Path, names: tuple[str, ...]) -> list[Path]:
    """The entries of ``folder`` named in ``names`` (none when it does not exist or is not a folder)."""
    if not folder.is_dir():
        return []
    return [folder / name for name in names if (folder / name).exists() or (folder / name).is_symlink()]


def claim_output_dir(folder: Path, names: tuple[str, ...], *, force: bool) -> list[Path]:
    """Make sure ``folder`` holds no earlier outputs; with ``force`` remove them. Returns what was removed.

    Raises:
        OutputError: ``folder`` holds outputs of an earlier run and ``force`` is false, or they cannot be
            removed (exit code 3).
    """
    found = previous_outputs(folder, names)
    if not found:
        return []
    listed = ", ".join(p.name for p in found)
    if not force:
        raise OutputError(
            f"{folder}: holds the outputs of an earlier run ({listed}); give another --out, or --force to replace them"
        )
    for path in found:
        try:
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink()
        except OSError as exc:
            raise OutputError(f"{path}: cannot remove the earlier output ({exc.strerror or exc})") from exc
    log.info("--force: removed the earlier outputs in %s: %s", folder, listed)
    return found
