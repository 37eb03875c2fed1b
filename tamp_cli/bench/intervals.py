"""Confidence intervals of the benchmark's statistics: Wilson score intervals for success rates and
percentile-bootstrap intervals for medians and means.

* Wilson: E. B. Wilson, "Probable Inference, the Law of Succession, and Statistical Inference", Journal of
  the American Statistical Association 22(158):209-212, 1927, doi:10.1080/01621459.1927.10502953. Unlike the
  normal approximation it stays inside [0, 1] and is sensible at 0 or n successes.
* Bootstrap: B. Efron, "Bootstrap Methods: Another Look at the Jackknife", The Annals of Statistics 7(1):1-26,
  1979, doi:10.1214/aos/1176344552. The resampling is seeded, so the same runs give the same interval.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["BOOTSTRAP_RESAMPLES", "Z95", "bootstrap_mean_interval", "bootstrap_median_interval", "wilson_interval"]

#: The two-sided 95 % normal quantile.
Z95 = 1.959963984540054
#: Resamples of :func:`bootstrap_median_interval`.
BOOTSTRAP_RESAMPLES = 2000


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """The Wilson score interval of a success rate ``successes / n`` (None when ``n`` is 0)."""
    if n <= 0:
        return None
    if not 0 <= successes <= n:
        raise ValueError(f"`successes` must be within [0, {n}], got {successes}")
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def bootstrap_median_interval(
    values: Sequence[float], level: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = 0
) -> tuple[float, float] | None:
    """The percentile-bootstrap interval of the median of ``values`` (None for no values)."""
    return _bootstrap(values, "median", level, resamples, seed)


def bootstrap_mean_interval(
    values: Sequence[float], level: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = 0
) -> tuple[float, float] | None:
    """The percentile-bootstrap interval of the mean of ``values`` (None for no values)."""
    return _bootstrap(values, "mean", level, resamples, seed)


def _bootstrap(
    values: Sequence[float], statistic: str, level: float, resamples: int, seed: int
) -> tuple[float, float] | None:
    data = np.asarray(values, dtype=np.float64)
    if data.size == 0:
        return None
    if data.size == 1:
        return float(data[0]), float(data[0])
    rng = np.random.default_rng(seed)
    samples = data[rng.integers(0, data.size, (resamples, data.size))]
    stats = np.median(samples, axis=1) if statistic == "median" else np.mean(samples, axis=1)
    alpha = (1.0 - level) / 2.0
    lo, hi = np.quantile(stats, [alpha, 1.0 - alpha])
    return float(lo), float(hi)
