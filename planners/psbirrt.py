"""PSBi-RRT: RRT-Connect with dual-target bias, a smoothed bias probability, restricted elliptical
sampling, node correction and θ-cut path optimization, each switchable for ablations.

Reference: the team's source paper describes PSBi-RRT only in words ("dual-target bias sampling, node
correction, and θ-cut mechanisms", "elliptical sampling", "restricted sampling", "alternates bidirectional
tree growth"); the original PSBi-RRT paper could not be found. This module is our **interpretation**;
docs/planners.md lists each choice and its reason:

* dual-target bias: with probability ``p_b`` a tree extends toward the *newest node of the other tree*
  (each tree has its own moving target; never the start/goal midpoint);
* skip failed target: after a CONNECT that failed to reach the other tree's newest node, a biased draw
  for the tree that tried would aim at that same node again (same nearest node, same blocked step); it is
  redrawn from the unbiased share instead;
* bias smoothing: ``p_b = bias_min + (bias_max - bias_min) / (1 + exp((f - bias_midpoint) / bias_width))``
  where ``f`` counts consecutive iterations whose CONNECT added no node; progress resets ``f`` to 0;
* restricted elliptical sampling: with probability ``ellipse_probability`` the target is drawn uniformly
  from the prolate hyperspheroid with foci start and goal and ``c_best = ellipse_factor * c_min``, in all
  dimensions and rotated onto the start->goal line; the remaining probability samples the whole box, which
  keeps the planner probabilistically complete;
* node correction: an EXTEND step whose edge collides is moved back along its segment toward the last
  collision-free point, by ``correction_depth`` bisection rounds (default 1: its midpoint, if the edge
  there is free); CONNECT steps stay plain RRT-Connect steps;
* θ-cut: collision-checked waypoint removal (:func:`planners.smoothing.theta_cut`);
* alternating growth: the two trees swap roles every iteration (RRT-Connect).

With ``dual_target``, ``elliptical_sampling``, ``node_correction`` and ``theta_cut`` off (``alternate``
on) the planner is exactly :class:`~planners.birrt.BiRRT`: same seed, same path. Ablations are comparable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from planners.base import Query
from planners.birrt import BiRRT, GrowState
from planners.checker import MotionChecker
from planners.sampling import InformedSampler
from planners.settings import PlannerSettings, setting
from planners.smoothing import theta_cut

__all__ = ["PSBiRRT", "PSBiRRTSettings", "smoothed_bias"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PSBiRRTSettings(PlannerSettings):
    """Settings of :class:`PSBiRRT` (plus ``range``, ``max_iterations``, ``seed``)."""

    dual_target: bool = setting(True, "mechanism: bias each tree toward the other tree's newest node")
    bias_smoothing: bool = setting(
        True,
        "mechanism: sigmoid schedule of the bias probability on "
        "consecutive connection failures (off: constant bias_max)",
    )
    skip_failed_target: bool = setting(
        True,
        "mechanism: a biased draw aimed at the very node the previous CONNECT just failed to reach "
        "is redrawn from the unbiased share (elliptical or uniform)",
    )
    elliptical_sampling: bool = setting(True, "mechanism: restricted sampling in the start-goal PHS")
    node_correction: bool = setting(
        True,
        "mechanism: move a colliding EXTEND step back along its segment to a "
        "collision-free point (bisection, see correction_depth)",
    )
    theta_cut: bool = setting(True, "mechanism: collision-checked θ-cut of the final path")
    alternate: bool = setting(
        True,
        "mechanism: swap the trees every iteration (off: only the start tree extends; the goal tree grows by CONNECT)",
    )
    bias_max: float = setting(
        0.5, "bias probability with no recent failure (the constant when bias_smoothing is off)", low=0.0, high=1.0
    )
    bias_min: float = setting(0.05, "bias probability after many consecutive failures", low=0.0, high=1.0)
    bias_midpoint: float = setting(
        20.0, "consecutive failures at which the bias is halfway between bias_max and bias_min", low=0.0
    )
    bias_width: float = setting(5.0, "sigmoid width [failures]", low=0.0, low_open=True)
    ellipse_factor: float = setting(
        1.2, "λ: the PHS transverse diameter is λ x the start-goal distance", low=1.0, high=100.0
    )
    ellipse_probability: float = setting(0.3, "probability of an elliptical sample", low=0.0, high=1.0)
    theta_threshold: float = setting(
        math.pi / 4, "θ-cut drops a waypoint whose turning angle is <= this [rad]", low=0.0, high=math.pi
    )
    correction_depth: int = setting(
        1,
        "node correction: bisection rounds toward the last collision-free "
        "point of a colliding step (1 = retreat to its midpoint)",
        low=1,
        high=64,
    )
    correction_min_fraction: float = setting(
        0.05, "node correction keeps a shortened step only if it is >= this fraction of range", low=0.0, high=1.0
    )

    def _check_consistency(self) -> None:
        from planners.errors import PlannerSettingsError

        if self.bias_min > self.bias_max:
            raise PlannerSettingsError(f"`bias_min` must be <= `bias_max`, got {self.bias_min!r} > {self.bias_max!r}")
        if self.bias_max + self.ellipse_probability >= 1.0:
            raise PlannerSettingsError(
                "`bias_max` + `ellipse_probability` must be < 1 so uniform samples keep the planner "
                f"complete, got {self.bias_max!r} + {self.ellipse_probability!r}"
            )


def smoothed_bias(failures: int, bias_min: float, bias_max: float, midpoint: float, width: float) -> float:
    """The sigmoid bias schedule: ``bias_max`` at 0 failures, falling smoothly to ``bias_min``."""
    z = (failures - midpoint) / width
    if z > 50.0:
        return bias_min
    return bias_min + (bias_max - bias_min) / (1.0 + math.exp(z))


class PSBiRRT(BiRRT):
    """PSBi-RRT (our interpretation; see the module docstring and docs/planners.md). Built on
    RRT-Connect: Kuffner & LaValle, ICRA 2000, doi:10.1109/ROBOT.2000.844730; elliptical sampling after
    Gammell et al., IROS 2014, doi:10.1109/IROS.2014.6942976."""

    NAME: ClassVar[str] = "psbirrt"
    Settings: ClassVar[type[PlannerSettings]] = PSBiRRTSettings

    def __init__(self, si: Any, settings: PlannerSettings | None = None, checker: MotionChecker | None = None) -> None:
        super().__init__(si, settings, checker)
        s = self.settings
        assert isinstance(s, PSBiRRTSettings)
        self.ps: PSBiRRTSettings = s
        self._alternate = s.alternate
        self._failures = 0
        self._informed: InformedSampler | None = None

    @property
    def bias_probability(self) -> float:
        """The current dual-target bias probability."""
        s = self.ps
        if not s.dual_target:
            return 0.0
        if not s.bias_smoothing:
            return s.bias_max
        return smoothed_bias(self._failures, s.bias_min, s.bias_max, s.bias_midpoint, s.bias_width)

    def _prepare(self, query: Query) -> None:
        super()._prepare(query)
        assert self.checker is not None
        self._failures = 0
        self._informed = None
        s = self.ps
        if s.elliptical_sampling and s.ellipse_probability > 0.0:
            informed = InformedSampler(
                query.starts[0], query.goals[0], self.checker.lower, self.checker.upper, self._rng
            )
            if informed.c_min > 0.0:
                informed.set_c_best(s.ellipse_factor * informed.c_min)
                self._informed = informed

    def _target(self, grow: int) -> FloatArray:
        s = self.ps
        if not s.dual_target and self._informed is None:
            return super()._target(grow)  # no random draw: identical stream to BiRRT
        u = self._rng.random()
        p_bias = self.bias_probability
        if u < p_bias:
            other = self.trees[1 - grow]
            newest = len(other) - 1
            self.counters.biased_targets += 1
            repeat = self.failed_connect == (grow, newest)
            if repeat:
                self.counters.biased_repeats += 1
            if not (repeat and s.skip_failed_target):
                target: FloatArray = other.q[newest]
                return target
            # Its EXTEND would retry the blocked step of that CONNECT (same nearest node, same direction).
            u = p_bias + (1.0 - p_bias) * self._rng.random()
        if self._informed is not None and u < p_bias + s.ellipse_probability:
            x = self._informed.sample()
            if x is not None:
                self.counters.elliptical_samples += 1
                return x
        return super()._target(grow)

    def _advance(self, q_near: FloatArray, q_new: FloatArray, extending: bool) -> FloatArray | None:
        """Node correction (EXTEND steps only). If the edge q_near -> q_new collides, bisect the segment
        for its last collision-free point: ``correction_depth`` rounds, each checking only the new piece
        beyond the validated prefix. Returns the farthest validated point, or None if it is shorter than
        ``correction_min_fraction * range``. CONNECT keeps RRT-Connect's plain fail-fast step."""
        if not (self.ps.node_correction and extending):
            return super()._advance(q_near, q_new, extending)
        check = self.checker.check_motion if self.checker is not None else None
        assert check is not None
        if check(q_near, q_new):
            return q_new
        delta = q_new - q_near
        lo, hi = 0.0, 1.0  # the edge to lo is validated; the edge to hi is known to collide
        q_lo = q_near
        for _ in range(self.ps.correction_depth):
            mid = 0.5 * (lo + hi)
            q_mid = q_near + mid * delta
            if check(q_lo, q_mid):
                lo, q_lo = mid, q_mid
            else:
                hi = mid
        if lo <= 0.0:
            return None
        d = math.sqrt(float(delta @ delta))
        if lo * d < self.ps.correction_min_fraction * self._range:
            return None
        self.counters.corrections += 1
        return q_lo

    def _after_iteration(self, extended: GrowState, connect_steps: int) -> None:
        self._failures = 0 if connect_steps > 0 else self._failures + 1

    def _postprocess(self, path: FloatArray) -> FloatArray:
        """θ-cut of the joined path; the joined path is kept as :attr:`unsmoothed_path`."""
        if not self.ps.theta_cut:
            return path
        assert self.checker is not None
        self.unsmoothed_path = path
        cut = theta_cut(path, self.ps.theta_threshold, self.checker.check_motion)
        self.counters.waypoints_cut += len(path) - len(cut)
        return cut
