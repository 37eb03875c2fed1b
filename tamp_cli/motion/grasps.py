"""Grasp candidates for the Panda's parallel gripper, generated from the object's shape and checked by rays.

All grasps are top-down: the tool frame (``panda_grasptarget``) points its z axis down, and the fingers
close along its y axis. Three families, tried in this order:

* **across** grasps straddle the whole object along one horizontal axis that is narrower than the open
  gripper (blocks, the mug's body, the sponge). They pass through the object's frame: a cylinder's axis,
  a box's centre. (A grasp of a solid cylinder off its axis lets one finger land on the cylinder.)
* **turned** grasps of a box or a mug close through its centre at 30 degrees off its axes: the hand then
  points elsewhere, which clears a bin wall or a tall neighbour (the pick solves them last; a cylinder's
  axis grasps already come at every 45 degrees).
* **rim** grasps straddle one wall of an object too wide for the gripper (the trays): the tool sits just
  inside the bounding box's edge and the fingers close across the wall.

A candidate survives only if PyBullet rays confirm the geometry in the current world: the line between
the finger pads hits the object (there is something to hold) and nothing else, and the whole footprint of
each finger pad (a 3 x 3 grid of vertical rays over its thickness and width) is free on the way down to
the grasp height: a finger may not land on the object, a neighbour or the table. The rays see through
the robot and the object it holds (``ignore``): an arm waiting above the object is not in the way.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Collection
from dataclasses import dataclass

import pybullet

from tamp_cli.geometry import Quat, Vec3
from tamp_cli.motion.rays import cast

#: Each finger opens 0.04 m (pybullet_data's URDF limit): 0.08 m between the pads.
MAX_OPENING_M = 0.04
#: Keep this much room on each side of the object when straddling it [m].
FINGER_CLEARANCE_M = 0.006
#: How deep the tool centre goes below the object's top [m] (the pads are about 2 cm tall above it).
GRASP_DEPTH_M = 0.02
#: The open finger pad's extent from the tool centre along the closing axis [m] (inner face to outer
#: face, measured on pybullet_data's Panda with Bullet's collision margin).
PAD_SPAN_M = (0.040, 0.057)
#: Half the finger pad's width across the closing axis [m].
PAD_HALF_WIDTH_M = 0.0115
#: The fingertips reach this far below the tool centre [m].
FINGERTIP_BELOW_TCP_M = 0.008
#: Lowest the tool centre may go above the supporting surface [m] (fingertips reach 7 mm below it).
MIN_HEIGHT_ABOVE_SUPPORT_M = 0.012
#: Turns of a box's across grasps off its axes [rad], tried after the axis-aligned grasps.
TURNED_GRASP_RAD = (math.radians(30.0), math.radians(-30.0))
#: Kinds of objects whose walls a rim grasp may take (hollow containers).
RIM_KINDS = frozenset({"urdf"})


@dataclass(frozen=True)
class Grasp:
    """A top-down grasp.

    Attributes:
        position_m: tool-centre position in the world [m].
        quat_xyzw: tool orientation in the world.
        closing_dir: unit vector (x, y, 0) along which the fingers close.
        width_m: extent of the object between the pads [m].
        family: ``across``, ``turned`` or ``rim``.
        label: readable description, e.g. ``across 90 deg``.
    """

    position_m: Vec3
    quat_xyzw: Quat
    closing_dir: tuple[float, float]
    width_m: float
    family: str
    label: str


def top_down_quat(closing_yaw: float) -> Quat:
    """Tool orientation pointing down with the fingers closing along world angle ``closing_yaw`` [rad]."""
    q = pybullet.getQuaternionFromEuler((math.pi, 0.0, closing_yaw + math.pi / 2.0))
    return (q[0], q[1], q[2], q[3])


def _yaw(quat: Quat) -> float:
    return float(pybullet.getEulerFromQuaternion(quat)[2])


def footprint_m(quat_xyzw: Quat, size_m: tuple[float, float, float]) -> tuple[float, float]:
    """Horizontal extents [m] of a body with bounding box ``size_m`` (its own frame) as it is oriented now,
    along the two horizontal axes its grasps close along (narrowest first). An upright body gives its own
    x and y sizes; one that fell over shows the sides it now lies with."""
    rows = pybullet.getMatrixFromQuaternion(quat_xyzw)  # row-major 3 x 3, columns are the body axes
    yaw = _yaw(quat_xyzw)
    extents = []
    for axis_yaw in (yaw, yaw + math.pi / 2):
        d = (math.cos(axis_yaw), math.sin(axis_yaw))
        extents.append(sum(abs(rows[i] * d[0] + rows[3 + i] * d[1]) * size_m[i] for i in range(3)))
    return min(extents), max(extents)


def tilt_rad(quat_xyzw: Quat) -> float:
    """Angle between a body's z axis and the vertical [rad] (0 for a body standing upright)."""
    zz = pybullet.getMatrixFromQuaternion(quat_xyzw)[8]
    return math.acos(max(-1.0, min(1.0, zz)))


def grasp_candidates(
    client: int,
    body: int,
    size_m: tuple[float, float, float],
    kind: str,
    support_z: float,
    blockers: Counter[int] | None = None,
    *,
    ignore: Collection[int] = (),
) -> list[Grasp]:
    """Top-down grasps of ``body`` (its declared bounding-box ``size_m`` and ``kind``), best first.

    ``support_z`` is the height of the surface the object rests on [m]; grasps never reach below it.
    Across grasps come first (narrowest hold first), then rim grasps (only for :data:`RIM_KINDS`). Bodies
    found in the finger pads' way of rejected candidates are counted into ``blockers`` (body id ->
    candidates they blocked); ``ignore`` are bodies the rays see through (the robot, the held object).
    """
    pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
    lo, hi = pybullet.getAABB(body, physicsClientId=client)
    top = hi[2]
    yaw = _yaw((quat[0], quat[1], quat[2], quat[3]))
    height = top - max(lo[2], support_z)
    z = max(top - min(GRASP_DEPTH_M, 0.5 * height), support_z + MIN_HEIGHT_ABOVE_SUPPORT_M)
    centres = [(pos[0], pos[1])]
    aabb_centre = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]))
    if kind in RIM_KINDS and math.dist(aabb_centre, centres[0]) > 1e-3:
        centres.append(aabb_centre)
    limit = 2 * (MAX_OPENING_M - FINGER_CLEARANCE_M)
    n_axes = 4 if kind == "cylinder" else 2
    probe = _Probe(client, body, set(ignore), blockers)
    across: list[Grasp] = []
    for cx, cy in centres:
        for k in range(n_axes):
            axis_yaw = yaw + k * math.pi / n_axes
            for flip in (0.0, math.pi):
                closing = axis_yaw + flip
                d = (math.cos(closing), math.sin(closing))
                width = probe.width((cx, cy, z), d)
                if width is not None and width <= limit:
                    label = f"across {math.degrees(k * math.pi / n_axes):.0f} deg" + (" flipped" if flip else "")
                    across.append(Grasp((cx, cy, z), top_down_quat(closing), d, width, "across", label))
    across.sort(key=lambda g: g.width_m)
    if kind != "cylinder":
        across += _turned_grasps(probe, (pos[0], pos[1], z), yaw, limit)
    if kind not in RIM_KINDS:
        return across
    # Rim grasps: straddle one wall, the tool just inside the declared bounding box's edge.
    rim: list[Grasp] = []
    half = (0.5 * size_m[0], 0.5 * size_m[1])
    rim_z = max(top - 0.015, support_z + MIN_HEIGHT_ABOVE_SUPPORT_M)
    for side, (axis, sign) in enumerate(((0, 1.0), (1, 1.0), (0, -1.0), (1, -1.0))):
        normal_yaw = yaw + (0.0 if axis == 0 else math.pi / 2) + (0.0 if sign > 0 else math.pi)
        n = (math.cos(normal_yaw), math.sin(normal_yaw))
        for inset in (0.008, 0.012, 0.016):
            r = half[axis] - inset
            p = (pos[0] + r * n[0], pos[1] + r * n[1], rim_z)
            for flip in (0.0, math.pi):
                closing = normal_yaw + flip
                d = (math.cos(closing), math.sin(closing))
                width = probe.width(p, d)
                if width is not None and width <= limit:
                    label = f"rim side {side} inset {inset * 1000:.0f} mm" + (" flipped" if flip else "")
                    rim.append(Grasp(p, top_down_quat(closing), d, width, "rim", label))
    return across + rim


def _turned_grasps(probe: _Probe, tcp: Vec3, yaw: float, limit: float) -> list[Grasp]:
    """Across grasps of a box or a mug through its centre, the closing line turned off its axes by
    :data:`TURNED_GRASP_RAD` (the pads meet the faces at that angle and turn the object square as they close).

    The hand reaches about 10 cm to either side of the fingers along the closing direction. Next to a bin
    wall or a tall object, every grasp along the axes can end the hand in it while a turned one clears it (a
    sponge whose long side faces a bin 8 cm away; a mug whose only body grasps point at a 12 cm can). Ranked
    after the axis-aligned ones."""
    grasps: list[Grasp] = []
    for k in range(2):
        for turn in TURNED_GRASP_RAD:
            for flip in (0.0, math.pi):
                closing = yaw + k * math.pi / 2 + turn + flip
                d = (math.cos(closing), math.sin(closing))
                width = probe.width(tcp, d)
                if width is not None and width <= limit:
                    label = f"across {math.degrees(k * math.pi / 2):.0f} deg turned {math.degrees(turn):+.0f}" + (
                        " flipped" if flip else ""
                    )
                    grasps.append(Grasp(tcp, top_down_quat(closing), d, width, "turned", label))
    return grasps


def pad_lane_points(tcp: Vec3, closing: tuple[float, float]) -> list[tuple[float, float]]:
    """x y of the vertical rays that cover both open finger pads of a grasp at ``tcp`` (3 x 3 per pad)."""
    x, y, _ = tcp
    dx, dy = closing
    points = []
    for sign in (-1.0, 1.0):
        for along in (PAD_SPAN_M[0] + 0.001, 0.5 * (PAD_SPAN_M[0] + PAD_SPAN_M[1]), PAD_SPAN_M[1]):
            for across in (-PAD_HALF_WIDTH_M, 0.0, PAD_HALF_WIDTH_M):
                points.append((x + sign * along * dx - across * dy, y + sign * along * dy + across * dx))
    return points


class _Probe:
    """Ray checks of one object's candidate grasps."""

    def __init__(self, client: int, body: int, ignore: set[int], blockers: Counter[int] | None) -> None:
        self.client, self.body, self.ignore, self.blockers = client, body, ignore, blockers

    def width(self, tcp: Vec3, closing: tuple[float, float]) -> float | None:
        """Width of the object between the pads [m] if the grasp geometry holds, else None.

        The closing line (probed at two heights along the pads) must hit the object first from both sides,
        and every ray over the finger pads' footprints must be free from 15 cm above the tool centre down
        to the fingertips.
        """
        x, y, z = tcp
        dx, dy = closing
        reach = PAD_SPAN_M[1]
        starts: list[Vec3] = []
        ends: list[Vec3] = []
        for dz in (0.004, 0.010):
            a = (x - reach * dx, y - reach * dy, z + dz)
            b = (x + reach * dx, y + reach * dy, z + dz)
            starts += [a, b]
            ends += [b, a]
        for px, py in pad_lane_points(tcp, closing):
            starts.append((px, py, z + 0.15))
            ends.append((px, py, z - FINGERTIP_BELOW_TCP_M))
        hits = cast(self.client, starts, ends, self.ignore)
        in_lanes = {h.body for h in hits[4:] if h.body != -1}
        if in_lanes:
            if self.blockers is not None:
                self.blockers.update(in_lanes - {self.body})
            return None
        for i in (0, 2):
            fwd, back = hits[i], hits[i + 1]
            if fwd.body == self.body and back.body == self.body:
                return max(0.0, 2 * reach * (1.0 - fwd.fraction - back.fraction))
        return None


def pose_above(position_m: Vec3, quat_xyzw: Quat, height_m: float) -> tuple[Vec3, Quat]:
    """The same orientation, ``height_m`` higher [m]."""
    return (position_m[0], position_m[1], position_m[2] + height_m), quat_xyzw


def relative_transform(parent_pos: Vec3, parent_quat: Quat, child_pos: Vec3, child_quat: Quat) -> tuple[Vec3, Quat]:
    """``child`` expressed in ``parent``'s frame."""
    inv_pos, inv_quat = pybullet.invertTransform(parent_pos, parent_quat)
    pos, quat = pybullet.multiplyTransforms(inv_pos, inv_quat, child_pos, child_quat)
    return (pos[0], pos[1], pos[2]), (quat[0], quat[1], quat[2], quat[3])


def compose(a_pos: Vec3, a_quat: Quat, b_pos: Vec3, b_quat: Quat) -> tuple[Vec3, Quat]:
    """``a ∘ b``."""
    pos, quat = pybullet.multiplyTransforms(a_pos, a_quat, b_pos, b_quat)
    return (pos[0], pos[1], pos[2]), (quat[0], quat[1], quat[2], quat[3])


def yaw_rotated(quat: Quat, dyaw: float) -> Quat:
    """``quat`` rotated by ``dyaw`` [rad] about the world z axis."""
    rz = pybullet.getQuaternionFromEuler((0.0, 0.0, dyaw))
    _, q = pybullet.multiplyTransforms((0, 0, 0), rz, (0, 0, 0), quat)
    return (q[0], q[1], q[2], q[3])


def inverse(t: tuple[Vec3, Quat]) -> tuple[Vec3, Quat]:
    """The inverse of a rigid transform."""
    pos, quat = pybullet.invertTransform(t[0], t[1])
    return (pos[0], pos[1], pos[2]), (quat[0], quat[1], quat[2], quat[3])


def yaw_of(quat: Quat) -> float:
    """Rotation about z [rad] of an (upright) orientation."""
    return float(pybullet.getEulerFromQuaternion(quat)[2])


__all__ = [
    "Grasp",
    "compose",
    "footprint_m",
    "grasp_candidates",
    "inverse",
    "pose_above",
    "relative_transform",
    "tilt_rad",
    "top_down_quat",
    "yaw_of",
    "yaw_rotated",
]
