"""Spatial relations between the bodies of a scenario, as declared in the file."""

from __future__ import annotations

from tamp_cli.scenario.checks import SUPPORT_TOLERANCE_M, bottom_box, xy_overlapping_pairs
from tamp_cli.scenario.model import Scenario, shape_size


def stacked_pairs(scenario: Scenario) -> frozenset[tuple[str, str]]:
    """(below, above) pairs of objects where ``above`` rests on ``below`` (declared ``rests_on:`` or touching)."""
    names = [o.name for o in scenario.objects]
    boxes = [bottom_box(o.pose, shape_size(o.shape)) for o in scenario.objects]
    pairs = {(o.rests_on, o.name) for o in scenario.objects if o.rests_on is not None}
    for i, j in xy_overlapping_pairs(boxes):
        for above, below in ((i, j), (j, i)):
            if abs(boxes[above].lo[2] - boxes[below].hi[2]) <= SUPPORT_TOLERANCE_M:
                pairs.add((names[below], names[above]))
    return frozenset(pairs)
