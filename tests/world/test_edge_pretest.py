"""The state-only pre-test of an edge's first states (:mod:`tamp_cli.world.edgepretest`): it decides the
colliding edges planners mostly check before the edge scan runs, it pauses while edges are free, and the
checker's verdicts and first failing states stay the PyBullet checker's."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tamp_cli.world import boundcheck, edgepretest
from tamp_cli.world.boundcheck import BoundChecker, _order_arrays
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.inscribed import PROOF_SLACK_M
from tamp_cli.world.statekernels import state_radius
from tamp_cli.world.world import World

from .conftest import ABOVE_TABLE_Q, INTO_TABLE_Q, tray_grasp


def _planner_edges(world: World, reference: CollisionChecker, rng: np.random.Generator, m: int) -> list[Any]:
    """``m`` edges as RRT* checks them: from a valid state, up to 2.6 rad toward a uniform sample."""
    edges = []
    while len(edges) < m:
        q = rng.uniform(world.lower, world.upper)
        if not reference.is_valid(q):
            continue
        x = rng.uniform(world.lower, world.upper)
        d = float(np.linalg.norm(x - q))
        edges.append((q, q + (x - q) * min(1.0, 2.6 / d)))
    return edges


def _count_edge_scans(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Count the checker's calls of the edge scan kernel: the returned list's one item, reset by the caller."""
    scans = [0]
    real_scan = boundcheck._edge_scan

    def counted(*args: Any) -> Any:
        scans[0] += 1
        return real_scan(*args)

    monkeypatch.setattr(boundcheck, "_edge_scan", counted)
    return scans


def test_colliding_edges_are_decided_before_the_edge_scan(
    world: World, checker: CollisionChecker, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the tray held and the planning clearance in force: every verdict and first failing state is the
    PyBullet checker's, and an edge that fails at one of the pre-tested states never reaches the (far
    costlier) edge scan. Each edge is checked both ways, outside and inside a motion."""
    world.attach("tray1", at_q=tray_grasp(world, checker, "tray1"))
    reference, bound = CollisionChecker(world), BoundChecker(world)
    scans = _count_edge_scans(monkeypatch)
    monkeypatch.setattr(boundcheck, "PRETEST_WORTH", 0.0)  # always pre-test (random edges are mostly free)
    edges = _planner_edges(world, reference, np.random.default_rng(11), 80)
    early = late = proven = 0
    for begin in (False, True):
        if begin:
            reference.begin_motion(edges[0][0], edges[1][0])
            bound.begin_motion(edges[0][0], edges[1][0])
        for q_a, q_b in edges + [(b, a) for a, b in edges]:
            reference.reset_counters()
            bound.reset_counters()
            scans[0] = 0
            verdict = reference.check_motion(q_a, q_b)
            assert bound.check_motion(q_a, q_b) == verdict, (q_a, q_b)
            assert bound.n_state_checks == reference.n_state_checks, (q_a, q_b)
            proven += bound.n_proven_collisions
            if not verdict and reference.n_state_checks <= edgepretest.PRETEST_POSITIONS:
                assert scans[0] == 0, (q_a, q_b, reference.n_state_checks)
                early += 1
            elif not verdict:
                late += 1
    assert early > 20, (early, late)
    assert proven > 5, proven


def test_the_pretest_pauses_while_edges_are_free(
    world: World, home: np.ndarray, monkeypatch: pytest.MonkeyPatch
) -> None:
    """After a run of free edges the pre-test stops (an edge into the table goes through the edge scan);
    after a run of edges that fail at their far end it runs again (the same edge needs no scan). The
    verdicts and first failing states stay the PyBullet checker's throughout."""
    reference, bound = CollisionChecker(world), BoundChecker(world)
    scans = _count_edge_scans(monkeypatch)
    rng = np.random.default_rng(3)
    into = (np.array(ABOVE_TABLE_Q), np.array(INTO_TABLE_Q))

    def check(q_a: np.ndarray, q_b: np.ndarray) -> tuple[bool, int]:
        reference.reset_counters()
        bound.reset_counters()
        scans[0] = 0
        verdict = bound.check_motion(q_a, q_b)
        assert verdict == reference.check_motion(q_a, q_b)
        assert bound.n_state_checks == reference.n_state_checks
        return verdict, scans[0]

    assert check(*into) == (False, 0)  # pre-tested from the start
    for _ in range(30):
        d = rng.normal(size=7)
        assert check(home, home + 0.05 * d / np.linalg.norm(d))[0]
    assert check(*into) == (False, 1)
    for _ in range(20):
        check(*into)
    assert check(*into) == (False, 0)


def test_the_pretest_stops_at_the_first_state_its_bounds_leave(world: World) -> None:
    """An edge into the table (links 5-7 in its top): the pre-test stops at its far end, at the test where
    ``state_radius`` stops there, and proves the collision. The reversed edge first clears its far end (the
    free state) and stops at the midpoint; a free edge in open space clears every pre-tested state."""
    bound = BoundChecker(world)
    model = bound.model()
    inner = bound._inner_arrays(model)
    margin, depth = bound.clear_margin(), bound.tolerance_m + PROOF_SLACK_M

    def pretest(q_a: np.ndarray, q_b: np.ndarray) -> tuple[int, int, int, bool]:
        n = max(1, math.ceil(float(np.linalg.norm(q_b - q_a)) / bound.resolution))
        order, _ = _order_arrays(n)
        out = edgepretest.edge_pretest(
            q_a, q_b, n, order, 0, edgepretest.PRETEST_POSITIONS, margin, depth, *model.args, *model.scratch, *inner
        )
        return int(out[0]), int(out[1]), int(out[2]), bool(out[3])

    above, into = np.array(ABOVE_TABLE_Q), np.array(INTO_TABLE_Q)
    r = state_radius(into, np.zeros(7), 0, 0, False, margin, *model.args, *model.scratch)
    assert r < 0
    assert pretest(above, into) == (0, 1, -1 - r, True)
    pos, evaluations, _, _ = pretest(into, above)
    reference = CollisionChecker(world)
    assert not reference.check_motion(into, above) and reference.n_state_checks == 2  # fails at the midpoint
    assert (pos, evaluations) == (1, 2)
    d = np.array([0.3, -0.2, 0.2, 0.1, 0.0, 0.2, 0.3])
    assert pretest(above, above + d)[:2] == (-1, edgepretest.PRETEST_POSITIONS)
