"""Settling is judged on task-level facts after a bounded wait, not on whether an object has stopped by a
deadline (class 7 of issue 9)."""

from __future__ import annotations

from pathlib import Path

import yaml

from tamp_cli.execution.settings import ExecutionSettings
from tamp_cli.run.events import RunStatus
from tamp_cli.run.options import RunOptions
from tamp_cli.run.pipeline import run_scenario
from tamp_cli.scenario import load_scenario
from tests.motion.conftest import cylinder, scene_dict


def test_an_object_still_moving_after_its_release_is_judged_once_it_rests(tmp_path: Path) -> None:
    data = scene_dict([cylinder("can", (0.45, 0.2), 0.025, 0.12)])
    del data["goals"]["clean"]
    path = tmp_path / "can.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    scenario = load_scenario(path)
    # Stop watching the released can after 12 steps (50 ms): it is still falling into the bin.
    options = RunOptions.resolve(
        scenario, max_replans=0, out_dir=None, render=False, execution=ExecutionSettings(release_max_steps=12)
    )
    report = run_scenario(scenario, options)
    assert report.status is RunStatus.SUCCESS, report.message
    assert report.replans == 0
    place = next(a for a in report.actions if a.action.startswith("place"))
    release = next(s for s in place.segments if s["label"] == "release")
    assert release["status"] == "still_moving"
    assert place.where_after["can"] == "can is in bin1"


def test_the_bounded_wait_lets_a_falling_object_come_to_rest_in_its_bin(tmp_path: Path) -> None:
    from tamp_cli.execution.executor import PhysicsExecutor
    from tamp_cli.execution.verify import Relation, locate
    from tamp_cli.world.world import World
    from tests.motion.conftest import Rig

    data = scene_dict([cylinder("can", (0.45, 0.2), 0.025, 0.12)])
    path = tmp_path / "can.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    scenario = load_scenario(path)
    rig = Rig(scenario)
    try:
        picked = rig.actions.pick(0, "pick(can)", "can", destination="bin1")
        placed = rig.actions.place(1, "place(can)", "can", "bin1")
        assert picked.ok and placed.ok
        segments = picked.segments + [s for s in placed.segments if s.label != "retreat"]
        with (
            World.from_scenario(scenario) as world,
            PhysicsExecutor(world, scenario, ExecutionSettings(release_max_steps=12)) as ex,
        ):
            outcomes = ex.execute(segments, stop_on_failure=True).outcomes
            assert outcomes[-1].segment.label == "release" and outcomes[-1].ok
            assert locate(world, scenario, "can").relation is not Relation.IN_BIN  # still on its way down
            assert "can" in ex.moving_objects()
            assert ex.wait_until_at_rest(720)
            assert locate(world, scenario, "can").relation is Relation.IN_BIN
    finally:
        rig.close()
