"""Each bad input is one clear line on stderr with its documented exit code (2 input, 3 output)."""

from __future__ import annotations

import builtins
from pathlib import Path
from typing import Any

import pytest
import yaml
from typer.testing import CliRunner

from tamp_cli.bench.pairs import MAX_ATTEMPTS_PER_PAIR
from tamp_cli.main import app

FAST = ["--trials", "1", "--max-iter", "50", "--time-limit", "1"]


def run(args: list[str], tmp_path: Path) -> Any:
    return CliRunner().invoke(app, ["bench", *args, "--out", str(tmp_path / "out")])


def error_line(result: Any) -> str:
    lines = result.stderr.strip().splitlines()
    assert lines and lines[-1].startswith("error: "), result.stderr
    return str(lines[-1])


def test_unknown_planner_lists_the_known_ones(tmp_path: Path) -> None:
    result = run(["-p", "nosuch", *FAST], tmp_path)
    assert result.exit_code == 2
    line = error_line(result)
    assert line.startswith("error: unknown planner 'nosuch'; valid: all, birrt, birrtstar, ")
    assert "ompl.RRTConnect" in line and "psbirrt" in line


def test_unknown_planner_parameter(tmp_path: Path) -> None:
    result = run(["-p", "psbirrt", "--param", "psbirrt:warp=1", *FAST], tmp_path)
    assert result.exit_code == 2
    assert error_line(result).startswith("error: planner psbirrt: unknown parameter 'warp' for PSBiRRTSettings")


def test_unreachable_distance(tmp_path: Path) -> None:
    result = run(["-p", "psbirrt", "--distances", "3.13,13.5", *FAST], tmp_path)
    assert result.exit_code == 2
    assert error_line(result) == (
        "error: distance 13.5 rad: no start-goal pair reaches it (the joint box's diagonal is 13.037 rad)"
    )


def test_distance_without_valid_pairs_after_bounded_attempts(tmp_path: Path) -> None:
    result = run(["-p", "psbirrt", "--distances", "12.9", *FAST], tmp_path)
    assert result.exit_code == 2
    assert error_line(result) == (
        f"error: distance 12.9 rad: no valid start-goal pair found: no valid pair from {MAX_ATTEMPTS_PER_PAIR} start states "
        "x 20 directions (pair 1 of 1); use a shorter distance"
    )
    result = run(["-p", "psbirrt", "--distances", "12.9", "--endpoints", "anywhere", *FAST], tmp_path)
    assert result.exit_code == 2
    assert error_line(result) == (
        f"error: distance 12.9 rad: no valid start-goal pair found: no valid goal from {MAX_ATTEMPTS_PER_PAIR} valid start "
        "states x 20 directions (pair 1 of 1); use a shorter distance"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--pairs", "bogus"], "error: --pairs 'bogus': valid: nontrivial, any"),
        (["--endpoints", "nowhere"], "error: --endpoints 'nowhere': valid: over-table, anywhere"),
        (
            ["--held", "mug2"],
            "error: --held 'mug2': not an object of scenario 'table_cleaning'; valid: none, tray1, tray2, mug",
        ),
    ],
)
def test_bad_table_protocol_options(args: list[str], message: str, tmp_path: Path) -> None:
    result = run(["-p", "psbirrt", "--distances", "3.13", *args, *FAST], tmp_path)
    assert result.exit_code == 2
    assert error_line(result) == message


def test_unreadable_moveit_file(tmp_path: Path) -> None:
    bad = tmp_path / "broken_set"
    bad.mkdir()
    (bad / "scene0001.yaml").write_text("world: [unclosed\n", encoding="utf-8")
    (bad / "request0001.yaml").write_text("group_name: panda_arm\n", encoding="utf-8")
    result = run(["--suite", "mbm", str(bad), "-p", "psbirrt", *FAST], tmp_path)
    assert result.exit_code == 2
    assert "scene0001.yaml" in error_line(result)


def test_unsupported_moveit_field(tmp_path: Path, mbm_dir: Path) -> None:
    src = mbm_dir / "box_panda"
    bad = tmp_path / "diff_set"
    bad.mkdir()
    scene = yaml.safe_load((src / "scene0001.yaml").read_text(encoding="utf-8"))
    scene["is_diff"] = True
    (bad / "scene0001.yaml").write_text(yaml.safe_dump(scene), encoding="utf-8")
    (bad / "request0001.yaml").write_text((src / "request0001.yaml").read_text(encoding="utf-8"), encoding="utf-8")
    result = run(["--suite", "mbm", str(bad), "-p", "psbirrt", *FAST], tmp_path)
    assert result.exit_code == 2
    line = error_line(result)
    assert "scene0001.yaml" in line and "diff scenes are not supported" in line


def test_output_folder_that_cannot_be_written(tmp_path: Path) -> None:
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder", encoding="utf-8")
    result = CliRunner().invoke(app, ["bench", "-p", "psbirrt", *FAST, "--out", str(blocker / "out")])
    assert result.exit_code == 3
    assert error_line(result).startswith(f"error: {blocker / 'out'}: cannot create output folder")


def test_scheduler_without_dask_names_the_extra(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real_import = builtins.__import__

    def no_dask(name: str, *args: Any, **kwargs: Any) -> Any:
        if name.startswith("dask"):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    result = run(["-p", "psbirrt", "--distances", "3.13", *FAST, "--scheduler", "tcp://127.0.0.1:1"], tmp_path)
    assert result.exit_code == 2
    assert error_line(result) == (
        "error: --scheduler needs Dask: install the optional extra tamp[distributed] (pip install 'tamp[distributed]')"
    )


def test_path_argument_needs_the_mbm_suite(tmp_path: Path) -> None:
    result = run([str(tmp_path), *FAST], tmp_path)
    assert result.exit_code == 2
    assert "only used with --suite mbm" in error_line(result)
