"""Grasp candidates for the Panda's parallel gripper, generated from the object's shape and checked by rays.

All grasps are top-down: the tool frame (``panda_grasptarget``) points its z axis down, and the fingers
close along its y axis. Two families:

* **across** grasps straddle the whole object along one horizontal axis that is narrower than the open
  gripper (blocks, cans, the mug's body, the sponge);
* **rim** grasps straddle one wall of an object too wide for the gripper (the trays): the tool sits just
  inside the bounding box's edge and the fingers close across the wall.

A candidate survives only if PyBullet rays confirm the geometry in the current world: the line between
the finger pads hits the object (there is something to hold) and nothing else, and the vertical lanes the
fingers descend through are free down to the grasp height (the fingers do not land on the object, a
neighbour or the table).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

import pybullet

from tamp_cli.geometry import Quat, Vec3

#: Each finger opens 0.04 m (pybullet_data's URDF limit): 0.08 m between the pads.
MAX_OPENING_M = 0.04
#: Keep this much room on each side of the object when straddling it [m].
FINGER_CLEARANCE_M = 0.006
#: How deep the tool centre goes below the object's top [m] (the pads are about 2 cm tall above it).
GRASP_DEPTH_M = 0.02
#: Half the thickness of a finger in its closing direction [m], for the descent lanes.
FINGER_HALF_THICKNESS_M = 0.01
#: Lowest the tool centre may go above the supporting surface [m] (fingertips reach 7 mm below it).
MIN_HEIGHT_ABOVE_SUPPORT_M = 0.012


@dataclass(frozen=True)
class Grasp:
    """A top-down grasp.

    Attributes:
        position_m: tool-centre position in the world [m].
        quat_xyzw: tool orientation in the world.
        closing_dir: unit vector (x, y, 0) along which the fingers close.
        width_m: extent of the object between the pads [m].
        family: ``across`` or ``rim``.
        label: readable description, e.g. ``across y, yaw 90°``.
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


def grasp_candidates(
    client: int,
    body: int,
    size_m: tuple[float, float, float],
    kind: str,
    support_z: float,
    blockers: Counter[int] | None = None,
) -> list[Grasp]:
    """Top-down grasps of ``body`` (its declared bounding-box ``size_m`` and ``kind``), best first.

    ``support_z`` is the height of the surface the object rests on [m]; grasps never reach below it.
    Across grasps come first (narrowest hold first), then rim grasps. Bodies found in the fingers' lanes
    of rejected candidates are counted into ``blockers`` (body id -> candidates they blocked).
    """
    pos, quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=client)
    lo, hi = pybullet.getAABB(body, physicsClientId=client)
    top = hi[2]
    yaw = _yaw((quat[0], quat[1], quat[2], quat[3]))
    height = top - max(lo[2], support_z)
    z = max(top - min(GRASP_DEPTH_M, 0.5 * height), support_z + MIN_HEIGHT_ABOVE_SUPPORT_M)
    centres = [(pos[0], pos[1])]
    aabb_centre = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]))
    if math.dist(aabb_centre, centres[0]) > 1e-3:
        centres.append(aabb_centre)
    limit = 2 * (MAX_OPENING_M - FINGER_CLEARANCE_M)
    n_axes = 4 if kind == "cylinder" else 2
    across: list[Grasp] = []
    for cx, cy in centres:
        for k in range(n_axes):
            axis_yaw = yaw + k * math.pi / n_axes
            for flip in (0.0, math.pi):
                closing = axis_yaw + flip
                d = (math.cos(closing), math.sin(closing))
                width = _probe(client, body, (cx, cy, z), d, blockers)
                if width is not None and width <= limit:
                    label = f"across {math.degrees(k * math.pi / n_axes):.0f} deg" + (" flipped" if flip else "")
                    across.append(Grasp((cx, cy, z), top_down_quat(closing), d, width, "across", label))
    across.sort(key=lambda g: g.width_m)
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
                width = _probe(client, body, p, d, blockers)
                if width is not None and width <= limit:
                    label = f"rim side {side} inset {inset * 1000:.0f} mm" + (" flipped" if flip else "")
                    rim.append(Grasp(p, top_down_quat(closing), d, width, "rim", label))
    return across + rim


def _probe(
    client: int, body: int, tcp: Vec3, closing: tuple[float, float], blockers: Counter[int] | None = None
) -> float | None:
    """Width of ``body`` between the pads [m] if the grasp geometry holds, else None.

    The closing line (probed at two heights along the pads) must hit ``body`` first from both sides, and
    the vertical lanes the fingers descend through must be free of every body down to the tool centre.
    """
    x, y, z = tcp
    dx, dy = closing
    reach = MAX_OPENING_M + FINGER_HALF_THICKNESS_M
    starts: list[Any] = []
    ends: list[Any] = []
    for dz in (0.004, 0.010):
        a = (x - reach * dx, y - reach * dy, z + dz)
        b = (x + reach * dx, y + reach * dy, z + dz)
        starts += [a, b]
        ends += [b, a]
    lane = MAX_OPENING_M + 0.5 * FINGER_HALF_THICKNESS_M
    for s in (-1.0, 1.0):
        fx, fy = x + s * lane * dx, y + s * lane * dy
        for off in (-0.008, 0.008):  # across the finger's width
            px, py = fx - off * dy, fy + off * dx
            starts.append((px, py, z + 0.15))
            ends.append((px, py, z - 0.005))
    hits = pybullet.rayTestBatch(starts, ends, physicsClientId=client)
    in_lanes = {h[0] for h in hits[4:] if h[0] != -1}
    if in_lanes:
        if blockers is not None:
            blockers.update(in_lanes - {body})
        return None
    for i in (0, 2):
        fwd, back = hits[i], hits[i + 1]
        if fwd[0] == body and back[0] == body:
            # Hit fractions along the 2*reach line from each end.
            return max(0.0, 2 * reach * (1.0 - float(fwd[2]) - float(back[2])))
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
    "grasp_candidates",
    "inverse",
    "pose_above",
    "relative_transform",
    "top_down_quat",
    "yaw_of",
    "yaw_rotated",
]
