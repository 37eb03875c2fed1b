"""The file and its YAML: every abuse gets one located line (exit 2), quickly, and nothing hangs."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tamp_cli.errors import ScenarioError
from tamp_cli.main import app
from tamp_cli.scenario import limits, load_scenario
from tamp_cli.scenario.order import find_cycle
from tests.conftest import PAPER_SCENARIO

PAPER = PAPER_SCENARIO.read_text()
assert "name: table_cleaning" in PAPER and "    mass_kg: 0.15\n" in PAPER


def _bomb(levels: int, width: int) -> str:
    lines = ["a0: &a0 [" + ",".join(["x"] * width) + "]"]
    lines += [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * width) + "]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


#: (id, file text, fragment of the one-line error)
TEXT_CASES = [
    ("complex key", PAPER + "? [a, b]\n: 1\n", "a mapping key must be plain text, not a list"),
    ("mapping key", PAPER + "? {a: 1}\n: 1\n", "a mapping key must be plain text, not a mapping"),
    (
        "python tag",
        PAPER.replace("name: table_cleaning", "name: !!python/object/apply:os.system ['true']"),
        "YAML tag 'tag:yaml.org,2002:python/object/apply:os.system' is not allowed",
    ),
    ("python name", PAPER.replace("name: table_cleaning", "name: !!python/name:os.system"), "is not allowed"),
    ("python tuple", PAPER.replace("name: table_cleaning", "name: !!python/tuple [a]"), "is not allowed"),
    ("local tag", PAPER.replace("name: table_cleaning", "name: !mine x"), "YAML tag '!mine' is not allowed"),
    ("verbatim tag", PAPER.replace("name: table_cleaning", "name: !<tag:x.org,2000:y> x"), "is not allowed"),
    ("binary", PAPER.replace("name: table_cleaning", "name: !!binary aGVsbG8="), "is not allowed"),
    ("set", PAPER.replace("name: table_cleaning", "name: !!set {a, b}"), "is not allowed"),
    ("timestamp tag", PAPER.replace("name: table_cleaning", "name: !!timestamp 2001-12-14"), "is not allowed"),
    ("deep nesting", "a: " + "[" * 5000 + "]" * 5000 + "\n", "YAML syntax error"),
    ("nesting past the limit", "a: " + "[" * 30 + "]" * 30 + "\n", "nest deeper than 20 levels"),
    ("recursive alias", "a: &a [*a]\n", "alias *a refers to itself"),
    ("recursive mapping alias", "a: &a {b: *a}\n", "alias *a refers to itself"),
    ("undefined alias", "a: *nowhere\n", "alias *nowhere has no anchor before it"),
    ("billion laughs", _bomb(9, 10), "the document expands to more than 200000 nodes"),
    ("small bomb", _bomb(6, 9), "the document expands to more than 200000 nodes"),
    ("NUL", PAPER.replace("name: table_cleaning", "name: table\x00cleaning"), "character U+0000 is not allowed"),
    ("bell", PAPER.replace("name: table_cleaning", "name: table\x07"), "character U+0007 is not allowed"),
    ("escape", PAPER.replace("name: table_cleaning", "name: \x1b[31m"), "character U+001B is not allowed"),
    ("long number", PAPER.replace("mass_kg: 0.15", "mass_kg: " + "9" * 5000), "a number of 5000 characters"),
    ("two documents", PAPER + "---\na: 1\n", "YAML syntax error"),
    ("duplicate key", PAPER.replace("    mass_kg: 0.15\n", "    mass_kg: 0.15\n    mass_kg: 0.3\n"), "duplicate key"),
    ("empty", "", "expected a mapping of scenario keys"),
    ("list", "- a\n", "expected a mapping of scenario keys"),
    (
        "newline in a key",
        PAPER.replace("    mass_kg: 0.15\n", '    mass_kg: 0.15\n    "a\\nb": 1\n'),
        r"a\nb: unknown key",
    ),
    ("bad merge", PAPER.replace("planning:\n", "planning:\n  <<: 3\n"), "YAML syntax error: expected a mapping"),
]


@pytest.mark.parametrize(("text", "fragment"), [c[1:] for c in TEXT_CASES], ids=[c[0] for c in TEXT_CASES])
def test_bad_yaml_is_one_located_line(tmp_path: Path, text: str, fragment: str) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(text, encoding="utf-8")
    start = time.perf_counter()
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert time.perf_counter() - start < 10.0
    message = str(info.value)
    assert message.startswith(str(path)), message[:300]
    assert fragment in message, message[:300]
    assert message.isprintable() and len(message) <= 2000


def test_dates_and_equals_signs_are_plain_text(tmp_path: Path) -> None:
    # PyYAML would make 2001-02-30 a crashing date and '=' a value it cannot build; both are names here.
    for value in ("2001-02-30", "="):
        path = tmp_path / "scene.yaml"
        path.write_text(PAPER.replace("name: table_cleaning", f"name: {value}"))
        with pytest.raises(ScenarioError, match=f"String should match pattern .*got '{value}'"):
            load_scenario(path)


def test_a_merge_key_is_read_as_yaml_means_it(tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    planning = "planning:\n  planner: psbirrt\n  time_limit_s: 5.0\n  seed: 0\n"
    assert planning in PAPER
    text = PAPER.replace(planning, "planning: {<<: *defaults}\n")
    path.write_text("x-defaults: &defaults {planner: birrt, seed: 4}\n" + text)
    with pytest.raises(ScenarioError, match="x-defaults: unknown key"):
        load_scenario(path)  # the anchor's holder is an unknown key; the merge itself is fine
    path.write_text(text.replace("{<<: *defaults}", "{<<: {planner: birrt, seed: 4}}"))
    assert load_scenario(path).planning.seed == 4


def test_a_number_yaml_reads_as_text_says_how_to_write_it(tmp_path: Path) -> None:
    path = tmp_path / "scene.yaml"
    path.write_text(PAPER.replace("mass_kg: 0.15", "mass_kg: 1e-1"))
    with pytest.raises(ScenarioError, match=r"got '1e-1', which YAML reads as text; write 0\.1 for a number"):
        load_scenario(path)


# --- the file itself ---------------------------------------------------------------------------


def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "scene.yaml"
    os.mkfifo(fifo)
    with pytest.raises(ScenarioError, match="is not a regular file"):
        load_scenario(fifo)


def test_a_folder_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="is a folder"):
        load_scenario(tmp_path)


def test_a_file_over_the_size_limit_is_refused_quickly(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_bytes(os.urandom(10 * limits.MAX_FILE_BYTES))
    start = time.perf_counter()
    with pytest.raises(ScenarioError, match=f"scenario files have at most {limits.MAX_FILE_BYTES}"):
        load_scenario(path)
    assert time.perf_counter() - start < 1.0


def test_text_that_is_not_utf8_names_the_byte(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(PAPER.replace("Panda", "Pand\xe4").encode("latin-1"))
    with pytest.raises(ScenarioError, match=r"not UTF-8 text \(byte 0xe4"):
        load_scenario(path)


@pytest.mark.parametrize(
    ("name", "fragment"),
    [("a" * 300 + ".yaml", "cannot open (File name too long)"), ("x\ny.yaml", r"x\ny.yaml: no such file")],
    ids=["too long", "newline"],
)
def test_odd_file_names_are_one_escaped_line(runner: CliRunner, tmp_path: Path, name: str, fragment: str) -> None:
    result = runner.invoke(app, ["validate", str(tmp_path / name)])
    assert result.exit_code == 2
    assert result.stderr.count("\n") == 1 and fragment in result.stderr, result.stderr


def test_a_file_name_with_a_newline_is_escaped_in_every_message(tmp_path: Path) -> None:
    path = tmp_path / "my\nscene.yaml"
    path.write_text(PAPER.replace("mass_kg: 0.15", "mass_kg: heavy"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert "my\\nscene.yaml:39: objects -> 2 (mug) -> mass_kg" in str(info.value)


# --- iterative walks -----------------------------------------------------------------------------


def test_cycle_search_is_iterative_on_long_chains() -> None:
    n = 20_000
    chain = {f"o{i}": [f"o{i + 1}"] for i in range(n)}
    assert find_cycle(chain, reversed(list(chain))) is None
    chain[f"o{n}"] = ["o0"]
    cycle = find_cycle(chain, chain)
    assert cycle is not None and len(cycle) == n + 2 and cycle[0] == cycle[-1]
