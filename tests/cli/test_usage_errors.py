"""Options Click rejects (wrong type, out of range, unknown, missing) end as one ``error:`` line and exit 2."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from tamp_cli.main import app
from tests.conftest import PAPER_SCENARIO, REPO

PAPER = str(PAPER_SCENARIO)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["plan", PAPER, "--seed", "x"], "tamp plan: Invalid value for '--seed'"),
        (["plan", PAPER, "--seed", "-1"], "tamp plan: Invalid value for '--seed'"),
        (["plan", PAPER, "--time-limit", "nan"], "tamp plan: Invalid value for '--time-limit'"),
        (["plan", PAPER, "--seeed", "3"], "tamp plan: no such option '--seeed'; valid: --audit, --checker"),
        (["plan", PAPER, "--planner"], "tamp plan: Option '--planner' requires an argument"),
        (["plan"], "tamp plan: Missing argument 'SCENARIO'"),
        (["validate", PAPER, "extra"], "tamp validate takes SCENARIO"),
        (["bench", "--trials", "x"], "tamp bench: Invalid value for '--trials'"),
        (["nope"], "No such command 'nope'; valid: plan"),
        (["scenarios", "copy"], "tamp scenarios copy: Missing argument 'name'"),
    ],
)
def test_a_usage_error_is_one_line_naming_the_option(runner: CliRunner, args: list[str], expected: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.stderr
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: tamp"), result.stderr
    assert expected in lines[0]


def test_no_arguments_still_prints_the_help(runner: CliRunner) -> None:
    result = runner.invoke(app, [])
    assert "Commands:" in result.stdout + result.stderr


_INTERRUPT_IMPORT = """
import sys
class Interrupt:
    def find_spec(self, name, path=None, target=None):
        if name == "tamp_cli.main":
            raise KeyboardInterrupt
        return None
sys.meta_path.insert(0, Interrupt())
from tamp_cli.entry import run
run()
"""


def test_ctrl_c_while_importing_the_cli_is_one_line_and_exit_130() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _INTERRUPT_IMPORT, "--help"],
        capture_output=True, text=True, timeout=60, env={**os.environ, "PYTHONPATH": str(REPO)},
    )  # fmt: skip
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "error: interrupted\n"
