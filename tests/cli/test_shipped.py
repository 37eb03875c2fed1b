"""Package data: the shipped scenarios and the MotionBenchMaker sample, reached by name from any folder."""

from __future__ import annotations

import shutil
from importlib import resources
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from tamp_cli.bench import BenchConfig, plan_bench
from tamp_cli.errors import InputError, OutputError, ScenarioError, UnknownNameError
from tamp_cli.main import app
from tamp_cli.shipped import (
    MBM_SAMPLE_SETS,
    copy_scenario,
    mbm_sample,
    resolve_scenario,
    scenario_names,
    scenario_path,
)
from tests.conftest import REPO


def test_the_repository_scenarios_folder_is_the_package_data() -> None:
    """One copy of each scenario: the top-level folder is a link to the package data, so they cannot drift."""
    packaged = Path(str(resources.files("tamp_cli.data").joinpath("scenarios")))
    assert (REPO / "scenarios").resolve() == packaged.resolve()
    assert sorted(p.stem for p in (REPO / "scenarios").glob("*.yaml")) == scenario_names()


def test_every_shipped_scenario_is_named_after_its_file() -> None:
    names = scenario_names()
    assert "table_cleaning" in names and len(names) >= 10
    for name in names:
        assert yaml.safe_load(scenario_path(name).read_text(encoding="utf-8"))["name"] == name


def test_a_scenario_argument_is_a_path_or_a_shipped_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert resolve_scenario("table_cleaning") == scenario_path("table_cleaning")
    (tmp_path / "table_cleaning").write_text("a local file wins over the shipped name\n", encoding="utf-8")
    assert resolve_scenario("table_cleaning") == Path("table_cleaning")
    with pytest.raises(ScenarioError, match=r"^nope: no such file, and no shipped scenario of that name; shipped: "):
        resolve_scenario("nope")
    with pytest.raises(ScenarioError, match=r"give 'two_bins' alone"):
        resolve_scenario("scenarios/two_bins.yaml")
    assert resolve_scenario("elsewhere/mine.yaml") == Path("elsewhere/mine.yaml")  # load_scenario says "no such file"


def test_copy_a_shipped_scenario_then_validate_the_copy(tmp_path: Path) -> None:
    runner = CliRunner()
    result = runner.invoke(app, ["scenarios", "copy", "two_bins", str(tmp_path / "mine.yaml")])
    assert result.exit_code == 0, result.stderr
    assert result.stdout == f"wrote {tmp_path / 'mine.yaml'}\n"
    assert (tmp_path / "mine.yaml").read_text() == scenario_path("two_bins").read_text()
    assert runner.invoke(app, ["validate", str(tmp_path / "mine.yaml")]).exit_code == 0
    again = runner.invoke(app, ["scenarios", "copy", "two_bins", str(tmp_path / "mine.yaml")])
    assert (
        again.exit_code == 3
        and again.stderr == f"error: {tmp_path / 'mine.yaml'}: exists; use --force to overwrite it\n"
    )
    assert copy_scenario("table_cleaning", tmp_path) == tmp_path / "table_cleaning.yaml"
    with pytest.raises(OutputError):
        copy_scenario("table_cleaning", tmp_path)
    copy_scenario("two_bins", tmp_path / "mine.yaml", force=True)
    with pytest.raises(UnknownNameError, match="no shipped scenario 'tabel'; shipped: blocked_grasp"):
        copy_scenario("tabel", tmp_path)


def test_scenarios_lists_every_shipped_name_with_its_description() -> None:
    result = CliRunner().invoke(app, ["scenarios"])
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert [line.split()[0] for line in lines] == scenario_names()
    assert any(line.startswith("table_cleaning ") and "table-cleaning scene" in line for line in lines)


def test_the_mbm_default_is_the_shipped_sample(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("TAMP_MBM_DIR", raising=False)
    _, experiments = plan_bench(BenchConfig(suite="mbm", planners=("birrt",), trials=1, max_problems=2))
    assert [e.key for e in experiments] == [f"mbm-{s}-{i:04d}" for s in MBM_SAMPLE_SETS for i in (1, 2)]


def test_tamp_mbm_dir_replaces_the_sample(tmp_path: Path, mbm_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    one = tmp_path / "sets" / "my_set"
    one.mkdir(parents=True)
    for name in ("scene0007.yaml", "request0007.yaml"):
        shutil.copy(mbm_dir / "box_panda" / name.replace("7", "1"), one / name)
    monkeypatch.setenv("TAMP_MBM_DIR", str(tmp_path / "sets"))
    _, experiments = plan_bench(BenchConfig(suite="mbm", planners=("birrt",), trials=1))
    assert [e.key for e in experiments] == ["mbm-my_set-0007"]
    monkeypatch.setenv("TAMP_MBM_DIR", str(tmp_path / "missing"))
    with pytest.raises(InputError, match=r"^\$TAMP_MBM_DIR=.*missing: no such folder"):
        plan_bench(BenchConfig(suite="mbm", planners=("birrt",), trials=1))


def test_the_extracted_sample_is_removed_afterwards(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("TAMP_MBM_DIR", raising=False)
    with mbm_sample() as root:
        assert sorted(p.name for p in root.iterdir()) == list(MBM_SAMPLE_SETS)
    assert not root.exists()
