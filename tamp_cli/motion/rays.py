"""Ray probes that see through chosen bodies (the robot itself, the object it holds).

PyBullet's ``rayTestBatch`` reports the first body a ray hits. A probe of the table must not stop at the
arm hovering above it, so :func:`cast` re-casts every ray that hit an ignored body from just beyond the
hit, until it hits something else or reaches its end.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import NamedTuple

import pybullet

from tamp_cli.geometry import Vec3

#: A re-cast ray starts this far beyond the ignored hit [m].
_STEP_M = 1e-4
#: Ignored bodies one ray may pass through (the arm's links and a held object).
_MAX_PASSES = 12


class RayHit(NamedTuple):
    """Where one ray first hit a body that is not ignored: ``body`` (-1: nothing), ``fraction`` of the
    way from start to end, and the hit ``point`` [m] (the end when nothing was hit)."""

    body: int
    fraction: float
    point: Vec3


def cast(client: int, starts: Sequence[Vec3], ends: Sequence[Vec3], ignore: Collection[int] = ()) -> list[RayHit]:
    """The first hit of each ray from ``starts[i]`` to ``ends[i]`` that is not a body in ``ignore``."""
    out = [RayHit(-1, 1.0, e) for e in ends]
    todo = list(range(len(starts)))
    begin = {i: 0.0 for i in todo}  # fraction of the full ray where the current cast starts
    for _ in range(_MAX_PASSES + 1):
        if not todo:
            break
        froms, tos = [], []
        for i in todo:
            froms.append(_lerp(starts[i], ends[i], begin[i]))
            tos.append(ends[i])
        hits = pybullet.rayTestBatch(froms, tos, physicsClientId=client)
        again = []
        for i, hit in zip(todo, hits, strict=True):
            body, frac = int(hit[0]), float(hit[2])
            if body == -1:
                continue
            full = begin[i] + (1.0 - begin[i]) * frac
            if body in ignore:
                length = _length(starts[i], ends[i])
                begin[i] = min(1.0, full + (_STEP_M / length if length > 0 else 1.0))
                if begin[i] < 1.0:
                    again.append(i)
                continue
            p = hit[3]
            out[i] = RayHit(body, full, (float(p[0]), float(p[1]), float(p[2])))
        todo = again
    return out


def _lerp(a: Vec3, b: Vec3, t: float) -> Vec3:
    return (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]))


def _length(a: Vec3, b: Vec3) -> float:
    return float(sum((b[k] - a[k]) ** 2 for k in range(3)) ** 0.5)
