"""Symbolic actions turned into motion segments, one primitive class per action, sharing one motion context.

* ``pick(o)`` (:class:`~.pick.PickPrimitive`): back off if needed, free move above a grasp, straight
  approach down, close, straight lift;
* ``place(o, b)`` (:class:`~.place.PlacePrimitive`): free transfer above the bin, open (the object drops
  in), straight retreat up;
* ``wipe(t, s)`` (:class:`~.wipe.WipePrimitive`): take the sponge, lower it onto the area, boustrophedon
  strokes in contact, lift, put it back;
* the final return home.

Each primitive edits the planning world inside a transaction (:meth:`World.preserved`): a primitive that
fails leaves it as it was. Faults and the release history are arguments of the call. When a pick is
followed by a place of the same object, the pick's grasp search looks ahead: a grasp is only taken if a
release above the destination bin has an IK solution with it (grasp x release).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tamp_cli.geometry import Vec3
from tamp_cli.motion.context import MotionContext, Stage, motion_failure_from
from tamp_cli.motion.grasps import Grasp
from tamp_cli.motion.pick import GraspCheck, PickPrimitive
from tamp_cli.motion.place import PlacePrimitive
from tamp_cli.motion.result import ActionMotion
from tamp_cli.motion.scene import SceneInfo
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.motion.wipe import WipePrimitive
from tamp_cli.scenario.model import Scenario


@dataclass(frozen=True)
class PlaceFaults:
    """What a place is told about faults and history: an injected release offset [m] (None: none) and how
    many releases of the object missed the bin so far."""

    offset_m: Vec3 | None = None
    missed: int = 0


class ActionPlanner:
    """The primitives of one run, over one motion context (see the module docstring)."""

    def __init__(self, ctx: MotionContext, scenario: Scenario) -> None:
        self.ctx = ctx
        self.world = ctx.world
        self.scene = SceneInfo.from_scenario(scenario)
        self.picker = PickPrimitive(ctx, self.scene)
        self.placer = PlacePrimitive(ctx, self.scene)
        self.wiper = WipePrimitive(ctx, self.scene, self.picker)

    def pick(self, index: int, action: str, obj: str, *, destination: str | None = None) -> ActionMotion:
        """Grasp ``obj`` and lift it; with a ``destination`` bin, only with a grasp that can release there."""
        then: GraspCheck | None = None
        if destination is not None:
            placer = self.placer

            def then(grasp: Grasp, q_lift: np.ndarray) -> str | None:
                return placer.reachable(obj, destination)

        return self.picker.plan(index, action, obj, then=then, then_stage=Stage.RELEASE).motion

    def place(
        self, index: int, action: str, obj: str, bin_name: str, faults: PlaceFaults | None = None
    ) -> ActionMotion:
        """Carry the held ``obj`` above ``bin_name`` and let it drop in."""
        f = faults or PlaceFaults()
        return self.placer.plan(index, action, obj, bin_name, offset_m=f.offset_m, missed=f.missed)

    def wipe(self, index: int, action: str, table: str, sponge: str) -> ActionMotion:
        """Take the sponge, wipe the wipe area, put the sponge back."""
        return self.wiper.plan(index, action, table, sponge)

    def home(self, index: int) -> ActionMotion:
        """Return to the scenario's home configuration (backing off first if the arm touches something)."""
        from tamp_cli.motion.recovery import recover

        w = self.world
        with w.preserved() as tx:
            prefix, failure = recover(self.ctx, index, "home")
            if failure is not None:
                return ActionMotion(failure=failure)
            q0 = w.joints()
            goal = self.scene.home_q
            if np.allclose(q0, goal):
                tx.keep()
                return ActionMotion(prefix)
            move = self.ctx.free(index, "return home", q0, goal)
            if not move.ok or move.path is None:
                failure = motion_failure_from(move, "returning home")
                failure.stage = Stage.HOME
                return ActionMotion(failure=failure)
            w.set_joints(goal)
            tx.keep()
            return ActionMotion([*prefix, Segment(index, "home", "return home", SegmentKind.FREE, move.path)])


__all__ = ["ActionMotion", "ActionPlanner", "Grasp", "PlaceFaults"]
