"""The Panda's link frames for many states at once, calibrated against PyBullet.

A chain of fixed transforms and joint rotations (``T_child = T_parent * O * Rot(axis, q)``, the URDF
convention), whose fixed parts ``O`` are read off PyBullet's own ``getLinkStates`` at one configuration
and then checked at a second one: if any frame differs by more than 1 µm (or 1e-6 in a rotation
entry), :attr:`Kinematics.ok` is False and the prefilter skips nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.bounds import rotation
from tamp_cli.world.weak import HoldsWorld
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

_JOINT_AXIS = 13  # getJointInfo: the joint axis in the joint (child link) frame
#: Largest disagreement [m] tolerated between the chain and PyBullet (and between rotations, unitless).
_FK_TOLERANCE = 1e-6
#: A second configuration [rad] at which the calibrated chain is checked against PyBullet.
_VERIFY_Q = (0.3, -0.4, 0.5, -1.6, 0.7, 1.2, -0.9)


class Kinematics(HoldsWorld):
    """The Panda's link frames as fixed transforms and joint rotations, vectorised over states.

    Frame 0 is the base's inertial frame, frame ``i + 1`` link ``i``'s URDF frame. ``frames(Q)`` fills,
    for states Q (n, 7) [rad], the rotations (n, L + 1, 3, 3) and origins (n, L + 1, 3) [m] of the
    ``wanted`` frames (other entries are undefined). Links that do not move with the arm joints (the
    fingers included) keep the pose relative to their parent that they had at calibration.
    """

    def __init__(self, world: World, wanted: Sequence[int]) -> None:
        self._hold(world)
        c, r = world.client, world.robot
        self.n_links = pybullet.getNumJoints(r, physicsClientId=c)
        column = {j: k for k, j in enumerate(world.arm_joint_indices)}
        self.parent = [0] + [info.parent_index + 1 for info in world.joint_infos]  # by frame
        self.column = [-1] + [column.get(info.joint_index, -1) for info in world.joint_infos]
        self.revolute = [False] + [info.joint_type == pybullet.JOINT_REVOLUTE for info in world.joint_infos]
        self.fixed = [True] + [info.joint_type == pybullet.JOINT_FIXED for info in world.joint_infos]
        self.lengths = np.zeros(self.n_links + 1)  # |origin of frame i - origin of its parent frame| [m]
        self.axis = [np.zeros(3)] + [
            np.asarray(pybullet.getJointInfo(r, j, physicsClientId=c)[_JOINT_AXIS], dtype=float)
            for j in range(self.n_links)
        ]
        self.wanted = sorted(set(wanted) - {0})
        self.computed = sorted({i for i in range(1, self.n_links + 1) if self.column[i] >= 0} | set(self.wanted))
        # (frame, ancestor frame, joint column or -1, c0, c1, c2, translation): see frames().
        self.steps: list[tuple[int, int, int, FloatArray, FloatArray, FloatArray, FloatArray]] = []
        self.base_r, self.base_t = np.eye(3), np.zeros(3)
        self.ok = False

    def _measured(self) -> tuple[FloatArray, FloatArray]:
        """PyBullet's frames at the current pose: rotations (L + 1, 3, 3) and origins (L + 1, 3)."""
        c, r = self.world.client, self.world.robot
        pos, quat = pybullet.getBasePositionAndOrientation(r, physicsClientId=c)
        states = pybullet.getLinkStates(r, list(range(self.n_links)), computeForwardKinematics=1, physicsClientId=c)
        rs = [rotation(quat)] + [rotation(s[pb.LINK_FRAME_ORIENTATION]) for s in states]
        ts = [np.asarray(pos)] + [np.asarray(s[pb.LINK_FRAME_POSITION]) for s in states]
        return np.array(rs), np.array(ts, dtype=float)

    def calibrate(self, q0: Sequence[float] | FloatArray) -> bool:
        """Fit the fixed transforms to PyBullet at ``q0`` [rad] and check them at a second configuration.

        Returns (and stores in :attr:`ok`) whether the chain reproduces PyBullet's frames within 1 µm;
        leaves the world posed at the check configuration.
        """
        w = self.world
        q0 = np.asarray(q0, dtype=float)
        w.set_joints(q0)
        rs, ts = self._measured()
        self.base_r, self.base_t = rs[0], ts[0]
        self.lengths = np.linalg.norm(ts - ts[self.parent], axis=1)
        computed = {0, *self.computed}
        self.steps = []
        for i in self.computed:
            p = self.parent[i]
            while p not in computed:
                p = self.parent[p]
            rel_r, rel_t = rs[p].T @ rs[i], rs[p].T @ (ts[i] - ts[p])  # frame i in frame p
            col, u = self.column[i], self.axis[i]
            if col < 0:  # fixed at calibration: T_i = T_p * rel
                self.steps.append((i, p, -1, rel_r, rel_r, rel_r, rel_t))
            elif self.revolute[i]:  # T_i = T_p * O * Rot(u, q);  O r(q) = O uu' + cos q (O - O uu') + sin q O [u]x
                k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
                q = float(q0[col])
                joint = np.cos(q) * np.eye(3) + np.sin(q) * k + (1.0 - np.cos(q)) * np.outer(u, u)
                o_r = rel_r @ joint.T
                c0 = o_r @ np.outer(u, u)
                self.steps.append((i, p, col, c0, o_r - c0, o_r @ k, rel_t))
            else:  # prismatic: T_i = T_p * O * Trans(u q)
                self.steps.append((i, p, -2 - col, rel_r, rel_r @ u, rel_r, rel_t - rel_r @ u * float(q0[col])))
        self.ok = self.matches(_VERIFY_Q)
        return self.ok

    def matches(self, q: Sequence[float] | FloatArray) -> bool:
        """Pose the world at ``q`` [rad]; True when the chain reproduces PyBullet's frames there."""
        q = np.asarray(q, dtype=float)
        self.world.set_joints(q)
        return self._agrees(q)

    def _agrees(self, q: FloatArray) -> bool:
        """True when the chain's frames at ``q`` match PyBullet's at the current pose (which must be ``q``)."""
        rs, ts = self._measured()
        fr, ft = self.frames(q[None])
        idx = [0, *self.computed]
        return bool(
            np.abs(fr[0, idx] - rs[idx]).max() < _FK_TOLERANCE and np.abs(ft[0, idx] - ts[idx]).max() < _FK_TOLERANCE
        )

    def chain(self, frame_a: int, frame_b: int) -> tuple[int, list[int], list[float]] | None:
        """How one frame moves relative to the other, if only arm revolute joints (and fixed ones) do.

        Returns (the distal frame, the arm joint columns between them, for each the summed frame offset
        lengths [m] from the joint's axis origin to the distal frame: valid after calibration), or None.
        """
        for distal, proximal in ((frame_b, frame_a), (frame_a, frame_b)):
            path, i = [], distal
            while i != proximal and i != 0:
                path.append(i)
                i = self.parent[i]
            if i != proximal:
                continue
            if any(not self.fixed[f] and (self.column[f] < 0 or not self.revolute[f]) for f in path):
                return None
            columns, reach = [], []
            for k, f in enumerate(path):
                if self.column[f] >= 0:
                    columns.append(self.column[f])
                    reach.append(float(sum(self.lengths[g] for g in path[:k])))
            return distal, columns, reach
        return None

    def frames(self, qs: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Frame rotations (n, L + 1, 3, 3) and origins (n, L + 1, 3) [m] at states ``qs`` (n, 7) [rad]."""
        n = len(qs)
        rot = np.empty((n, self.n_links + 1, 3, 3))
        org = np.empty((n, self.n_links + 1, 3))
        rot[:, 0], org[:, 0] = self.base_r, self.base_t
        cos, sin = np.cos(qs)[:, :, None, None], np.sin(qs)[:, :, None, None]
        for i, p, col, c0, c1, c2, t in self.steps:
            if col == -1:
                rot[:, i] = rot[:, p] @ c0
                org[:, i] = org[:, p] + rot[:, p] @ t
            elif col >= 0:
                rot[:, i] = rot[:, p] @ (c0 + cos[:, col] * c1 + sin[:, col] * c2)
                org[:, i] = org[:, p] + rot[:, p] @ t
            else:  # prismatic: c1 is the axis in frame p, scaled by the joint value
                rot[:, i] = rot[:, p] @ c0
                org[:, i] = org[:, p] + rot[:, p] @ t + np.einsum("nij,j->ni", rot[:, p], c1) * qs[:, -2 - col, None]
        return rot, org
