"""``import tamp``: the facade's functions wrap the library the CLI runs, and raise (never print) on bad input."""

from __future__ import annotations

from pathlib import Path

import pytest

import tamp
from tamp_cli.generate import scene_yaml


def test_scenarios_are_the_shipped_names_and_load_by_name() -> None:
    names = tamp.scenarios()
    assert "table_cleaning" in names and names == sorted(names)
    assert tamp.load_scenario("table_cleaning").name == "table_cleaning"


def test_unknown_scenario_names_the_shipped_ones(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(tamp.ScenarioError, match=r"shipped: .*table_cleaning"):
        tamp.load_scenario("no_such_scene")
    assert capsys.readouterr() == ("", "")  # a library raises; it does not print


def test_copy_scenario_copies_the_shipped_file(tmp_path: Path) -> None:
    target = tamp.copy_scenario("two_bins", tmp_path)
    assert target == tmp_path / "two_bins.yaml"
    assert tamp.load_scenario(target).name == tamp.load_scenario("two_bins").name
    with pytest.raises(tamp.OutputError, match="exists"):
        tamp.copy_scenario("two_bins", target)


def test_task_plan_of_a_shipped_scenario() -> None:
    plan = tamp.task_plan("table_cleaning")
    assert plan.as_strings()[0] == "pick(tray1, table1, l_gripper)" and len(plan) == 10


def test_generate_returns_scenes_or_writes_them(tmp_path: Path) -> None:
    scenes = tamp.generate(seed=4, count=2, objects=(1, 3))
    assert [s.name for s in scenes] == ["gen_s4_0000", "gen_s4_0001"]
    paths = tamp.generate(seed=4, count=2, objects="1-3", out=tmp_path)
    assert [p.read_text(encoding="utf-8") for p in paths] == [scene_yaml(s) for s in scenes]
    assert [tamp.load_scenario(p).name for p in paths] == [s.name for s in scenes]
    with pytest.raises(tamp.InputError, match="--objects"):
        tamp.generate(objects="0-9")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"planner": "nope"}, "unknown planner 'nope'"),
        ({"planner": "psbirrt", "params": {"goal_bias": 0.1}}, "unknown parameter 'goal_bias'"),
        ({"seed": -1}, "seed"),
        ({"record": "gif"}, "needs an output folder"),
        ({"record": "avi", "out": "unused"}, "valid: gif, mp4"),
    ],
)
def test_plan_rejects_bad_input_before_running(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(tamp.InputError, match=match):
        tamp.plan("table_cleaning", **kwargs)  # type: ignore[arg-type]


def test_bench_mbm_runs_the_shipped_sample(tmp_path: Path) -> None:
    result = tamp.bench("mbm", planners=["birrt"], problems=1, time_limit=2.0, out=tmp_path)
    assert result.planners == ["ompl.RRTConnect", "birrt"]
    assert len(result.records) == 6  # 3 shipped sets x 1 problem x 2 planners
    assert result.summary["suite"] == "mbm" and result.summary["max_iterations"] is None
    assert (tmp_path / "summary.json").is_file()


@pytest.mark.parametrize(
    ("suite", "kwargs", "match"),
    [
        ("table", {"tirals": 3}, r"unknown option 'tirals'; valid: .*trials"),
        ("nope", {}, "valid: mbm, scenes, table"),
        ("table", {"planners": ["nope"]}, "unknown planner 'nope'"),
        ("scenes", {"planners": ["birrt", "psbirrt"]}, "one motion planner"),
        ("scenes", {"generate": 1, "trials": 2}, "unknown option 'trials'"),
    ],
)
def test_bench_rejects_bad_input(suite: str, kwargs: dict[str, object], match: str, tmp_path: Path) -> None:
    with pytest.raises(tamp.InputError, match=match):
        tamp.bench(suite, out=tmp_path, **kwargs)  # type: ignore[call-overload]
