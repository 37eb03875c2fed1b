"""Samplers over a joint-space box: uniform, and the prolate hyperspheroid (PHS) informed sampler.

Both draw from a seeded ``numpy.random.Generator`` in batches (one numpy call per batch, not per sample),
so the per-iteration cost is an index increment. Returned rows are read-only views into the batch buffer;
copy them if you keep them.

The PHS follows Gammell, Srinivasa & Barfoot, "Informed RRT*: Optimal Sampling-based Path Planning Focused
via Direct Sampling of an Admissible Ellipsoidal Heuristic", IROS 2014, doi:10.1109/IROS.2014.6942976,
as OMPL's ``PathLengthDirectInfSampler`` does it: foci ``x_s``, ``x_g``, transverse diameter ``c_best``,
rotated onto the start->goal line in all dimensions.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["InformedSampler", "UniformSampler", "phs_measure", "rotation_to_world", "unit_ball_volume"]

FloatArray = NDArray[np.float64]


def unit_ball_volume(d: int) -> float:
    """Lebesgue measure of the unit ball in ``d`` dimensions, ``pi^(d/2) / Gamma(d/2 + 1)``."""
    return float(math.pi ** (d / 2.0)) / math.gamma(d / 2.0 + 1.0)


def phs_measure(d: int, c_min: float, c_best: float) -> float:
    """Measure of the PHS with focal distance ``c_min`` and transverse diameter ``c_best``."""
    if not math.isfinite(c_best):
        return math.inf
    r1 = c_best / 2.0
    rj = math.sqrt(max(c_best * c_best - c_min * c_min, 0.0)) / 2.0
    return r1 * rj ** (d - 1) * unit_ball_volume(d)


def rotation_to_world(a1: FloatArray) -> FloatArray:
    """An orthonormal (d, d) matrix whose first column is the unit vector ``a1`` (QR of [a1 | I])."""
    d = a1.shape[0]
    q, _ = np.linalg.qr(np.column_stack([a1, np.eye(d)]))
    q = q[:, :d]
    if float(q[:, 0] @ a1) < 0.0:  # QR fixes columns only up to sign; the ball is symmetric anyway
        q[:, 0] = -q[:, 0]
    return np.ascontiguousarray(q)


class UniformSampler:
    """Uniform samples in the box ``[lower, upper]``."""

    def __init__(self, lower: FloatArray, upper: FloatArray, rng: np.random.Generator, batch: int = 256) -> None:
        self.lower = np.asarray(lower, dtype=np.float64)
        self.span = np.asarray(upper, dtype=np.float64) - self.lower
        self.rng = rng
        self.batch = batch
        self._buf: FloatArray = np.empty((0, self.lower.shape[0]))
        self._i = 0

    def sample(self) -> FloatArray:
        if self._i >= self._buf.shape[0]:
            self._buf = self.lower + self.rng.random((self.batch, self.lower.shape[0])) * self.span
            self._buf.setflags(write=False)
            self._i = 0
        row: FloatArray = self._buf[self._i]
        self._i += 1
        return row


class InformedSampler:
    """Uniform samples from the informed set ``{x : |x - x_s| + |x - x_g| <= c_best}`` within the box.

    Mirrors OMPL's ``PathLengthDirectInfSampler``: with ``c_best = inf`` it samples the box uniformly; if
    the PHS is larger than the box it samples the box and rejects points outside the PHS; otherwise it
    samples the PHS directly and rejects points outside the box. :meth:`sample` returns ``None`` when
    ``max_attempts`` candidates were all rejected (the caller then skips the iteration or falls back).
    """

    def __init__(
        self,
        x_s: FloatArray,
        x_g: FloatArray,
        lower: FloatArray,
        upper: FloatArray,
        rng: np.random.Generator,
        *,
        batch: int = 64,
        max_attempts: int = 100,
    ) -> None:
        self.x_s = np.asarray(x_s, dtype=np.float64).copy()
        self.x_g = np.asarray(x_g, dtype=np.float64).copy()
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        self.rng = rng
        self.batch = batch
        self.max_attempts = max_attempts
        self.dim = self.x_s.shape[0]
        self.center = 0.5 * (self.x_s + self.x_g)
        diff = self.x_g - self.x_s
        self.c_min = math.sqrt(float(diff @ diff))
        if self.c_min > 0.0:
            self.rotation = rotation_to_world(diff / self.c_min)
        else:  # coincident foci: the PHS is a ball
            self.rotation = np.eye(self.dim)
        self.box_measure = float(np.prod(self.upper - self.lower))
        self._uniform = UniformSampler(self.lower, self.upper, rng, batch=batch)
        self._c_best = math.inf
        self._transform: FloatArray = np.eye(self.dim)
        self._buf: FloatArray = np.empty((0, self.dim))
        self._i = 0
        #: Candidates drawn and rejected so far (outside the box, or outside the PHS), cumulative.
        self.n_rejected = 0

    @property
    def c_best(self) -> float:
        return self._c_best

    def set_c_best(self, c_best: float) -> None:
        """Set the transverse diameter (a path cost); values below ``c_min`` are clamped to ``c_min``."""
        c_best = max(float(c_best), self.c_min)
        if c_best == self._c_best:
            return
        self._c_best = c_best
        self._buf = np.empty((0, self.dim))
        self._i = 0
        if math.isfinite(c_best):
            r1 = c_best / 2.0
            rj = math.sqrt(max(c_best * c_best - self.c_min * self.c_min, 0.0)) / 2.0
            radii = np.full(self.dim, rj)
            radii[0] = r1
            self._transform = self.rotation * radii  # C @ diag(radii)

    @property
    def direct(self) -> bool:
        """True if the PHS is sampled directly (it is smaller than the box)."""
        return math.isfinite(self._c_best) and phs_measure(self.dim, self.c_min, self._c_best) < self.box_measure

    def in_phs(self, x: FloatArray) -> NDArray[np.bool_]:
        """Focal-sum test for a (m, dim) array."""
        ds = np.sqrt(np.einsum("ij,ij->i", x - self.x_s, x - self.x_s))
        dg = np.sqrt(np.einsum("ij,ij->i", x - self.x_g, x - self.x_g))
        return np.asarray(ds + dg <= self._c_best * (1.0 + 1e-12))

    def sample_phs(self, m: int) -> FloatArray:
        """``m`` uniform samples from the whole PHS (no box rejection); needs a finite ``c_best``."""
        z = self.rng.standard_normal((m, self.dim))
        z /= np.linalg.norm(z, axis=1, keepdims=True)
        z *= self.rng.random((m, 1)) ** (1.0 / self.dim)
        return np.asarray(z @ self._transform.T + self.center)

    def _refill(self) -> None:
        if self.direct:
            cand = self.sample_phs(self.batch)
            ok = np.all((cand >= self.lower) & (cand <= self.upper), axis=1)
        else:
            cand = self.lower + self.rng.random((self.batch, self.dim)) * (self.upper - self.lower)
            ok = self.in_phs(cand)
        self._buf = cand[ok]
        self.n_rejected += int(ok.size - np.count_nonzero(ok))
        self._buf.setflags(write=False)
        self._i = 0

    def sample(self) -> FloatArray | None:
        if not math.isfinite(self._c_best):
            return self._uniform.sample()
        drawn = 0
        while self._i >= self._buf.shape[0]:
            if drawn >= self.max_attempts:
                return None
            self._refill()
            drawn += self.batch
        row: FloatArray = self._buf[self._i]
        self._i += 1
        return row
