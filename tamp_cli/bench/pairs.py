"""Seeded start-goal pairs at an exact joint-space distance, both collision-free.

A pair is drawn as: a uniformly random valid start ``s`` in the joint box, then up to
:data:`DIRECTIONS_PER_START` random unit directions ``u`` (isotropic Gaussian, normalised) until
``g = s + d u`` lies inside the (inclusive) joint bounds and is valid; otherwise a new start. So
``||g - s|| = d`` up to floating-point rounding (< 1e-12 rad).

Each distance has its own random stream, seeded from ``(seed, distance)``: the pairs of one distance do
not depend on which other distances are swept, and the first ``n`` pairs of ``--trials N`` are the pairs
of ``--trials n``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from tamp_cli.errors import InputError

__all__ = ["DIRECTIONS_PER_START", "MAX_ATTEMPTS_PER_PAIR", "NoPairError", "distance_rng", "sample_pairs"]

FloatArray = NDArray[np.float64]
#: Directions tried from one valid start before a new start is drawn.
DIRECTIONS_PER_START = 20
#: Start states drawn (valid or not) per requested pair before giving up on a distance.
MAX_ATTEMPTS_PER_PAIR = 2000


class NoPairError(InputError):
    """No valid start-goal pair reaches the requested distance within the attempt budget."""


def distance_rng(seed: int, distance: float) -> np.random.Generator:
    """The random stream of one distance: a function of the seed and the distance rounded to 1 µrad."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), round(distance * 1e6)]))


def sample_pairs(
    is_valid: Callable[[FloatArray], bool],
    lower: FloatArray,
    upper: FloatArray,
    distance: float,
    n: int,
    seed: int,
    max_attempts_per_pair: int = MAX_ATTEMPTS_PER_PAIR,
) -> list[tuple[FloatArray, FloatArray]]:
    """``n`` pairs ``(start, goal)`` of (dof,) configurations [rad] with ``||goal - start|| = distance``.

    Args:
        is_valid: collision check of one configuration (bounds are enforced here).
        lower / upper: inclusive joint bounds [rad].
        distance: the L2 joint-space distance [rad], > 0.
        n: number of pairs.
        seed: the benchmark seed.
        max_attempts_per_pair: start states drawn per pair before giving up.

    Raises:
        NoPairError: the distance exceeds the joint box's diagonal, or no valid pair was found after
            ``max_attempts_per_pair`` starts (the message says how many states were tried).
    """
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    diagonal = float(np.linalg.norm(upper - lower))
    if not distance > 0:
        raise InputError(f"distance {distance:g} rad: distances must be > 0")
    if distance >= diagonal:
        raise NoPairError(
            f"distance {distance:g} rad: no start-goal pair reaches it (the joint box's diagonal is {diagonal:.3f} rad)"
        )
    rng = distance_rng(seed, distance)
    dof = lower.shape[0]
    pairs: list[tuple[FloatArray, FloatArray]] = []
    for _ in range(n):
        pair = _one_pair(is_valid, lower, upper, distance, dof, rng, max_attempts_per_pair)
        if pair is None:
            raise NoPairError(
                f"distance {distance:g} rad: no valid start-goal pair found after {max_attempts_per_pair} start "
                f"states x {DIRECTIONS_PER_START} directions (pair {len(pairs) + 1} of {n}); use a shorter "
                "distance"
            )
        pairs.append(pair)
    return pairs


def _one_pair(
    is_valid: Callable[[FloatArray], bool],
    lower: FloatArray,
    upper: FloatArray,
    distance: float,
    dof: int,
    rng: np.random.Generator,
    attempts: int,
) -> tuple[FloatArray, FloatArray] | None:
    for _ in range(attempts):
        start = rng.uniform(lower, upper)
        if not is_valid(start):
            continue
        for _ in range(DIRECTIONS_PER_START):
            u = rng.standard_normal(dof)
            norm = float(np.linalg.norm(u))
            if norm < 1e-12:
                continue
            goal = start + (distance / norm) * u
            if np.all(goal >= lower) and np.all(goal <= upper) and is_valid(goal):
                return start, goal
    return None
