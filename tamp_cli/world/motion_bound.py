"""How far any point of a robot link, or of the held object, can move between two arm configurations.

For arm joint ``j`` and a body ``B`` (a link with geometry, or the held object), ``R[j, B]`` bounds the
distance from joint j's axis to any point of B's collision geometry at *every* configuration; then every
point of B moves at most ``sum_j |q'_j - q_j| R[j, B]`` between ``q`` and ``q'``, and so does B's signed
distance to a fixed body. The radii come from the bounding capsules of :mod:`.bounds`, which contain
PyBullet's geometry. Proof and use (edge certificates): ``docs/safety.md``.
"""

from __future__ import annotations

import itertools
import weakref

import numpy as np
import numpy.typing as npt
import pybullet

from tamp_cli.world import pb
from tamp_cli.world.bounds import Capsule, held_capsule, link_capsules, model_key, rotation
from tamp_cli.world.weak import HoldsWorld
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]

_JOINT_AXIS = 13  # getJointInfo: the joint axis in the joint (child link) frame
#: Stands for the held object in :attr:`MotionBound.bodies` (its last entry when something is held).
HELD = -2


def _point_line_distance(p: FloatArray, origin: FloatArray, direction: FloatArray) -> float:
    """Distance [m] from point p to the line through ``origin`` along the unit vector ``direction``."""
    v = p - origin
    return float(np.linalg.norm(v - (v @ direction) * direction))


def _capsule_in_world(capsule: Capsule, rot: FloatArray, origin: FloatArray) -> Capsule:
    return Capsule(rot @ capsule.a + origin, rot @ capsule.b + origin, capsule.radius)


class MotionBound(HoldsWorld):
    """The radii ``R[j, B]`` [m] of one world's robot at its current finger opening and held object.

    Rows of :attr:`radii` (shape (7, n_bodies)) follow :attr:`bodies`: every robot link with geometry
    (PyBullet link index), then ``HELD`` when an object is held. A body without a bounded capsule gets
    infinite radii (nothing can be certified about it). Use :func:`motion_bound_for` to reuse one.

    Attributes:
        bodies: the link indices (and ``HELD``) of the columns of :attr:`radii`.
        radii: ``R[j, B]`` [m], shape (7, n_bodies).
        chain: for each pair of columns, the arm joints between them: ``chain[a][b]`` is a boolean (7,)
            mask of the joints that move body b relative to body a (see :meth:`relative`).
    """

    def __init__(self, world: World) -> None:
        self._hold(world)
        c, r = world.client, world.robot
        n = pybullet.getNumJoints(r, physicsClientId=c)
        states = pybullet.getLinkStates(r, list(range(n)), computeForwardKinematics=1, physicsClientId=c)
        base_pos, base_quat = pybullet.getBasePositionAndOrientation(r, physicsClientId=c)
        # Frame f = link f - 1 (frame 0: the base's inertial frame, in which its capsule is given).
        rots = [rotation(base_quat)] + [rotation(s[pb.LINK_FRAME_ORIENTATION]) for s in states]
        origins = [np.asarray(base_pos, dtype=float)] + [np.asarray(s[pb.LINK_FRAME_POSITION]) for s in states]
        parent = [0] + [info.parent_index + 1 for info in world.joint_infos]
        column = {joint + 1: k for k, joint in enumerate(world.arm_joint_indices)}  # frame -> arm joint
        axes = {}
        for frame, k in column.items():
            local = np.asarray(pybullet.getJointInfo(r, frame - 1, physicsClientId=c)[_JOINT_AXIS], dtype=float)
            axes[k] = (origins[frame], rots[frame] @ (local / np.linalg.norm(local)))
        capsules = link_capsules(world)
        bodies: list[int] = []
        frames: list[int] = []
        world_caps: list[Capsule | None] = []
        for link in world.geometric_links:
            bodies.append(link)
            frames.append(link + 1)
            cap = capsules.get(link)
            world_caps.append(None if cap is None else _capsule_in_world(cap, rots[link + 1], origins[link + 1]))
        if world.attached is not None:
            bodies.append(HELD)
            frames.append(world.hand_link + 1)
            cap = held_capsule(world)
            hand = world.hand_link + 1
            world_caps.append(None if cap is None else _capsule_in_world(cap, rots[hand], origins[hand]))
        self.bodies = tuple(bodies)
        self.radii = np.zeros((len(column), len(bodies)))
        # movers[b]: the arm joint columns on the path from the base to body b's frame, nearest first.
        movers: list[list[int]] = []
        for b, frame in enumerate(frames):
            path: list[int] = []
            f = frame
            while f != 0:
                if f in column:
                    path.append(f)
                f = parent[f]
            movers.append([column[f] for f in path])
            cap = world_caps[b]
            for i, f in enumerate(path):
                k = column[f]
                if cap is None:
                    self.radii[k, b] = np.inf
                    continue
                axis_origin, direction = axes[k]
                if i == 0:  # rigid in joint k's child frame: the capsule's exact farthest distance from the axis
                    far = max(_point_line_distance(p, axis_origin, direction) for p in (cap.a, cap.b))
                    self.radii[k, b] = far + cap.radius
                    continue
                # The next arm joint's origin is rigid in joint k's frame; then the joint origins further
                # down are rigid in their predecessors' frames; the capsule is rigid in the last one's.
                nearer = [path[m] for m in range(i - 1, -1, -1)]  # joint frames from k's successor down to b
                reach = _point_line_distance(origins[nearer[0]], axis_origin, direction)
                reach += sum(float(np.linalg.norm(origins[g] - origins[h])) for h, g in itertools.pairwise(nearer))
                last = origins[nearer[-1]]
                reach += max(float(np.linalg.norm(p - last)) for p in (cap.a, cap.b)) + cap.radius
                self.radii[k, b] = reach
        self._movers = movers
        self.chain = [[self._between(a, b) for b in range(len(bodies))] for a in range(len(bodies))]

    def _between(self, a: int, b: int) -> npt.NDArray[np.bool_]:
        """Mask (7,) of the arm joints that move body b relative to body a: those on one's path to the base
        but not on the other's."""
        mask = np.zeros(self.radii.shape[0], dtype=bool)
        mask[list(set(self._movers[a]) ^ set(self._movers[b]))] = True
        return mask

    def column(self, body: int) -> int:
        """The column of :attr:`radii` of a link index, or of ``HELD``."""
        return self.bodies.index(body)

    def absolute(self, body: int) -> FloatArray:
        """Weights (7,) [m/rad]: ``|dq| @ w`` bounds how far any point of ``body`` moves (world frame)."""
        result: FloatArray = self.radii[:, self.column(body)].copy()
        return result

    def relative(self, body_a: int, body_b: int) -> FloatArray:
        """Weights (7,) [m/rad]: ``|dq| @ w`` bounds how much the signed distance of two robot bodies (links
        or ``HELD``) can change. The joints between them move the distal one relative to the proximal one;
        joints they share move both rigidly, which changes nothing. Where neither is an ancestor of the other,
        both sides' radii count."""
        a, b = self.column(body_a), self.column(body_b)
        mask = self.chain[a][b]
        mb = set(self._movers[b])
        weights = np.zeros(self.radii.shape[0])
        for k in np.flatnonzero(mask):
            weights[k] += self.radii[k, b] if k in mb else self.radii[k, a]
        return weights

    def displacement(self, q_a: FloatArray, q_b: FloatArray) -> FloatArray:
        """Upper bounds [m] of how far any point of each body (columns of :attr:`radii`) moves from q_a to q_b."""
        result: FloatArray = np.abs(np.asarray(q_b, dtype=float) - np.asarray(q_a, dtype=float)) @ self.radii
        return result


_BOUNDS: weakref.WeakKeyDictionary[World, dict[tuple[object, ...], MotionBound]] = weakref.WeakKeyDictionary()
#: Bounds kept per world (a run alternates between holding nothing and holding the object it carries).
_KEPT = 4


def motion_bound_for(world: World) -> MotionBound:
    """A :class:`MotionBound` for the world's robot, finger opening and held object, reused while they are
    unchanged (it is computed at the world's current configuration, which it does not change); the last
    few per world are kept."""
    key = (model_key(world), world.finger_opening_m, world.attached)
    kept = _BOUNDS.setdefault(world, {})
    bound = kept.pop(key, None)
    if bound is None:
        bound = MotionBound(world)
    kept[key] = bound  # the newest last
    while len(kept) > _KEPT:
        del kept[next(iter(kept))]
    return bound
