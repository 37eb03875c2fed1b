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
