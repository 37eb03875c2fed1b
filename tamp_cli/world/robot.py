"""The Franka Panda of pybullet_data: joint names, limits, links and the self-collision pair list.

Joint limits are the Franka datasheet's (the URDF's ``safety_controller`` soft limits), inclusive at both
ends. Joint 4's upper bound is configurable: the datasheet says -0.0698 rad, the model MotionBenchMaker
generated its problems with allows 0.0873 rad (two of its table_pick goals need it).

Self-collision pairs
--------------------
The Panda has 11 links with collision geometry (``panda_link0`` .. ``panda_link7``, ``panda_hand`` and
the two fingers; ``panda_link8`` and ``panda_grasptarget`` have none), hence 55 link pairs. We exempt
21 of them and check the other 34:

* the 10 kinematically adjacent pairs (link0-link1, ..., link6-link7, link7-hand through the
  geometry-less link8, hand-leftfinger, hand-rightfinger). Their meshes overlap at *every* joint value
  (measured at home and on 20,000 uniform random states: penetration 1-52 mm, always);
* leftfinger-rightfinger: both fingers move together and touch whenever the gripper is closed;
* the 10 pairs of :data:`PROVEN_SEPARATED`, whose relative pose depends on at most two joints (plus
  the fingers) and which an exhaustive sweep proves stay at least 26 mm apart.

Every other pair is checked, including 12 that never came within 38 mm of each other on 30,000
uniform random states (e.g. link3-link6): they depend on three or more joints, sampling cannot prove
they never collide, and together they cost under 1 µs per state. MotionBenchMaker's
allowed-collision matrix exempts 34 pairs: we check all 21 pairs it checks plus 13 more, among them
link2-link6, which it exempts although the two collide on 0.08 % of uniform random states (by up to
56 mm).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np
import pybullet

from tamp_cli.world import pb

PANDA_URDF = "franka_panda/panda.urdf"
ARM_JOINT_NAMES: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINT_NAMES: tuple[str, ...] = ("panda_finger_joint1", "panda_finger_joint2")
BASE_LINK_NAME = "panda_link0"
HAND_LINK_NAME = "panda_hand"
#: The tool centre point between the fingertips; IK targets this link.
EE_LINK_NAME = "panda_grasptarget"
#: Links that hold a grasped object: they may touch it.
GRIPPER_LINK_NAMES: tuple[str, ...] = ("panda_hand", "panda_leftfinger", "panda_rightfinger")

#: Datasheet joint limits [rad], inclusive.
DATASHEET_LOWER: tuple[float, ...] = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973)
DATASHEET_UPPER: tuple[float, ...] = (2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973)
JOINT4_UPPER_DATASHEET_RAD = -0.0698
JOINT4_UPPER_MOTIONBENCHMAKER_RAD = 0.0873
#: pybullet_data's URDF limit of each finger joint [m]; ``resetJointState`` does not clamp to it.
FINGER_URDF_MAX_M = 0.04
#: The widest finger opening we accept [m] (MotionBenchMaker's problems use 0.065).
FINGER_MAX_M = 0.08
HOME_Q: tuple[float, ...] = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)

#: Link pairs that always touch although they are not parent and child.
ALWAYS_TOUCHING: tuple[tuple[str, str], ...] = (("panda_leftfinger", "panda_rightfinger"),)


class SeparatedPair(NamedTuple):
    """A link pair and the joints its relative pose depends on (see :mod:`.selfpairs`).

    Attributes:
        link_a / link_b: link names (``link_a`` proximal).
        joints: 0-based arm joint indices that move ``link_b`` relative to ``link_a``.
        fingers: True when the finger opening moves ``link_b`` relative to ``link_a``.
        bound_m: proven lower bound of their distance [m] (grid of 0.01 rad and 0.002 m).
    """

    link_a: str
    link_b: str
    joints: tuple[int, ...]
    fingers: bool
    bound_m: float


#: Pairs that depend on at most two joints and were swept exhaustively: they never come closer than
#: ``bound_m``, so they are exempt (computed by :func:`tamp_cli.world.selfpairs.separation_bound`).
PROVEN_SEPARATED: tuple[SeparatedPair, ...] = (
    SeparatedPair("panda_link0", "panda_link2", (0, 1), False, 0.119),
    SeparatedPair("panda_link1", "panda_link3", (1, 2), False, 0.119),
    SeparatedPair("panda_link2", "panda_link4", (2, 3), False, 0.042),
    SeparatedPair("panda_link3", "panda_link5", (3, 4), False, 0.043),
    SeparatedPair("panda_link4", "panda_link6", (4, 5), False, 0.132),
    SeparatedPair("panda_link6", "panda_hand", (6,), False, 0.026),
    SeparatedPair("panda_link6", "panda_leftfinger", (6,), True, 0.109),
    SeparatedPair("panda_link6", "panda_rightfinger", (6,), True, 0.109),
    SeparatedPair("panda_link7", "panda_leftfinger", (), True, 0.055),
    SeparatedPair("panda_link7", "panda_rightfinger", (), True, 0.055),
)


class JointInfo(NamedTuple):
    """One joint of the robot, read from ``getJointInfo``.

    Attributes:
        name: joint name, e.g. ``panda_joint4``.
        joint_index: PyBullet joint index (= index of its child link).
        joint_type: PyBullet joint type (``pybullet.JOINT_REVOLUTE``, ``JOINT_PRISMATIC``, ``JOINT_FIXED``).
        lower / upper: the URDF limits [rad or m] (not the datasheet's).
        link_name: name of the child link.
        parent_index: index of the parent link (-1 = base).
    """

    name: str
    joint_index: int
    joint_type: int
    lower: float
    upper: float
    link_name: str
    parent_index: int


def read_joints(body: int, client: int) -> tuple[JointInfo, ...]:
    """All joints of ``body``, in index order."""
    joints = []
    for j in range(pybullet.getNumJoints(body, physicsClientId=client)):
        raw = pybullet.getJointInfo(body, j, physicsClientId=client)
        joints.append(
            JointInfo(
                name=raw[pb.JOINT_NAME].decode(),
                joint_index=int(raw[pb.JOINT_INDEX]),
                joint_type=int(raw[pb.JOINT_TYPE]),
                lower=float(raw[pb.JOINT_LOWER]),
                upper=float(raw[pb.JOINT_UPPER]),
                link_name=raw[pb.JOINT_LINK_NAME].decode(),
                parent_index=int(raw[pb.JOINT_PARENT_INDEX]),
            )
        )
    return tuple(joints)


def arm_bounds(joint4_upper_rad: float = JOINT4_UPPER_DATASHEET_RAD) -> tuple[np.ndarray, np.ndarray]:
    """Inclusive lower and upper bounds [rad] of the 7 arm joints, shape (7,) each."""
    lower = np.array(DATASHEET_LOWER, dtype=float)
    upper = np.array(DATASHEET_UPPER, dtype=float)
    upper[3] = joint4_upper_rad
    if not lower[3] < upper[3]:
        raise ValueError(f"`joint4_upper_rad` must be above joint 4's lower bound {lower[3]}; got {joint4_upper_rad}")
    return lower, upper


def adjacent_pairs(joints: Sequence[JointInfo], with_geometry: Iterable[str]) -> set[frozenset[str]]:
    """Parent-child pairs of links with collision geometry, skipping geometry-less links in between.

    Args:
        joints: the robot's joints (:func:`read_joints`).
        with_geometry: names of the links that have collision shapes (the base included).
    """
    geometric = set(with_geometry)
    name_of = {j.joint_index: j.link_name for j in joints}
    name_of[pb.BASE_LINK] = BASE_LINK_NAME
    parent_of = {j.joint_index: j.parent_index for j in joints}
    pairs: set[frozenset[str]] = set()
    for j in joints:
        if j.link_name not in geometric:
            continue
        parent = j.parent_index
        while parent != pb.BASE_LINK and name_of[parent] not in geometric:
            parent = parent_of[parent]
        if name_of[parent] in geometric:
            pairs.add(frozenset((j.link_name, name_of[parent])))
    return pairs


def self_collision_pairs(joints: Sequence[JointInfo], with_geometry: Sequence[str]) -> tuple[tuple[str, str], ...]:
    """The robot link pairs to check for self-collision (see the module docstring), sorted."""
    exempt = adjacent_pairs(joints, with_geometry) | {frozenset(p) for p in ALWAYS_TOUCHING}
    exempt |= {frozenset((p.link_a, p.link_b)) for p in PROVEN_SEPARATED}
    names = list(with_geometry)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if frozenset((a, b)) not in exempt]
    return tuple(sorted(pairs))
