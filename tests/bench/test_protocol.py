"""The Table-I protocol: non-trivial pairs, filtered endpoints, the work area, paper settings and the
statistics' intervals (no planner runs here)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planners import FunctionChecker
from tamp_cli.bench.intervals import bootstrap_median_interval, wilson_interval
from tamp_cli.bench.pairs import NoPairError, sample_pair_set, sample_pairs
from tamp_cli.bench.scenes import CARRY_HEIGHT_M, work_area
from tamp_cli.bench.selection import resolve_planners
from tamp_cli.bench.spec import PAPER_SETTINGS
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import scenario_path

LOWER, UPPER = np.full(7, -1.0), np.full(7, 1.0)


def free(q: np.ndarray) -> bool:
    return bool(np.linalg.norm(q) > 1.2)  # a ball of radius 1.2 around the origin is the obstacle


CHECKER = FunctionChecker(free, LOWER, UPPER, resolution=0.01)


def test_nontrivial_pairs_have_a_blocked_straight_segment() -> None:
    drawn = sample_pair_set(free, CHECKER.check_motion, LOWER, UPPER, 1.6, 20, seed=4, mode="nontrivial")
    assert len(drawn.pairs) == 20 and drawn.straight_free == [False] * 20
    for start, goal in drawn.pairs:
        assert abs(np.linalg.norm(goal - start) - 1.6) < 1e-12 and free(start) and free(goal)
        t = np.linspace(0.0, 1.0, 2001)[:, None]
        assert not all(free(q) for q in start + t * (goal - start)), "the straight segment must collide"
    assert drawn.candidates > 20 and 0.0 < drawn.free_fraction == drawn.candidates_free / drawn.candidates < 1.0
    shorter = sample_pair_set(free, CHECKER.check_motion, LOWER, UPPER, 1.6, 7, seed=4, mode="nontrivial")
    for (s1, g1), (s2, g2) in zip(drawn.pairs[:7], shorter.pairs, strict=True):  # a prefix
        np.testing.assert_array_equal(s1, s2)
        np.testing.assert_array_equal(g1, g2)


def test_any_pairs_are_the_old_protocols_pairs() -> None:
    drawn = sample_pair_set(free, CHECKER.check_motion, LOWER, UPPER, 1.6, 15, seed=4, mode="any")
    old = sample_pairs(free, LOWER, UPPER, 1.6, 15, seed=4)
    for (s1, g1), (s2, g2), straight in zip(drawn.pairs, old, drawn.straight_free, strict=True):
        np.testing.assert_array_equal(s1, s2)
        np.testing.assert_array_equal(g1, g2)
        assert straight == CHECKER.check_motion(s1, g1)
    assert drawn.candidates == 15 and drawn.candidates_free == sum(drawn.straight_free)


def test_filtered_endpoints_pass_the_filter_and_keep_the_prefix() -> None:
    def right_half(qs: np.ndarray) -> np.ndarray:
        return np.asarray(qs[:, 0] > 0.2)

    drawn = sample_pair_set(free, None, LOWER, UPPER, 1.0, 12, seed=1, mode="any", endpoint_ok=right_half)
    for start, goal in drawn.pairs:
        assert start[0] > 0.2 and goal[0] > 0.2 and free(start) and free(goal)
        assert abs(np.linalg.norm(goal - start) - 1.0) < 1e-12
    shorter = sample_pair_set(free, None, LOWER, UPPER, 1.0, 5, seed=1, mode="any", endpoint_ok=right_half)
    np.testing.assert_array_equal(np.array(drawn.pairs[:5]), np.array(shorter.pairs))


def test_a_scene_too_open_for_nontrivial_pairs_says_so() -> None:
    with pytest.raises(NoPairError, match=r"all have a collision-free straight segment .* use --pairs any"):
        sample_pair_set(lambda q: True, lambda a, b: True, LOWER, UPPER, 1.0, 1, seed=0, mode="nontrivial")


def test_work_area_spans_the_bins_and_the_objects() -> None:
    scenario = load_scenario(scenario_path("table_cleaning"))
    area = work_area(scenario)
    top = scenario.table.pose.position_m[2]
    assert area.lower[2] == pytest.approx(top + CARRY_HEIGHT_M[0])
    assert area.upper[2] == pytest.approx(top + CARRY_HEIGHT_M[1])
    for x, y, _ in [b.pose.position_m for b in scenario.bins] + [o.pose.position_m for o in scenario.objects]:
        assert area.lower[0] < x < area.upper[0] and area.lower[1] < y < area.upper[1]
    assert area.upper[0] - area.lower[0] < scenario.table.size_m[0]  # over part of the table, not all of it


def test_paper_settings_apply_to_tamp_planners_unless_given() -> None:
    specs = resolve_planners(
        ["psbirrt", "rrtstar", "ompl.RRTstar"], params=["rrtstar:range=0.3"], defaults=PAPER_SETTINGS
    )
    params = {s.label: dict(s.params) for s in specs}
    assert params["psbirrt"] == {"range": "0.1", "connection_threshold": "0.025"}
    assert params["rrtstar"] == {"range": "0.3", "connection_threshold": "0.025"}
    assert params["ompl.RRTstar"] == {} and params["ompl.RRTConnect"] == {}


@pytest.mark.parametrize(
    ("successes", "n", "low", "high"),
    [(0, 10, 0.0, 0.2775), (8, 10, 0.4902, 0.9433), (50, 100, 0.4038, 0.5962), (100, 100, 0.9630, 1.0)],
)
def test_wilson_interval(successes: int, n: int, low: float, high: float) -> None:
    interval = wilson_interval(successes, n)
    assert interval is not None
    assert interval[0] == pytest.approx(low, abs=1e-4) and interval[1] == pytest.approx(high, abs=1e-4)
    assert wilson_interval(0, 0) is None


def test_bootstrap_median_interval_is_seeded_and_brackets_the_median() -> None:
    values = list(np.random.default_rng(3).lognormal(size=60))
    interval = bootstrap_median_interval(values)
    assert interval == bootstrap_median_interval(values)
    assert interval is not None and interval[0] < float(np.median(values)) < interval[1]
    assert bootstrap_median_interval([]) is None and bootstrap_median_interval([2.0]) == (2.0, 2.0)
    assert math.isfinite(interval[1] - interval[0])
