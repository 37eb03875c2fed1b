"""The bench tables fit the terminal: split by columns, never wider than it, every planner still shown."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from tamp_cli.main import app

PLANNERS = ["birrt", "psbirrt", "rrtstar", "ompl.RRT"]


def test_tables_split_to_the_terminal_width(runner: CliRunner, tmp_path: Path) -> None:
    args = ["bench", "--trials", "1", "--distances", "3.13", "--time-limit", "0.5", "--out", str(tmp_path / "b")]
    for p in PLANNERS:
        args += ["-p", p]
    result = runner.invoke(app, args, env={"COLUMNS": "70"})
    assert result.exit_code == 0, result.stderr
    box = [ln for ln in result.stdout.splitlines() if ln[:1] in "┏┃┡│└"]
    assert box and max(len(ln) for ln in box) <= 70, max(box, key=len)
    assert sum(ln.startswith("┏") for ln in box) >= 4  # Table I and the effort table, each split
    headers = "\n".join(ln for ln in box if ln.startswith("┃"))
    for name in ["ompl.RRTConnect", *PLANNERS, "med time ms", "med checks", "certified"]:
        assert name in headers or name in result.stdout, name
    wide = runner.invoke(app, [*args, "--force"], env={"COLUMNS": "400"})
    assert wide.exit_code == 0, wide.stderr
    assert sum(ln.startswith("┏") for ln in wide.stdout.splitlines()) == 2  # room for all: one table each
