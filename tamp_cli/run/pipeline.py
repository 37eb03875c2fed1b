"""``tamp plan`` end to end, with geometric feedback into the task planner.

The loop: plan the task from the current facts; for each step, plan its motion in the planning world and
execute it under physics in the execution world; then compare what the simulation shows with what the
plan expected, on task-level facts, once moving objects have come to rest (a bounded wait). A motion
failure that geometry can explain (an object in the way) adds ``blocked`` facts; a divergence (an object
that slipped or missed the bin) replaces the facts with the observed ones. Either sends the run back to
the task planner, at most ``max_replans`` times. The run succeeds only when every goal is verified in the
simulated world.
"""

from __future__ import annotations

import contextlib
import logging
import time
from dataclasses import asdict
from typing import Any, NoReturn

from tamp_cli.atomic import ensure_dir
from tamp_cli.errors import NoPlanError
from tamp_cli.execution.audit import AuditPair, audit_execution
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.execution.verify import GoalCheck, verify_goals
from tamp_cli.motion.actions import ActionPlanner
from tamp_cli.motion.context import MotionContext, MotionSettings
from tamp_cli.motion.trajectory import Segment
from tamp_cli.run.collided import mark_collided
from tamp_cli.run.events import (
    AttemptOutcome,
    EventHandler,
    GoalEvent,
    PlanEvent,
    ReplanEvent,
    RunEvent,
    RunStatus,
)
from tamp_cli.run.options import RunOptions
from tamp_cli.run.outputs import write_outputs
from tamp_cli.run.report import AttemptReport, RunReport, allowed_collisions
from tamp_cli.run.steps import Replan, StepRunner, Stop
from tamp_cli.scenario.model import Scenario
from tamp_cli.task.domain import TaskFacts, initial_facts
from tamp_cli.task.solve import TaskPlan, solve_task
from tamp_cli.world.checkers import make_checker
from tamp_cli.world.world import World

log = logging.getLogger(__name__)


def run_scenario(
    scenario: Scenario,
    options: RunOptions,
    *,
    scenario_file: str = "",
    on_event: EventHandler | None = None,
) -> RunReport:
    """Run ``scenario`` and write its outputs to ``options.out_dir``; the report says whether it succeeded.

    Raises nothing for planning or execution failures: they are recorded in the report (``status``,
    ``message`` and ``failure``); the caller decides the exit code. Bad input (unknown planner, bad
    parameter) raises. ``on_event`` receives each :data:`~tamp_cli.run.events.RunEvent` as it happens.
    """
    emit: EventHandler = on_event or (lambda _event: None)
    log.info(
        "run %s: planner %s (%g s per query, seed %d, params %s, checker %s), up to %d replans",
        scenario.name, options.planner, options.time_limit_s, options.seed, dict(options.params) or "none",
        options.checker, options.max_replans,
    )  # fmt: skip
    if options.out_dir is not None:
        ensure_dir(options.out_dir)  # an unwritable output folder fails before any planning
    report = RunReport(scenario.name, scenario_file, options.seed, _options_dict(options))
    executed: list[Segment] = []
    planning = World.from_scenario(scenario)
    execution = World.from_scenario(scenario)
    runner: _Runner | None = None
    try:
        runner = _Runner(scenario, options, planning, execution, report, executed, emit)
        runner.run()
        runner.audit()
        runner.mark_collided()
    except BaseException as exc:
        report.status = RunStatus.FAILED
        report.message = f"interrupted by {type(exc).__name__}: {exc}"
        raise
    finally:
        report.allowed_collisions = allowed_collisions(executed, planning.acm.model_pairs, planning.acm.history)
        if options.out_dir is not None:
            gif = " (rendering execution.gif)" if options.record else ""
            log.info("writing the outputs to %s%s", options.out_dir, gif)
        try:
            write_outputs(
                scenario, options, report, executed, execution,
                recorder=runner.steps.recorder if runner else None,
                coverage=runner.steps.executor.coverage if runner else None,
            )  # fmt: skip
        finally:
            planning.close()
            execution.close()
    return report


class _Runner:
    """The attempts of one run: task plans, and what became of each."""

    def __init__(
        self,
        scenario: Scenario,
        options: RunOptions,
        planning: World,
        execution: World,
        report: RunReport,
        executed: list[Segment],
        emit: EventHandler,
    ) -> None:
        self.scenario, self.options, self.report, self.emit = scenario, options, report, emit
        self.checker = make_checker(planning, options.checker, clearance_m=options.clearance_m)
        settings = MotionSettings(
            planner=options.planner, time_limit_s=options.time_limit_s, seed=options.seed, params=options.params
        )
        self.ctx = MotionContext(planning, self.checker, settings)
        self.actions = ActionPlanner(self.ctx, scenario)
        executor = PhysicsExecutor(execution, scenario, options.execution)
        if options.audit:
            executor.log_states()
        recorder: Any = None
        if options.record:
            from tamp_cli.execution.render import Recorder

            recorder = Recorder(execution)
        self.steps = StepRunner(scenario, self.ctx, self.actions, executor, report, executed, emit, recorder)
        self.unallowed: list[AuditPair] = []

    def run(self) -> None:
        home = self.actions.scene.home_q
        if not self.checker.is_valid(home):
            self._fail(f"start in collision: the home configuration collides ({self.ctx.describe(home)})")
            return
        facts = initial_facts(self.scenario)
        reason = "initial plan"
        if facts.blocked:
            known = ", ".join(f"blocked({below}, {above})" for below, above in sorted(facts.blocked))
            reason += f"; from the scenario's stacking: {known}"
        with self.steps.executor, contextlib.suppress(Stop):
            while True:
                attempt = len(self.report.attempts)
                plan = self._task_plan(facts, attempt, reason)
                outcome = self.steps.follow(plan, facts, attempt)
                if outcome is None:
                    self.report.attempts[-1].outcome = AttemptOutcome.COMPLETED.value
                    break
                facts, reason = outcome.facts, outcome.reason
                self.report.attempts[-1].added_facts = list(outcome.added)
                if len(self.report.attempts) > self.options.max_replans:
                    self.steps.stop(f"gave up after {self.options.max_replans} replans: {reason}")
                self._emit(ReplanEvent(attempt, reason, outcome.added))
            self._finish()

    def audit(self) -> None:
        """Replay what was executed and measure every penetration (report.json's ``audit``)."""
        executor = self.steps.executor
        if executor.states is None:
            return
        result = audit_execution(
            self.scenario,
            executor.states,
            [o.segment for o in executor.outcomes],
            time_step_s=executor.settings.time_step_s,
        )
        self.report.audit = result.as_dict()
        self.report.audit["summary"] = result.summary()
        self.unallowed = list(result.unallowed)

    def mark_collided(self) -> None:
        """Mark the ``ok`` steps that hit something the plan did not allow (:mod:`tamp_cli.run.collided`)."""
        for entry in mark_collided(self.steps.segment_steps, self.unallowed, self.steps.executor.monitor.events):
            log.info("step %d %s collided: %s", entry.index + 1, entry.action, entry.message)

    def _task_plan(self, facts: TaskFacts, attempt: int, reason: str) -> TaskPlan:
        log.info("task planning with Fast Downward (attempt %d: %s)", attempt + 1, reason)
        try:
            plan = solve_task(self.scenario, facts)
        except NoPlanError as exc:
            self.report.attempts.append(
                AttemptReport(attempt, reason, [], 0.0, outcome=AttemptOutcome.NO_TASK_PLAN.value)
            )
            self.report.failure = {"step": "", "action": "task", "cause": "no_plan", "cls": "task:no_plan"}
            self._stop(exc.message)
        self.report.times_s["task"] += plan.time_s
        log.info("task plan: %d steps in %.2f s", len(plan), plan.time_s)
        self.report.attempts.append(AttemptReport(attempt, reason, plan.as_strings(), plan.time_s))
        self._emit(PlanEvent(attempt, reason, plan))
        return plan

    def _finish(self) -> None:
        goals = self.scenario.goals
        log.info("returning home and verifying %d goals", len(goals.in_bin) + (goals.clean is not None))
        t0 = time.perf_counter()
        home = self.actions.home(len(self.report.actions))
        self.report.times_s["motion"] += time.perf_counter() - t0
        if home.ok:
            self.steps.execute(home)
        executor = self.steps.executor
        checks = verify_goals(executor.world, self.scenario, executor.coverage, held=executor.held)
        self.report.goals = [_goal_dict(c) for c in checks]
        self.report.coverage = executor.coverage.fraction() if self.scenario.goals.clean else None
        self.report.contacts = [asdict(e) for e in executor.monitor.events]
        for check in checks:
            self._emit(GoalEvent(check))
        failed = [c for c in checks if not c.passed]
        if not home.ok and home.failure is not None:
            self.report.failure = {
                "step": "home",
                "action": "home",
                "cause": home.failure.cause,
                "cls": "home:" + home.failure.cause,
            }
            self._fail(home.failure.message)
        elif failed:
            kind = failed[0].kind.value
            self.report.failure = {"step": "", "action": "goal", "cause": kind, "cls": f"goal:{kind}"}
            self._fail("goal not verified: " + "; ".join(c.message for c in failed))
        else:
            self.report.status = RunStatus.SUCCESS
            self.report.message = f"all {len(checks)} goals verified in simulation"

    def _emit(self, event: RunEvent) -> None:
        self.emit(event)

    def _stop(self, message: str) -> NoReturn:
        self._fail(message)
        raise Stop

    def _fail(self, message: str) -> None:
        self.report.status = RunStatus.FAILED
        self.report.message = message


def _options_dict(options: RunOptions) -> dict[str, Any]:
    data = asdict(options)
    data["out_dir"] = str(options.out_dir) if options.out_dir else None
    return data


def _goal_dict(check: GoalCheck) -> dict[str, Any]:
    return {
        "goal": check.goal,
        "kind": check.kind.value,
        "passed": check.passed,
        "message": check.message,
        "coverage": check.coverage,
        "left_on_table": list(check.left_on_table),
    }


__all__ = ["Replan", "run_scenario"]
