"""Lazy (delayed) collision checking of RRT* and Bi-RRT*, and the star planners' default ``range``.

Lazy and eager checking pick the same parent (the cheapest collision-free one) and the same connection
(the cheapest collision-free one that beats ``c_best``), so with one seed they build the same trees; lazy
checking only skips the checks that cannot change the outcome.
"""

from __future__ import annotations

import numpy as np
import pytest
from planner_toyworlds import World, boxes_3d, free, solution_array, wall_2d

from planners import (
    BiRRTSettings,
    BiRRTstarSettings,
    PlannerSettingsError,
    PSBiRRTSettings,
    RRTstarSettings,
    make_planner,
)

STAR = ["rrtstar", "birrtstar"]
STAR_SETTINGS = [RRTstarSettings, BiRRTstarSettings]


def _solve(name: str, world: World, lazy: bool, seed: int) -> tuple[np.ndarray, object]:
    ss, si = world.simple_setup()
    iterations = 600 if world.dof == 2 else 1500
    params = {"range": 0.2, "max_iterations": iterations, "delay_collision_checking": lazy}
    planner = make_planner(name, si, params, checker=world.checker(), seed=seed)
    ss.setPlanner(planner)
    ss.solve(20.0)
    assert ss.haveExactSolutionPath(), f"{name} lazy={lazy} seed {seed}"
    return solution_array(ss), planner


@pytest.mark.parametrize("cls", STAR_SETTINGS)
def test_delay_collision_checking_validation(cls: type[RRTstarSettings | BiRRTstarSettings]) -> None:
    assert cls().delay_collision_checking is True  # OMPL's default
    assert cls.from_params({"delay_collision_checking": "off"}).delay_collision_checking is False
    with pytest.raises(PlannerSettingsError, match="`delay_collision_checking` must be a boolean, got 1"):
        cls(delay_collision_checking=1)  # type: ignore[arg-type]
    with pytest.raises(PlannerSettingsError, match="`delay_collision_checking` must be a boolean"):
        cls.from_params({"delay_collision_checking": "sometimes"})


@pytest.mark.parametrize("name", STAR)
@pytest.mark.parametrize("world_fn", [wall_2d, boxes_3d], ids=["wall2d", "boxes3d"])
def test_lazy_and_eager_build_the_same_valid_trees_lazy_checks_less(name: str, world_fn: object) -> None:
    world: World = world_fn()  # type: ignore[operator]
    path_lazy, lazy = _solve(name, world, lazy=True, seed=5)
    path_eager, eager = _solve(name, world, lazy=False, seed=5)
    for path, planner in ((path_lazy, lazy), (path_eager, eager)):
        assert world.dense_path_ok(path), "a path edge fails the dense check"
        for tree in planner.trees:  # type: ignore[attr-defined]
            parents, children = tree.edges()
            for p, c in zip(parents, children, strict=True):
                assert world.dense_edge_ok(tree.q[p], tree.q[c]), "a tree edge fails the dense check"
            np.testing.assert_allclose(tree.cost[children], tree.cost[parents] + tree.edge_lengths(), atol=1e-9)
    np.testing.assert_array_equal(path_lazy, path_eager)
    for a, b in zip(lazy.trees, eager.trees, strict=True):  # type: ignore[attr-defined]
        assert len(a) == len(b)
        np.testing.assert_array_equal(a.parent[: len(a)], b.parent[: len(b)])
    n_lazy, n_eager = lazy.last_stats.n_checks, eager.last_stats.n_checks  # type: ignore[attr-defined]
    assert n_lazy < 0.9 * n_eager, f"lazy {n_lazy} vs eager {n_eager} state checks"


@pytest.mark.parametrize("name", ["rrtstar", "birrtstar", "birrt", "psbirrt"])
def test_default_range(name: str) -> None:
    """Every planner's default step is OMPL's 0.2 x extent (as RRTConnect and RRTstar, for fair
    comparisons). An explicit ``range`` always wins."""
    world = free(7)
    _, si = world.simple_setup()
    planner = make_planner(name, si, checker=world.checker(0.02))
    planner.setup()
    extent = float(np.linalg.norm(world.upper - world.lower))
    assert planner.range == pytest.approx(0.2 * extent)  # type: ignore[attr-defined]
    explicit = make_planner(name, si, {"range": 0.7}, checker=world.checker(0.02))
    explicit.setup()
    assert explicit.range == pytest.approx(0.7)  # type: ignore[attr-defined]


def test_star_defaults_are_ompls() -> None:
    for cls in STAR_SETTINGS:
        (info,) = (p for p in cls.describe() if p.name == "range")
        assert info.default is None and "0.2 x the space's maximum extent" in info.doc
        defaults = cls()
        assert defaults.use_k_nearest and defaults.delay_collision_checking and defaults.rewire_factor == 1.1
        assert defaults.rewire_range is None and defaults.resolve_range(13.04, 0.01) == pytest.approx(0.2 * 13.04)
    assert RRTstarSettings().goal_bias == 0.05
    assert BiRRTSettings().resolve_range(13.04, 0.01) == pytest.approx(0.2 * 13.04)
    assert PSBiRRTSettings().resolve_range(13.04, 0.01) == pytest.approx(0.2 * 13.04)
