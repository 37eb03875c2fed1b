"""The star planners' mechanisms on trees built by hand (choose-parent, rewiring with descendant costs,
Bi-RRT*'s connection) and in real searches (informed sampling after the first solution, both trees grown)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from planner_toyworlds import World, free, long_queries, spheres_7d, wall_2d

from planners import BiRRTstarSettings, FunctionChecker, make_planner
from planners.birrtstar import BiRRTstar
from planners.rrtstar import rewiring_constants, star_extend
from planners.sampling import InformedSampler, UniformSampler, phs_measure
from planners.tree import Tree

LOWER, UPPER = np.zeros(2), np.ones(2)


X = np.array([0.5, 0.9])  # the sample each hand-built tree is extended toward
E = np.array([0.8, 0.9])


def _chain_tree() -> Tree:
    """Root r = (0, 0); an expensive branch r -> a = (0, 1) -> b = (0.5, 1) -> d = (0.5, 1.45), and
    a -> e = (0.8, 0.9); a cheap node c = (0.45, 0.55) straight off the root. Seen from X, b is the nearest
    node (0.1), e is 0.3 away, c 0.35 away, and a and d lie outside the 0.5 rewiring radius."""
    tree = Tree(2, track_children=True)
    tree.add(np.array([0.0, 0.0]), -1)  # 0: r
    tree.add(np.array([0.0, 1.0]), 0, 1.0)  # 1: a
    tree.add(np.array([0.5, 1.0]), 1, 1.5)  # 2: b
    tree.add(np.array([0.5, 1.45]), 2, 1.95)  # 3: d, b's child
    tree.add(np.array([0.45, 0.55]), 0, math.hypot(0.45, 0.55))  # 4: c
    tree.add(E, 1, 1.0 + math.hypot(0.8, 0.1))  # 5: e
    return tree


def _checker(blocked: list[tuple[np.ndarray, np.ndarray]] | None = None) -> Any:
    """Free unit square, except straight edges that pass through the small discs of ``blocked``."""
    discs = [c for c, _ in blocked or []]

    def valid(q: np.ndarray) -> bool:
        return all(float(np.linalg.norm(q - c)) > 0.02 for c in discs)

    return FunctionChecker(valid, LOWER, UPPER, resolution=0.005).check_motion


def _extend(tree: Tree, check: Any, lazy: bool) -> Any:
    k_rrt, r_rrt = rewiring_constants(LOWER, UPPER, 1.1)
    return star_extend(tree, X, 0.5, check, use_k=False, k_rrt=k_rrt, r_rrt=r_rrt, lazy=lazy)


@pytest.mark.parametrize("lazy", [True, False])
def test_new_node_takes_its_cheapest_parent_and_rewires_through_it(lazy: bool) -> None:
    tree = _chain_tree()
    ext = _extend(tree, _checker(), lazy)
    assert ext is not None
    i = ext.i_new
    assert tree.parent[i] == 4 and ext.parent_changed, "the cheapest parent is c, not the nearest node b"
    assert tree.cost[i] == pytest.approx(tree.cost[4] + math.hypot(0.05, 0.35))
    assert ext.rewired == 2 and tree.parent[2] == i and tree.parent[5] == i, "b and e are cheaper through it"
    assert tree.cost[2] == pytest.approx(tree.cost[i] + 0.1)
    assert tree.cost[5] == pytest.approx(tree.cost[i] + 0.3)
    assert tree.cost[3] == pytest.approx(tree.cost[2] + 0.45), "the rewired node's child must get cheaper too"
    parents, children = tree.edges()
    np.testing.assert_allclose(tree.cost[children], tree.cost[parents] + tree.edge_lengths(), atol=1e-12)


@pytest.mark.parametrize("lazy", [True, False])
def test_blocked_edges_are_neither_parents_nor_rewires(lazy: bool) -> None:
    block_parent = [(0.5 * (X + np.array([0.45, 0.55])), X)]  # a disc on the edge c -> X
    tree = _chain_tree()
    ext = _extend(tree, _checker(block_parent), lazy)
    assert ext is not None and tree.parent[ext.i_new] == 2 and not ext.parent_changed
    block_rewire = [(0.5 * (X + E), X)]  # a disc on the edge X -> e
    tree = _chain_tree()
    cost_e = float(tree.cost[5])
    ext = _extend(tree, _checker(block_rewire), lazy)
    assert ext is not None and tree.parent[ext.i_new] == 4
    assert ext.rewired == 1 and tree.parent[2] == ext.i_new
    assert tree.parent[5] == 1 and tree.cost[5] == pytest.approx(cost_e), "e must keep its parent"


def test_birrtstar_connects_through_the_cheapest_neighbour_not_the_nearest() -> None:
    world = free(2)
    _, si = world.simple_setup()
    planner = BiRRTstar(si, BiRRTstarSettings(range=0.2), FunctionChecker(world.valid, LOWER, UPPER))
    planner.setup()
    start_tree = Tree(2, track_children=True)
    start_tree.add(np.array([0.0, 0.0]), -1)
    i_new = start_tree.add(np.array([0.5, 0.5]), 0, math.hypot(0.5, 0.5))
    goal_tree = Tree(2, track_children=True)
    goal_tree.add(np.array([1.0, 1.0]), -1)
    far = goal_tree.add(np.array([0.0, 1.0]), 0, 1.0)
    nearest = goal_tree.add(np.array([0.55, 0.5]), far, 1.0 + math.hypot(0.55, 0.5))  # 0.05 away, costly
    cheap = goal_tree.add(np.array([0.6, 0.6]), 0, math.hypot(0.4, 0.4))  # 0.14 away, cheap
    assert goal_tree.nearest(start_tree.q[i_new]) == nearest
    k_rrt, r_rrt = rewiring_constants(LOWER, UPPER, 1.1)
    link = planner._connect(start_tree, goal_tree, i_new, math.inf, k_rrt, r_rrt)
    assert link is not None and link[0] == cheap
    assert link[1] == pytest.approx(math.hypot(0.1, 0.1))
    assert planner._connect(start_tree, goal_tree, i_new, 0.5, k_rrt, r_rrt) is None, "must beat c_best"


class SpyBiRRTstar(BiRRTstar):
    """Bi-RRT* that records every sample it draws with the best cost at that moment."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.samples: list[tuple[np.ndarray, float]] = []

    def _sample(
        self, uniform: UniformSampler, informed: InformedSampler | None, trees: list[Tree], best: float
    ) -> np.ndarray | None:
        x = super()._sample(uniform, informed, trees, best)
        if x is not None:
            self.samples.append((np.array(x, copy=True), best))
        return x


def _spy_birrtstar(world: World, params: dict[str, object], seed: int) -> SpyBiRRTstar:
    ss, si = world.simple_setup()
    settings = BiRRTstarSettings.from_params(params, seed=seed)
    planner = SpyBiRRTstar(si, settings, world.checker())  # type: ignore[arg-type]
    ss.setPlanner(planner)
    ss.solve(10.0)
    assert ss.haveExactSolutionPath()
    return planner


@pytest.mark.parametrize("dof", [3, 4])
def test_informed_sampling_draws_only_samples_that_can_improve_the_solution(dof: int) -> None:
    world = free(dof)
    planner = _spy_birrtstar(world, {"range": 0.2, "max_iterations": 500}, seed=2)
    stats = planner.last_stats
    assert stats is not None
    after = [(x, best) for x, best in planner.samples if math.isfinite(best)]
    assert len(after) > 100
    for x, best in after:
        assert np.linalg.norm(x - world.start) + np.linalg.norm(x - world.goal) <= best * (1 + 1e-9)
    assert stats.counters.informed_samples == len(after)
    c_min = float(np.linalg.norm(world.goal - world.start))
    box = float(np.prod(world.upper - world.lower))
    assert phs_measure(world.dof, c_min, after[-1][1]) < 0.6 * box, "uniform samples would fall outside"


def test_birrtstar_grows_and_rewires_both_trees() -> None:
    planner = _spy_birrtstar(wall_2d(), {"range": 0.2, "max_iterations": 600}, seed=1)
    stats = planner.last_stats
    assert stats is not None and min(stats.tree_sizes) > 100
    assert stats.counters.rewires > 0 and stats.counters.connections > 0
    for tree in planner.trees:
        assert np.any(tree.cost[: len(tree)] > 0) and np.count_nonzero(tree.parent[: len(tree)] < 0) == 1


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar"])
def test_star_planners_rewire_and_improve_at_their_defaults_in_7d(name: str) -> None:
    """At their default settings, in the Panda's 7-D joint box, the star planners rewire (before the
    defaults were OMPL's, a 0.15 rad step also capped the rewiring radius and RRT* never rewired) and
    their best cost falls after the first solution."""
    world = spheres_7d(radius=2.3)
    improved = 0
    for k, (start, goal) in enumerate(long_queries(world, 3, 4.0, seed=3)):
        ss, si = world.simple_setup(start, goal)
        planner = make_planner(name, si, {"max_iterations": 300}, checker=world.checker(), seed=k)
        ss.setPlanner(planner)
        ss.solve(20.0)
        assert ss.haveExactSolutionPath()
        stats = planner.last_stats
        assert stats.counters.rewires > 0 and stats.counters.parent_changes > 0, f"query {k}: {stats.counters}"
        improved += stats.counters.cost_improvements > 0
        assert stats.counters.cost_improvements == len(stats.best_cost_history) - 1
    assert improved >= 2, f"the best cost fell after the first solution in only {improved} of 3 runs"
