"""Path post-processing: the collision-checked θ-cut of PSBi-RRT (docs/planners.md, "θ-cut").

Walk the path with an anchor ``a`` (the last kept waypoint). At waypoint ``p_i`` compute the turning angle
between ``p_i - a`` and ``p_{i+1} - p_i``. If it is at most ``θ_th`` **and** the shortcut ``a -> p_{i+1}``
passes ``check_motion``, drop ``p_i``; otherwise keep it and make it the anchor. Repeat until a pass drops
nothing. Unlike the source project's version, every shortcut is collision-checked, angles use the kept
neighbours, and zero-length segments are removed instead of producing NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["theta_cut", "turning_angle"]

FloatArray = NDArray[np.float64]
_EPS = 1e-12


def turning_angle(u: FloatArray, v: FloatArray) -> float:
    """Angle between directions ``u`` and ``v`` [rad], in [0, π]; 0 if either is (near) zero."""
    nu = math.sqrt(float(u @ u))
    nv = math.sqrt(float(v @ v))
    if nu <= _EPS or nv <= _EPS:
        return 0.0
    return math.acos(max(-1.0, min(1.0, float(u @ v) / (nu * nv))))


def theta_cut(
    path: FloatArray,
    theta_threshold: float,
    check_motion: Callable[[FloatArray, FloatArray], bool],
    max_passes: int = 100,
) -> FloatArray:
    """Drop nearly-straight waypoints of ``path`` ((m, dof)) where the shortcut is collision-free.

    Invariant: every edge of the returned path is either an edge of the input path or a shortcut that
    passed ``check_motion``. The first and last waypoints are always kept.
    """
    pts = np.asarray(path, dtype=np.float64)
    for _ in range(max_passes):
        m = len(pts)
        if m <= 2:
            break
        keep = [0]
        for i in range(1, m - 1):
            anchor = pts[keep[-1]]
            incoming = pts[i] - anchor
            outgoing = pts[i + 1] - pts[i]
            if float(incoming @ incoming) <= _EPS or float(outgoing @ outgoing) <= _EPS:
                continue  # duplicate waypoint: the anchor->p_{i+1} edge equals a checked edge
            if turning_angle(incoming, outgoing) <= theta_threshold and check_motion(anchor, pts[i + 1]):
                continue
            keep.append(i)
        keep.append(m - 1)
        if len(keep) == m:
            break
        pts = pts[keep]
    return pts.copy()
