"""What a primitive returns: the segments of one task-plan step, or why there are none."""

from __future__ import annotations

from dataclasses import dataclass, field

from tamp_cli.motion.context import MotionFailure
from tamp_cli.motion.trajectory import Segment


@dataclass
class ActionMotion:
    """Segments for one task-plan step, or the failure that stopped its planning."""

    segments: list[Segment] = field(default_factory=list)
    failure: MotionFailure | None = None

    @property
    def ok(self) -> bool:
        return self.failure is None


__all__ = ["ActionMotion"]
