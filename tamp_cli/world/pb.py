"""PyBullet's positional tuples, named once.

PyBullet returns plain tuples from ``getJointInfo``, ``getContactPoints``, ``getClosestPoints`` and
``getLinkState``. Every other module reads them through these names (or the NamedTuples built from
them), never through bare indices.
"""

from __future__ import annotations

from typing import NamedTuple

# getJointInfo(body, j) fields.
JOINT_INDEX = 0
JOINT_NAME = 1
JOINT_TYPE = 2
JOINT_LOWER = 8
JOINT_UPPER = 9
JOINT_LINK_NAME = 12
JOINT_PARENT_INDEX = 16

# getContactPoints() / getClosestPoints() fields.
CONTACT_BODY_A = 1
CONTACT_BODY_B = 2
CONTACT_LINK_A = 3
CONTACT_LINK_B = 4
CONTACT_POSITION_ON_A = 5
CONTACT_POSITION_ON_B = 6
CONTACT_DISTANCE = 8

# getLinkState(body, link) fields: the URDF link frame (not the inertial frame).
LINK_FRAME_POSITION = 4
LINK_FRAME_ORIENTATION = 5

# getDynamicsInfo(body, link) fields.
DYNAMICS_MASS = 0
DYNAMICS_LOCAL_INERTIAL_POSITION = 3
DYNAMICS_LOCAL_INERTIAL_ORIENTATION = 4

#: The link index PyBullet uses for a body's base.
BASE_LINK = -1


class Contact(NamedTuple):
    """One contact or closest-point record, with names instead of positions.

    Attributes:
        body_a / body_b: PyBullet body ids.
        link_a / link_b: link indices (-1 = base).
        distance_m: signed distance [m]; negative means penetration.
        position_on_b: the point on body B [m, world frame].
    """

    body_a: int
    body_b: int
    link_a: int
    link_b: int
    distance_m: float
    position_on_b: tuple[float, float, float]


def contact_from_tuple(raw: tuple[object, ...]) -> Contact:
    """Convert one raw ``getContactPoints``/``getClosestPoints`` tuple into a :class:`Contact`."""
    pos = raw[CONTACT_POSITION_ON_B]
    return Contact(
        body_a=int(raw[CONTACT_BODY_A]),  # type: ignore[call-overload]
        body_b=int(raw[CONTACT_BODY_B]),  # type: ignore[call-overload]
        link_a=int(raw[CONTACT_LINK_A]),  # type: ignore[call-overload]
        link_b=int(raw[CONTACT_LINK_B]),  # type: ignore[call-overload]
        distance_m=float(raw[CONTACT_DISTANCE]),  # type: ignore[arg-type]
        position_on_b=tuple(pos),  # type: ignore[arg-type]
    )
