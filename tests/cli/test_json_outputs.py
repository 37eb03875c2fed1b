"""``--json`` for scripts: errors as JSON, nulls not "None", OMPL's real defaults, one encoder, provenance."""

from __future__ import annotations

import enum
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tamp_cli.atomic import write_json
from tamp_cli.console import print_json
from tamp_cli.main import app
from tests.conftest import PAPER_SCENARIO


def test_validate_json_on_an_invalid_file_prints_an_error_object(runner: CliRunner, tmp_path: Path) -> None:
    bad = tmp_path / "scene.yaml"
    bad.write_text(PAPER_SCENARIO.read_text().replace("mass_kg: 0.15", "mass_kg: heavy", 1))
    result = runner.invoke(app, ["validate", str(bad), "--json"])
    assert result.exit_code == 2
    printed = json.loads(result.stdout)
    assert printed == {"file": str(bad), "valid": False, "error": printed["error"], "exit_code": 2}
    assert "mass_kg" in printed["error"] and result.stderr == f"error: {printed['error']}\n"


@pytest.fixture(scope="module")
def planners_json() -> list[dict[str, object]]:
    result = CliRunner().invoke(app, ["planners", "--json"])
    assert result.exit_code == 0, result.stderr
    assert '"None"' not in result.stdout
    data: list[dict[str, object]] = json.loads(result.stdout)
    return data


def test_planners_json_gives_null_for_no_range(planners_json: list[dict[str, object]]) -> None:
    ranges = [q["range"] for p in planners_json for q in p["params"]]  # type: ignore[attr-defined]
    assert None in ranges and "[0, 10000]" in ranges


def test_planners_json_gives_ompl_builtins_their_real_defaults(planners_json: list[dict[str, object]]) -> None:
    from tamp_cli.world.robot import arm_bounds

    ompl = {p["name"]: {q["name"]: q["default"] for q in p["params"]} for p in planners_json if p["kind"] == "ompl"}  # type: ignore[attr-defined]
    assert all(v is not None for params in ompl.values() for v in params.values()), ompl
    lower, upper = arm_bounds()
    extent = math.dist(lower, upper)
    assert ompl["ompl.RRTConnect"]["range"] == pytest.approx(0.2 * extent)  # OMPL's rule, on the Panda
    assert ompl["ompl.RRTstar"]["goal_bias"] == pytest.approx(0.05)
    assert ompl["ompl.PRM"]["max_nearest_neighbors"] == 10


class _Kind(enum.Enum):
    CARTESIAN = "cartesian"


def test_print_json_and_the_json_files_share_one_encoder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    payload = {"kind": _Kind.CARTESIAN, "q": np.array([0.5, 1.0]), "n": np.int64(3), "path": tmp_path}
    print_json(payload)
    written = write_json(tmp_path / "x.json", payload).read_text()
    assert capsys.readouterr().out == written
    assert json.loads(written) == {"kind": "cartesian", "q": [0.5, 1.0], "n": 3, "path": str(tmp_path)}


def test_bench_summary_records_versions_command_inputs_and_wall_time(runner: CliRunner, tmp_path: Path) -> None:
    args = ["bench", "--trials", "1", "--distances", "3.13", "-p", "birrt", "--time-limit", "1"]
    result = runner.invoke(app, [*args, "--out", str(tmp_path / "b"), "--json"])
    assert result.exit_code == 0, result.stderr
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert json.loads(result.stdout) == summary
    assert summary["versions"]["ompl"] and summary["versions"]["tamp"]
    assert summary["inputs"] == {"scenario": str(PAPER_SCENARIO.resolve())}
    assert summary["wall_time_s"] > 0 and summary["started_utc"].endswith("+00:00")
    assert isinstance(summary["command"], str)
