"""The table suite's scene: the paper's table-cleaning scene with the arm holding an object, as in the
held-object phase of ``tamp plan`` (after ``pick``, before ``place``), the work area the object is carried
over, and how cluttered that scene is.

The grasp is the one ``tamp plan`` makes: :meth:`tamp_cli.motion.actions.ActionPlanner.pick` in a planning
world of the scenario (grasp candidates, IK, approach and lift lines). What the benchmark keeps is the
arm configuration at the grasp; a worker rebuilds the world from its spec and attaches the object at that
configuration, which reproduces the hand-object transform exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from tamp_cli.bench.spec import HeldObject
from tamp_cli.errors import InputError

if TYPE_CHECKING:
    from tamp_cli.scenario.model import Scenario

__all__ = [
    "CARRY_HEIGHT_M",
    "ENDPOINT_MODES",
    "VALID_FRACTION_SAMPLES",
    "HandRegion",
    "grasp_for",
    "valid_state_fraction",
    "work_area",
]

FloatArray = NDArray[np.float64]
#: Uniform joint states drawn to estimate a scene's valid-state fraction.
VALID_FRACTION_SAMPLES = 2000
#: Heights of the hand above the table top [m] that count as carrying over the work area.
CARRY_HEIGHT_M = (0.02, 0.40)
#: Values of ``--endpoints``: ``over-table`` (the hand over the work area, see :func:`work_area`) or
#: ``anywhere`` (any valid configuration of the joint box).
ENDPOINT_MODES = ("over-table", "anywhere")


@dataclass(frozen=True)
class HandRegion:
    """An axis-aligned box in the world [m] that the ``panda_hand`` frame's origin must lie in."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def predicate(self, world: Any) -> Callable[[FloatArray], NDArray[np.bool_]]:
        """``Q (m, 7) -> (m,) bool``: the hand is inside the box at each configuration. Uses the vectorised
        forward kinematics calibrated against PyBullet (:class:`tamp_cli.world.kinematics.Kinematics`), or
        PyBullet itself state by state if the calibration fails."""
        from tamp_cli.world.kinematics import Kinematics

        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        frame = world.hand_link + 1  # Kinematics numbers frames from the base (0)
        kin = Kinematics(world, [frame])
        q_home = world.joints()
        fast = kin.calibrate(q_home)
        world.set_joints(q_home)

        def inside(qs: FloatArray) -> NDArray[np.bool_]:
            qs = np.atleast_2d(qs)
            if fast:
                hands = kin.frames(qs)[1][:, frame]
            else:
                hands = np.empty((len(qs), 3))
                for k, q in enumerate(qs):
                    world.set_joints(q)
                    hands[k] = world.link_pose(world.hand_link)[0]
            return np.asarray(np.all((hands >= lo) & (hands <= hi), axis=1))

        return inside


def work_area(scenario: Scenario) -> HandRegion:
    """Where the hand carries an object between the bins and the objects: over the table area spanned by
    the bins and the objects' resting places (their footprints), :data:`CARRY_HEIGHT_M` above the top."""
    from tamp_cli.scenario.model import shape_size

    footprints = [(b.pose.position_m, b.size_m) for b in scenario.bins]
    footprints += [(o.pose.position_m, shape_size(o.shape)) for o in scenario.objects]
    if not footprints:
        raise InputError(f"scenario {scenario.name!r} has no bins or objects: no work area (use --endpoints anywhere)")
    lo = np.min([np.asarray(p[:2]) - np.asarray(size[:2]) / 2 for p, size in footprints], axis=0)
    hi = np.max([np.asarray(p[:2]) + np.asarray(size[:2]) / 2 for p, size in footprints], axis=0)
    top = float(scenario.table.pose.position_m[2])
    return HandRegion(
        (float(lo[0]), float(lo[1]), top + CARRY_HEIGHT_M[0]), (float(hi[0]), float(hi[1]), top + CARRY_HEIGHT_M[1])
    )


def grasp_for(scenario: Scenario, name: str, seed: int = 0) -> HeldObject:
    """The grasp ``tamp plan`` would make of object ``name`` from the scenario's home configuration.

    Raises:
        InputError: ``name`` is not an object of the scenario, or no grasp of it can be planned.
    """
    from tamp_cli.motion.actions import ActionPlanner
    from tamp_cli.motion.context import MotionContext, MotionSettings
    from tamp_cli.motion.trajectory import SegmentKind
    from tamp_cli.world.collision import CollisionChecker
    from tamp_cli.world.world import World

    objects = [o.name for o in scenario.objects]
    if name not in objects:
        valid = ", ".join(["none", *objects])
        raise InputError(f"--held {name!r}: not an object of scenario {scenario.name!r}; valid: {valid}")
    with World.from_scenario(scenario) as world:
        ctx = MotionContext(world, CollisionChecker(world), MotionSettings(seed=seed))
        motion = ActionPlanner(ctx, scenario).pick(0, f"pick({name})", name)
        if not motion.ok:
            why = motion.failure.message if motion.failure is not None else "no motion"
            raise InputError(f"--held {name!r}: the arm cannot pick it in this scene: {why}")
        (grasp,) = (s for s in motion.segments if s.kind is SegmentKind.CLOSE)
        return HeldObject(name, tuple(float(v) for v in grasp.path[0]))


def valid_state_fraction(
    checker: Any,
    samples: int = VALID_FRACTION_SAMPLES,
    seed: int = 0,
    where: Callable[[FloatArray], NDArray[np.bool_]] | None = None,
) -> float:
    """Share of uniformly random joint states (within the checker's bounds) that are collision-free; with
    ``where`` (vectorised, as :meth:`HandRegion.predicate`), among the states it accepts (``samples`` of
    them, from at most 1000 x ``samples`` draws)."""
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(checker.lower), np.asarray(checker.upper)
    kept: list[FloatArray] = []
    for _ in range(1000):
        states = lower + rng.random((samples, len(lower))) * (upper - lower)
        kept += list(states if where is None else states[where(states)])
        if len(kept) >= samples:
            break
    kept = kept[:samples]
    return float(np.mean(checker.valid_many(np.asarray(kept)))) if kept else 0.0
