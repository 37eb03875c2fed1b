"""The shipped scenarios are the test catalogue: each loads and task-plans as its `expect:` says."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from tamp_cli.errors import ScenarioError
from tamp_cli.scenario import load_scenario
from tamp_cli.task import solve_task
from tests.conftest import SCENARIOS

SHIPPED = sorted(SCENARIOS.glob("*.yaml"))


def test_catalogue_has_the_required_variety() -> None:
    names = {p.stem for p in SHIPPED}
    assert {"table_cleaning", "crowded_table", "two_bins", "no_constraints", "dependency_cycle"} <= names


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_scenario_loads_and_task_plans_as_expected(path: Path) -> None:
    expect = yaml.safe_load(path.read_text())["expect"]
    if expect["outcome"] == "bad_input":
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        assert expect["message_contains"] in str(info.value)
        assert str(path) in str(info.value)
        return
    scenario = load_scenario(path)
    plan = solve_task(scenario)
    if expect.get("plan_length") is not None:
        assert len(plan) == expect["plan_length"]
    # Every in_bin goal is achieved by a place into that bin, and wiping comes last.
    placed = {a.args[0]: a.args[1] for a in plan.actions if a.name == "place"}
    assert placed == dict(scenario.goals.in_bin)
    if scenario.goals.clean is not None:
        assert plan.actions[-1].name == "wipe"


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_plans_respect_after_constraints(path: Path) -> None:
    if yaml.safe_load(path.read_text())["expect"]["outcome"] == "bad_input":
        pytest.skip("scenario is invalid by design")
    scenario = load_scenario(path)
    steps = solve_task(scenario).actions
    placed_at = {a.args[0]: i for i, a in enumerate(steps) if a.name == "place"}
    picked_at = {a.args[0]: i for i, a in enumerate(steps) if a.name == "pick"}
    for obj in scenario.objects:
        for dep in obj.after:
            assert placed_at[dep] < picked_at[obj.name], f"{obj.name} picked before {dep} was placed"
    wipes = [i for i, a in enumerate(steps) if a.name == "wipe"]
    for name in scenario.wipe_after():
        assert all(placed_at[name] < w for w in wipes)
