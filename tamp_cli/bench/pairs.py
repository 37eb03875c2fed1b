"""Seeded start-goal pairs at an exact joint-space distance, both collision-free.

A pair is drawn as: a uniformly random valid start ``s`` in the joint box, then up to
:data:`DIRECTIONS_PER_START` random unit directions ``u`` (isotropic Gaussian, normalised) until
``g = s + d u`` lies inside the (inclusive) joint bounds and is valid; otherwise a new start. So
``||g - s|| = d`` up to floating-point rounding (< 1e-12 rad).

Pair modes (``--pairs``): ``nontrivial`` keeps only pairs whose straight segment collides, so a planner
cannot solve a pair by trying the straight line; ``any`` keeps every valid pair (the source paper's
protocol). Either way the straight segment of every valid pair drawn is checked, and
:attr:`PairSample.free_fraction` says how many of them were free: how trivial the distance is in the scene.

Each distance has its own random stream, seeded from ``(seed, distance)``: the pairs of one distance do
not depend on which other distances are swept, and the first ``n`` pairs of ``--trials N`` are the pairs
of ``--trials n``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from tamp_cli.errors import InputError

__all__ = [
    "DIRECTIONS_PER_START",
    "DRAWS_PER_START",
    "MAX_ATTEMPTS_PER_PAIR",
    "MAX_CANDIDATES_PER_PAIR",
    "PAIR_MODES",
    "NoPairError",
    "PairSample",
    "distance_rng",
    "sample_pair_set",
    "sample_pairs",
]

FloatArray = NDArray[np.float64]
#: Directions tried from one valid start before a new start is drawn.
DIRECTIONS_PER_START = 20
#: Valid start states tried per requested pair before giving up on a distance ... At 6 rad in the default
#: scene (tray held, both ends over the work area) pairs are rare enough that 2000 ran out at pair 49 of
#: the default 100. Pairs that 2000 found are unchanged (same stream); a distance no pair reaches still fails
#: in about 1.5 s (9 rad).
MAX_ATTEMPTS_PER_PAIR = 20000
#: ... and uniform draws per valid start state allowed to find them.
DRAWS_PER_START = 1000
_BATCH = 256  # candidate starts drawn at once when the ends are filtered
#: ``nontrivial``: valid pairs drawn per requested pair before giving up (all had a free straight segment).
MAX_CANDIDATES_PER_PAIR = 500
#: Values of ``--pairs``.
PAIR_MODES = ("nontrivial", "any")


@dataclass
class PairSample:
    """The pairs of one distance and what drawing them showed.

    Attributes:
        pairs: ``(start, goal)`` (dof,) configurations [rad].
        straight_free: per pair, whether its straight segment is collision-free.
        candidates: valid pairs drawn (before the ``nontrivial`` filter).
        candidates_free: of those, pairs whose straight segment was free.
    """

    pairs: list[tuple[FloatArray, FloatArray]] = field(default_factory=list)
    straight_free: list[bool] = field(default_factory=list)
    candidates: int = 0
    candidates_free: int = 0

    @property
    def free_fraction(self) -> float:
        """Share of the valid pairs drawn at this distance whose straight segment is free."""
        return self.candidates_free / self.candidates if self.candidates else 0.0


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
        max_attempts_per_pair: valid start states tried per pair before giving up.

    Raises:
        NoPairError: the distance exceeds the joint box's diagonal, or no valid pair was found after
            ``max_attempts_per_pair`` valid starts (the message says what was tried).
    """
    return sample_pair_set(is_valid, None, lower, upper, distance, n, seed, "any", max_attempts_per_pair).pairs


def sample_pair_set(
    is_valid: Callable[[FloatArray], bool],
    check_motion: Callable[[FloatArray, FloatArray], bool] | None,
    lower: FloatArray,
    upper: FloatArray,
    distance: float,
    n: int,
    seed: int,
    mode: str = "nontrivial",
    max_attempts_per_pair: int = MAX_ATTEMPTS_PER_PAIR,
    endpoint_ok: Callable[[FloatArray], NDArray[np.bool_]] | None = None,
) -> PairSample:
    """``n`` pairs at ``distance`` as :func:`sample_pairs` draws them, with each straight segment checked by
    ``check_motion`` (None: not checked; only with mode ``any``). ``endpoint_ok`` (vectorised: (m, dof) ->
    (m,) bool) restricts both ends further, e.g. to configurations with the hand over the work area; it is
    applied to batches of candidates before ``is_valid``, so its random stream differs from the unfiltered
    one.

    Raises:
        NoPairError: as :func:`sample_pairs`; or, with ``nontrivial``, :data:`MAX_CANDIDATES_PER_PAIR` valid
            pairs in a row all had a free straight segment.
        InputError: an unknown ``mode``.
    """
    if mode not in PAIR_MODES:
        raise InputError(f"--pairs {mode!r}: valid: {', '.join(PAIR_MODES)}")
    if mode == "nontrivial" and check_motion is None:
        raise ValueError("mode 'nontrivial' needs check_motion")
    lower = np.asarray(lower, dtype=np.float64)
    upper = np.asarray(upper, dtype=np.float64)
    _check_distance(lower, upper, distance)
    rng = distance_rng(seed, distance)
    dof = lower.shape[0]
    out = PairSample()
    while len(out.pairs) < n:
        for _ in range(MAX_CANDIDATES_PER_PAIR):
            if endpoint_ok is None:
                pair = _one_pair(is_valid, lower, upper, distance, dof, rng, max_attempts_per_pair)
            else:
                pair = _one_filtered_pair(is_valid, endpoint_ok, lower, upper, distance, rng, max_attempts_per_pair)
            if isinstance(pair, str):
                raise NoPairError(
                    f"distance {distance:g} rad: no valid start-goal pair found: {pair} (pair {len(out.pairs) + 1} "
                    f"of {n}); use a shorter distance"
                )
            free = None if check_motion is None else bool(check_motion(*pair))
            out.candidates += 1
            out.candidates_free += bool(free)
            if mode == "any" or not free:
                out.pairs.append(pair)
                out.straight_free.append(bool(free))
                break
        else:
            raise NoPairError(
                f"distance {distance:g} rad: the last {MAX_CANDIDATES_PER_PAIR} valid start-goal pairs all have a "
                f"collision-free straight segment (pair {len(out.pairs) + 1} of {n}); the scene is too open at "
                "this distance: use --pairs any or a longer distance"
            )
    return out


def _check_distance(lower: FloatArray, upper: FloatArray, distance: float) -> None:
    diagonal = float(np.linalg.norm(upper - lower))
    if not distance > 0:
        raise InputError(f"distance {distance:g} rad: distances must be > 0")
    if distance >= diagonal:
        raise NoPairError(
            f"distance {distance:g} rad: no start-goal pair reaches it (the joint box's diagonal is {diagonal:.3f} rad)"
        )


def _one_pair(
    is_valid: Callable[[FloatArray], bool],
    lower: FloatArray,
    upper: FloatArray,
    distance: float,
    dof: int,
    rng: np.random.Generator,
    attempts: int,
) -> tuple[FloatArray, FloatArray] | str:
    """A pair, or why there is none: ``attempts`` valid starts were tried (at most
    :data:`DRAWS_PER_START` x ``attempts`` uniform draws)."""
    starts = 0
    for _ in range(DRAWS_PER_START * attempts):
        if starts == attempts:
            break
        start = rng.uniform(lower, upper)
        if not is_valid(start):
            continue
        starts += 1
        for _ in range(DIRECTIONS_PER_START):
            u = rng.standard_normal(dof)
            norm = float(np.linalg.norm(u))
            if norm < 1e-12:
                continue
            goal = start + (distance / norm) * u
            if np.all(goal >= lower) and np.all(goal <= upper) and is_valid(goal):
                return start, goal
    if starts < attempts:
        return f"only {starts} valid start states in {DRAWS_PER_START * attempts} uniform draws"
    return f"no valid goal from {attempts} valid start states x {DIRECTIONS_PER_START} directions"


def _one_filtered_pair(
    is_valid: Callable[[FloatArray], bool],
    endpoint_ok: Callable[[FloatArray], NDArray[np.bool_]],
    lower: FloatArray,
    upper: FloatArray,
    distance: float,
    rng: np.random.Generator,
    attempts: int,
) -> tuple[FloatArray, FloatArray] | str:
    """As :func:`_one_pair`, with both ends also passing ``endpoint_ok``, drawn in batches. ``attempts``
    counts starts that pass ``endpoint_ok``; a start is collision-checked only once one of its candidate
    goals passes ``endpoint_ok`` too (the cheap test first)."""
    dof = lower.shape[0]
    starts = draws = 0
    while starts < attempts and draws < DRAWS_PER_START * attempts:
        batch = rng.uniform(lower, upper, (_BATCH, dof))
        draws += _BATCH
        for start in batch[endpoint_ok(batch)]:
            starts += 1
            u = rng.standard_normal((DIRECTIONS_PER_START, dof))
            norms = np.linalg.norm(u, axis=1)
            goals = start + (distance / np.maximum(norms, 1e-12))[:, None] * u
            ok = (norms >= 1e-12) & np.all((goals >= lower) & (goals <= upper), axis=1)
            if ok.any():
                ok[ok] = endpoint_ok(goals[ok])
            if ok.any() and is_valid(start):
                for goal in goals[ok]:
                    if is_valid(goal):
                        return start, goal
            if starts == attempts:
                break
    if starts < attempts:
        return f"only {starts} start states with both ends allowed in {draws} uniform draws"
    return f"no valid pair from {attempts} start states x {DIRECTIONS_PER_START} directions"
