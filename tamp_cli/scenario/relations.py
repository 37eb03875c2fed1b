"""Spatial relations between the bodies of a scenario, as declared in the file."""

from __future__ import annotations

from tamp_cli.scenario.checks import SUPPORT_TOLERANCE_M, bottom_box
from tamp_cli.scenario.model import Scenario, shape_size


def stacked_pairs(scenario: Scenario) -> frozenset[tuple[str, str]]:
    """(below, above) pairs of objects where ``above`` rests on ``below`` (declared ``rests_on:`` or touching)."""
    boxes = {o.name: bottom_box(o.pose, shape_size(o.shape)) for o in scenario.objects}
    pairs = {(o.rests_on, o.name) for o in scenario.objects if o.rests_on is not None}
    for above, a in boxes.items():
        for below, b in boxes.items():
            if above == below:
                continue
            touching = abs(a.lo[2] - b.hi[2]) <= SUPPORT_TOLERANCE_M
            overlap_xy = all(a.lo[i] < b.hi[i] and b.lo[i] < a.hi[i] for i in range(2))
            if touching and overlap_xy:
                pairs.add((below, above))
    return frozenset(pairs)
