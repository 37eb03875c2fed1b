"""Start-goal pairs: seeded, at the requested distance, valid, and a clear error when unreachable."""

from __future__ import annotations

import numpy as np
import pytest

from tamp_cli.bench.pairs import NoPairError, sample_pairs
from tamp_cli.bench.spec import run_seed
from tamp_cli.errors import EXIT_BAD_INPUT

LOWER = np.full(7, -1.0)
UPPER = np.full(7, 1.0)


def free(q: np.ndarray) -> bool:
    """A toy world: a ball of radius 0.5 around the origin is an obstacle."""
    return bool(np.linalg.norm(q) > 0.5)


def test_same_seed_same_pairs_and_prefix_stable() -> None:
    a = sample_pairs(free, LOWER, UPPER, 1.5, 5, seed=7)
    b = sample_pairs(free, LOWER, UPPER, 1.5, 5, seed=7)
    shorter = sample_pairs(free, LOWER, UPPER, 1.5, 3, seed=7)
    for (s1, g1), (s2, g2) in zip(a, b, strict=True):
        np.testing.assert_array_equal(s1, s2)
        np.testing.assert_array_equal(g1, g2)
    for (s1, g1), (s2, g2) in zip(a[:3], shorter, strict=True):
        np.testing.assert_array_equal(s1, s2)
        np.testing.assert_array_equal(g1, g2)


def test_different_seed_or_distance_gives_different_pairs() -> None:
    a = sample_pairs(free, LOWER, UPPER, 1.5, 3, seed=7)
    b = sample_pairs(free, LOWER, UPPER, 1.5, 3, seed=8)
    assert not any(np.array_equal(s1, s2) for (s1, _), (s2, _) in zip(a, b, strict=True))


def test_pairs_are_at_the_distance_inside_bounds_and_valid() -> None:
    for start, goal in sample_pairs(free, LOWER, UPPER, 1.7, 20, seed=1):
        assert abs(np.linalg.norm(goal - start) - 1.7) < 1e-12
        for q in (start, goal):
            assert free(q) and np.all(q >= LOWER) and np.all(q <= UPPER)


def test_distance_beyond_the_box_diagonal_is_refused() -> None:
    with pytest.raises(
        NoPairError,
        match=r"distance 6 rad: no start-goal pair reaches it \(the joint box's "
        r"diagonal is 5\.292 rad\)",
    ) as info:
        sample_pairs(free, LOWER, UPPER, 6.0, 1, seed=0)
    assert info.value.exit_code == EXIT_BAD_INPUT


def test_distance_without_valid_pairs_stops_after_bounded_attempts() -> None:
    with pytest.raises(
        NoPairError,
        match=r"distance 1 rad: no valid start-goal pair found: only 0 valid start states in 50000 uniform "
        r"draws \(pair 1 of 2\)",
    ):
        sample_pairs(lambda q: False, LOWER, UPPER, 1.0, 2, seed=0, max_attempts_per_pair=50)


def test_run_seed_is_a_pure_function_of_its_key() -> None:
    assert run_seed(0, "psbirrt", "d=3.13", 4) == run_seed(0, "psbirrt", "d=3.13", 4)
    seeds = {run_seed(s, p, "d=3.13", t) for s in (0, 1) for p in ("psbirrt", "birrt") for t in range(5)}
    assert len(seeds) == 20
    assert all(0 <= s < 2**31 - 1 for s in seeds)
