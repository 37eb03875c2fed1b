"""User names never collide with the task encoding's own names: refused at load, or planned as written."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from tamp_cli.errors import ScenarioError
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.reserved import ENCODING_NAMES
from tamp_cli.task import build_problem, solve_task
from tests.conftest import PAPER_SCENARIO

#: Where a name can stand in the paper's scene, as (path of keys, what the name replaces).
NAME_PLACES = [
    (("objects", 0, "name"), "tray1"),
    (("bins", 0, "name"), "bin1"),
    (("table", "name"), "table1"),
    (("tools", "gripper"), "l_gripper"),
    (("tools", "sponge", "name"), "sponge"),
]


def renamed(tmp_path: Path, renames: dict[str, str], scenario_name: str | None = None) -> Path:
    """The paper's scene with bodies renamed: every string value that names one follows, and so do goal keys."""
    data = _rename(yaml.safe_load(PAPER_SCENARIO.read_text()), renames)
    data["goals"]["in_bin"] = {renames.get(k, k): v for k, v in data["goals"]["in_bin"].items()}
    if scenario_name is not None:
        data["name"] = scenario_name
    path = tmp_path / "renamed.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _rename(value: Any, renames: dict[str, str]) -> Any:
    if isinstance(value, dict):
        return {k: _rename(v, renames) for k, v in value.items()}
    if isinstance(value, list):
        return [_rename(v, renames) for v in value]
    return renames.get(value, value) if isinstance(value, str) else value


def test_the_reserved_list_is_exactly_the_encodings_names() -> None:
    problem = build_problem(load_scenario(PAPER_SCENARIO)).problem
    names = {t.name for t in problem.user_types}  # type: ignore[attr-defined]
    names |= {f.name for f in problem.fluents} | {a.name for a in problem.actions}
    assert set(ENCODING_NAMES) == names


@pytest.mark.parametrize("name", sorted(ENCODING_NAMES))
def test_every_encoding_name_is_refused_wherever_a_name_stands(tmp_path: Path, name: str) -> None:
    for (*_, _key), old in NAME_PLACES:
        path = renamed(tmp_path, {old: name})
        with pytest.raises(ScenarioError) as info:
            load_scenario(path)
        message = str(info.value)
        assert f"the name {name!r} is taken by the task encoding's {ENCODING_NAMES[name]} {name!r}" in message
        assert "\n" not in message


def test_pddl_keywords_and_encoding_names_elsewhere_plan_under_the_users_names(tmp_path: Path) -> None:
    # PDDL keywords are renamed by the PDDL writer and mapped back; a scenario may share an action's name.
    renames = {"tray1": "object", "tray2": "either", "mug": "and", "bin1": "domain", "table1": "define"}
    renames |= {"l_gripper": "action", "sponge": "forall"}
    plan = solve_task(load_scenario(renamed(tmp_path, renames, scenario_name="pick")))
    assert plan.as_strings() == [
        "pick(object, define, action)",
        "place(object, domain, action)",
        "allow_next_pick(either)",
        "pick(either, define, action)",
        "place(either, domain, action)",
        "allow_next_pick(and)",
        "pick(and, define, action)",
        "place(and, domain, action)",
        "allow_wiping(define)",
        "wipe(define, forall)",
    ]
