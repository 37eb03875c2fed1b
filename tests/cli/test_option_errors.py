"""Options that would be ignored or misread are bad input: ``--trials 0``, a ``--param`` nobody uses."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from tamp_cli.main import app
from tests.conftest import PAPER_SCENARIO


def _one_line(result: object, code: int) -> str:
    stderr: str = result.stderr  # type: ignore[attr-defined]
    assert result.exit_code == code, stderr  # type: ignore[attr-defined]
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    return lines[0]


@pytest.mark.parametrize("suite", ["table", "mbm"])
def test_zero_trials_is_an_error(runner: CliRunner, suite: str) -> None:
    line = _one_line(runner.invoke(app, ["bench", "--suite", suite, "--trials", "0"]), 2)
    assert "'--trials'" in line and "greater than or equal to 1" in line


def test_a_bench_param_for_a_planner_not_selected_is_an_error(runner: CliRunner, tmp_path: object) -> None:
    result = runner.invoke(app, ["bench", "-p", "birrt", "--param", "rrtstar:range=0.5", "--trials", "1"])
    line = _one_line(result, 2)
    assert "--param rrtstar:range=0.5: planner rrtstar is not selected" in line
    assert "selected: ompl.RRTConnect, birrt (add -p rrtstar)" in line


def test_a_plan_param_the_planner_lacks_names_the_planners_that_have_it(runner: CliRunner) -> None:
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--param", "goal_bias=0.1"])
    line = _one_line(result, 2)
    assert "--param goal_bias=0.1: unknown parameter 'goal_bias' for planner psbirrt" in line
    assert "(it is a setting of rrtstar, " in line and "valid: alternate, " in line


def test_a_plan_param_no_planner_has_says_so(runner: CliRunner) -> None:
    line = _one_line(runner.invoke(app, ["plan", str(PAPER_SCENARIO), "-p", "birrt", "--param", "nope=1"]), 2)
    assert "unknown parameter 'nope' for planner birrt (no planner has it); valid: " in line
