"""The MoveIt loader against the MotionBenchMaker sample shipped as package data (the ``mbm_dir`` fixture)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamp_cli.moveit import (
    MBM_FINGER_OPENING_M,
    MBM_JOINT4_UPPER_RAD,
    PANDA_ARM_JOINTS,
    list_problems,
    load_mbm_problem,
    load_mbm_set,
    to_world_spec,
)

# Objects per scene in each set (the same ids in the same order in all 100 scenes of a set).
SET_OBJECTS = {
    "bookshelf_small_panda": ("Can1", "Can2", "Can3", "shelf_bottom", "shelf_top", "side_left", "side_right"),
    "box_panda": ("Can1", "base", "side_back", "side_cap", "side_front", "side_left", "side_right"),
    "table_pick_panda": (
        "Can1", "Cube", "Object1", "Object2", "Object3", "Object4", "Object5", "table_leg_left_back",
        "table_leg_left_front", "table_leg_right_back", "table_leg_right_front", "table_top",
    ),
}  # fmt: skip
READY = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)  # every start in the three sets


def test_box_panda_problem_1_obstacles(mbm_dir: Path) -> None:
    problem = load_mbm_problem(mbm_dir / "box_panda", 1)
    scene = problem.scene
    assert (problem.set_name, problem.index) == ("box_panda", 1)
    assert scene.robot_model_name == "panda"
    assert tuple(o.id for o in scene.collision_objects) == SET_OBJECTS["box_panda"]
    cap = scene.object("side_cap")
    assert cap.pose is None and cap.frame_id == ""
    (box,) = cap.primitives
    assert box.type == "box"
    assert box.size_m == (0.7, 0.7, 0.04)
    assert box.pose.position_m == (0.6688661993428116, 0.1777992022538258, 0.4237735542248464)
    assert box.pose.quat_xyzw == pytest.approx(
        (-0.0283616206065852, 0.3818591884381666, 0.06842333535374601, 0.9212477548743235), rel=1e-12
    )
    (can,) = scene.object("Can1").primitives
    assert (can.type, can.height_m, can.radius_m) == ("cylinder", 0.14, 0.03)
    assert can.pose.position_m == (0.5408380884576693, 0.3580155146897772, -0.3762264457751537)


def test_box_panda_problem_1_world_spec(mbm_dir: Path) -> None:
    world = to_world_spec(load_mbm_problem(mbm_dir / "box_panda", 1).scene)
    assert tuple(b.name for b in world.bodies) == SET_OBJECTS["box_panda"]
    assert world.base_position_m == (0.0, 0.0, 0.0)
    assert (world.finger_opening_m, world.joint4_upper_rad, world.floor) == (0.065, 0.0873, False)
    can = world.bodies[0]
    assert (can.kind, can.radius_m, can.height_m, can.movable) == ("cylinder", 0.03, 0.14, False)
    base = world.bodies[1]
    assert (base.kind, base.size_m) == ("box", (0.7, 0.7, 0.04))
    assert base.position_m == (0.5699634262116842, 0.1630262043531711, -0.4862264457751538)


def test_box_panda_problem_1_start_and_goal(mbm_dir: Path) -> None:
    problem = load_mbm_problem(mbm_dir / "box_panda", 1)
    assert problem.start.shape == (7,) and problem.goal.shape == (7,)
    np.testing.assert_array_equal(problem.start, READY)
    goal = (0.4534448383669427, 1.7628, 0.1941262264518609, -0.8667848896139277, -0.3798524112731043,
            2.606927984171601, -0.1898611792470702)  # fmt: skip
    np.testing.assert_array_equal(problem.goal, goal)
    assert not problem.start.flags.writeable and not problem.goal.flags.writeable
    assert problem.request.start_positions["panda_finger_joint1"] == 0.065
    assert problem.request.group_name == "panda_arm"
    assert (problem.request.planner_id, problem.request.allowed_planning_time_s) == ("BKPIECEGood", 60.0)
    assert problem.request.num_planning_attempts == 2


def test_allowed_collision_pairs(mbm_dir: Path) -> None:
    scene = load_mbm_problem(mbm_dir / "box_panda", 1).scene
    pairs = scene.allowed_collisions
    assert len(pairs) == 34
    assert all(a < b for a, b in pairs)
    hand = {b if a == "panda_hand" else a for a, b in pairs if "panda_hand" in (a, b)}
    # Row panda_hand of the file's matrix.
    assert hand == {"panda_leftfinger", "panda_rightfinger", "panda_link3", "panda_link4", "panda_link6",
                    "panda_link7"}  # fmt: skip
    assert ("panda_link0", "panda_link1") in pairs and ("panda_hand", "panda_link5") not in pairs
    assert to_world_spec(scene).allowed_pairs == tuple(sorted(pairs))


@pytest.mark.parametrize("set_name", sorted(SET_OBJECTS))
def test_every_problem_loads(mbm_dir: Path, set_name: str) -> None:
    set_dir = mbm_dir / set_name
    assert list_problems(set_dir) == list(range(1, 101))
    problems = load_mbm_set(set_dir)
    assert len(problems) == 100
    first_pairs = problems[0].scene.allowed_collisions
    for problem in problems:
        assert problem.set_name == set_name
        assert tuple(o.id for o in problem.scene.collision_objects) == SET_OBJECTS[set_name]
        assert problem.scene.allowed_collisions == first_pairs
        # The scene's robot_state is all zeros; the start is in the request.
        assert set(problem.scene.joint_positions.values()) == {0.0}
        np.testing.assert_array_equal(problem.start, READY)
        assert np.all(np.isfinite(problem.goal))
        assert set(problem.request.goal_constraints) == set(PANDA_ARM_JOINTS)
        world = to_world_spec(problem.scene)
        assert len(world.bodies) == len(SET_OBJECTS[set_name])
        assert world.finger_opening_m == MBM_FINGER_OPENING_M
        assert world.joint4_upper_rad == MBM_JOINT4_UPPER_RAD
