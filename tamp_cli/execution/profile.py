"""Time parameterization of a piecewise-linear joint path: a velocity profile along the path.

The geometric path is followed exactly (straight joint-space edges between waypoints); only the speed
along it is chosen. The path parameter ``u`` is *time at full speed* [s]: edge ``e`` with joint
displacement ``Δq_e`` has length ``τ_e = max_i |Δq_e,i| / v_max,i``, so that ``du/dt = 1`` moves the
edge's limiting joint exactly at its velocity limit and every other joint below its own. Hence
``|du/dt| <= 1`` keeps every joint within ``v_max``, and ``|d²u/dt²| <= a_e = min_i a_max,i / |d_e,i|`` with
``d_e = Δq_e / τ_e`` keeps every joint within ``a_max`` inside edge ``e``.

At a waypoint the joint-velocity direction changes abruptly; the jump in joint ``i``'s velocity is
``|d_e+1,i - d_e,i| · du/dt``. The profile passes a waypoint no faster than
the speed at which that jump could be absorbed by ``a_max,i`` within ``corner_blend_s`` (default 0.02 s,
about 5 control steps at 240 Hz). Collinear waypoints (dense Cartesian paths) are passed at full
speed; a sharp corner of a planner's path is passed almost at rest, so the tracked path does not cut
the corner. The profile starts and ends at rest.

Between waypoints the speed follows the classic trapezoid: accelerate at ``a_e``, cruise at
``du/dt = 1``, decelerate at ``a_e``; a forward and a backward pass make the waypoint speeds
reachable (as in CNC look-ahead planners). With no interior corner limits this is a single
trapezoid over the whole path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: Franka Panda datasheet joint velocity limits [rad/s].
PANDA_MAX_VELOCITY_RAD_S: tuple[float, ...] = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
#: Franka Panda datasheet joint acceleration limits [rad/s²].
PANDA_MAX_ACCELERATION_RAD_S2: tuple[float, ...] = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)

#: Waypoints closer than this (max joint difference) are merged [rad].
_DUPLICATE_RAD = 1e-9


@dataclass(frozen=True)
class TimedPath:
    """A joint path with a velocity profile; sample it with :meth:`sample`.

    Attributes:
        waypoints: (M + 1, dof) joint waypoints [rad] (duplicates removed).
        edge_lengths: (M,) edge lengths ``τ_e`` in time at full speed [s].
        edge_times: (M,) time to traverse each edge [s].
        knot_times: (M + 1,) time at which each waypoint is passed [s]; ``knot_times[-1]`` is the duration.
        knot_speeds: (M + 1,) path speed ``du/dt`` at each waypoint [1] (0 at both ends).
        edge_accels: (M,) path acceleration ``a_e`` of each edge [1/s].
    """

    waypoints: FloatArray
    edge_lengths: FloatArray
    edge_times: FloatArray
    knot_times: FloatArray
    knot_speeds: FloatArray
    edge_accels: FloatArray

    @property
    def duration_s(self) -> float:
        """Total duration [s] (0 for a single configuration)."""
        return float(self.knot_times[-1])

    def sample(self, times_s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Joint positions [rad] and velocities [rad/s] at ``times_s``, each shape (len(times_s), dof).

        Times outside ``[0, duration_s]`` are clamped (the path rests at its ends).
        """
        t = np.clip(np.asarray(times_s, dtype=float), 0.0, self.duration_s)
        q0 = self.waypoints[0]
        if len(self.edge_times) == 0:
            return np.tile(q0, (len(t), 1)), np.zeros((len(t), len(q0)))
        edge = np.clip(np.searchsorted(self.knot_times, t, side="right") - 1, 0, len(self.edge_times) - 1)
        tau = t - self.knot_times[edge]
        u, du = _edge_profile(
            tau, self.edge_lengths[edge], self.knot_speeds[edge], self.knot_speeds[edge + 1], self.edge_accels[edge]
        )
        frac = np.clip(u / self.edge_lengths[edge], 0.0, 1.0)
        delta = self.waypoints[edge + 1] - self.waypoints[edge]
        q = self.waypoints[edge] + frac[:, None] * delta
        qd = (du / self.edge_lengths[edge])[:, None] * delta
        return q, qd


def time_parameterize(
    path: FloatArray,
    max_velocity: FloatArray,
    max_acceleration: FloatArray,
    *,
    corner_blend_s: float = 0.02,
) -> TimedPath:
    """Velocity profile for ``path`` (N, dof) [rad] within per-joint limits (see the module docstring).

    Args:
        path: joint waypoints, N >= 1.
        max_velocity: (dof,) velocity limits [rad/s], > 0.
        max_acceleration: (dof,) acceleration limits [rad/s²], > 0.
        corner_blend_s: time over which a waypoint's velocity jump is absorbed [s], > 0.
    """
    path = np.asarray(path, dtype=float)
    vmax = np.asarray(max_velocity, dtype=float)
    amax = np.asarray(max_acceleration, dtype=float)
    if path.ndim != 2 or len(path) < 1:
        raise ValueError(f"`path` must have shape (N >= 1, dof); got {path.shape}")
    if vmax.shape != (path.shape[1],) or amax.shape != (path.shape[1],):
        raise ValueError("`max_velocity` and `max_acceleration` must have one entry per joint")
    if not (np.all(vmax > 0) and np.all(amax > 0)):
        raise ValueError("`max_velocity` and `max_acceleration` must be > 0")
    if not corner_blend_s > 0:
        raise ValueError(f"`corner_blend_s` must be > 0 s; got {corner_blend_s}")
    keep = [0]
    for i in range(1, len(path)):
        if np.max(np.abs(path[i] - path[keep[-1]])) > _DUPLICATE_RAD:
            keep.append(i)
    pts = path[keep]
    if len(pts) == 1:
        zero = np.zeros(0)
        return TimedPath(pts, zero, zero, np.zeros(1), np.zeros(1), zero)
    delta = np.diff(pts, axis=0)
    lengths = np.max(np.abs(delta) / vmax, axis=1)  # τ_e [s at full speed]
    direction = delta / lengths[:, None]  # d_e = dq/du, |component i| <= vmax_i
    with np.errstate(divide="ignore"):
        accel = np.min(amax / np.abs(direction), axis=1)  # a_e; finite: one component equals vmax_i
    m = len(lengths)
    speeds = np.zeros(m + 1)
    if m > 1:
        jump = np.abs(direction[1:] - direction[:-1])  # (m - 1, dof)
        with np.errstate(divide="ignore"):
            limit = np.min(np.where(jump > 0, amax * corner_blend_s / jump, np.inf), axis=1)
        speeds[1:-1] = np.minimum(1.0, limit)
    for k in range(1, m + 1):  # forward pass: reachable from the previous knot
        speeds[k] = min(speeds[k], math.sqrt(speeds[k - 1] ** 2 + 2 * accel[k - 1] * lengths[k - 1]))
    for k in range(m - 1, -1, -1):  # backward pass: can stop in time for the next knot
        speeds[k] = min(speeds[k], math.sqrt(speeds[k + 1] ** 2 + 2 * accel[k] * lengths[k]))
    times = np.array([_edge_duration(lengths[e], speeds[e], speeds[e + 1], accel[e]) for e in range(m)])
    knots = np.concatenate(([0.0], np.cumsum(times)))
    return TimedPath(pts, lengths, times, knots, speeds, accel)


def _peak(
    length: FloatArray | float, v0: FloatArray | float, v1: FloatArray | float, a: FloatArray | float
) -> FloatArray:
    """Highest path speed on an edge (capped at 1) given its end speeds."""
    v0, v1 = np.asarray(v0, dtype=float), np.asarray(v1, dtype=float)
    peak: FloatArray = np.minimum(1.0, np.sqrt((2 * np.asarray(a) * np.asarray(length) + v0**2 + v1**2) / 2))
    return peak


def _edge_duration(length: float, v0: float, v1: float, a: float) -> float:
    vp = float(_peak(length, v0, v1, a))
    d_acc = (vp**2 - v0**2) / (2 * a)
    d_dec = (vp**2 - v1**2) / (2 * a)
    cruise = max(0.0, length - d_acc - d_dec)
    return (vp - v0) / a + (vp - v1) / a + cruise / vp


def _edge_profile(
    tau: FloatArray, length: FloatArray, v0: FloatArray, v1: FloatArray, a: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Path position ``u`` [s] and speed ``du/dt`` [1] at time ``tau`` into each edge (vectorized)."""
    vp = _peak(length, v0, v1, a)
    t_acc = (vp - v0) / a
    d_acc = (vp**2 - v0**2) / (2 * a)
    d_dec = (vp**2 - v1**2) / (2 * a)
    cruise = np.maximum(0.0, length - d_acc - d_dec)
    t_cruise = cruise / vp
    t_dec_start = t_acc + t_cruise
    in_acc = tau < t_acc
    in_cruise = ~in_acc & (tau < t_dec_start)
    td = tau - t_dec_start
    u = np.where(
        in_acc,
        v0 * tau + 0.5 * a * tau**2,
        np.where(in_cruise, d_acc + vp * (tau - t_acc), d_acc + cruise + vp * td - 0.5 * a * td**2),
    )
    du = np.where(in_acc, v0 + a * tau, np.where(in_cruise, vp, vp - a * td))
    return np.minimum(u, length), np.maximum(du, 0.0)
