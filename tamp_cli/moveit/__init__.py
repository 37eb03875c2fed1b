"""Read MoveIt planning scenes and motion plan requests (YAML), and MotionBenchMaker problem sets.

See :mod:`tamp_cli.moveit.loader` for the functions and :mod:`tamp_cli.moveit.messages` for the types.
"""

from tamp_cli.moveit.loader import (
    MBM_FINGER_OPENING_M,
    MBM_JOINT4_UPPER_RAD,
    PANDA_ARM_JOINTS,
    PANDA_JOINTS,
    MbmProblem,
    list_problems,
    load_mbm_problem,
    load_mbm_set,
    load_motion_plan_request,
    load_planning_scene,
    to_world_spec,
)
from tamp_cli.moveit.messages import (
    CollisionObject,
    JointConstraint,
    MotionPlanRequest,
    PlanningScene,
    Pose,
    SolidPrimitive,
)

__all__ = [
    "MBM_FINGER_OPENING_M",
    "MBM_JOINT4_UPPER_RAD",
    "PANDA_ARM_JOINTS",
    "PANDA_JOINTS",
    "CollisionObject",
    "JointConstraint",
    "MbmProblem",
    "MotionPlanRequest",
    "PlanningScene",
    "Pose",
    "SolidPrimitive",
    "list_problems",
    "load_mbm_problem",
    "load_mbm_set",
    "load_motion_plan_request",
    "load_planning_scene",
    "to_world_spec",
]
