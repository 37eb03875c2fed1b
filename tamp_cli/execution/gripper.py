"""Grasp and release under physics: close the fingers until both touch, hold with a fixed constraint.

CLOSE: both finger motors drive towards 0 at ``finger_speed_m_s`` with ``finger_force_n`` until each
finger has a contact point with the segment's object (or a finger reaches ``min_finger_opening_m``:
the grasp failed). Then a ``JOINT_FIXED`` constraint is created between ``panda_hand`` and the object
at their current relative pose (constraint frames are the bodies' centre-of-mass frames, as PyBullet
requires), the fingers keep squeezing ``grip_squeeze_m`` inside the contact width with
``grip_force_n``, and the world records the attachment (``World.attach``).

OPEN: the fingers open to the segment's ``finger_opening_m`` (at most the URDF's 0.04 m) while the
constraint still holds the object, so that the pads leave it; then the constraint is removed
(``World.detach``) and physics runs until the released object has been at rest for ``rest_steps`` steps
(bounded by ``release_max_steps``).
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np
import pybullet

from tamp_cli.execution.results import SegmentOutcome, SegmentStatus
from tamp_cli.motion.trajectory import Segment
from tamp_cli.world import pb

if TYPE_CHECKING:
    from tamp_cli.execution.executor import PhysicsExecutor

log = logging.getLogger(__name__)

#: pybullet_data's finger joint limit [m]; physics cannot open wider.
FINGER_URDF_MAX_M = 0.04

_LINK_COM_POSITION, _LINK_COM_ORIENTATION = 0, 1
#: Steps after letting go at which a released object that still touches only the fingers counts as hung
#: on them (0.1 s: time to fall clear of open fingers).
UNHOOK_AFTER_STEPS = 24


def fingers_touching(ex: PhysicsExecutor, body: int) -> tuple[bool, bool]:
    """Whether the left and the right finger each have a contact point with ``body``."""
    w = ex.world
    left, right = w.finger_joint_indices  # a finger's link index equals its joint index
    tol = ex.settings.touch_distance_m

    def touching(link: int) -> bool:
        points = pybullet.getContactPoints(w.robot, body, linkIndexA=link, physicsClientId=w.client)
        return any(p[pb.CONTACT_DISTANCE] < tol for p in points)

    return touching(left), touching(right)


def attach(ex: PhysicsExecutor, name: str) -> int:
    """Fix ``name`` to the hand at the current relative pose; returns the constraint id."""
    w, c = ex.world, ex.world.client
    body = w.body_id(name)
    hand = pybullet.getLinkState(w.robot, w.hand_link, computeForwardKinematics=1, physicsClientId=c)
    hand_pos, hand_quat = hand[_LINK_COM_POSITION], hand[_LINK_COM_ORIENTATION]
    obj_pos, obj_quat = pybullet.getBasePositionAndOrientation(body, physicsClientId=c)  # its COM frame
    inv_pos, inv_quat = pybullet.invertTransform(hand_pos, hand_quat)
    rel_pos, rel_quat = pybullet.multiplyTransforms(inv_pos, inv_quat, obj_pos, obj_quat)
    cid = int(
        pybullet.createConstraint(
            w.robot,
            w.hand_link,
            body,
            pb.BASE_LINK,
            pybullet.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            parentFramePosition=rel_pos,
            childFramePosition=[0.0, 0.0, 0.0],
            parentFrameOrientation=rel_quat,
            childFrameOrientation=[0.0, 0.0, 0.0, 1.0],
            physicsClientId=c,
        )
    )
    pybullet.changeConstraint(cid, maxForce=ex.settings.constraint_max_force_n, physicsClientId=c)
    if w.attached is None:
        w.attach(name)
    ex.constraint_id = cid
    ex.held = name
    ex.monitor.set_held(name)
    return cid


def detach(ex: PhysicsExecutor) -> str | None:
    """Remove the grasp constraint; returns the released object's name (None if nothing was held)."""
    name = ex.held
    if ex.constraint_id is not None:
        pybullet.removeConstraint(ex.constraint_id, physicsClientId=ex.world.client)
    ex.constraint_id = None
    ex.held = None
    ex.monitor.set_held(None)
    if ex.world.attached is not None:
        ex.world.detach()
    return name


def close(ex: PhysicsExecutor, seg: Segment, outcome: SegmentOutcome) -> None:
    """Close on ``seg.obj`` and hold it (see the module docstring); sets ``outcome.status`` on failure."""
    assert seg.obj is not None
    s = ex.settings
    if ex.held is not None:
        outcome.status = SegmentStatus.GRASP_FAILED
        outcome.message = f"cannot grasp {seg.obj}: the hand already holds {ex.held}"
        return
    body = ex.world.body_id(seg.obj)
    ex.finger_target_m = 0.0
    ex.finger_force_n = s.finger_force_n
    both = False
    for _ in range(s.grasp_max_steps):
        ex.step()
        left, right = fingers_touching(ex, body)
        if left and right:
            both = True
            break
        if float(np.min(ex.finger_positions())) <= s.min_finger_opening_m:
            break
    fingers = ex.finger_positions()
    if not both:
        outcome.status = SegmentStatus.GRASP_FAILED
        outcome.message = (
            f"the fingers closed to {float(np.mean(fingers)) * 1000:.1f} mm without holding {seg.obj} "
            f"(touching left/right: {fingers_touching(ex, body)})"
        )
        return
    ex.finger_target_m = max(0.0, float(np.mean(fingers)) - s.grip_squeeze_m)
    ex.finger_force_n = s.grip_force_n
    attach(ex, seg.obj)
    log.debug("grasped %s with the fingers at %s m", seg.obj, np.round(fingers, 4).tolist())
    ex.step(s.grasp_settle_steps)


def open_and_release(ex: PhysicsExecutor, seg: Segment, outcome: SegmentOutcome) -> None:
    """Release ``seg.obj``, open the fingers and wait until it rests; sets ``outcome.status``.

    With no ``seg.obj`` the fingers only open (backing off after a grasp that did not hold). A released
    object still moving after ``release_max_steps`` is ``STILL_MOVING``: a note, not a failure.
    """
    s = ex.settings
    if seg.obj is None:
        ex.finger_target_m = min(seg.finger_opening_m, FINGER_URDF_MAX_M)
        ex.finger_force_n = s.finger_force_n
        for _ in range(s.grasp_max_steps):
            ex.step()
            if float(np.max(np.abs(ex.finger_positions() - ex.finger_target_m))) < 1e-3:
                return
        return
    ex.finger_target_m = min(seg.finger_opening_m, FINGER_URDF_MAX_M)
    ex.finger_force_n = s.finger_force_n
    if ex.held != seg.obj:
        outcome.status = SegmentStatus.NOT_HELD
        outcome.message = f"cannot release {seg.obj}: the hand holds {ex.held or 'nothing'}"
    else:
        # Open first, let go once the fingers have left the object: released while the pads still pressed on
        # it, an object can stay hung on one finger (Bullet's soft finger contacts hold it by friction).
        for _ in range(s.grasp_max_steps):
            ex.step()
            if float(np.max(np.abs(ex.finger_positions() - ex.finger_target_m))) < 1e-3:
                break
        detach(ex)
    body = ex.world.body_id(seg.obj)
    still = 0
    unhooked = False
    try:
        for step in range(s.release_max_steps):
            ex.step()
            if step == UNHOOK_AFTER_STEPS and outcome.status is SegmentStatus.OK:
                unhooked = _unhook(ex, body)
            lin, ang = pybullet.getBaseVelocity(body, physicsClientId=ex.world.client)
            opened = float(np.max(np.abs(ex.finger_positions() - ex.finger_target_m))) < 1e-3
            resting = (
                float(np.linalg.norm(lin)) < s.rest_speed_m_s
                and float(np.linalg.norm(ang)) < s.rest_angular_speed_rad_s
            )
            still = still + 1 if resting and opened else 0
            if still >= s.rest_steps:
                return
    finally:
        if unhooked:
            _finger_contacts(ex, body, enable=True)
    if outcome.status is SegmentStatus.OK:
        outcome.status = SegmentStatus.STILL_MOVING
        outcome.message = f"{seg.obj} was still moving {s.release_max_steps} steps after its release"


def _touching_only_fingers(ex: PhysicsExecutor, body: int) -> bool:
    """Whether ``body`` touches the fingers and nothing else (it hangs on them)."""
    w = ex.world
    points = [p for p in pybullet.getContactPoints(bodyA=body, physicsClientId=w.client)
              if p[pb.CONTACT_DISTANCE] < ex.settings.touch_distance_m]  # fmt: skip
    fingers = set(w.finger_joint_indices)
    on_fingers = [p for p in points if p[2] == w.robot and p[4] in fingers]
    return bool(on_fingers) and len(on_fingers) == len(points)


def _finger_contacts(ex: PhysicsExecutor, body: int, *, enable: bool) -> None:
    w = ex.world
    for link in w.finger_joint_indices:
        pybullet.setCollisionFilterPair(w.robot, body, link, pb.BASE_LINK, int(enable), physicsClientId=w.client)


def _unhook(ex: PhysicsExecutor, body: int) -> bool:
    """A released object that still hangs on the open (or opening) fingers is let fall: Bullet's soft
    finger contacts can hold a box or a mug pressed into a pad's convex hull by friction, where real
    fingers opened around it would let it drop. Finger contacts with it are off until its release ends;
    returns whether they were switched off."""
    if not _touching_only_fingers(ex, body):
        return False
    log.debug("released object %s hangs on the fingers: finger contacts off until it rests", body)
    _finger_contacts(ex, body, enable=False)
    return True
