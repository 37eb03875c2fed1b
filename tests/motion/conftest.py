"""Small scenes for the motion primitives' unit tests: the paper's table and robot, and only the bodies a
test needs. Every world is real PyBullet, every plan real IK and OMPL."""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from tamp_cli.motion.actions import ActionPlanner
from tamp_cli.motion.context import MotionContext, MotionSettings
from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.world import World
from tests.conftest import PAPER_SCENARIO


def yaw_quat(yaw: float) -> list[float]:
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def scene_dict(
    objects: list[dict[str, Any]], *, sponge_yaw: float = 0.0, bins: list[dict[str, Any]] | None = None
) -> dict[str, Any]:
    """The paper's scene with ``objects`` (each into bin1 unless it says otherwise) and a wipe goal."""
    data = yaml.safe_load(PAPER_SCENARIO.read_text(encoding="utf-8"))
    data = copy.deepcopy(data)
    data.pop("expect", None)
    data["objects"] = [{k: v for k, v in o.items() if k != "bin"} for o in objects]
    if bins is not None:
        data["bins"] = bins
    data["tools"]["sponge"]["pose"]["quat_xyzw"] = yaw_quat(sponge_yaw)
    data["goals"] = {"in_bin": {o["name"]: o.get("bin", "bin1") for o in objects}, "clean": {"table": "table1"}}
    return data


def box(name: str, xy: tuple[float, float], size: tuple[float, float, float], yaw: float = 0.0) -> dict[str, Any]:
    return {
        "name": name,
        "shape": {"kind": "box", "size_m": list(size)},
        "pose": {"position_m": [xy[0], xy[1], 0.6], "quat_xyzw": yaw_quat(yaw)},
        "mass_kg": 0.1,
    }


def cylinder(name: str, xy: tuple[float, float], radius: float, height: float) -> dict[str, Any]:
    return {
        "name": name,
        "shape": {"kind": "cylinder", "radius_m": radius, "height_m": height},
        "pose": {"position_m": [xy[0], xy[1], 0.6]},
        "mass_kg": 0.1,
    }


class Rig:
    """A planning world with its checker, motion context and primitives."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.world = World.from_scenario(scenario)
        self.checker = CollisionChecker(self.world)
        self.ctx = MotionContext(self.world, self.checker, MotionSettings(seed=0))
        self.actions = ActionPlanner(self.ctx, scenario)

    def close(self) -> None:
        self.world.close()


MakeRig = Callable[..., Rig]


@pytest.fixture()
def make_rig(tmp_path: Path) -> Iterator[MakeRig]:
    rigs: list[Rig] = []

    def make(objects: list[dict[str, Any]], **kwargs: Any) -> Rig:
        path = tmp_path / f"scene{len(rigs)}.yaml"
        path.write_text(yaml.safe_dump(scene_dict(objects, **kwargs)), encoding="utf-8")
        rig = Rig(load_scenario(path))
        rigs.append(rig)
        return rig

    yield make
    for rig in rigs:
        rig.close()


def snapshot(world: World) -> tuple[Any, ...]:
    """Everything a primitive may change in the planning world, rounded for comparison."""
    state = world.snapshot()
    poses = {n: (np.round(p, 6).tolist(), np.round(q, 6).tolist()) for n, (p, q) in state.poses.items()}
    grasp = None if state.grasp is None else (state.grasp[0], np.round(state.grasp[1], 6).tolist())
    return (np.round(state.q, 6).tolist(), round(state.fingers_m, 6), grasp, poses)
