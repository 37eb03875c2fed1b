"""One task plan, step by step: motion in the planning world, execution under physics, observation.

Each step's action is looked up in the action table (:mod:`tamp_cli.task.actions`): symbolic actions only
change the facts; the others go to their motion primitive. After execution the simulation is read on
task-level facts. When they differ from the plan's expectation while objects are still moving (a can
rolling in its bin), the run waits for them to come to rest (bounded) and reads the facts again: only a
difference that remains is a divergence.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, replace
from typing import Any, NoReturn

from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.execution.results import SegmentOutcome
from tamp_cli.motion.actions import ActionPlanner, PlaceFaults
from tamp_cli.motion.context import MotionContext, MotionFailure
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.trajectory import Segment, SegmentKind, split_path
from tamp_cli.run.events import ActionEvent, EventHandler, FaultEvent, FaultKind, RunStatus, StepStatus
from tamp_cli.run.feedback import apply_effects, diverges, explain_failure, observe
from tamp_cli.run.report import ActionReport, RunReport
from tamp_cli.run.sync import sync_objects
from tamp_cli.scenario.model import Fault, ReleaseOffsetFault, Scenario, SlipFault
from tamp_cli.task.actions import ActionName, MotionKind, spec_of
from tamp_cli.task.domain import TaskFacts
from tamp_cli.task.solve import TaskAction, TaskPlan
from tamp_cli.world.acm import gripper_touch

log = logging.getLogger(__name__)

#: After a step whose outcome differs from the plan, wait at most this long for objects to rest [steps].
SETTLE_WAIT_STEPS = 720


class Stop(Exception):
    """Internal: the run ended with a recorded failure."""


@dataclass(frozen=True)
class Replan:
    """Go back to the task planner from ``facts``, because of ``reason``, with the ``added`` facts."""

    facts: TaskFacts
    reason: str
    added: tuple[str, ...] = ()


class StepRunner:
    """Runs the steps of task plans against the two worlds (see the module docstring)."""

    def __init__(
        self,
        scenario: Scenario,
        ctx: MotionContext,
        actions: ActionPlanner,
        executor: PhysicsExecutor,
        report: RunReport,
        executed: list[Segment],
        emit: EventHandler,
        recorder: Any,
    ) -> None:
        self.scenario, self.ctx, self.actions, self.executor = scenario, ctx, actions, executor
        self.report, self.executed, self.emit, self.recorder = report, executed, emit, recorder
        self.planning = ctx.world
        self.wiped = False
        self.pending_slips: list[Fault] = [f for f in scenario.faults if isinstance(f, SlipFault)]
        self.release_offsets = {f.object: f.offset_m for f in scenario.faults if isinstance(f, ReleaseOffsetFault)}
        self.missed: dict[str, int] = {}
        self.checks: dict[int, dict[str, Any] | None] = {}  # id(outcome) -> how its path was verified
        #: The step of every executed segment, by its position in the executed sequence.
        self.segment_steps: dict[int, ActionReport] = {}

    # ------------------------------------------------------------------------------------ a plan
    def follow(self, plan: TaskPlan, facts: TaskFacts, attempt: int) -> Replan | None:
        """Execute the plan; None when it completed, else how to replan."""
        for index, step in enumerate(plan.actions):
            spec = spec_of(step.name)
            if spec.symbolic:
                facts = apply_effects(facts, step)
                self._record(ActionReport(attempt, index, str(step), StepStatus.SYMBOLIC))
                continue
            outcome = self._step(plan, index, step, facts, attempt)
            if isinstance(outcome, Replan):
                return outcome
            facts = outcome
        return None

    def _step(self, plan: TaskPlan, index: int, step: TaskAction, facts: TaskFacts, attempt: int) -> TaskFacts | Replan:
        t0 = time.perf_counter()
        n_records = len(self.ctx.records)
        log.info("step %d/%d %s: planning its motion", index + 1, len(plan), step)
        motion = self._motion(index, step, _next_motion_step(plan, index))
        self.report.times_s["motion"] += time.perf_counter() - t0
        entry = self._entry(attempt, index, step, n_records)
        if not motion.ok:
            assert motion.failure is not None
            return self._motion_failed(entry, step, facts, motion.failure)
        log.info("step %d/%d %s: executing %d segments under physics", index + 1, len(plan), step, len(motion.segments))
        outcomes = self.execute(motion)
        first = len(self.executor.outcomes) - len(outcomes)
        self.segment_steps.update(dict.fromkeys(range(first, first + len(outcomes)), entry))
        entry.segments = [_outcome_dict(o, self.checks.get(id(o))) for o in outcomes]
        entry.unplanned_contacts = sum(len(o.contacts) for o in outcomes)
        expected = apply_effects(facts, step)
        if spec_of(step.name).motion is MotionKind.WIPE:
            self.wiped = True
        failed = next((o for o in outcomes if not o.ok), None)
        observed = self._observe(expected)
        differences = diverges(expected, observed.facts)
        if differences and failed is None and self.executor.moving_objects():
            self.executor.wait_until_at_rest(SETTLE_WAIT_STEPS, on_frame=self.recorder)
            observed = self._observe(expected)
            differences = diverges(expected, observed.facts)
        entry.where_after = observed.where
        sync_objects(self.planning, self.executor.world, self.executor.held)
        if observed.lost:
            entry.status, entry.message = (
                StepStatus.EXECUTION_FAILED,
                "; ".join(observed.where[n] for n in observed.lost),
            )
            self._record(entry)
            self.report.attempts[-1].outcome = "object lost"
            self._set_failure(step, "lost")
            self.stop(f"{step}: {entry.message}; it is out of the arm's reach")
        if failed is not None or differences:
            why = "; ".join(differences) or f"{failed.segment.label}: {failed.message}"  # type: ignore[union-attr]
            entry.status, entry.message = StepStatus.DIVERGED, why
            if spec_of(step.name).name is ActionName.PLACE and step.args[0] not in observed.facts.in_bin:
                self.missed[step.args[0]] = self.missed.get(step.args[0], 0) + 1
            self._record(entry)
            self.report.attempts[-1].outcome = f"{step}: {why}"
            self._set_failure(step, "diverged:" + _divergence_cause(differences, failed))
            self._resync_planning()
            return Replan(observed.facts, f"after {step}: {why}")
        entry.status = StepStatus.OK
        self._record(entry)
        return expected

    def _motion_failed(self, entry: ActionReport, step: TaskAction, facts: TaskFacts, failure: MotionFailure) -> Replan:
        entry.status, entry.message = StepStatus.MOTION_FAILED, failure.message
        self._record(entry)
        self._set_failure(step, failure.cause)
        explanation = explain_failure(failure, step, facts, self.scenario)
        if explanation is None:
            self.report.attempts[-1].outcome = "motion failed"
            self.stop(failure.message)
        self.report.attempts[-1].outcome = f"{step}: {explanation.reason}"
        self._resync_planning()
        return Replan(explanation.facts, f"{step} failed: {explanation.reason}", explanation.added)

    def _observe(self, expected: TaskFacts) -> Any:
        ex = self.executor
        return observe(ex.world, self.scenario, expected, ex.held, ex.coverage.fraction(), self.wiped)

    # ------------------------------------------------------------------------------------ motion
    def _motion(self, index: int, step: TaskAction, next_step: TaskAction | None) -> ActionMotion:
        spec, args, label = spec_of(step.name), step.args, str(step)
        if spec.motion is MotionKind.PICK:
            places_it = (
                next_step is not None
                and spec_of(next_step.name).motion is MotionKind.PLACE
                and next_step.args[0] == args[0]
            )
            destination = next_step.args[1] if places_it and next_step is not None else None
            return self.actions.pick(index, label, args[0], destination=destination)
        if spec.motion is MotionKind.PLACE:
            faults = PlaceFaults(self.release_offsets.pop(args[0], None), self.missed.get(args[0], 0))
            return self.actions.place(index, label, args[0], args[1], faults)
        if spec.motion is MotionKind.WIPE:
            return self.actions.wipe(index, label, args[0], args[1])
        raise AssertionError(f"{step}: the action table gives no motion primitive")  # symbolic steps never get here

    def execute(self, motion: ActionMotion) -> list[SegmentOutcome]:
        """Execute the motion's segments (injecting pending slips); stops after a failed segment."""
        t0 = time.perf_counter()
        outcomes = []
        for seg in motion.segments:
            check = self._verified(seg)
            for piece in self._inject_slip(seg):
                if piece is None:
                    slipped = self.executor.slip()
                    self.emit(FaultEvent(FaultKind.SLIP, slipped or "", seg.action))
                    self.report.faults.append(f"{slipped} slipped out of the gripper during {seg.action}")
                    continue
                if self.recorder is not None:
                    self.recorder.label = f"step {piece.action_index + 1}: {piece.action} / {piece.label}"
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
            self.stop(f"{where}: its path never passed the independent check; it was not executed")
        if set(verdict.allowances) != set(seg.allowances):
            self.stop(f"{where}: its path was checked with other allowed contacts than it carries; not executed")
        summary = verdict.as_dict()
        totals = self.report.verification
        for key in ("edges", "certified_edges", "dense_edges"):
            totals[key] = totals.get(key, 0) + summary[key]
        totals["segments"] = totals.get("segments", 0) + 1
        return summary

    def _inject_slip(self, seg: Segment) -> list[Segment | None]:
        """``[seg]``, or, for a pending slip fault, the segment split where it slips (``None`` marks it)."""
        fault = next(
            (f for f in self.pending_slips
             if isinstance(f, SlipFault) and f.object == seg.obj and seg.label == "transfer"),
            None,
        )  # fmt: skip
        if fault is None or len(seg.path) < 2 or seg.kind is not SegmentKind.FREE:
            return [seg]
        assert isinstance(fault, SlipFault)
        self.pending_slips.remove(fault)
        first, second = split_path(seg.path, fault.at_fraction)
        # The fingers were on the object when it slipped: that allowed grasp contact ends as it falls away,
        # during the rest of the transfer, which carries the entry (one ACM for the monitor and the audit).
        label = "transfer (object slipped)"
        residual = gripper_touch(fault.object, f"{seg.action}/{label}", "it slipped out of the fingers (a fault)")
        slipped = replace(
            seg, path=second, label=label, obj=None, finger_opening_m=0.04, allowances=(*seg.allowances, residual)
        )
        return [replace(seg, path=first), None, slipped]

    # ------------------------------------------------------------------------------------ records
    def _entry(self, attempt: int, index: int, step: TaskAction, first_record: int) -> ActionReport:
        records = self.ctx.records[first_record:]
        joint = [r for r in records if r.kind.value == "joint"]
        retries = sum(1 for r in joint if r.attempt > 0)
        if retries:
            totals = self.report.verification
            totals["recheck_retries"] = totals.get("recheck_retries", 0) + retries
        return ActionReport(
            attempt, index, str(step), StepStatus.RUNNING,
            planner=self.ctx.settings.planner,
            planning_time_s=sum(r.planning_time_s for r in joint),
            path_length_rad=sum(r.length_rad for r in records),
            collision_checks=sum(r.collision_checks for r in records),
            queries=[r.as_dict() for r in records],
            recheck_retries=retries,
        )  # fmt: skip

    def _record(self, entry: ActionReport) -> None:
        self.report.actions.append(entry)
        self.emit(ActionEvent(entry))

    def _set_failure(self, step: TaskAction, cause: str) -> None:
        """The last failure of the run (what report.json's ``failure`` says if the run does not succeed)."""
        self.report.failure = {"step": str(step), "action": step.name, "cause": cause, "cls": f"{step.name}:{cause}"}

    def _resync_planning(self) -> None:
        """Before replanning, the planning world takes the simulated state: the arm where it really is
        (execution may have stopped before the action's end), the objects where they really are."""
        self.planning.detach()
        self.planning.set_joints(self.executor.arm_positions())
        sync_objects(self.planning, self.executor.world, self.executor.held)

    def stop(self, message: str) -> NoReturn:
        """Record a final failure and end the run."""
        self.report.status = RunStatus.FAILED
        self.report.message = message
        raise Stop


def _next_motion_step(plan: TaskPlan, index: int) -> TaskAction | None:
    """The first step after ``index`` that has motion."""
    for step in plan.actions[index + 1 :]:
        if not spec_of(step.name).symbolic:
            return step
    return None


def _divergence_cause(differences: list[str], failed: SegmentOutcome | None) -> str:
    text = " ".join(differences)
    if "hold" in text:
        return "grasp_lost"
    if "expected in" in text:
        return "missed_bin"
    if "clean" in text:
        return "coverage"
    if failed is not None:
        return failed.status.value
    return "other"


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
