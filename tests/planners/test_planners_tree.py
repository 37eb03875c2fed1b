"""Tree arrays: nearest / radius / k-nearest against brute force, growth, and descendant cost updates."""

from __future__ import annotations

import numpy as np

from planners.tree import Tree, path_length


def _random_tree(n: int, dof: int, seed: int) -> Tree:
    rng = np.random.default_rng(seed)
    tree = Tree(dof, capacity=4, track_children=True)
    tree.add(rng.random(dof), -1)
    for _ in range(n - 1):
        q = rng.random(dof)
        p = int(rng.integers(len(tree)))
        tree.add(q, p, float(tree.cost[p] + np.linalg.norm(q - tree.q[p])))
    return tree


def test_queries_match_brute_force() -> None:
    tree = _random_tree(500, 7, seed=1)
    assert tree.capacity >= 500  # grew from 4 by doubling
    rng = np.random.default_rng(2)
    for _ in range(20):
        x = rng.random(7)
        d = np.linalg.norm(tree.q[: len(tree)] - x, axis=1)
        assert tree.nearest(x) == int(np.argmin(d))
        np.testing.assert_allclose(tree.distances(x), d)
        idx, dist = tree.within(x, 0.6)
        assert sorted(idx.tolist()) == np.flatnonzero(d <= 0.6).tolist()
        np.testing.assert_allclose(dist, d[idx])
        idx, dist = tree.k_nearest(x, 10)
        assert sorted(idx.tolist()) == sorted(np.argsort(d)[:10].tolist())
        np.testing.assert_allclose(dist, d[idx])
    idx, _ = tree.k_nearest(rng.random(7), 10_000)
    assert len(idx) == len(tree)


def test_reparent_updates_all_descendants() -> None:
    tree = Tree(1, track_children=True)
    root = tree.add(np.array([0.0]), -1)
    a = tree.add(np.array([1.0]), root, 1.0)
    b = tree.add(np.array([3.0]), a, 5.0)  # deliberately expensive edge a->b (cost 5)
    c = tree.add(np.array([4.0]), b, 6.0)
    d = tree.add(np.array([5.0]), c, 7.0)
    s = tree.add(np.array([2.0]), root, 2.0)
    changed = tree.reparent(b, s, 3.0)  # b via s: cost 3, so c, d drop by 2
    assert changed == 3
    np.testing.assert_allclose(tree.cost[: len(tree)], [0.0, 1.0, 3.0, 4.0, 5.0, 2.0])
    assert tree.parent[b] == s and b in tree.children[s] and b not in tree.children[a]  # type: ignore[index]
    assert tree.branch(d) == [d, c, b, s, root]
    parents, children = tree.edges()
    assert set(zip(parents.tolist(), children.tolist(), strict=True)) == {(0, 1), (5, 2), (2, 3), (3, 4), (0, 5)}


def test_path_length() -> None:
    assert path_length(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])) == 6.0
    assert path_length(np.zeros((1, 2))) == 0.0
