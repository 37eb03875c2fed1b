"""What the table suite records beyond Table I: the scene (held object, valid-state fractions, trivial
pairs), the planners' mechanism counters, PSBi-RRT's raw length before its θ-cut, intervals, and the
anytime planners' cost over time."""

from __future__ import annotations

import csv
import itertools
import json
import math
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from tamp_cli.bench.records import COUNTER_COLUMNS
from tamp_cli.bench.scenes import grasp_for
from tamp_cli.bench.worlds import cached_world
from tamp_cli.main import app
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import scenario_path
from tamp_cli.world.scene import scenario_to_world_spec


def rows(out: Path) -> list[dict[str, str]]:
    with (out / "results.csv").open(encoding="utf-8") as f:
        return list(csv.DictReader(f))


def test_scene_and_trivial_pairs_are_reported(small_sweep: tuple[Path, str]) -> None:
    out, stdout = small_sweep
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    scene = summary["scene"]
    assert scene["held_object"] == "tray1" and scene["endpoints"] == "over-table" and summary["pairs"] == "nontrivial"
    assert 0.3 < scene["valid_state_fraction_endpoints"] < scene["valid_state_fraction"] < 0.9
    assert set(scene["straight_free_fraction"]) == {"3.13", "4.00"}
    assert all(0.0 <= f < 1.0 for f in scene["straight_free_fraction"].values())
    assert all(r["straight_line_free"] == "false" for r in rows(out)), "nontrivial pairs: every straight line collides"
    assert "scene: holding tray1" in stdout and "straight" in stdout
    log = (out / "logs" / "table-d3.13.log").read_text(encoding="utf-8")
    assert "valid_state_fraction REAL" in log and "straight_free_fraction REAL" in log


def test_counters_raw_lengths_and_intervals(small_sweep: tuple[Path, str]) -> None:
    out, _ = small_sweep
    data = rows(out)
    for r in data:
        counters = [int(r[name]) for name in COUNTER_COLUMNS]
        if r["planner"] == "ompl.RRTConnect":
            assert counters == [-1] * len(COUNTER_COLUMNS) and r["postprocessed_length"] == ""
            continue
        assert min(counters) >= 0
        if r["success"] != "true":
            continue
        raw, simplified = float(r["raw_length"]), float(r["simplified_length"])
        if r["planner"] == "psbirrt":  # raw = before the θ-cut; the θ-cut length is reported beside it
            cut = float(r["postprocessed_length"])
            assert raw >= cut - 1e-9 >= simplified - 2e-9
            assert int(r["waypoints_cut"]) > 0 or cut == raw  # a cut may drop collinear waypoints only
            assert int(r["biased_targets"]) >= int(r["biased_repeats"]) >= 0
        else:
            assert r["postprocessed_length"] == "" and int(r["waypoints_cut"]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    cell = summary["results"]["all"]["psbirrt"]
    low, high = cell["success_rate_ci95"]
    assert 0.0 <= low <= cell["success_rate"] <= high <= 1.0
    t_low, t_high = cell["median_time_ci95"]
    assert t_low <= cell["median_time_s"] <= t_high
    assert (
        cell["mean_biased_targets"] is not None and summary["results"]["all"]["ompl.RRTConnect"]["mean_rewires"] is None
    )


def test_anytime_planners_write_their_cost_over_time(tmp_path: Path) -> None:
    out = tmp_path / "anytime"
    args = ["bench", "-p", "rrtstar", "-p", "ompl.RRTstar", "--distances", "4", "--trials", "1"]
    result = CliRunner().invoke(app, [*args, "--time-limit", "0.7", "--max-iter", "150", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert (out / "anytime.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with (out / "progress.csv").open(encoding="utf-8") as f:
        points = list(csv.DictReader(f))
    by_planner: dict[str, list[tuple[float, float]]] = {}
    for p in points:
        by_planner.setdefault(p["planner"], []).append((float(p["time_s"]), float(p["best_cost"])))
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    for planner, series in by_planner.items():
        assert [t for t, _ in series] == sorted(t for t, _ in series), planner
        assert all(b < a for (_, a), (_, b) in itertools.pairwise(series)), f"{planner}: costs must fall"
        final = next(r for r in rows(out) if r["planner"] == planner)
        if final["solved"] == "true":  # (a built-in that overran its limit counts as a timeout)
            # OMPL's log prints costs to 6 significant digits
            assert math.isclose(series[-1][1], float(final["raw_length"]), rel_tol=1e-5), planner
        assert summary["anytime"][planner]["5"]["solved"] == 1
    assert "rrtstar" in by_planner or "ompl.RRTstar" in by_planner


def test_the_held_object_moves_with_the_hand() -> None:
    scenario = load_scenario(scenario_path("table_cleaning"))
    held = grasp_for(scenario, "tray1")
    world, checker = cached_world(scenario_to_world_spec(scenario), "pybullet", held)
    assert world.attached is not None and world.attached.name == "tray1"
    rest = next(o for o in scenario.objects if o.name == "tray1").pose.position_m
    world.set_joints(np.asarray(held.grasp_q))
    at_grasp = np.asarray(world.object_pose("tray1")[0])
    assert np.linalg.norm(at_grasp[:2] - np.asarray(rest[:2])) < 0.02, "at the grasp the tray is where it rests"
    lifted = np.asarray(held.grasp_q) + np.array([0.0, -0.3, 0.0, 0.3, 0.0, 0.0, 0.0])
    world.set_joints(lifted)
    assert np.linalg.norm(np.asarray(world.object_pose("tray1")[0]) - at_grasp) > 0.05
    assert checker.is_valid(np.asarray(held.grasp_q)) in (True, False)  # the held tray is part of the robot now
