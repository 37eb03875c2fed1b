"""``tamp bench`` end to end: a small sweep's outputs, its OMPL log, and the Table-I-shaped output."""

from __future__ import annotations

import csv
import json
import sqlite3
import subprocess
from pathlib import Path

import pytest

from tamp_cli.bench.benchlog import stats_command
from tamp_cli.bench.records import CSV_COLUMNS

PLANNERS = ["ompl.RRTConnect", "psbirrt", "birrt"]


def rows(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_outputs_exist_and_parse(small_sweep: tuple[Path, str]) -> None:
    out, _ = small_sweep
    for name in (
        "results.csv",
        "summary.json",
        "benchmark.db",
        "success.png",
        "path_length.png",
        "planning_time.png",
        "logs/table-d3.13.log",
        "logs/table-d4.00.log",
    ):
        assert (out / name).is_file(), name
    assert (out / "success.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = rows(out)
    assert list(data[0]) == list(CSV_COLUMNS)
    assert len(data) == 2 * 3 * 3
    assert [r["planner"] for r in data[:9]] == [p for p in PLANNERS for _ in range(3)]
    for r in data:
        assert r["suite"] == "table" and r["seed"] == "3"
        assert abs(float(r["start_goal_distance"]) - float(r["requested_distance"])) < 1e-9
        if r["success"] == "true":
            assert (
                float(r["raw_length"]) >= float(r["simplified_length"]) - 1e-9 >= float(r["start_goal_distance"]) - 2e-9
            )
            assert int(r["collision_checks"]) > 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["groups"] == ["3.13", "4.00"] and summary["planners"] == PLANNERS
    cell = summary["results"]["3.13"]["psbirrt"]
    for key in (
        "runs",
        "solved",
        "success_rate",
        "median_time_s",
        "mean_time_s",
        "mean_path_length",
        "median_collision_checks",
        "median_time_ratio",
        "invalid_paths",
    ):
        assert key in cell
    assert cell["runs"] == 3
    assert summary["results"]["all"]["ompl.RRTConnect"]["median_time_ratio"] == 1.0


def test_log_is_written_by_benchmark_and_loads_into_planner_arena_db(
    small_sweep: tuple[Path, str], tmp_path: Path
) -> None:
    out, _ = small_sweep
    log = (out / "logs" / "table-d3.13.log").read_text(encoding="utf-8")
    assert log.startswith("OMPL version ")
    assert "start_goal_distance REAL = 3.13" in log
    for name in (
        "geometric_ompl.RRTConnect",
        "geometric_psbirrt",
        "valid independent BOOLEAN",
        "collision checks INTEGER",
        "simplified solution length REAL",
    ):
        assert name in log
    command = stats_command()
    if command is None:
        pytest.skip("ompl_benchmark_statistics is not installed")
    db = tmp_path / "arena.db"
    logs = sorted(str(p) for p in (out / "logs").glob("*.log"))
    subprocess.run([*command, *logs, "-d", str(db)], check=True, capture_output=True)
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT COUNT(*) FROM runs").fetchone() == (18,)
        assert conn.execute("SELECT COUNT(*) FROM experiments").fetchone() == (2,)
        columns = {row[1] for row in conn.execute("PRAGMA table_info(runs)")}
        assert {"valid_independent", "collision_checks", "iterations", "time"} <= columns
        distances = sorted(r[0] for r in conn.execute("SELECT start_goal_distance FROM experiments"))
        assert distances == [3.13, 4.0]
        # the runs in the log are the runs in results.csv, in the same order per planner
        times = [
            r[0]
            for r in conn.execute(
                "SELECT time FROM runs JOIN plannerConfigs p ON p.id = runs.plannerid "
                "JOIN experiments e ON e.id = runs.experimentid WHERE e.start_goal_distance = 3.13 "
                "AND p.name = 'geometric_psbirrt' ORDER BY runs.id"
            )
        ]
    csv_times = [float(r["time_s"]) for r in rows(out) if r["planner"] == "psbirrt" and r["group"] == "3.13"]
    assert times == pytest.approx(csv_times, rel=1e-5)
    with sqlite3.connect(out / "benchmark.db") as conn:
        assert conn.execute("SELECT COUNT(*) FROM runs").fetchone() == (18,)


def test_table_is_shaped_like_table_one(small_sweep: tuple[Path, str]) -> None:
    _, stdout = small_sweep
    assert (
        "Table suite (the source paper's Table I): mean raw path length [rad] and successful paths (seed 3)" in stdout
    )
    for token in ("ompl.RRTConnect", "psbirrt", "birrt", "3.13", "4.00", "3/3", "med time ms"):
        assert token in stdout
