"""Fast Downward runs in a private folder, and child processes die with tamp on every way out."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tamp_cli.scenario import load_scenario
from tamp_cli.task import solve_task
from tamp_cli.task.process import ChildTimeout, run_guarded
from tests.conftest import PAPER_PLAN, PAPER_SCENARIO, REPO, SCENARIOS

TAMP = [sys.executable, "-m", "tamp_cli"]


def test_the_callers_folder_is_left_untouched(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert solve_task(load_scenario(PAPER_SCENARIO)).as_strings() == PAPER_PLAN
    assert list(tmp_path.iterdir()) == []


def test_a_folder_named_output_sas_in_the_callers_folder_does_not_matter(tmp_path: Path) -> None:
    (tmp_path / "output.sas").mkdir()
    (tmp_path / "plan.txt").write_text("(pick nothing here)\n")
    result = subprocess.run(
        [*TAMP, "plan", str(PAPER_SCENARIO), "--task-only", "--json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["plan"] == PAPER_PLAN


def test_concurrent_task_plans_from_one_folder_each_get_their_own_plan(tmp_path: Path) -> None:
    scenes = ["table_cleaning", "two_bins", "crowded_table", "table_cleaning"]
    expected = {name: solve_task(load_scenario(SCENARIOS / f"{name}.yaml")).as_strings() for name in set(scenes)}
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    procs = [
        subprocess.Popen(
            [*TAMP, "plan", str(SCENARIOS / f"{name}.yaml"), "--task-only", "--json"],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        for name in scenes
    ]
    for name, proc in zip(scenes, procs, strict=True):
        out, err = proc.communicate(timeout=180)
        assert proc.returncode == 0, err
        assert json.loads(out)["plan"] == expected[name]
    assert list(tmp_path.iterdir()) == []


# --- the guard: a process tree that outlives nothing ---------------------------------------------

#: A command that starts two grandchildren and writes their pids, then waits for them.
_TREE = "sleep 60 & echo $! > {pids}; sleep 60 & echo $! >> {pids}; wait"

#: A Python parent standing in for tamp: runs the tree guarded, says when it runs, then waits for its fate.
_PARENT = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    sys.path.insert(0, {repo!r})
    from tamp_cli.task.process import run_guarded
    folder = Path({folder!r})
    try:
        run_guarded(["sh", "-c", {tree!r}], cwd=folder, log=folder / "log.txt")
    except KeyboardInterrupt:
        sys.exit(130)
    """
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie still answers kill(0); it has finished, which is what matters.
    with open(f"/proc/{pid}/stat") as stat:
        return stat.read().split(")")[-1].split()[0] != "Z"


def _start_parent(tmp_path: Path) -> tuple[subprocess.Popen[bytes], list[int]]:
    pids = tmp_path / "pids.txt"
    script = _PARENT.format(repo=str(REPO), folder=str(tmp_path), tree=_TREE.format(pids=pids))
    parent = subprocess.Popen([sys.executable, "-c", script])
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        text = pids.read_text() if pids.exists() else ""
        if len(text.split()) == 2:
            return parent, [int(p) for p in text.split()]
        time.sleep(0.05)
    parent.kill()
    raise AssertionError("the guarded tree did not start")


def _wait_gone(pids: list[int], seconds: float = 5.0) -> list[int]:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if _alive(p)]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT], ids=["kill", "term", "ctrl-c"])
def test_grandchildren_die_when_the_parent_dies(tmp_path: Path, how: signal.Signals) -> None:
    parent, grandchildren = _start_parent(tmp_path)
    try:
        assert all(_alive(p) for p in grandchildren)
        parent.send_signal(how)
        parent.wait(timeout=10)
        assert _wait_gone(grandchildren) == []
    finally:
        parent.kill()
        for pid in grandchildren:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def test_a_timeout_kills_the_whole_tree(tmp_path: Path) -> None:
    pids = tmp_path / "pids.txt"
    with pytest.raises(ChildTimeout):
        run_guarded(["sh", "-c", _TREE.format(pids=pids)], cwd=tmp_path, log=tmp_path / "log.txt", timeout_s=1.0)
    assert _wait_gone([int(p) for p in pids.read_text().split()]) == []


def test_the_exit_code_comes_through(tmp_path: Path) -> None:
    result = run_guarded(["sh", "-c", "echo hello; exit 11"], cwd=tmp_path, log=tmp_path / "log.txt")
    assert result.returncode == 11
    assert result.log.read_text() == "hello\n"
