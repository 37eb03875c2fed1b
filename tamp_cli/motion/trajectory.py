"""What the motion layer hands to execution: a sequence of segments of joint waypoints and gripper events."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tamp_cli.world.acm import Allowance

FloatArray = NDArray[np.float64]


class SegmentKind(enum.Enum):
    """How a segment was made and how execution treats it.

    * ``FREE``: a joint-space path planned in OMPL (transfer, approach from afar).
    * ``CARTESIAN``: a straight line of the tool in task space, followed by IK (approach, lift, retreat).
    * ``WIPE``: a Cartesian coverage stroke with the sponge on the table; execution tracks coverage.
    * ``CLOSE``: close the fingers on ``obj`` and hold it (``path`` is the single configuration).
    * ``OPEN``: open the fingers and let ``obj`` go (``path`` is the single configuration); with no ``obj``,
      only open them (backing off after a grasp that did not hold).
    """

    FREE = "free"
    CARTESIAN = "cartesian"
    WIPE = "wipe"
    CLOSE = "close"
    OPEN = "open"


@dataclass(frozen=True)
class Segment:
    """One piece of motion.

    Attributes:
        action_index: index of the task-plan step this segment belongs to.
        action: the step, e.g. ``pick(tray1, table1, l_gripper)``.
        label: what the segment does, e.g. ``approach``, ``lift``, ``transfer``.
        kind: see :class:`SegmentKind`.
        path: (N, 7) joint waypoints [rad]; N >= 1. Consecutive waypoints are collision-free edges.
        obj: the object grasped (CLOSE), released (OPEN), or carried during this segment, if any.
        allowances: the allowed-collision-matrix entries (:mod:`tamp_cli.world.acm`) its path was planned and
            re-checked with, and that the execution monitor applies: e.g. the fingers may touch the object
            being grasped, the sponge the table while wiping. The grasp of a held object is implied.
        finger_opening_m: finger joint position [m] to hold during the segment (each finger).
    """

    action_index: int
    action: str
    label: str
    kind: SegmentKind
    path: FloatArray
    obj: str | None = None
    allowances: tuple[Allowance, ...] = ()
    finger_opening_m: float = 0.04

    def __post_init__(self) -> None:
        if self.path.ndim != 2 or self.path.shape[1] != 7 or len(self.path) < 1:
            raise ValueError(f"segment path must have shape (N >= 1, 7), got {self.path.shape}")
        if self.kind is SegmentKind.CLOSE and self.obj is None:
            raise ValueError("a close segment needs the object it grasps")

    @property
    def start(self) -> FloatArray:
        return np.asarray(self.path[0], dtype=np.float64)

    @property
    def end(self) -> FloatArray:
        return np.asarray(self.path[-1], dtype=np.float64)


def split_path(path: FloatArray, fraction: float) -> tuple[FloatArray, FloatArray]:
    """Split a joint path at ``fraction`` (0..1) of its length; both parts contain the split point."""
    steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
    target = float(fraction) * float(steps.sum())
    cumulative = np.concatenate([[0.0], np.cumsum(steps)])
    k = int(np.clip(np.searchsorted(cumulative, target, side="right") - 1, 0, len(steps) - 1))
    t = 0.0 if steps[k] == 0 else (target - cumulative[k]) / steps[k]
    point = path[k] + t * (path[k + 1] - path[k])
    return np.vstack([path[: k + 1], point]), np.vstack([point, path[k + 1 :]])
