"""Planners from outside the package: ``tamp.planners.register`` and the ``tamp.planners`` entry points, in
this process, in spawned ``--workers`` processes and in Dask worker processes."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

import tamp
from planners.errors import PlannerError
from planners.plugins import reload_entry_points

PLUGIN_PKG = Path(__file__).resolve().parents[1] / "plugin_pkg"
SMALL = {"distances": (3.13, 3.16), "trials": 2, "seed": 3, "time_limit": 2.0, "max_iterations": 300}


@pytest.fixture()
def plugin_path(monkeypatch: pytest.MonkeyPatch) -> Path:
    """The test package importable here and in spawned workers (they inherit sys.path and PYTHONPATH)."""
    monkeypatch.syspath_prepend(str(PLUGIN_PKG))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(PLUGIN_PKG), os.environ.get("PYTHONPATH", "")]))
    return PLUGIN_PKG


@pytest.fixture()
def registered(plugin_path: Path) -> Iterator[str]:
    from tamp_plugin_demo import StraightFirst

    tamp.planners.register("straightfirst", StraightFirst)
    yield "straightfirst"
    tamp.planners.unregister("straightfirst")


def _bench_planners(out: Path) -> dict[str, int]:
    with (out / "results.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    counts: dict[str, int] = {}
    for row in rows:
        counts[row["planner"]] = counts.get(row["planner"], 0) + 1
    return counts


def test_registered_planner_is_listed_with_its_settings(registered: str) -> None:
    assert registered in tamp.planners.available()
    info = tamp.planners.info(registered)
    assert info.kind == "plugin"
    assert "straight_first" in {p.name for p in info.params}
    assert "Bi-RRT that returns the straight" in info.description


def test_register_refuses_builtins_duplicates_and_unimportable_factories(registered: str) -> None:
    from tamp_plugin_demo import StraightFirst

    with pytest.raises(PlannerError, match="built in"):
        tamp.planners.register("psbirrt", StraightFirst)
    with pytest.raises(PlannerError, match="already registered"):
        tamp.planners.register(registered, StraightFirst)
    with pytest.raises(PlannerError, match="importable"):
        tamp.planners.register("local", lambda si, settings, checker: None)
    with pytest.raises(PlannerError, match="PlannerSettings subclass"):
        tamp.planners.register("badsettings", StraightFirst, dict)  # type: ignore[arg-type]
    assert "local" not in tamp.planners.available()


def test_bad_plugin_setting_is_bad_input(registered: str, tmp_path: Path) -> None:
    with pytest.raises(tamp.InputError, match="straight_first"):
        tamp.bench("table", planners=[registered], params={registered: {"straight_first": "maybe"}}, out=tmp_path)


def test_registered_planner_runs_in_spawned_workers(registered: str, tmp_path: Path) -> None:
    result = tamp.bench("table", planners=[registered], workers=2, out=tmp_path, **SMALL)
    assert not result.interrupted
    mine = [r for r in result.records if r.planner == registered]
    assert len(mine) == 4 and all(r.planner_base == registered for r in mine)
    assert sum(r.solved for r in mine) >= 1  # it planned, in the workers
    assert _bench_planners(tmp_path) == {"ompl.RRTConnect": 4, registered: 4}


def test_registered_planner_runs_in_dask_worker_processes(registered: str, tmp_path: Path) -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        result = tamp.bench("table", planners=[registered], scheduler=cluster.scheduler_address, out=tmp_path, **SMALL)
    mine = [r for r in result.records if r.planner == registered]
    assert len(mine) == 4 and sum(r.solved for r in mine) >= 1


def test_registered_planner_runs_in_scene_suite_workers(registered: str, tmp_path: Path) -> None:
    result = tamp.bench("scenes", planners=[registered], generate=2, objects="1", paper_runs=0, workers=2, out=tmp_path)
    assert len(result.records) == 2
    reports = [tamp_report(tmp_path / "runs" / r.key / "report.json") for r in result.records]
    used = {a["planner"] for rep in reports for a in rep["actions"] if a["planner"]}  # type: ignore[attr-defined]
    assert registered in used and not used & {"psbirrt", "birrt", "rrtstar", "birrtstar"}, used


def tamp_report(path: Path) -> dict[str, object]:
    data: dict[str, object] = json.loads(path.read_text(encoding="utf-8"))
    return data


@pytest.fixture()
def entry_point(
    plugin_path: Path, tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> Iterator[str]:
    """A temporary installed distribution whose entry point names the test planner ``straightfirst_ep``."""
    site = tmp_path_factory.mktemp("site")
    info = site / "tamp_plugin_demo-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: tamp-plugin-demo\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(
        "[tamp.planners]\nstraightfirst_ep = tamp_plugin_demo:StraightFirst\n", encoding="utf-8"
    )
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]))
    reload_entry_points()
    yield "straightfirst_ep"
    monkeypatch.undo()
    reload_entry_points()


def test_entry_point_planner_runs_from_the_cli_with_workers(entry_point: str, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tamp_cli.main import app

    assert tamp.planners.info(entry_point).kind == "plugin"
    assert "entry point tamp-plugin-demo" in tamp.planners.info(entry_point).description
    listed = CliRunner().invoke(app, ["planners", "--json"])
    assert listed.exit_code == 0, listed.output
    mine = [p for p in json.loads(listed.stdout) if p["name"] == entry_point]
    assert [p["kind"] for p in mine] == ["plugin"] and "straight_first" in {q["name"] for q in mine[0]["params"]}
    args = ["bench", "-p", entry_point, "--distances", "3.13,3.16", "--trials", "2", "--seed", "3"]
    args += ["--time-limit", "2", "--max-iter", "300", "--workers", "2", "--out", str(tmp_path)]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert _bench_planners(tmp_path) == {"ompl.RRTConnect": 4, entry_point: 4}
