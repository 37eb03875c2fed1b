"""The CLI through Typer's test runner: exact output and exit codes, including every bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tamp_cli.errors import ScenarioError
from tamp_cli.main import app
from tests.conftest import DATA, PAPER_SCENARIO

PAPER_PLAN_TEXT = """\
task plan for 'table_cleaning' (10 steps, Fast Downward):
   1. pick(tray1, table1, l_gripper)
   2. place(tray1, bin1, l_gripper)
   3. allow_next_pick(tray2)
   4. pick(tray2, table1, l_gripper)
   5. place(tray2, bin1, l_gripper)
   6. allow_next_pick(mug)
   7. pick(mug, table1, l_gripper)
   8. place(mug, bin1, l_gripper)
   9. allow_wiping(table1)
  10. wipe(table1, sponge)
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_help_lists_the_commands(runner: CliRunner) -> None:
    result = runner.invoke(app, ["--help"])
    assert result.exit_code == 0
    for command in ("plan", "pddl", "validate", "schema", "planners"):
        assert command in result.stdout


def test_validate_prints_a_summary(runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", str(PAPER_SCENARIO)])
    assert result.exit_code == 0
    assert result.stdout == (
        f"{PAPER_SCENARIO}: valid scenario 'table_cleaning'\n"
        "  bins:    bin1\n"
        "  objects: tray1, tray2, mug\n"
        "  tray2 after tray1\n"
        "  mug after tray2\n"
        "  goals:   tray1 in bin1; tray2 in bin1; mug in bin1; table1 clean\n"
    )


def test_validate_json(runner: CliRunner) -> None:
    result = runner.invoke(app, ["validate", str(PAPER_SCENARIO), "--json"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["valid"] is True
    assert data["objects"] == ["tray1", "tray2", "mug"]
    assert data["after"] == {"tray2": ["tray1"], "mug": ["tray2"]}


def test_schema_is_json_schema_of_the_format(runner: CliRunner) -> None:
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.stdout)
    assert schema["$schema"].endswith("2020-12/schema")
    assert {"schema", "robot", "table", "bins", "objects", "tools", "goals", "planning"} <= set(schema["properties"])
    assert schema["additionalProperties"] is False


def test_pddl_writes_domain_and_problem(runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["pddl", str(PAPER_SCENARIO), "--out", str(tmp_path)])
    assert result.exit_code == 0
    assert result.stdout == f"wrote {tmp_path / 'domain.pddl'}\nwrote {tmp_path / 'problem.pddl'}\n"
    assert "(:action allow_next_pick" in (tmp_path / "domain.pddl").read_text()
    assert "(depends mug tray2)" in (tmp_path / "problem.pddl").read_text()


def test_plan_prints_the_task_plan(runner: CliRunner) -> None:
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--task-only"])
    assert result.exit_code == 0
    assert result.stdout == PAPER_PLAN_TEXT


def test_plan_json(runner: CliRunner) -> None:
    result = runner.invoke(app, ["plan", str(PAPER_SCENARIO), "--task-only", "--json"])
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["plan"][0] == "pick(tray1, table1, l_gripper)"
    assert len(data["plan"]) == 10


# --- bad input: one line on stderr, documented exit code, no traceback -------------------------


def assert_one_line_error(result: object, code: int, *fragments: str) -> None:
    assert result.exit_code == code, result.stdout  # type: ignore[attr-defined]
    err = result.stderr  # type: ignore[attr-defined]
    assert err.startswith("error: ") and err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, err


def test_missing_file(runner: CliRunner, tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    result = runner.invoke(app, ["plan", str(missing)])
    assert_one_line_error(result, 2, f"{missing}: no such file")


def test_yaml_syntax_error_names_its_line(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("  name: table1\n", "  name: [table1\n", 1))
    result = runner.invoke(app, ["validate", str(path)])
    line = paper_yaml.splitlines().index("  name: table1") + 1
    assert_one_line_error(result, 2, f"{path}:", "YAML syntax error")
    assert f"{path}:{line}" in result.stderr or f"{path}:{line + 1}" in result.stderr


def test_unknown_key_names_its_path_and_line(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("    mass_kg: 0.15\n", "    mass_kg: 0.15\n    colour: red\n", 1))
    result = runner.invoke(app, ["validate", str(path)])
    line = paper_yaml.splitlines().index("    mass_kg: 0.15") + 2
    assert_one_line_error(result, 2, f"{path}:{line}: objects -> 2 (mug) -> colour: unknown key")


def test_wrong_type(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("    mass_kg: 0.15\n", "    mass_kg: heavy\n", 1))
    result = runner.invoke(app, ["validate", str(path)])
    assert_one_line_error(result, 2, "objects -> 2 (mug) -> mass_kg", "valid number", "'heavy'")


def test_wrong_unit_or_shape_of_a_vector(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("size_m: [0.3, 0.3, 0.14]", "size_m: [0.3, 0.3]", 1))
    result = runner.invoke(app, ["validate", str(path)])
    assert_one_line_error(result, 2, "bins -> 0 (bin1) -> size_m")


def test_unknown_unit_key_is_rejected(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("time_limit_s: 5.0", "time_limit_ms: 5000", 1))
    result = runner.invoke(app, ["validate", str(path)])
    assert_one_line_error(result, 2, "planning -> time_limit_ms: unknown key")


def test_unknown_bin_lists_the_known_ones(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("mug: bin1}", "mug: bin9}", 1))
    result = runner.invoke(app, ["validate", str(path)])
    assert_one_line_error(result, 2, "goals -> in_bin -> mug: unknown bin 'bin9'; valid: bin1")


def test_unknown_object_in_after_lists_the_known_ones(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    path = write(tmp_path, paper_yaml.replace("after: [tray1]", "after: [tray7]", 1))
    result = runner.invoke(app, ["validate", str(path)])
    assert_one_line_error(
        result, 2, "objects -> 1 (tray2) -> after -> 0: unknown object 'tray7'; valid: mug, tray1, tray2"
    )


def test_dependency_cycle_is_named(runner: CliRunner, tmp_path: Path, paper_yaml: str) -> None:
    text = paper_yaml.replace(
        "    mass_kg: 0.2\n  - name: tray2", "    mass_kg: 0.2\n    after: [mug]\n  - name: tray2", 1
    )
    result = runner.invoke(app, ["plan", str(write(tmp_path, text))])
    assert_one_line_error(result, 2, "form a cycle (tray1 -> mug -> tray2 -> tray1")


def test_a_stacking_deadlock_is_refused_at_load(runner: CliRunner) -> None:
    result = runner.invoke(app, ["plan", str(DATA / "unsolvable_stack.yaml"), "--task-only"])
    assert_one_line_error(result, 2, "objects -> 1 (tray2): no order can pick these objects (tray2 -> mug -> tray2")


def test_tamp_debug_shows_the_traceback_and_keeps_the_exit_code(runner: CliRunner, tmp_path: Path) -> None:
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")], env={"TAMP_DEBUG": "1"})
    assert result.exit_code == 2
    lines = result.stderr.splitlines()
    assert lines[0] == "Traceback (most recent call last):"
    assert f"{ScenarioError.__module__}.{ScenarioError.__name__}: " in result.stderr
    assert lines[-1].startswith("error: ") and "no such file" in lines[-1]


@pytest.mark.parametrize("folder_is_file", [True])
def test_pddl_into_an_unwritable_place(runner: CliRunner, tmp_path: Path, folder_is_file: bool) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = runner.invoke(app, ["pddl", str(PAPER_SCENARIO), "--out", str(blocker / "sub")])
    assert_one_line_error(result, 3, f"{blocker / 'sub'}: cannot create output folder")
