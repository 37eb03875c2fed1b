"""A search tree in preallocated numpy arrays, with vectorized nearest-neighbour queries.

Layout (``capacity`` rows, the first ``n`` used; capacity doubles when full):

* ``q``: (capacity, dof) float64 configurations [rad]
* ``parent``: (capacity,) int64 parent index, ``-1`` for a root
* ``cost``: (capacity,) float64 cost-to-root (path length [rad]); roots have cost 0
* ``sqnorm``: (capacity,) float64 ``|q|^2``, so nearest queries are one matrix-vector product
* ``children``: per-node child lists (only when ``track_children``), for descendant cost updates

A tree may hold several roots (several start or goal states).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["Tree", "distance", "path_length"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class Tree:
    """Search tree over ``dof``-dimensional configurations."""

    def __init__(self, dof: int, capacity: int = 256, *, track_children: bool = False) -> None:
        if dof < 1 or capacity < 1:
            raise ValueError(f"`dof` and `capacity` must be >= 1, got {dof} and {capacity}")
        self.dof = dof
        self.n = 0
        self.q: FloatArray = np.empty((capacity, dof), dtype=np.float64)
        self.parent: IntArray = np.empty(capacity, dtype=np.int64)
        self.cost: FloatArray = np.empty(capacity, dtype=np.float64)
        self.sqnorm: FloatArray = np.empty(capacity, dtype=np.float64)
        self.children: list[list[int]] | None = [] if track_children else None

    @property
    def capacity(self) -> int:
        return int(self.q.shape[0])

    def __len__(self) -> int:
        return self.n

    def _grow(self) -> None:
        cap = 2 * self.capacity
        n = self.n
        for name in ("q", "parent", "cost", "sqnorm"):
            old = getattr(self, name)
            new = np.empty((cap, *old.shape[1:]), dtype=old.dtype)
            new[:n] = old[:n]
            setattr(self, name, new)

    def add(self, q: FloatArray, parent: int, cost: float = 0.0) -> int:
        """Append configuration ``q`` (copied) with ``parent`` (-1 for a root); return its index."""
        if self.n == self.capacity:
            self._grow()
        i = self.n
        self.q[i] = q
        self.parent[i] = parent
        self.cost[i] = cost
        row = self.q[i]
        self.sqnorm[i] = float(row @ row)
        if self.children is not None:
            self.children.append([])
            if parent >= 0:
                self.children[parent].append(i)
        self.n = i + 1
        return i

    def nearest(self, x: FloatArray) -> int:
        """Index of the node closest to ``x`` (L2)."""
        n = self.n
        return int(np.argmin(self.sqnorm[:n] - 2.0 * (self.q[:n] @ x)))

    def distances(self, x: FloatArray) -> FloatArray:
        """(n,) exact L2 distances from every node to ``x``."""
        diff = self.q[: self.n] - x
        return np.asarray(np.sqrt(np.einsum("ij,ij->i", diff, diff)), dtype=np.float64)

    def within(self, x: FloatArray, radius: float) -> tuple[IntArray, FloatArray]:
        """Indices of nodes with distance <= ``radius`` from ``x``, and their exact distances."""
        n = self.n
        approx = self.sqnorm[:n] - 2.0 * (self.q[:n] @ x) + float(x @ x)
        idx = np.flatnonzero(approx <= radius * radius * (1.0 + 1e-9) + 1e-12)
        if idx.size == 0:
            return idx.astype(np.int64), np.empty(0)
        diff = self.q[idx] - x
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        keep = dist <= radius
        return idx[keep].astype(np.int64), dist[keep]

    def k_nearest(self, x: FloatArray, k: int) -> tuple[IntArray, FloatArray]:
        """The ``k`` nodes closest to ``x`` (all if k >= n), unsorted, with their exact distances."""
        n = self.n
        if k >= n:
            idx = np.arange(n, dtype=np.int64)
        else:
            approx = self.sqnorm[:n] - 2.0 * (self.q[:n] @ x)
            idx = np.argpartition(approx, k - 1)[:k].astype(np.int64)
        diff = self.q[idx] - x
        return idx, np.sqrt(np.einsum("ij,ij->i", diff, diff))

    def branch(self, i: int) -> list[int]:
        """Indices from node ``i`` up to its root (inclusive), ``i`` first."""
        out = []
        parent = self.parent
        while i >= 0:
            out.append(i)
            i = int(parent[i])
        return out

    def reparent(self, i: int, new_parent: int, new_cost: float) -> int:
        """Make ``new_parent`` the parent of ``i`` with cost ``new_cost`` and lower the cost of every
        descendant of ``i`` by the same amount. Needs ``track_children``. Returns the number of nodes whose
        cost changed."""
        if self.children is None:
            raise RuntimeError("reparent() needs a tree built with track_children=True")
        old_parent = int(self.parent[i])
        if old_parent >= 0:
            self.children[old_parent].remove(i)
        self.children[new_parent].append(i)
        self.parent[i] = new_parent
        delta = float(self.cost[i]) - new_cost
        self.cost[i] = new_cost
        children = self.children
        stack = list(children[i])
        if not stack:
            return 1
        subtree = []
        while stack:
            j = stack.pop()
            subtree.append(j)
            stack.extend(children[j])
        self.cost[np.asarray(subtree, dtype=np.int64)] -= delta
        return 1 + len(subtree)

    def edges(self) -> tuple[IntArray, IntArray]:
        """(parent, child) index arrays of every tree edge."""
        child = np.flatnonzero(self.parent[: self.n] >= 0).astype(np.int64)
        return self.parent[child].copy(), child

    def edge_lengths(self) -> FloatArray:
        """(m,) length of every edge, in the order of :meth:`edges`."""
        parent, child = self.edges()
        diff = self.q[child] - self.q[parent]
        return np.asarray(np.sqrt(np.einsum("ij,ij->i", diff, diff)), dtype=np.float64)


def path_length(path: FloatArray) -> float:
    """Sum of segment lengths of a (m, dof) waypoint array [rad]."""
    if len(path) < 2:
        return 0.0
    diff = np.diff(path, axis=0)
    return float(np.sqrt(np.einsum("ij,ij->i", diff, diff)).sum())


def distance(a: FloatArray, b: FloatArray) -> float:
    """L2 distance between two configurations."""
    d = a - b
    return math.sqrt(float(d @ d))
