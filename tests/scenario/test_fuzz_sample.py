"""A fast sample of the fuzz benchmark (benchmarks/fuzz_cli.py runs thousands through the real CLI).

Property: whatever the generated file, loading it returns a scenario or raises a ScenarioError whose
message is one printable line; it never raises anything else, and a number it accepts lies within the
range that docs/scenario-format.md documents for its key.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from tamp_cli.errors import MAX_MESSAGE_CHARS, ScenarioError
from tamp_cli.main import app
from tamp_cli.scenario import load_scenario
from tests.conftest import REPO

sys.path.insert(0, str(REPO / "benchmarks"))
from fuzz_cases import generate, in_documented_range

FILE_FAMILIES = ["keys", "types", "numbers", "names", "references", "geometry", "yaml", "tags", "counts"]
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@SETTINGS
@given(family=st.sampled_from(FILE_FAMILIES), index=st.integers(0, 10_000), seed=st.integers(0, 3))
def test_a_generated_file_loads_or_fails_in_one_line(tmp_path: Path, family: str, index: int, seed: int) -> None:
    case = generate(family, seed, index)
    assert case.text is not None
    if family == "counts" and len(case.text) > 100_000:
        return  # scenes of hundreds of objects belong to the long run
    path = tmp_path / "scene.yaml"
    path.write_text(case.text, encoding="utf-8", errors="surrogatepass")
    try:
        load_scenario(path)
    except ScenarioError as exc:
        message = str(exc)
        assert message.isprintable() and len(message) <= MAX_MESSAGE_CHARS, (case.name, message[:300])
        return
    if case.number is not None:
        key_path, value = case.number
        assert in_documented_range(tuple(key_path), value), f"{case.name}: accepted {value!r}"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(index=st.integers(0, 10_000))
def test_a_generated_command_line_fails_in_one_line(tmp_path: Path, index: int) -> None:
    case = generate("cli", 0, index)
    if case.args[0] == "bench" or ("--task-only" not in case.args and case.args[0] == "plan"):
        return  # benchmarks and motion planning belong to the long run
    file = tmp_path / "scene.yaml"
    file.write_text(case.text or "", encoding="utf-8")
    args = [a.replace("{file}", str(file)).replace("{tmp}", str(tmp_path)) for a in case.args]
    cwd = os.getcwd()
    os.chdir(tmp_path)  # options such as --out x write into the current folder
    try:
        result = CliRunner().invoke(app, args)
    finally:
        os.chdir(cwd)
    assert result.exit_code != 70, (args, result.stderr)
    lines = result.stderr.splitlines()
    assert result.exit_code == 0 or (len(lines) == 1 and lines[0].startswith("error: ")), (args, result.stderr)
