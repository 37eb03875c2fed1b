"""``tamp plan`` end to end, with geometric feedback into the task planner.

The loop: plan the task from the current facts; for each step, plan its motion in the planning world and
execute it under physics in the execution world; then compare what the simulation shows with what the
plan expected. A motion failure that geometry can explain (an object in the way) adds ``blocked`` facts;
a divergence (an object that slipped or missed the bin) replaces the facts with the observed ones. Either
sends the run back to the task planner, at most ``max_replans`` times. The run succeeds only when every
goal is verified in the simulated world.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from typing import Any, NoReturn

import numpy as np

from tamp_cli.atomic import ensure_dir
from tamp_cli.errors import NoPlanError
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.execution.results import SegmentOutcome
from tamp_cli.execution.verify import verify_goals
from tamp_cli.motion.actions import ActionMotion, ActionPlanner
from tamp_cli.motion.context import MotionContext, MotionSettings
from tamp_cli.motion.trajectory import Segment, SegmentKind, split_path
from tamp_cli.run.feedback import apply_effects, diverges, explain_failure, observe
from tamp_cli.run.options import RunOptions
from tamp_cli.run.outputs import write_outputs
from tamp_cli.run.report import ActionReport, AttemptReport, RunReport, allowed_collisions
from tamp_cli.run.sync import sync_objects
from tamp_cli.scenario.model import Fault, ReleaseOffsetFault, Scenario, SlipFault
from tamp_cli.task.domain import TaskFacts, initial_facts
from tamp_cli.task.solve import TaskAction, TaskPlan, solve_task
from tamp_cli.world.checkers import make_checker
from tamp_cli.world.world import World

EventHandler = Callable[[str, Any], None]
SYMBOLIC = ("allow_next_pick", "allow_wiping")


def run_scenario(
    scenario: Scenario,
    options: RunOptions,
    *,
    scenario_file: str = "",
    on_event: EventHandler | None = None,
) -> RunReport:
    """Run ``scenario`` and write its outputs to ``options.out_dir``; the report says whether it succeeded.

    Raises nothing for planning or execution failures: they are recorded in the report (``status`` and
    ``message``); the caller decides the exit code. Bad input (unknown planner, bad parameter) raises.
    """
    emit = on_event or (lambda _kind, _data: None)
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
    except BaseException as exc:
        report.status = "failed"
        report.message = f"interrupted by {type(exc).__name__}: {exc}"
        raise
    finally:
        report.allowed_collisions = allowed_collisions(executed, planning.acm.model_pairs)
        try:
            write_outputs(
                scenario, options, report, executed, execution,
                recorder=runner.recorder if runner else None,
                coverage=runner.executor.coverage if runner else None,
            )  # fmt: skip
        finally:
            planning.close()
            execution.close()
    return report


class _Runner:
    """State of one run (kept out of :func:`run_scenario` so each phase is a small method)."""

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
        self.scenario, self.options, self.report, self.executed, self.emit = (
            scenario, options, report, executed, emit,
        )  # fmt: skip
        self.planning, self.execution = planning, execution
        self.checker = make_checker(planning, options.checker)
        settings = MotionSettings(
            planner=options.planner, time_limit_s=options.time_limit_s, seed=options.seed, params=options.params
        )
        self.ctx = MotionContext(planning, self.checker, settings)
        self.actions = ActionPlanner(self.ctx, scenario)
        self.executor = PhysicsExecutor(execution, scenario)
        self.recorder: Any = None
        if options.record:
            from tamp_cli.execution.render import Recorder

            self.recorder = Recorder(execution)
        self.wiped = False
        self.checks: dict[int, dict[str, Any] | None] = {}  # id(outcome) -> how its path was verified
        self.pending_faults: list[Fault] = list(scenario.faults)
        self.actions.release_offsets = {
            f.object: f.offset_m for f in scenario.faults if isinstance(f, ReleaseOffsetFault)
        }

    # ------------------------------------------------------------------------------------ phases
    def run(self) -> None:
        home = np.asarray(self.scenario.robot.home_joints_rad, dtype=float)
        if not self.checker.is_valid(home):
            self._fail(f"start in collision: the home configuration collides ({self.ctx.describe(home)})")
            return
        facts = initial_facts(self.scenario)
        reason = "initial plan"
        if facts.blocked:
            known = ", ".join(f"blocked({below}, {above})" for below, above in sorted(facts.blocked))
            reason += f"; from the scenario's stacking: {known}"
        with self.executor, contextlib.suppress(_Stop):
            while True:
                attempt = len(self.report.attempts)
                plan = self._task_plan(facts, attempt, reason)
                outcome = self._follow_plan(plan, facts, attempt)
                if outcome is None:
                    self.report.attempts[-1].outcome = "completed"
                    break
                facts, reason, added = outcome
                self.report.attempts[-1].added_facts = list(added)
                if len(self.report.attempts) > self.options.max_replans:
                    self._stop(f"gave up after {self.options.max_replans} replans: {reason}")
                self.emit("replan", {"attempt": attempt, "reason": reason, "added": list(added)})
            self._finish()

    def _task_plan(self, facts: TaskFacts, attempt: int, reason: str) -> TaskPlan:
        try:
            plan = solve_task(self.scenario, facts)
        except NoPlanError as exc:
            self.report.attempts.append(AttemptReport(attempt, reason, [], 0.0, outcome="no task plan"))
            self._stop(exc.message)
        self.report.times_s["task"] += plan.time_s
        self.report.attempts.append(AttemptReport(attempt, reason, plan.as_strings(), plan.time_s))
        self.emit("plan", {"attempt": attempt, "reason": reason, "plan": plan})
        return plan

    def _follow_plan(
        self, plan: TaskPlan, facts: TaskFacts, attempt: int
    ) -> tuple[TaskFacts, str, tuple[str, ...]] | None:
        """Execute the plan; None when it completed, else (new facts, why, added facts) to replan."""
        for index, step in enumerate(plan.actions):
            if step.name in SYMBOLIC:
                facts = apply_effects(facts, step)
                self._record(ActionReport(attempt, index, str(step), "symbolic"))
                continue
            t0 = time.perf_counter()
            n_records = len(self.ctx.records)
            motion = self._motion(index, step)
            self.report.times_s["motion"] += time.perf_counter() - t0
            entry = self._action_entry(attempt, index, step, n_records)
            if not motion.ok:
                assert motion.failure is not None
                entry.status, entry.message = "motion_failed", motion.failure.message
                self._record(entry)
                explanation = explain_failure(motion.failure, step, facts, self.scenario)
                if explanation is None:
                    self.report.attempts[-1].outcome = "motion failed"
                    self._stop(motion.failure.message)
                self.report.attempts[-1].outcome = f"{step}: {explanation.reason}"
                self._resync_planning()
                return explanation.facts, f"{step} failed: {explanation.reason}", explanation.added
            outcomes = self._execute(motion)
            entry.segments = [_outcome_dict(o, self.checks.get(id(o))) for o in outcomes]
            entry.unplanned_contacts = sum(len(o.contacts) for o in outcomes)
            expected = apply_effects(facts, step)
            if step.name == "wipe":
                self.wiped = True
            observed = observe(
                self.execution,
                self.scenario,
                expected,
                self.executor.held,
                self.executor.coverage.fraction(),
                self.wiped,
            )
            entry.where_after = observed.where
            sync_objects(self.planning, self.execution, self.executor.held)
            failed = next((o for o in outcomes if not o.ok), None)
            if observed.lost:
                entry.status, entry.message = "execution_failed", "; ".join(observed.where[n] for n in observed.lost)
                self._record(entry)
                self.report.attempts[-1].outcome = "object lost"
                self._stop(f"{step}: {entry.message}; it is out of the arm's reach")
            differences = diverges(expected, observed.facts)
            if failed is not None or differences:
                why = "; ".join(differences) or f"{failed.segment.label}: {failed.message}"  # type: ignore[union-attr]
                entry.status, entry.message = "diverged", why
                if step.name == "place" and step.args[0] not in observed.facts.in_bin:
                    self.actions.missed_releases[step.args[0]] = self.actions.missed_releases.get(step.args[0], 0) + 1
                self._record(entry)
                self.report.attempts[-1].outcome = f"{step}: {why}"
                self._resync_planning()
                return observed.facts, f"after {step}: {why}", ()
            entry.status = "ok"
            self._record(entry)
            facts = expected
        return None

    def _stop(self, message: str) -> NoReturn:
        """Record a final failure and end the run."""
        self._fail(message)
        raise _Stop

    def _finish(self) -> None:
        t0 = time.perf_counter()
        home = self.actions.home(len(self.report.actions))
        self.report.times_s["motion"] += time.perf_counter() - t0
        if home.ok:
            self._execute(home)
        checks = verify_goals(self.execution, self.scenario, self.executor.coverage, held=self.executor.held)
        self.report.goals = [_goal_dict(c) for c in checks]
        self.report.coverage = self.executor.coverage.fraction() if self.scenario.goals.clean else None
        self.report.contacts = [asdict(e) for e in self.executor.monitor.events]
        for check in checks:
            self.emit("goal", check)
        failed = [c for c in checks if not c.passed]
        if not home.ok and home.failure is not None:
            self._fail(home.failure.message)
        elif failed:
            self._fail("goal not verified: " + "; ".join(c.message for c in failed))
        else:
            self.report.status = "success"
            self.report.message = f"all {len(checks)} goals verified in simulation"

    # ----------------------------------------------------------------------------------- pieces
    def _motion(self, index: int, step: TaskAction) -> ActionMotion:
        args = step.args
        if step.name == "pick":
            return self.actions.pick(index, str(step), args[0])
        if step.name == "place":
            return self.actions.place(index, str(step), args[0], args[1])
        if step.name == "wipe":
            return self.actions.wipe(index, str(step), args[0], args[1])
        raise NoPlanError(f"{step}: no motion primitive for task action {step.name!r}")

    def _execute(self, motion: ActionMotion) -> list[SegmentOutcome]:
        t0 = time.perf_counter()
        outcomes = []
        for seg in motion.segments:
            check = self._verified(seg)
            for piece in self._inject_slip(seg):
                if piece is None:
                    slipped = self.executor.slip()
                    self.emit("fault", {"kind": "slip", "object": slipped, "action": seg.action})
                    self.report.faults.append(f"{slipped} slipped out of the gripper during {seg.action}")
                    continue
                outcome = self.executor.execute_segment(piece, on_frame=self.recorder)
                self.checks[id(outcome)] = check
                outcomes.append(outcome)
                self.executed.append(piece)
                if not outcome.ok:
                    break
            if outcomes and not outcomes[-1].ok:
                break
        self.report.times_s["execution"] += time.perf_counter() - t0
        return outcomes

    def _verified(self, seg: Segment) -> dict[str, Any] | None:
        """How the segment's path was shown free (for the report); stops the run, executing nothing, if a
        moving segment's path never passed the independent check with the segment's allowances."""
        if seg.kind in (SegmentKind.CLOSE, SegmentKind.OPEN) and len(seg.path) == 1:
            return None  # no motion: its configuration ends a verified path
        verdict = self.ctx.verifier.verdict_of(seg.path)
        where = f"{seg.action}/{seg.label}"
        if verdict is None:
            self._stop(f"{where}: its path never passed the independent check; it was not executed")
        if set(verdict.allowances) != set(seg.allowances):
            self._stop(f"{where}: its path was checked with other allowed contacts than it carries; not executed")
        summary = verdict.as_dict()
        totals = self.report.verification
        for key in ("edges", "certified_edges", "dense_edges"):
            totals[key] = totals.get(key, 0) + summary[key]
        totals["segments"] = totals.get("segments", 0) + 1
        return summary

    def _inject_slip(self, seg: Segment) -> list[Segment | None]:
        """``[seg]``, or, for a pending slip fault, the segment split where it slips (``None`` marks it)."""
        fault = next(
            (f for f in self.pending_faults
             if isinstance(f, SlipFault) and f.object == seg.obj and seg.label == "transfer"),
            None,
        )  # fmt: skip
        if fault is None or len(seg.path) < 2:
            return [seg]
        self.pending_faults.remove(fault)
        first, second = split_path(seg.path, fault.at_fraction)
        slipped = replace(seg, path=second, label="transfer (object slipped)", obj=None, finger_opening_m=0.04)
        return [replace(seg, path=first), None, slipped]

    def _action_entry(self, attempt: int, index: int, step: TaskAction, first_record: int) -> ActionReport:
        records = self.ctx.records[first_record:]
        joint = [r for r in records if r.kind == "joint"]
        return ActionReport(
            attempt, index, str(step), "running",
            planner=self.options.planner,
            planning_time_s=sum(r.planning_time_s for r in joint),
            path_length_rad=sum(r.length_rad for r in records),
            collision_checks=sum(r.collision_checks for r in records),
            queries=[r.as_dict() for r in records],
        )  # fmt: skip

    def _record(self, entry: ActionReport) -> None:
        self.report.actions.append(entry)
        self.emit("action", entry)

    def _resync_planning(self) -> None:
        """Before replanning, the planning world takes the simulated state: the arm where it really is
        (execution may have stopped before the action's end), the objects where they really are."""
        self.planning.detach()
        self.planning.set_joints(self.executor.arm_positions())
        sync_objects(self.planning, self.execution, self.executor.held)

    def _fail(self, message: str) -> None:
        self.report.status = "failed"
        self.report.message = message


class _Stop(Exception):
    """Internal: the run ended with a recorded failure."""


def _options_dict(options: RunOptions) -> dict[str, Any]:
    data = asdict(options)
    data["out_dir"] = str(options.out_dir) if options.out_dir else None
    return data


def _outcome_dict(o: SegmentOutcome, check: dict[str, Any] | None) -> dict[str, Any]:
    return {
        "label": o.segment.label,
        "kind": o.segment.kind.value,
        "status": o.status.value,
        "message": o.message,
        "sim_time_s": round(o.end_time_s - o.start_time_s, 4),
        "planned_duration_s": round(o.planned_duration_s, 4),
        "max_tracking_error_rad": o.max_tracking_error_rad,
        "final_error_rad": o.final_error_rad,
        "unplanned_contacts": [c.describe() for c in o.contacts],
        "allowed": [f"{', '.join(e.parts())} may touch {e.body}" for e in o.segment.allowances],
        "check": check,
        "coverage_after": o.coverage_after if o.segment.kind is SegmentKind.WIPE else None,
    }


def _goal_dict(check: Any) -> dict[str, Any]:
    return {
        "goal": check.goal,
        "kind": check.kind.value,
        "passed": check.passed,
        "message": check.message,
        "coverage": check.coverage,
        "left_on_table": list(check.left_on_table),
    }


__all__ = ["run_scenario"]
