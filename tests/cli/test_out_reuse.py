"""An --out folder holding an earlier run's outputs is refused (exit 3), or cleared with --force."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from tamp_cli.main import app
from tests.conftest import PAPER_SCENARIO

BENCH = ["bench", "--trials", "1", "--distances", "3.13", "-p", "birrt", "--time-limit", "1"]


def _earlier_plan(folder: Path) -> None:
    folder.mkdir()
    (folder / "report.json").write_text('{"old": true}')
    (folder / "execution.gif").write_bytes(b"GIF89a")
    (folder / "notes.txt").write_text("mine")


def test_plan_refuses_a_folder_with_an_earlier_run(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "out"
    _earlier_plan(out)
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--out", str(out)])
    assert result.exit_code == 3, result.stderr
    assert result.stderr == (
        f"error: {out}: holds the outputs of an earlier run (report.json, execution.gif); "
        "give another --out, or --force to replace them\n"
    )
    assert (out / "execution.gif").exists()


def test_plan_accepts_a_folder_without_outputs(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--out", str(out), "-p", "nope"])
    assert result.exit_code == 2 and "unknown planner" in result.stderr  # got past the folder check


def test_plan_force_replaces_the_earlier_outputs(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "out"
    _earlier_plan(out)
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--out", str(out), "--force", "-p", "birrt"])
    assert result.exit_code == 0, result.stderr
    assert not (out / "execution.gif").exists()  # stale: this run did not record
    assert "old" not in json.loads((out / "report.json").read_text())
    assert (out / "notes.txt").read_text() == "mine"  # not an output: left alone


def test_bench_refuses_an_earlier_benchmark_and_force_clears_stale_logs(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "bench"
    first = runner.invoke(app, [*BENCH, "--out", str(out)])
    assert first.exit_code == 0, first.stderr
    stale = out / "logs" / "table-d9.99.log"
    stale.write_text("an experiment this run does not have")
    again = runner.invoke(app, [*BENCH, "--out", str(out)])
    assert again.exit_code == 3
    assert again.stderr.startswith(f"error: {out}: holds the outputs of an earlier run (results.csv, summary.json")
    assert again.stderr.count("\n") == 1
    forced = runner.invoke(app, [*BENCH, "--out", str(out), "--force"])
    assert forced.exit_code == 0, forced.stderr
    assert not stale.exists()
    assert sorted(p.name for p in (out / "logs").iterdir()) == ["table-d3.13.log"]
