"""Samplers: uniform stays in bounds; the informed PHS sampler stays inside the ellipse and covers it."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planners.sampling import InformedSampler, UniformSampler, phs_measure, rotation_to_world, unit_ball_volume

FOCI = st.integers(min_value=2, max_value=7).flatmap(
    lambda d: st.tuples(
        st.just(d),
        st.lists(st.floats(-2.0, 2.0), min_size=d, max_size=d),
        st.lists(st.floats(-2.0, 2.0), min_size=d, max_size=d),
    )
)


def _sampler(
    d: int, a: list[float], b: list[float], seed: int, lo: float = -100.0, hi: float = 100.0
) -> InformedSampler:
    return InformedSampler(np.array(a), np.array(b), np.full(d, lo), np.full(d, hi), np.random.default_rng(seed))


@settings(max_examples=30, deadline=None, derandomize=True)
@given(FOCI, st.floats(1.05, 3.0), st.integers(0, 2**31))
def test_phs_samples_inside_centered_and_spread(
    foci: tuple[int, list[float], list[float]], factor: float, seed: int
) -> None:
    d, a, b = foci
    sampler = _sampler(d, a, b, seed)
    assume(sampler.c_min >= 0.1)  # near-coincident foci: covered by the ball test below
    c_best = factor * sampler.c_min
    sampler.set_c_best(c_best)
    x = sampler.sample_phs(4000)
    xs, xg = np.array(a), np.array(b)
    focal = np.linalg.norm(x - xs, axis=1) + np.linalg.norm(x - xg, axis=1)
    assert np.all(focal <= c_best * (1 + 1e-9))
    r1 = c_best / 2
    assert np.linalg.norm(x.mean(axis=0) - sampler.center) < 0.1 * r1
    axis = (xg - xs) / sampler.c_min
    along = (x - sampler.center) @ axis
    assert along.max() > 0.7 * r1 and along.min() < -0.7 * r1  # reaches both ends of the major axis
    rj = math.sqrt(c_best**2 - sampler.c_min**2) / 2
    across = (x - sampler.center) - np.outer(along, axis)
    assert np.linalg.norm(across, axis=1).max() > 0.7 * rj  # and the minor axes (all dimensions)
    per_dim_spread = (x - sampler.center).std(axis=0)
    assert np.all(per_dim_spread > 0.05 * rj)


@settings(max_examples=20, deadline=None, derandomize=True)
@given(FOCI, st.floats(1.05, 2.0), st.integers(0, 2**31))
def test_sample_respects_box_and_ellipse(foci: tuple[int, list[float], list[float]], factor: float, seed: int) -> None:
    d, a, b = foci
    sampler = _sampler(d, a, b, seed, lo=-2.5, hi=2.5)
    sampler.set_c_best(factor * max(sampler.c_min, 1e-3))
    got = [s for s in (sampler.sample() for _ in range(300)) if s is not None]
    assert got, "the sampler returned nothing"
    x = np.array(got)
    assert np.all((x >= -2.5) & (x <= 2.5))
    focal = np.linalg.norm(x - np.array(a), axis=1) + np.linalg.norm(x - np.array(b), axis=1)
    assert np.all(focal <= sampler.c_best * (1 + 1e-9))


def test_infinite_c_best_is_uniform_over_the_box() -> None:
    sampler = _sampler(3, [0, 0, 0], [1, 1, 1], seed=1, lo=-1.0, hi=2.0)
    x = np.array([sampler.sample() for _ in range(2000)])
    assert np.all((x >= -1.0) & (x <= 2.0))
    np.testing.assert_allclose(x.mean(axis=0), 0.5, atol=0.1)


def test_coincident_foci_give_a_ball() -> None:
    sampler = _sampler(4, [0.5] * 4, [0.5] * 4, seed=2)
    sampler.set_c_best(1.0)
    x = sampler.sample_phs(3000)
    r = np.linalg.norm(x - 0.5, axis=1)
    assert r.max() <= 0.5 + 1e-12 and r.max() > 0.45


def test_rotation_maps_e1_to_the_focal_axis() -> None:
    rng = np.random.default_rng(3)
    for d in (2, 3, 7):
        a1 = rng.normal(size=d)
        a1 /= np.linalg.norm(a1)
        c = rotation_to_world(a1)
        np.testing.assert_allclose(c @ c.T, np.eye(d), atol=1e-12)
        np.testing.assert_allclose(c[:, 0], a1, atol=1e-12)


def test_measures() -> None:
    assert unit_ball_volume(2) == math.pi
    assert unit_ball_volume(3) == 4 / 3 * math.pi
    assert phs_measure(2, 0.0, 2.0) == math.pi  # a unit disc
    assert phs_measure(2, 1.0, math.inf) == math.inf


def test_uniform_sampler_in_bounds_and_seeded() -> None:
    lo, hi = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 0.5, 3.0])
    a = UniformSampler(lo, hi, np.random.default_rng(9))
    b = UniformSampler(lo, hi, np.random.default_rng(9))
    xa = np.array([a.sample() for _ in range(600)])
    xb = np.array([b.sample() for _ in range(600)])
    np.testing.assert_array_equal(xa, xb)
    assert np.all((xa >= lo) & (xa <= hi))


def _ks_distance(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sample Kolmogorov-Smirnov statistic: the largest gap between the empirical CDFs."""
    grid = np.sort(np.concatenate([a, b]))
    fa = np.searchsorted(np.sort(a), grid, side="right") / len(a)
    fb = np.searchsorted(np.sort(b), grid, side="right") / len(b)
    return float(np.abs(fa - fb).max())


def _reference_phs(x_s: np.ndarray, x_g: np.ndarray, c_best: float, m: int, seed: int) -> np.ndarray:
    """``m`` uniform samples of the PHS by a different construction than the sampler's: rejection from the
    bounding box of the ellipsoid in its own frame, then a Householder reflection onto the focal axis."""
    d = len(x_s)
    rng = np.random.default_rng(seed)
    c_min = float(np.linalg.norm(x_g - x_s))
    radii = np.full(d, math.sqrt(c_best**2 - c_min**2) / 2)
    radii[0] = c_best / 2
    out: list[np.ndarray] = []
    while sum(len(o) for o in out) < m:
        y = rng.uniform(-1.0, 1.0, (50_000, d)) * radii
        out.append(y[np.sum((y / radii) ** 2, axis=1) <= 1.0])
    y = np.concatenate(out)[:m]
    a = (x_g - x_s) / c_min
    v = a - np.eye(d)[0]
    if np.linalg.norm(v) > 1e-12:  # H maps e1 to a
        v /= np.linalg.norm(v)
        y = y - 2.0 * np.outer(y @ v, v)
    return np.asarray(y + 0.5 * (x_s + x_g))


@settings(max_examples=12, deadline=None, derandomize=True)
@given(FOCI, st.floats(1.02, 2.0), st.integers(0, 2**31))
def test_phs_samples_are_uniform(foci: tuple[int, list[float], list[float]], factor: float, seed: int) -> None:
    """The sampler's distribution matches an independent uniform PHS sampler: focal sums (the radial
    profile), the coordinate along the focal axis and along a random direction (the shape and rotation)."""
    d, a, b = foci
    xs, xg = np.array(a), np.array(b)
    sampler = _sampler(d, a, b, seed)
    assume(sampler.c_min >= 0.1)
    c_best = factor * sampler.c_min
    sampler.set_c_best(c_best)
    n = 4000
    x = sampler.sample_phs(n)
    ref = _reference_phs(xs, xg, c_best, n, seed + 1)
    axis = (xg - xs) / sampler.c_min
    u = np.random.default_rng(seed + 2).normal(size=d)
    u /= np.linalg.norm(u)
    critical = 2.8 * math.sqrt(2.0 / n)  # KS at a family-wise error far below 1e-3
    for stat in (
        lambda p: np.linalg.norm(p - xs, axis=1) + np.linalg.norm(p - xg, axis=1),
        lambda p: p @ axis,
        lambda p: p @ u,
    ):
        assert _ks_distance(stat(x), stat(ref)) < critical


def test_phs_directions_are_uniform_in_2d() -> None:
    """In the ellipse's own frame a uniform sample has a uniform polar angle; a sampler that drew its
    directions from a square (or any other non-spherical law) would crowd them on the diagonals."""
    xs, xg = np.array([0.3, -0.2]), np.array([1.1, 0.4])
    sampler = _sampler(2, list(xs), list(xg), seed=5)
    c_best = 1.3 * sampler.c_min
    sampler.set_c_best(c_best)
    x = sampler.sample_phs(20_000) - 0.5 * (xs + xg)
    a = (xg - xs) / sampler.c_min
    r1, r2 = c_best / 2, math.sqrt(c_best**2 - sampler.c_min**2) / 2
    angle = np.arctan2((x @ np.array([-a[1], a[0]])) / r2, (x @ a) / r1)
    uniform = np.random.default_rng(6).uniform(-math.pi, math.pi, 20_000)
    assert _ks_distance(np.abs(angle), np.abs(uniform)) < 2.8 * math.sqrt(2.0 / 20_000)
