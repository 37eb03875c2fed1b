"""A planner from outside tamp, for the plugin tests: Bi-RRT that first tries the straight start-goal edge.

Installed in the tests either by ``tamp.planners.register`` or through a ``tamp.planners`` entry point of a
temporary distribution (tests/api/test_plugins.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from planners.base import Outcome, Query
from planners.birrt import BiRRT
from planners.settings import PlannerSettings, setting

#: Straight edges the planner tried in this process (a test reads it to see the mechanism run).
STRAIGHT_TRIES: list[int] = []


@dataclass(frozen=True)
class StraightFirstSettings(PlannerSettings):
    """Bi-RRT's settings plus the straight-edge shortcut."""

    straight_first: bool = setting(True, "mechanism: try the straight start-goal edge before growing trees")


class StraightFirst(BiRRT):
    """Bi-RRT that returns the straight start-goal edge when it is free (a test plugin)."""

    Settings: ClassVar[type[PlannerSettings]] = StraightFirstSettings

    def _search(self, query: Query, pdef: Any) -> Outcome:
        settings = self.settings
        assert isinstance(settings, StraightFirstSettings)
        if settings.straight_first and self.checker is not None:
            for start in query.starts:
                for goal in query.goals:
                    STRAIGHT_TRIES.append(1)
                    if self.checker.check_motion(start, goal):
                        return Outcome(np.stack([start, goal]), exact=True, difference=0.0)
        return super()._search(query, pdef)
