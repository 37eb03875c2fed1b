"""Distance tables for robot link pairs moved by at most two arm joints, filled as states need them;
likewise for a robot link and the held object when at most two arm joints lie between the link and the hand.

``panda_link5`` sits about 2 cm from ``panda_link7`` and 5 cm from ``panda_hand`` at most
configurations, too close for bounding volumes to separate them, yet their relative pose depends on
joints 6 and 7 only. For such a pair, the distance is measured with ``getClosestPoints`` (search
distance :data:`SEARCH_M`) at the vertices of a grid of step :data:`GRID_STEP_RAD` over those
joints, the first time a state near that vertex needs it, and kept for the process (keyed by the
robot's geometry and kinematics, so every world with the same robot shares the table). A table against
the held object (``panda_link6`` and a held tray: 15 cm apart at every configuration, while their bounding
capsules overlap) is keyed by the held object's collision shapes and its fixed pose in the hand as well: it is
rigid in the hand, so its pose relative to the link depends on the same joints.

Why ``d(v) - sum_k R_k |q_k - v_k|`` is a lower bound of the distance at ``q``
---------------------------------------------------------------------------------
Hold the proximal link A still and go from the vertex ``v`` to ``q`` one joint at a time. Turning
joint ``k`` by ``δ`` moves every point ``x`` of the distal link B along a circle about the joint's
axis, by at most ``|δ| dist(x, axis_k) <= |δ| R_k`` (chord <= arc), where ``R_k`` bounds the
distance of B's geometry from the axis at every configuration: the axis passes through the origin of
the joint's child frame, and a point of B is within the constant lengths of the frame offsets from
that origin to B's frame, plus B's reach from its own origin (from its bounding capsule, see
:mod:`.bounds`; for the held object, B's frame is the hand's and its capsule is in the hand frame),
of it. The distance between a fixed set and a set whose points each move at most ``m`` changes by at
most ``m``. Distances measured farther than ``SEARCH_M`` are recorded as
``SEARCH_M``, which only lowers the bound.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb, robot
from tamp_cli.world.bounds import model_key
from tamp_cli.world.weak import HoldsWorld
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

#: Grid step [rad] of the tables.
GRID_STEP_RAD = 0.02
#: Search distance of the table measurements [m]; farther pairs are recorded at this distance.
SEARCH_M = 0.1


class DistanceGrid:
    """Distances [m] at the vertices ``lower + i * step`` of a grid over some joints; NaN: not measured."""

    def __init__(self, lower: FloatArray, upper: FloatArray, step: float) -> None:
        self.lower = lower
        self.step = step
        self.top = np.array([math.ceil((u - lo) / step - 1e-9) for lo, u in zip(lower, upper, strict=True)])
        self.values = np.full(tuple(int(t) + 1 for t in self.top), np.nan)


_GRIDS: dict[tuple[object, ...], DistanceGrid] = {}


def held_key(world: World) -> tuple[object, ...]:
    """What a table against the held object depends on besides the robot: its name, collision shapes and
    fixed pose in the hand (the world must hold a single-body object)."""
    att = world.attached
    assert att is not None
    shapes = tuple(
        tuple(s[1:]) for s in pybullet.getCollisionShapeData(att.body, pb.BASE_LINK, physicsClientId=world.client)
    )
    return (att.name, shapes, att.position_in_hand_m, att.quat_in_hand_xyzw)


class PairTable(HoldsWorld):
    """The table bound of one robot link pair, or of a robot link and the held object (see the module
    docstring).

    Args:
        world: the world whose robot is measured (its arm is moved while vertices are measured).
        link_a / link_b: PyBullet link indices of the pair; ``link_b`` None: the held object (a single body
            without joints).
        columns: the arm joints (0-based) that move one link relative to the other.
        radii: ``R_k`` for each of ``columns`` [m].
    """

    def __init__(
        self, world: World, link_a: int, link_b: int | None, columns: Sequence[int], radii: Sequence[float]
    ) -> None:
        self._hold(world)
        self.link_a, self.link_b = link_a, link_b
        self.columns = np.array(columns, dtype=int)
        self.radii = np.array(radii, dtype=float)
        lower, upper = world.lower[self.columns], world.upper[self.columns]
        other = held_key(world) if link_b is None else link_b
        key = (model_key(world), link_a, other, tuple(columns), tuple(lower), tuple(upper), GRID_STEP_RAD)
        grid = _GRIDS.get(key)
        if grid is None:
            grid = _GRIDS[key] = DistanceGrid(lower, upper, GRID_STEP_RAD)
        self.grid = grid

    def bound(self, qs: FloatArray) -> FloatArray:
        """Lower bounds [m] of the pair's distance at states ``qs`` (m, 7) [rad], measuring missing vertices."""
        g = self.grid
        q = qs[:, self.columns]
        index = np.clip(np.rint((q - g.lower) / g.step), 0, g.top).astype(int)
        vertex = g.lower + index * g.step
        flat = np.ravel_multi_index(tuple(index.T), g.values.shape)
        d = g.values.flat[flat]
        missing = np.isnan(d)
        if missing.any():
            _, first = np.unique(flat[missing], return_index=True)
            for row in np.flatnonzero(missing)[first]:
                g.values.flat[flat[row]] = self._measure(vertex[row])
            d = g.values.flat[flat]
        result: FloatArray = d - np.abs(q - vertex) @ self.radii
        return result

    def _measure(self, values: FloatArray) -> float:
        w = self.world
        q = np.array(robot.HOME_Q, dtype=float)
        q[self.columns] = values
        w.set_joints(q)  # carries the held object along
        if self.link_b is None:
            assert w.attached is not None
            points = pybullet.getClosestPoints(
                w.robot, w.attached.body, SEARCH_M, linkIndexA=self.link_a, physicsClientId=w.client
            )
        else:
            points = pybullet.getClosestPoints(
                w.robot, w.robot, SEARCH_M, linkIndexA=self.link_a, linkIndexB=self.link_b, physicsClientId=w.client
            )
        distances = [float(p[pb.CONTACT_DISTANCE]) for p in points]
        return min([SEARCH_M, *distances])
