"""The CI script runs the README's test command first, and every other command it runs is in the README."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: The README's test command (its quick start), which CI must run first.
TEST_COMMAND = "pip install '.[test]' && pytest"
#: Lines that only prepare the shell the script runs in.
SHELL_SETUP = ("set -euo pipefail", 'cd "$(dirname "$0")/.."')


def ci_commands(text: str) -> list[str]:
    lines = (line.strip() for line in text.splitlines())
    return [line for line in lines if line and not line.startswith("#") and line not in SHELL_SETUP]


def readme_section(readme: str, title: str) -> str:
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## )", readme, flags=re.MULTILINE | re.DOTALL)
    assert match, f"README.md has no '## {title}' section"
    return match.group(1)


def test_every_ci_command_is_listed_in_the_readme_in_order() -> None:
    commands = ci_commands((REPO / ".ci" / "run").read_text(encoding="utf-8"))
    section = readme_section((REPO / "README.md").read_text(encoding="utf-8"), "Development checks")
    listed = [line.strip() for line in section.splitlines()]
    missing = [c for c in commands if c not in listed]
    assert not missing, f"commands of .ci/run missing from the README's Development checks: {missing}"
    positions = [listed.index(c) for c in commands]
    assert positions == sorted(positions), "the README lists .ci/run's commands in another order"


def test_ci_runs_the_readme_test_command_before_anything_else() -> None:
    commands = ci_commands((REPO / ".ci" / "run").read_text(encoding="utf-8"))
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    assert TEST_COMMAND in readme_section(readme, "Quick start").splitlines()
    first = commands.index(TEST_COMMAND)
    setup = commands[:first]
    assert all(c.startswith(("python3 -m venv", ". .venv/", "pip install --quiet --upgrade pip")) for c in setup), setup


def test_ci_runs_the_installed_wheel_from_an_empty_folder() -> None:
    commands = ci_commands((REPO / ".ci" / "run").read_text(encoding="utf-8"))
    cd = next(i for i, c in enumerate(commands) if c.startswith("mkdir ") and "cd " in c)
    after = commands[cd:]
    assert any(c.startswith("tamp plan ") for c in after)
    assert {"table", "mbm", "scenes"} <= {
        "table" if "--suite" not in c else c.split("--suite ")[1].split()[0]
        for c in after
        if c.startswith("tamp bench")
    }
    assert any(c.startswith("python -c 'import tamp;") for c in after)
    assert any("wheel" in c for c in commands[:cd]) and any('-m venv "$work' in c for c in commands[:cd])
