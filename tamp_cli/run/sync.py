"""Make the planning world match the execution world after an action (objects and the grasp).

The arm stays at its planned configuration (the executor settles onto it); objects take the poses the
simulation gave them, and a held object is re-attached with the grasp the simulation actually has, so
the next motion is planned from what really happened.
"""

from __future__ import annotations

import pybullet

from tamp_cli.motion.grasps import compose, relative_transform
from tamp_cli.world.world import World


def sync_objects(planning: World, execution: World, held: str | None) -> None:
    """Copy every movable body's pose from ``execution`` into ``planning``; attach ``held`` there."""
    planning.detach()
    for name in sorted(planning.movable):
        pos, quat = execution.object_pose(name)
        planning.set_object_pose(name, pos, quat)
    if held is None:
        return
    # The grasp as it is in the simulation: object in the hand frame, applied to the planned hand pose.
    hand_pos, hand_quat = _hand_pose(execution)
    obj_pos, obj_quat = execution.object_pose(held)
    rel = relative_transform(hand_pos, hand_quat, obj_pos, obj_quat)
    p_hand_pos, p_hand_quat = planning.link_pose(planning.hand_link)
    pos, quat = compose(p_hand_pos, p_hand_quat, *rel)
    planning.set_object_pose(held, pos, quat)
    planning.attach(held)


def _hand_pose(world: World) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    state = pybullet.getLinkState(
        world.robot, world.hand_link, computeForwardKinematics=1, physicsClientId=world.client
    )
    p, q = state[4], state[5]
    return (p[0], p[1], p[2]), (q[0], q[1], q[2], q[3])
