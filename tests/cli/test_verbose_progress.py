"""``-v`` shows the library's INFO log; without it stderr stays quiet; progress lines and bars on stderr."""

from __future__ import annotations

import os
import pty
import select
import subprocess
import sys
import time
from pathlib import Path

from typer.testing import CliRunner

from tamp_cli.main import app
from tests.conftest import PAPER_SCENARIO, REPO


def test_verbose_logs_the_stages_of_a_task_plan(runner: CliRunner) -> None:
    result = runner.invoke(app, ["-v", "plan", str(PAPER_SCENARIO), "--task-only"])
    assert result.exit_code == 0, result.stderr
    assert f"INFO tamp_cli.scenario.load: reading and checking the scenario {PAPER_SCENARIO}" in result.stderr
    assert "INFO tamp_cli.task.solve: encoding the task of 'table_cleaning' and running Fast Downward" in result.stderr
    assert "INFO" not in result.stdout


def test_without_verbose_stderr_is_empty(runner: CliRunner) -> None:
    runner.invoke(app, ["-v", "validate", str(PAPER_SCENARIO)])  # -v of an earlier call does not stick
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--task-only"])
    assert result.exit_code == 0
    assert result.stderr == ""


def test_verbose_logs_the_planner_each_query_and_the_files_written(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = runner.invoke(app, ["-v", "plan", str(PAPER_SCENARIO), "--out", str(out), "-p", "birrt"])
    assert result.exit_code == 0, result.stderr
    err = result.stderr
    assert "INFO tamp_cli.run.pipeline: run table_cleaning: planner birrt (5 s per query, seed 0" in err
    assert "INFO tamp_cli.run.pipeline: task plan: 10 steps in" in err
    assert "INFO tamp_cli.run.steps: step 1/10 pick(tray1, table1, l_gripper): planning its motion" in err
    assert err.count("INFO tamp_cli.motion.ompl_query: motion query with birrt: solved in") >= 7
    assert f"INFO tamp_cli.atomic: wrote {out / 'report.json'}" in err


def _env(**extra: str) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(REPO), **extra}


def test_plain_progress_lines_when_stderr_is_not_a_terminal(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "tamp_cli", "plan", str(PAPER_SCENARIO), "--task-only"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=_env(TAMP_PROGRESS_INTERVAL="0.2"))
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert lines and all(ln.startswith("tamp plan: ") and ln.endswith(" elapsed)") for ln in lines), proc.stderr
    quiet = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=_env())
    assert quiet.stderr == ""  # the default interval (30 s) is longer than the command


def test_bench_prints_plain_progress_with_the_time_left(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "tamp_cli", "bench", "--trials", "2", "--distances", "3.13", "-p", "birrt"]
    cmd += ["--out", str(tmp_path / "b"), "--time-limit", "1"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=_env(TAMP_PROGRESS_INTERVAL="0.3"))
    assert proc.returncode == 0, proc.stderr
    assert "bench: 0/4 runs (0%)" in proc.stderr or "bench: 2/4 runs (50%)" in proc.stderr, proc.stderr
    assert "left" in proc.stderr


def _on_a_terminal(cmd: list[str], timeout: float) -> tuple[int, str]:
    """Run ``cmd`` with stderr on a pseudo-terminal; return its exit code and what the terminal showed."""
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=slave, env=_env(TERM="xterm"))
    os.close(slave)
    shown = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            shown += chunk
        elif proc.poll() is not None:
            break
    os.close(master)
    return proc.wait(timeout=10), shown.decode("utf-8", errors="replace")


def test_bench_shows_a_progress_bar_with_eta_on_a_terminal(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "tamp_cli", "bench", "--trials", "2", "--distances", "3.13", "-p", "birrt"]
    code, shown = _on_a_terminal([*cmd, "--out", str(tmp_path / "b"), "--time-limit", "1"], timeout=300)
    assert code == 0, shown
    assert "ETA" in shown and "/4" in shown, shown


def test_plan_shows_a_spinner_on_a_terminal() -> None:
    cmd = [sys.executable, "-m", "tamp_cli", "plan", str(PAPER_SCENARIO), "--task-only"]
    code, shown = _on_a_terminal(cmd, timeout=120)
    assert code == 0, shown
    assert "tamp plan: " in shown and "Fast Downward" in shown, shown
