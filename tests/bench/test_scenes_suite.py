"""`tamp bench --suite scenes`: the CI smoke run of `tamp generate` + `tamp plan` on small generated scenes,
and how the benchmark lays out its runs and reports them."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from tamp_cli.bench.scene_suite import SceneBenchConfig, run_scene_bench, scene_jobs
from tamp_cli.bench.scene_suite.classify import failure_class
from tamp_cli.errors import InputError
from tamp_cli.main import app


def test_three_small_generated_scenes_plan_and_verify_every_goal(tmp_path: Path, runner) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "bench"
    result = runner.invoke(
        app,
        [
            "bench",
            "--suite",
            "scenes",
            "--generate",
            "3",
            "--objects",
            "1-2",
            "--paper-runs",
            "0",
            "--out",
            str(out),
            "--json",
        ],
    )
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["scenes"] == 3 and summary["succeeded"] == 3, summary["failures"]
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [r["scene"] for r in rows] == ["gen_s0_0000", "gen_s0_0001", "gen_s0_0002"]
    for row in rows:
        assert row["status"] == "success" and row["goals_verified"] == row["goals_total"]
        report = json.loads((out / "runs" / row["key"] / "report.json").read_text())
        assert all(g["passed"] for g in report["goals"])
    assert sorted(p.name for p in (out / "scenes").glob("*.yaml")) == [f"gen_s0_000{i}.yaml" for i in range(3)]
    page = (out / "report.html").read_text(encoding="utf-8")  # the suite's page links each run's own page
    assert 'id="headline">3/3 scenes succeeded' in page
    for row in rows:
        assert f'<a href="runs/{row["key"]}/report.html">{row["key"]}</a>' in page
        assert (out / "runs" / row["key"] / "report.html").is_file()


def test_the_paper_scene_runs_at_the_start_middle_and_end(tmp_path: Path) -> None:
    config = SceneBenchConfig(out=tmp_path, generate=6, objects=(1, 2), paper_runs=3)
    keys = [j.key for j in scene_jobs(config, tmp_path)]
    assert len(keys) == 9
    assert keys[0] == "paper-1" and keys[-1] == "paper-3" and keys[4] == "paper-2"
    assert [k for k in keys if not k.startswith("paper")] == [f"gen_s0_000{i}" for i in range(6)]


def test_bad_options_are_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="folder of scenario files or --generate"):
        run_scene_bench(SceneBenchConfig(out=tmp_path))
    with pytest.raises(InputError, match="no such folder"):
        run_scene_bench(SceneBenchConfig(out=tmp_path, scenes=tmp_path / "missing"))
    with pytest.raises(InputError, match="not both"):
        run_scene_bench(SceneBenchConfig(out=tmp_path, scenes=tmp_path, generate=2))


@pytest.mark.parametrize(
    ("message", "expected"),
    [
        (
            "wipe(table1, sponge): the wipe strokes cannot be followed (IK joint_limits at waypoint 20)",
            "wipe:wipe_strokes",
        ),
        (
            "gave up after 5 replans: after place(o1, bin1, g): release: o1 was still moving 720 steps",
            "place:not_at_rest",
        ),
        (
            "pick(o1, table1, g): moving to 'o1': start configuration is invalid: panda_rightfinger vs o1",
            "pick:start_in_collision",
        ),
    ],
)
def test_failures_are_classified_by_step_and_cause(message: str, expected: str) -> None:
    step = message.split(":", 1)[0].replace("gave up after 5 replans", "place(o1, bin1, g)")
    report = {
        "status": "failed",
        "message": message,
        "actions": [{"action": step, "status": "motion_failed", "message": message}],
    }
    assert failure_class(report)[0] == expected
