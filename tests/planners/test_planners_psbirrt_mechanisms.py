"""PSBi-RRT's mechanisms seen through what the search does, not only through its counters.

A spy records every EXTEND of a real search (which tree, its target, the other tree's newest node, the
nearest node, the node added). Each test then checks that a mechanism acts as documented when it is on,
that it does not act when it is off, and that its counter agrees with what was observed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from planner_toyworlds import World, boxes_3d, free, needle_7d, solution_array, wall_2d

from planners import FunctionChecker, PSBiRRTSettings
from planners.birrt import BiRRT, BiRRTSettings, GrowState
from planners.psbirrt import PSBiRRT
from planners.tree import Tree, path_length


@dataclass
class Step:
    grow: int
    target: np.ndarray
    other_newest: np.ndarray
    near: np.ndarray
    added: np.ndarray | None
    bias: float
    #: The previous CONNECT failed to reach the other tree's newest node, from this tree.
    after_failed_connect: bool = False
    #: The previous CONNECT, from this tree toward the other tree's newest node, advanced without joining.
    after_advanced_connect: bool = False


class SpyPSBiRRT(PSBiRRT):
    """PSBi-RRT that records each EXTEND step; the search itself is unchanged."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.log: list[Step] = []
        self._last_connect: tuple[int, GrowState] | None = None

    def _connect(self, tree: Tree, target: np.ndarray) -> tuple[GrowState, int, int]:
        state, i, steps = super()._connect(tree, target)
        self._last_connect = (0 if tree is self.trees[0] else 1, state)
        return state, i, steps

    def _extend(self, tree: Tree, target: np.ndarray) -> tuple[GrowState, int]:
        grow = 0 if tree is self.trees[0] else 1
        other = self.trees[1 - grow]
        newest = other.q[len(other) - 1].copy()
        near = tree.q[tree.nearest(target)].copy()
        bias = self.bias_probability
        after_failed = self.failed_connect == (grow, len(other) - 1)
        last, self._last_connect = self._last_connect, None
        after_advanced = last == (grow, GrowState.ADVANCED)
        before = len(tree)
        state, i = super()._extend(tree, target)
        added = tree.q[i].copy() if len(tree) > before else None
        step = Step(grow, np.array(target, copy=True), newest, near, added, bias, after_failed, after_advanced)
        self.log.append(step)
        return state, i


def spy_solve(world: World, params: dict[str, object], seed: int) -> tuple[SpyPSBiRRT, np.ndarray]:
    ss, si = world.simple_setup()
    planner = SpyPSBiRRT(si, PSBiRRTSettings.from_params(params, seed=seed), world.checker())  # type: ignore[arg-type]
    ss.setPlanner(planner)
    ss.solve(10.0)
    assert ss.haveExactSolutionPath()
    return planner, solution_array(ss)


def spy_runs(world: World, params: dict[str, object], seeds: range) -> tuple[list[SpyPSBiRRT], list[Step]]:
    planners = [spy_solve(world, params, seed)[0] for seed in seeds]
    return planners, [step for p in planners for step in p.log]


def total(planners: list[SpyPSBiRRT], counter: str) -> int:
    return sum(getattr(p.last_stats.counters, counter) for p in planners)  # type: ignore[union-attr]


def test_dual_target_aims_each_tree_at_the_other_trees_newest_node() -> None:
    world = needle_7d()
    params: dict[str, object] = {
        "range": 0.3,
        "elliptical_sampling": False,
        "bias_smoothing": False,
        "skip_failed_target": False,
    }
    planners, steps = spy_runs(world, params, range(6))
    biased = [s for s in steps if np.array_equal(s.target, s.other_newest)]
    assert len(steps) > 150
    assert 0.35 < len(biased) / len(steps) < 0.65  # bias_max = 0.5 with smoothing off
    assert {s.grow for s in biased} == {0, 1}, "both trees must be pulled toward the other"
    assert total(planners, "biased_targets") == len(biased)
    repeats = [s for s in biased if s.after_failed_connect]
    assert 0 < total(planners, "biased_repeats") == len(repeats) <= len(biased)
    _, unbiased = spy_runs(world, {**params, "dual_target": False}, range(3))
    assert not any(np.array_equal(s.target, s.other_newest) for s in unbiased)


def test_a_biased_draw_never_retries_the_connect_that_just_failed() -> None:
    """After a failed CONNECT toward the other tree's newest node, the tree that tried would aim its biased
    EXTEND at that very node (the same blocked step). With skip_failed_target (default) such draws are
    redrawn; without it they are a large share of the biased steps (37 % here, seeded)."""
    world = needle_7d()
    params: dict[str, object] = {"range": 0.3, "elliptical_sampling": False, "bias_smoothing": False}
    planners, steps = spy_runs(world, params, range(6))
    biased = [s for s in steps if np.array_equal(s.target, s.other_newest)]
    assert biased, "the bias must still act"
    assert not any(s.after_failed_connect for s in biased), "a biased step repeated the failed CONNECT"
    redrawn = total(planners, "biased_repeats")
    assert redrawn > 0 and total(planners, "biased_targets") - redrawn == len(biased)
    assert sum(s.after_failed_connect for s in steps) >= redrawn, "redrawn targets must be unbiased ones"
    off, steps_off = spy_runs(world, {**params, "skip_failed_target": False}, range(6))
    biased_off = [s for s in steps_off if np.array_equal(s.target, s.other_newest)]
    repeats_off = sum(s.after_failed_connect for s in biased_off)
    assert total(off, "biased_repeats") == repeats_off > 0.25 * len(biased_off)


def test_a_connect_step_that_advanced_without_joining_is_not_a_failure() -> None:
    """Under the source project's joining rule (``connection_threshold``) CONNECT is a single step; one that
    advanced but did not join is progress, so the bias keeps pulling that tree toward the same node."""
    world = boxes_3d()
    params: dict[str, object] = {
        "range": 0.1,
        "connection_threshold": 0.025,
        "elliptical_sampling": False,
        "bias_smoothing": False,
    }
    _, steps = spy_runs(world, params, range(3))
    biased = [s for s in steps if np.array_equal(s.target, s.other_newest)]
    assert any(s.after_advanced_connect for s in biased), "the bias must follow an advancing CONNECT"
    assert not any(s.after_failed_connect for s in biased)


def test_both_trees_extend_when_alternating_and_only_the_start_tree_otherwise() -> None:
    world = wall_2d()
    _, steps = spy_runs(world, {"range": 0.2}, range(3))
    grown = [s.grow for s in steps]
    assert 0.4 < sum(grown) / len(grown) < 0.6
    _, steps = spy_runs(world, {"range": 0.2, "alternate": False}, range(3))
    assert {s.grow for s in steps} == {0}


def test_bias_probability_falls_on_failures_and_recovers() -> None:
    world = boxes_3d()
    planners, steps = spy_runs(world, {"range": 0.2, "elliptical_sampling": False}, range(3))
    settings = planners[0].ps
    bias = np.array([s.bias for s in steps])
    assert bias.min() < 0.25 * settings.bias_max, "a run of failed connections must lower the bias"
    low = int(np.argmin(bias))
    assert bias[low:].max() > 0.9 * settings.bias_max, "progress must restore the bias"
    _, constant = spy_runs(world, {"range": 0.2, "elliptical_sampling": False, "bias_smoothing": False}, range(2))
    assert {s.bias for s in constant} == {settings.bias_max}


def _in_ellipse(world: World, x: np.ndarray, factor: float) -> np.ndarray:
    c_min = float(np.linalg.norm(world.goal - world.start))
    focal = np.linalg.norm(x - world.start, axis=1) + np.linalg.norm(x - world.goal, axis=1)
    return np.asarray(focal <= factor * c_min * (1 + 1e-9))


def test_elliptical_targets_fill_the_restricted_ellipse_in_every_dimension() -> None:
    world = needle_7d()  # the 1.2 x c_min ellipse is ~1e-9 of the box: uniform targets never land in it
    params: dict[str, object] = {"range": 0.3, "dual_target": False, "ellipse_probability": 0.4}
    planners, steps = spy_runs(world, params, range(6))
    targets = np.array([s.target for s in steps])
    inside = _in_ellipse(world, targets, 1.2)
    assert 0.25 < inside.mean() < 0.55
    assert total(planners, "elliptical_samples") == int(inside.sum())
    rj = math.sqrt(1.2**2 - 1.0) / 2 * float(np.linalg.norm(world.goal - world.start))
    spread = targets[inside].std(axis=0)
    assert np.all(spread > 0.15 * rj), f"the ellipse must cover every joint, spread {spread}"
    _, steps = spy_runs(world, {**params, "elliptical_sampling": False}, range(3))
    assert not _in_ellipse(world, np.array([s.target for s in steps]), 1.2).any()


def _corrected(step: Step, reach: float) -> bool:
    """The node added is short of both the target and a full step: node correction moved it back."""
    if step.added is None:
        return False
    wanted = min(reach, float(np.linalg.norm(step.target - step.near)))
    return float(np.linalg.norm(step.added - step.near)) < wanted - 1e-9


@pytest.mark.parametrize("world_fn", [wall_2d, boxes_3d], ids=["wall2d", "boxes3d"])
def test_node_correction_keeps_the_free_half_of_a_colliding_step(world_fn: Any) -> None:
    world: World = world_fn()
    reach = 0.2
    planners, steps = spy_runs(world, {"range": reach}, range(4))
    corrected = [s for s in steps if _corrected(s, reach)]
    assert corrected, "no EXTEND step was corrected"
    assert total(planners, "corrections") == len(corrected)
    for s in corrected:  # depth 1: the midpoint of the steered step, and its edge is free
        assert s.added is not None
        d = float(np.linalg.norm(s.target - s.near))
        steered = s.near + (s.target - s.near) * min(1.0, reach / d)
        np.testing.assert_allclose(s.added, 0.5 * (s.near + steered), atol=1e-12)
        assert world.dense_edge_ok(s.near, s.added)
        assert not world.checker().check_motion(s.near, steered)
    planners, steps = spy_runs(world, {"range": reach, "node_correction": False}, range(3))
    assert not any(_corrected(s, reach) for s in steps) and total(planners, "corrections") == 0


def _is_subsequence(short: np.ndarray, long: np.ndarray) -> bool:
    it = iter(range(len(long)))
    return all(any(np.array_equal(row, long[j]) for j in it) for row in short)


@pytest.mark.parametrize("world_fn", [wall_2d, needle_7d], ids=["wall2d", "needle7d"])
def test_theta_cut_removes_waypoints_of_the_joined_path(world_fn: Any) -> None:
    world: World = world_fn()
    shortened = 0
    for seed in range(4):
        params: dict[str, object] = {"range": 0.2}
        cut, path_cut = spy_solve(world, params, seed)
        _, path_raw = spy_solve(world, {**params, "theta_cut": False}, seed)  # the same search
        assert cut.unsmoothed_path is not None
        np.testing.assert_array_equal(cut.unsmoothed_path, path_raw)
        assert _is_subsequence(path_cut, path_raw)
        np.testing.assert_array_equal(path_cut[[0, -1]], path_raw[[0, -1]])
        assert world.dense_path_ok(path_cut)
        stats = cut.last_stats
        assert stats is not None
        assert stats.counters.waypoints_cut == len(path_raw) - len(path_cut)
        assert stats.unsmoothed_cost == pytest.approx(path_length(path_raw))
        assert stats.best_cost == pytest.approx(path_length(path_cut))
        shortened += len(path_cut) < len(path_raw) and path_length(path_cut) < path_length(path_raw) - 1e-9
    assert shortened >= 2, f"θ-cut shortened only {shortened} of 4 paths"


def test_an_extend_that_lands_on_the_other_trees_node_connects() -> None:
    """Start and goal within one step in free space: a biased EXTEND lands exactly on the goal root,
    and the trees must be joined right there, in the first iteration, whatever the first target."""
    world = free(2)
    params: dict[str, object] = {"range": 1.0, "bias_smoothing": False, "bias_max": 0.9, "ellipse_probability": 0.0}
    landed = 0
    for seed in range(10):
        planner, path = spy_solve(world, params, seed)
        stats = planner.last_stats
        assert stats is not None and stats.iterations == 1, f"seed {seed}: {stats.iterations if stats else None}"
        if np.array_equal(planner.log[0].target, world.goal):
            landed += 1
            np.testing.assert_array_equal(path, np.vstack([world.start, world.goal]))  # the goal appears once
    assert landed >= 5


def test_connect_reaches_a_target_that_already_is_a_node() -> None:
    world = free(3)
    _, si = world.simple_setup()
    planner = BiRRT(si, BiRRTSettings(range=0.1), FunctionChecker(world.valid, world.lower, world.upper))
    planner.setup()
    tree = Tree(3)
    tree.add(np.full(3, 0.5), -1)
    i = tree.add(np.full(3, 0.55), 0)
    state, j, added = planner._connect(tree, np.full(3, 0.55))
    assert (state, j, added, len(tree)) == (GrowState.REACHED, i, 0, 2)


def test_counters_add_up() -> None:
    planners, _ = spy_runs(boxes_3d(), {"range": 0.2}, range(3))
    for planner in planners:
        stats = planner.last_stats
        assert stats is not None
        c = stats.counters
        assert c.extends == stats.iterations == len(planner.log)
        # skip_failed_target (default) redraws the repeats: they end up elliptical or uniform targets
        assert (c.biased_targets - c.biased_repeats) + c.elliptical_samples + c.uniform_samples == c.extends
        assert c.connects == c.extends - c.extends_trapped
        assert c.connect_nodes > 0 and c.rewires == c.informed_samples == c.goal_samples == 0
