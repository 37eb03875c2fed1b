"""Execute planned segments under PyBullet physics: track joint paths, grasp, release, monitor.

The executor runs on an *execution* :class:`~tamp_cli.world.world.World`, built from the scenario
separately from the planning world, inside its ``physics_mode()``. Gravity is on and Bullet steps at
240 Hz. The arm is never teleported: each motion segment is time-parameterized
(:mod:`.profile`: per-joint velocity limits at a fraction of the Panda's, slower for CARTESIAN and
WIPE segments, trapezoidal speed along the path) and tracked with ``POSITION_CONTROL`` motors
(URDF effort limits, ``positionGain`` 0.3, ``velocityGain`` 1). Bullet's motor makes the next
step's velocity ``qd* + kp (q* - q) / dt``; commanding the reference at the current time as ``q*``
and the reference's displacement over the step divided by ``dt`` as ``qd*`` follows the path with no
lag (measured tracking error below 1e-4 rad; commanding the *next* reference instead leads by one
step, 4.5 mrad at 1 rad/s). After a segment the arm settles (bounded) and the errors are recorded.
Grasping and releasing are in :mod:`.gripper`.

Every step (see :mod:`.contacts`) unplanned contacts are recorded, and during WIPE segments the
sponge's footprint updates the :class:`~.coverage.CoverageGrid`. PyBullet in DIRECT mode is
deterministic: the same world and segments give bit-identical results.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from types import TracebackType

import numpy as np
import pybullet

from tamp_cli.errors import InputError
from tamp_cli.execution import gripper
from tamp_cli.execution.audit import StateLog
from tamp_cli.execution.contacts import ContactMonitor
from tamp_cli.execution.coverage import CoverageGrid
from tamp_cli.execution.profile import (
    PANDA_MAX_ACCELERATION_RAD_S2,
    PANDA_MAX_VELOCITY_RAD_S,
    FloatArray,
    time_parameterize,
)
from tamp_cli.execution.results import ExecutionResult, SegmentOutcome, SegmentStatus
from tamp_cli.execution.settings import ExecutionSettings
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.scenario.model import BoxShape, Scenario
from tamp_cli.world.world import World

log = logging.getLogger(__name__)

#: Called after every physics step with the step count and the simulated time [s].
FrameCallback = Callable[[int, float], None]

_ARM_EFFORT_N_M = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)  # URDF effort limits [N m]


class PhysicsExecutor:
    """Runs segments on an execution world under physics. Use as a context manager (or :meth:`close`).

    Args:
        world: the execution world (never the planning world): its arm must be at the first
            segment's start configuration.
        scenario: the scenario the world was built from (masses, sponge size, wipe area).
        settings: execution settings; defaults when None.
    """

    def __init__(self, world: World, scenario: Scenario, settings: ExecutionSettings | None = None) -> None:
        self.world = world
        self.scenario = scenario
        self.settings = settings or ExecutionSettings()
        s = self.settings
        self.monitor = ContactMonitor(world, touch_distance_m=s.touch_distance_m)
        self.coverage = CoverageGrid.for_scenario(
            scenario, cell_m=s.coverage_cell_m, tolerance_m=s.coverage_tolerance_m
        )
        self.sim_time_s = 0.0
        self.steps = 0
        self.wall_time_s = 0.0
        self.outcomes: list[SegmentOutcome] = []
        #: The segment being executed (or the last one, while waiting for objects to rest); -1 before any.
        self.segment_index = -1
        #: The simulated states for the audit, when :meth:`log_states` was called.
        self.states: StateLog | None = None
        self.held: str | None = world.attached.name if world.attached is not None else None
        self.constraint_id: int | None = None
        self.finger_target_m = float(world.finger_opening_m)
        self.finger_force_n = s.finger_force_n
        self._arm_target: FloatArray = self.arm_positions()
        self._arm_velocity: FloatArray = np.zeros(7)
        self._stack: ExitStack | None = None
        self._prepared = False
        self._wipe_size: tuple[float, float, float] | None = None
        self._on_frame: FrameCallback | None = None
        self._vmax = np.array(PANDA_MAX_VELOCITY_RAD_S)
        self._amax = np.array(PANDA_MAX_ACCELERATION_RAD_S2) * s.accel_scale
        self._sizes = {scenario.tools.sponge.name: scenario.tools.sponge.size_m} | {
            o.name: o.shape.size_m for o in scenario.objects if isinstance(o.shape, BoxShape)
        }

    # --------------------------------------------------------------------------------- lifecycle
    def __enter__(self) -> PhysicsExecutor:
        self.start()
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def start(self) -> None:
        """Enter the world's physics mode (done automatically by the first segment)."""
        if self._stack is not None:
            return
        self._stack = ExitStack()
        self._stack.enter_context(self.world.physics_mode())
        if not self._prepared:
            self._prepare()
            self._prepared = True

    def log_states(self) -> StateLog:
        """From now on record the simulated state every ``audit_every_steps`` physics steps (for the audit)."""
        if self.states is None:
            self.states = StateLog(self.world, self.settings.audit_every_steps)
        return self.states

    def close(self) -> None:
        """Leave physics mode. The world keeps its simulated state (and any grasp constraint)."""
        if self._stack is not None:
            self._stack.close()
            self._stack = None

    def _prepare(self) -> None:
        """Gravity, time step, deterministic pairs, scenario masses, friction and damping."""
        w, c, s = self.world, self.world.client, self.settings
        pybullet.setGravity(0.0, 0.0, s.gravity_mps2, physicsClientId=c)
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=s.time_step_s, deterministicOverlappingPairs=1, physicsClientId=c
        )
        masses = {o.name: o.mass_kg for o in self.scenario.objects}
        masses[self.scenario.tools.sponge.name] = self.scenario.tools.sponge.mass_kg
        for name in sorted(w.movable):
            kwargs: dict[str, float] = {"mass": masses[name]} if name in masses else {}
            pybullet.changeDynamics(
                w.body_id(name),
                -1,
                lateralFriction=s.object_friction,
                spinningFriction=s.object_spinning_friction,
                rollingFriction=s.object_rolling_friction,
                linearDamping=s.object_damping,
                angularDamping=s.object_damping,
                physicsClientId=c,
                **kwargs,
            )
        for link in w.finger_joint_indices:
            pybullet.changeDynamics(w.robot, link, lateralFriction=s.object_friction, physicsClientId=c)
        self._arm_target = self.arm_positions()
        if self.held is not None:
            gripper.attach(self, self.held)

    # ----------------------------------------------------------------------------------- state
    def _joint_states(self, joints: Sequence[int]) -> tuple[FloatArray, FloatArray]:
        states = pybullet.getJointStates(self.world.robot, joints, physicsClientId=self.world.client)
        return np.array([st[0] for st in states]), np.array([st[1] for st in states])

    def arm_positions(self) -> FloatArray:
        """The simulated arm joint positions [rad], shape (7,)."""
        return self._joint_states(self.world.arm_joint_indices)[0]

    def arm_velocities(self) -> FloatArray:
        """The simulated arm joint velocities [rad/s], shape (7,)."""
        return self._joint_states(self.world.arm_joint_indices)[1]

    def finger_positions(self) -> FloatArray:
        """The two finger joint positions [m]."""
        return self._joint_states(self.world.finger_joint_indices)[0]

    # ------------------------------------------------------------------------------- execution
    def execute(
        self, segments: Sequence[Segment], *, on_frame: FrameCallback | None = None, stop_on_failure: bool = True
    ) -> ExecutionResult:
        """Execute ``segments`` in order; stop after the first non-OK one when ``stop_on_failure``.

        Leaves physics mode at the end unless it was already entered (``with executor:`` or :meth:`start`).
        """
        outcomes = []
        start_events = len(self.monitor.events)
        start_steps, start_sim, t0 = self.steps, self.sim_time_s, time.perf_counter()
        entered_here = self._stack is None
        try:
            for seg in segments:
                outcome = self.execute_segment(seg, on_frame=on_frame)
                outcomes.append(outcome)
                if stop_on_failure and not outcome.ok:
                    log.warning("execution stopped at segment %d (%s): %s", outcome.index, seg.label, outcome.message)
                    break
        finally:
            if entered_here:
                self.close()
        return ExecutionResult(
            outcomes=outcomes,
            contacts=self.monitor.events[start_events:],
            coverage=self.coverage,
            sim_time_s=self.sim_time_s - start_sim,
            steps=self.steps - start_steps,
            wall_time_s=time.perf_counter() - t0,
        )

    def execute_segment(self, seg: Segment, *, on_frame: FrameCallback | None = None) -> SegmentOutcome:
        """Execute one segment and return its outcome.

        Enters physics mode if needed and stays in it until :meth:`close` (so that the pipeline can
        monitor between segments without the filter switch disturbing resting contacts).
        """
        if self.world.closed:
            raise InputError("the execution world is closed")
        self.start()
        t0 = time.perf_counter()
        index = len(self.outcomes)
        outcome = SegmentOutcome(index=index, segment=seg, start_time_s=self.sim_time_s)
        steps0 = self.steps
        self._on_frame = on_frame
        self.segment_index = index
        self.monitor.begin_segment(index, seg)
        self._wipe_size = None
        if seg.kind is SegmentKind.WIPE:
            self._wipe_size = self._sizes.get(seg.obj or self.held or "")
            if self._wipe_size is None:
                log.warning("WIPE segment %d: no box size for %r, coverage is not tracked", index, seg.obj or self.held)
        try:
            self._follow(seg, outcome)
            if seg.kind is SegmentKind.CLOSE:
                gripper.close(self, seg, outcome)
            elif seg.kind is SegmentKind.OPEN:
                gripper.open_and_release(self, seg, outcome)
        finally:
            self._on_frame = None
            self._wipe_size = None
        outcome.steps = self.steps - steps0
        outcome.end_time_s = self.sim_time_s
        outcome.held_after = self.held
        outcome.contacts = self.monitor.events_of_segment(index)
        outcome.coverage_after = self.coverage.fraction()
        self.outcomes.append(outcome)
        self.wall_time_s += time.perf_counter() - t0
        log.debug(
            "segment %d %s/%s: %s, %.2f s sim, tracking %.2g rad, %d contacts",
            index, seg.action, seg.label, outcome.status.value, outcome.end_time_s - outcome.start_time_s,
            outcome.max_tracking_error_rad, len(outcome.contacts),
        )  # fmt: skip
        return outcome

    # ------------------------------------------------------------------------------- motion
    def _follow(self, seg: Segment, outcome: SegmentOutcome) -> None:
        """Track the segment's path (gripper segments: move to their configuration), then settle."""
        s = self.settings
        q_now = self.arm_positions()
        path = np.asarray(seg.path, dtype=float)
        outcome.start_gap_rad = float(np.max(np.abs(path[0] - q_now)))
        if outcome.start_gap_rad > s.start_tolerance_rad:
            log.warning(
                "segment %d (%s) starts %.3g rad from the arm; moving there smoothly first",
                outcome.index, seg.label, outcome.start_gap_rad,
            )  # fmt: skip
            path = np.vstack([q_now, path])
        if seg.kind in (SegmentKind.CLOSE, SegmentKind.OPEN):
            path = path[[0, -1]] if outcome.start_gap_rad > s.start_tolerance_rad else path[-1:]
        elif self.held is None:
            self.finger_target_m = min(seg.finger_opening_m, gripper.FINGER_URDF_MAX_M)
            self.finger_force_n = s.finger_force_n
        timed = time_parameterize(
            path, self._vmax * s.speed_scale(seg.kind), self._amax, corner_blend_s=s.corner_blend_s
        )
        outcome.planned_duration_s = timed.duration_s
        n = math.ceil(timed.duration_s / s.time_step_s - 1e-9)
        q_ref, _ = timed.sample(np.arange(n + 1, dtype=np.float64) * s.time_step_s)
        # Bullet's motor sets the velocity over the next step to qd* + kp (q* - q) / dt (velocityGain 1),
        # so the reference *now* and the exact step displacement / dt track the path with no lag.
        qd_step = np.diff(q_ref, axis=0) / s.time_step_s
        worst = 0.0
        for k in range(n):
            self.command_arm(q_ref[k], qd_step[k])
            self.step()
            worst = max(worst, float(np.max(np.abs(self.arm_positions() - q_ref[k + 1]))))
        outcome.max_tracking_error_rad = worst
        self.command_arm(path[-1], np.zeros(7))
        settled, err = self.settle(path[-1])
        outcome.final_error_rad = err
        if not settled:
            outcome.status = SegmentStatus.NOT_SETTLED
            outcome.message = f"the arm did not settle within {s.settle_max_steps} steps (error {err:.3g} rad)"

    def settle(self, q_goal: FloatArray) -> tuple[bool, float]:
        """Hold ``q_goal`` until the arm is there and still (bounded); returns (settled, max-joint error [rad])."""
        s = self.settings
        for _ in range(s.settle_max_steps + 1):
            err = float(np.max(np.abs(self.arm_positions() - q_goal)))
            if err < s.settle_tolerance_rad and float(np.max(np.abs(self.arm_velocities()))) < s.settle_speed_rad_s:
                return True, err
            self.step()
        return False, float(np.max(np.abs(self.arm_positions() - q_goal)))

    def command_arm(self, q: FloatArray, qd: FloatArray) -> None:
        """Set the arm motors' reference position [rad] and velocity [rad/s] (held until changed)."""
        self._arm_target, self._arm_velocity = q, qd

    def slip(self) -> str | None:
        """Injected fault: the held object slips out (constraint gone, fingers open); returns its name."""
        name = gripper.detach(self)
        self.finger_target_m = 0.04
        self.finger_force_n = self.settings.finger_force_n
        return name

    def moving_objects(self) -> list[str]:
        """Movable bodies (not the held one) faster than the rest speeds, sorted."""
        s, c = self.settings, self.world.client
        moving = []
        for name in sorted(self.world.movable - {self.held or ""}):
            lin, ang = pybullet.getBaseVelocity(self.world.body_id(name), physicsClientId=c)
            if (
                float(np.linalg.norm(lin)) >= s.rest_speed_m_s
                or float(np.linalg.norm(ang)) >= s.rest_angular_speed_rad_s
            ):
                moving.append(name)
        return moving

    def wait_until_at_rest(self, max_steps: int, *, on_frame: FrameCallback | None = None) -> bool:
        """Hold the arm and step physics until no object moves (at most ``max_steps``); True when at rest."""
        self.start()
        self._on_frame = on_frame
        try:
            still = 0
            for _ in range(max_steps):
                if self.moving_objects():
                    still = 0
                else:
                    still += 1
                    if still >= self.settings.rest_steps:
                        return True
                self.step()
            return not self.moving_objects()
        finally:
            self._on_frame = None

    def step(self, n: int = 1) -> None:
        """Advance physics ``n`` steps, applying the current motor commands, monitors and frame callback."""
        w, c, s = self.world, self.world.client, self.settings
        for _ in range(n):
            pybullet.setJointMotorControlArray(
                w.robot,
                w.arm_joint_indices,
                pybullet.POSITION_CONTROL,
                targetPositions=self._arm_target.tolist(),
                targetVelocities=self._arm_velocity.tolist(),
                forces=_ARM_EFFORT_N_M,
                positionGains=[s.position_gain] * 7,
                velocityGains=[s.velocity_gain] * 7,
                physicsClientId=c,
            )
            for j in w.finger_joint_indices:
                pybullet.setJointMotorControl2(
                    w.robot,
                    j,
                    pybullet.POSITION_CONTROL,
                    targetPosition=self.finger_target_m,
                    force=self.finger_force_n,
                    maxVelocity=s.finger_speed_m_s,
                    physicsClientId=c,
                )
            pybullet.stepSimulation(physicsClientId=c)
            self.steps += 1
            self.sim_time_s = self.steps * s.time_step_s
            if self.steps % s.contact_every_steps == 0:
                self.monitor.check(self.sim_time_s)
            if self.states is not None:
                self.states.record(self.steps, self.sim_time_s, self.segment_index, self.held)
            if self._wipe_size is not None and self.held is not None:
                pos, quat = pybullet.getBasePositionAndOrientation(w.body_id(self.held), physicsClientId=c)
                self.coverage.update_box(pos, quat, self._wipe_size)
            if self._on_frame is not None:
                self._on_frame(self.steps, self.sim_time_s)
