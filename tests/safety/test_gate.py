"""The run executes a moving segment only if its path passed the independent check with its own allowances."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from tamp_cli.motion.actions import ActionMotion
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.run.events import RunStatus
from tamp_cli.run.options import RunOptions
from tamp_cli.run.pipeline import _Runner
from tamp_cli.run.report import RunReport
from tamp_cli.run.steps import StepRunner, Stop
from tamp_cli.scenario import load_scenario
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO


@pytest.fixture()
def runner() -> Iterator[StepRunner]:
    scenario = load_scenario(PAPER_SCENARIO)
    with World.from_scenario(scenario) as planning, World.from_scenario(scenario) as execution:
        report = RunReport(scenario.name, str(PAPER_SCENARIO), 0, {})
        options = RunOptions(planner="birrt", time_limit_s=1.0, seed=0)
        run = _Runner(scenario, options, planning, execution, report, [], lambda _event: None)
        with run.steps.executor:
            yield run.steps


def _move(runner: StepRunner, **kwargs: object) -> Segment:
    home = runner.planning.joints()
    away = home.copy()
    away[0] += 0.2
    return Segment(0, "home", "return home", SegmentKind.FREE, np.stack([home, away]), **kwargs)  # type: ignore[arg-type]


def test_an_unverified_path_is_not_executed(runner: StepRunner) -> None:
    with pytest.raises(Stop):
        runner.execute(ActionMotion([_move(runner)]))
    assert runner.report.status is RunStatus.FAILED and "never passed the independent check" in runner.report.message
    assert runner.executor.steps == 0 and runner.executed == []


def test_a_verified_path_is_executed_and_reported(runner: StepRunner) -> None:
    segment = _move(runner)
    assert runner.ctx.recheck(segment.path) == (True, "")
    outcomes = runner.execute(ActionMotion([segment]))
    assert len(outcomes) == 1 and outcomes[0].ok and runner.executed == [segment]
    check = runner.checks[id(outcomes[0])]
    assert check is not None and check["edges"] == check["certified_edges"] + check["dense_edges"] == 1
    assert runner.report.verification == {"edges": 1, "certified_edges": 1, "dense_edges": 0, "segments": 1}


def test_a_path_checked_with_other_allowances_is_not_executed(runner: StepRunner) -> None:
    plain = _move(runner)
    assert runner.ctx.recheck(plain.path)[0]  # verified with nothing allowed
    more = _move(runner, allowances=(gripper_touch("tray1", "home/return home", "the test claims it"),))
    with pytest.raises(Stop):
        runner.execute(ActionMotion([more]))
    assert "other allowed contacts" in runner.report.message and runner.executor.steps == 0
