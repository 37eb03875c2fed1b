"""Fixtures for the end-to-end tests: `tamp plan` runs through Typer's CliRunner, each made once per session.

A run takes 5-25 s (real Fast Downward, OMPL and PyBullet), so :func:`plan_run` memoizes by arguments: every
test that asks for the same command line shares one run and reads its outputs. Every run is seeded by its
scenario's ``planning.seed`` (0 when the scenario does not say).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from click.testing import Result
from typer.testing import CliRunner

from tamp_cli.main import app
from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO, SCENARIOS

SHIPPED = sorted(SCENARIOS.glob("*.yaml"))


def expect_of(path: Path) -> dict[str, Any]:
    """The scenario's ``expect:`` block (read as plain YAML, so invalid scenarios have one too)."""
    return dict(yaml.safe_load(path.read_text(encoding="utf-8")).get("expect") or {"outcome": "success"})


@dataclass(frozen=True)
class PlanRun:
    """One ``tamp plan`` invocation: the CliRunner result and the --out folder."""

    result: Result
    out: Path

    def json(self, name: str) -> Any:
        return json.loads((self.out / name).read_text(encoding="utf-8"))


PlanRunner = Callable[..., PlanRun]


@pytest.fixture(scope="session")
def plan_run(tmp_path_factory: pytest.TempPathFactory) -> PlanRunner:
    """``plan_run(scenario, *options, out=None)`` runs ``tamp plan`` once per distinct command line."""
    cache: dict[tuple[Any, ...], PlanRun] = {}

    def run(scenario: Path, *options: str, out: Path | None = None) -> PlanRun:
        key = (str(scenario), options, str(out))
        if key not in cache:
            folder = out if out is not None else tmp_path_factory.mktemp(scenario.stem) / "out"
            result = CliRunner().invoke(app, ["plan", str(scenario), "--out", str(folder), *options])
            cache[key] = PlanRun(result, folder)
        return cache[key]

    return run


def assert_one_line_error(result: Result, code: int, *fragments: str) -> None:
    """Exit ``code`` with exactly one ``error: ...`` line on stderr that contains every fragment."""
    assert result.exit_code == code, (result.exit_code, result.stderr)
    err = result.stderr
    assert err.startswith("error: ") and err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, err


# --------------------------------------------------------------------- the paper scene, no physics run
@pytest.fixture(scope="session")
def paper_scenario() -> Scenario:
    return load_scenario(PAPER_SCENARIO)


@pytest.fixture(scope="module")
def paper_world(paper_scenario: Scenario) -> Iterator[World]:
    with World.from_scenario(paper_scenario) as world:
        yield world


@pytest.fixture()
def paper_checker(paper_world: World, paper_scenario: Scenario) -> CollisionChecker:
    """A fresh checker on the paper world, with the arm back at home."""
    paper_world.set_joints(np.asarray(paper_scenario.robot.home_joints_rad, dtype=float))
    return CollisionChecker(paper_world)
