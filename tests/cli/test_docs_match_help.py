"""docs/cli.md and the README say what ``--help`` says: every command and every option is documented."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import typer

from tamp_cli.main import app
from tests.conftest import REPO

CLI_MD = (REPO / "docs" / "cli.md").read_text(encoding="utf-8")
README = (REPO / "README.md").read_text(encoding="utf-8")


def _commands(command: Any, path: tuple[str, ...] = ("tamp",)) -> Iterator[tuple[tuple[str, ...], Any]]:
    yield path, command
    for name, sub in getattr(command, "commands", {}).items():
        yield from _commands(sub, (*path, name))


COMMANDS = list(_commands(typer.main.get_command(app)))
OPTIONS = [
    (" ".join(path), opt)
    for path, command in COMMANDS
    for param in command.params
    for opt in [*param.opts, *getattr(param, "secondary_opts", [])]
    if opt.startswith("-") and opt != "--help"
]


@pytest.mark.parametrize(("command", "option"), OPTIONS, ids=[f"{c}:{o}" for c, o in OPTIONS])
def test_every_option_in_help_is_in_docs_cli_md(command: str, option: str) -> None:
    assert f"`{option}" in CLI_MD or f"{option}`" in CLI_MD or f"[{option}" in CLI_MD, f"{command} {option}"


def test_every_command_in_help_is_in_docs_cli_md_and_the_readme() -> None:
    top = [path[1] for path, _ in COMMANDS if len(path) == 2]
    assert {"plan", "bench", "validate", "planners"} <= set(top)
    for name in top:
        assert f"`tamp {name}" in CLI_MD, name
        assert f"`tamp {name}" in README, name


def test_the_readme_names_every_option_of_tamp_plan() -> None:
    row = next(line for line in README.splitlines() if line.startswith("| `tamp plan SCENARIO`"))
    plan = [opt for command, opt in OPTIONS if command == "tamp plan" and opt.startswith("--")]
    missing = [opt for opt in plan if opt not in row and opt not in README]
    assert not missing, missing
