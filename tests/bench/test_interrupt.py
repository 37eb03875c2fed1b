"""Two Ctrl-Cs (as GNU ``timeout -s INT`` sends them: to tamp and to its group) still write the finished rows."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import REPO


def _interrupt_twice(cmd: list[str], after_runs: int, wait_s: float) -> tuple[int, str]:
    """Start ``cmd``, wait until its progress lines report ``after_runs`` finished runs (at most ``wait_s``),
    send two SIGINTs 50 ms apart; its exit code and stderr."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "TAMP_PROGRESS_INTERVAL": "0.2"}
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stderr is not None
    deadline = time.monotonic() + wait_s
    for line in proc.stderr:
        done = line.split(" runs ")[0].removeprefix("bench: ").split("/")[0]
        if (done.isdigit() and int(done) >= after_runs) or time.monotonic() > deadline:
            break
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


@pytest.mark.parametrize("workers", ["1"])
def test_a_second_ctrl_c_still_writes_the_finished_runs(tmp_path: Path, workers: str) -> None:
    out = tmp_path / "bench"
    cmd = [sys.executable, "-m", "tamp_cli", "bench", "--trials", "40", "--distances", "3.13,3.2", "-p", "birrt"]
    cmd += ["--time-limit", "1", "--workers", workers, "--out", str(out)]
    returncode, err = _interrupt_twice(cmd, after_runs=3, wait_s=240)  # once some runs have finished
    assert returncode == 130, err
    assert "interrupted: " in err and f"outputs written to {out}" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert 3 <= len(rows) < 160, len(rows)


def test_a_second_ctrl_c_still_writes_the_finished_scenes(tmp_path: Path) -> None:
    out = tmp_path / "scenes"
    cmd = [sys.executable, "-m", "tamp_cli", "bench", "--suite", "scenes", "--generate", "4", "--objects", "1"]
    cmd += ["--paper-runs", "0", "--out", str(out)]
    returncode, err = _interrupt_twice(cmd, after_runs=1, wait_s=300)  # once a scene has finished
    assert returncode == 130, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert 1 <= len(rows) < 4, len(rows)
