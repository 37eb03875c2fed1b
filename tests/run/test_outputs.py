"""The output files' contracts: trajectory.json in execution order, report.json documented field by field."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from tamp_cli.execution.contacts import ContactEvent
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.run.report import write_trajectory
from tests.conftest import PAPER_SCENARIO, REPO
from tests.run.conftest import PlanRunner

OUTPUTS_DOC = REPO / "docs" / "outputs.md"


def segment(index: int, action: str, label: str, value: float) -> Segment:
    return Segment(index, action, label, SegmentKind.FREE, np.full((2, 7), value))


def test_trajectory_keeps_the_execution_order_when_a_replan_repeats_steps(tmp_path: Path) -> None:
    # place(a) diverged (a missed the bin), and the new plan starts with the same two steps again.
    executed = [
        segment(0, "pick(a)", "lift", 0.1),
        segment(1, "place(a)", "transfer", 0.2),
        segment(0, "pick(a)", "lift", 0.3),
        segment(1, "place(a)", "transfer", 0.4),
        segment(2, "home", "return home", 0.5),
    ]
    data = json.loads(write_trajectory(tmp_path / "trajectory.json", "s", executed).read_text())
    steps = [(a["index"], a["action"], [s["waypoints_rad"][0][0] for s in a["segments"]]) for a in data["actions"]]
    assert steps == [
        (0, "pick(a)", [0.1]),
        (1, "place(a)", [0.2]),
        (0, "pick(a)", [0.3]),
        (1, "place(a)", [0.4]),
        (2, "home", [0.5]),
    ]


def keys(value: Any, found: set[str]) -> set[str]:
    if isinstance(value, dict):
        for k, v in value.items():
            found.add(k)
            if k not in ("times_s", "versions", "outputs", "options", "where_after"):  # keys are data there
                keys(v, found)
    elif isinstance(value, list):
        for v in value:
            keys(v, found)
    return found


def test_every_report_field_is_documented(plan_run: PlanRunner) -> None:
    report = plan_run(PAPER_SCENARIO).json("report.json")
    fields = keys(report, set()) | {f.name for f in dataclasses.fields(ContactEvent)}
    fields |= set(report["times_s"]) | set(report["options"]) | set(report["outputs"]) | {"recording", "error"}
    documented = set(re.findall(r"`([a-z_]+)`", OUTPUTS_DOC.read_text(encoding="utf-8")))
    assert sorted(fields - documented) == []


def test_the_report_lists_every_allowed_collision_used(plan_run: PlanRunner) -> None:
    report = plan_run(PAPER_SCENARIO).json("report.json")
    entries = report["allowed_collisions"]["entries"]
    listed = {
        f"{', '.join(sorted(e['links']) + ([e['held']] if e['held'] else []))} may touch {e['body']}" for e in entries
    }
    used = {a for action in report["actions"] for seg in action["segments"] for a in seg["allowed"]}
    assert used and used <= listed
    gripper = {"panda_hand", "panda_leftfinger", "panda_rightfinger"}
    assert all(set(e["links"]) <= gripper and e["body"] != "floor" and e["reason"] for e in entries)
    assert {"sponge may touch table1", "panda_hand, panda_leftfinger, panda_rightfinger may touch mug"} <= listed
    assert ["panda_link0", "panda_link1"] in report["allowed_collisions"]["robot_model_pairs"]
    # every entry pushed while planning is listed too: executed, or planning only (never both)
    planning_only = report["allowed_collisions"]["planning_only"]
    assert all(e not in entries and e["reason"] for e in planning_only)


def test_every_executed_motion_says_how_it_was_shown_free(plan_run: PlanRunner) -> None:
    report = plan_run(PAPER_SCENARIO).json("report.json")
    segments = [seg for action in report["actions"] for seg in action["segments"]]
    moving = [seg for seg in segments if seg["kind"] not in ("close", "open")]
    assert moving and all(seg["check"] is not None for seg in moving)
    for seg in moving:
        check = seg["check"]
        assert check["edges"] == check["certified_edges"] + check["dense_edges"] >= 1
        assert check["recheck_states"] > check["edges"]
    totals = report["verification"]
    assert totals["segments"] == len(moving) + 1  # the return home is executed but belongs to no action
    assert totals["edges"] >= sum(seg["check"]["edges"] for seg in moving)
