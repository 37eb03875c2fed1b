"""Without -v, stderr holds tamp's own lines only: no OMPL ``Error:``/``Info:`` lines, no nanobind leak report."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.conftest import REPO

# BIT* inside ompl.tools.Benchmark leaves its SpaceInformation to nanobind's leak report at exit.
BENCH = ["bench", "--trials", "1", "--distances", "3.13", "-p", "ompl.BITstar", "--time-limit", "0.5"]
# OMPL's AORRTC logs "Error: AORRTC: Zero-length path found" on every query (docs/planners.md).
PLAN = ["plan", "table_cleaning", "-p", "ompl.AORRTC", "--time-limit", "0.5", "--max-replans", "0"]


def _tamp(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("TAMP_OMPL_LOG", "TAMP_DEBUG")}
    cmd = [sys.executable, "-m", "tamp_cli", *args, "--out", str(tmp_path / "out")]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env={**env, "PYTHONPATH": str(REPO)})


def test_bench_stderr_is_empty_without_verbose_and_shows_the_teardown_with_it(tmp_path: Path) -> None:
    proc = _tamp(tmp_path, *BENCH)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    loud = _tamp(tmp_path, "-v", *BENCH, "--force")
    assert "nanobind: leaked" in loud.stderr


def test_plan_shows_no_ompl_lines_without_verbose(tmp_path: Path) -> None:
    proc = _tamp(tmp_path, *PLAN)
    assert proc.returncode == 1
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: pick(tray1"), proc.stderr
    loud = _tamp(tmp_path, "-v", *PLAN, "--force")
    assert "Error:   AORRTC: Zero-length path found" in loud.stderr
