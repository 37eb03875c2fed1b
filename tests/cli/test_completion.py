"""Shell completion: ``--show-completion``, ``--install-completion`` and the completion protocol itself."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from tamp_cli.main import app
from tests.conftest import REPO


def test_show_completion_prints_the_bash_script(runner: CliRunner) -> None:
    result = runner.invoke(app, ["--show-completion", "bash"])
    assert result.exit_code == 0, result.stderr
    assert "_tamp_completion()" in result.stdout and "_TAMP_COMPLETE=complete_bash" in result.stdout


def test_install_completion_writes_the_script_for_the_shell(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO), "HOME": str(tmp_path), "SHELL": "/bin/bash"}
    proc = subprocess.run(
        [sys.executable, "-m", "tamp_cli", "--install-completion", "bash"], capture_output=True, text=True, env=env,
        timeout=60,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "_tamp_completion" in (tmp_path / ".bash_completions" / "tamp.sh").read_text()
    assert "tamp.sh" in (tmp_path / ".bashrc").read_text()


def test_the_shell_gets_the_commands_that_match() -> None:
    env = {**os.environ, "PYTHONPATH": str(REPO), "_TAMP_COMPLETE": "complete_bash", "COMP_WORDS": "tamp pl"}
    proc = subprocess.run(
        [sys.executable, "-m", "tamp_cli"], capture_output=True, text=True, env={**env, "COMP_CWORD": "1"}, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["plan", "planners"]
