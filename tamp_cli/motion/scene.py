"""What the primitives know of the scenario besides the world: object shapes, the table, the bins, home."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet
from numpy.typing import NDArray

from tamp_cli.scenario.model import BinSpec, Scenario, TableSpec, shape_size
from tamp_cli.world.world import World

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SceneInfo:
    """Static facts of a scenario that the motion primitives share.

    Attributes:
        sizes: each movable body's bounding box in its own frame [m] (objects and the sponge).
        kinds: each movable body's shape kind (``box``, ``cylinder``, ``urdf``; the sponge is a box).
        table: the table; bins: the bins by name.
        sponge: the sponge's name.
        home_q: the scenario's home configuration [rad].
    """

    sizes: dict[str, tuple[float, float, float]]
    kinds: dict[str, str]
    table: TableSpec
    bins: dict[str, BinSpec]
    sponge: str
    home_q: FloatArray

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> SceneInfo:
        sponge = scenario.tools.sponge
        sizes = {o.name: shape_size(o.shape) for o in scenario.objects} | {sponge.name: sponge.size_m}
        kinds: dict[str, str] = {o.name: str(o.shape.kind) for o in scenario.objects} | {sponge.name: "box"}
        return cls(
            sizes,
            kinds,
            scenario.table,
            {b.name: b for b in scenario.bins},
            sponge.name,
            np.asarray(scenario.robot.home_joints_rad, dtype=float),
        )

    @property
    def top_z(self) -> float:
        """Height of the table top [m]."""
        return float(self.table.pose.position_m[2])


def support_below(world: World, scene: SceneInfo, obj: str) -> str:
    """The body ``obj`` stands on (a ray down from its bottom centre; the table when nothing else)."""
    body = world.body_id(obj)
    lo, hi = pybullet.getAABB(body, physicsClientId=world.client)
    cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
    hits = pybullet.rayTestBatch([(cx, cy, lo[2] + 0.002)], [(cx, cy, lo[2] - 0.02)], physicsClientId=world.client)
    hit = hits[0][0]
    if hit in (-1, body, world.robot):
        return scene.table.name
    return world.name_of(hit)


def resting_on(world: World, obj: str) -> list[str]:
    """Movable bodies whose bottom rests on ``obj``'s top (a mug standing on a tray)."""
    lo, hi = pybullet.getAABB(world.body_id(obj), physicsClientId=world.client)
    found = []
    for name in sorted(world.movable - {obj}):
        if world.attached is not None and world.attached.name == name:
            continue
        olo, ohi = pybullet.getAABB(world.body_id(name), physicsClientId=world.client)
        overlap = all(olo[i] < hi[i] and lo[i] < ohi[i] for i in range(2))
        if overlap and lo[2] + 0.5 * (hi[2] - lo[2]) < olo[2] <= hi[2] + 0.01:
            found.append(name)
    return found


def limit_margin(q: FloatArray, lower: FloatArray, upper: FloatArray) -> float:
    """Smallest distance of any joint to its nearer bound, as a fraction of that joint's range."""
    return float(np.min(np.minimum(q - lower, upper - q) / (upper - lower)))


def shoulder(world: World) -> tuple[float, float, float]:
    """World position of joint 2 (the shoulder), from which reach is measured [m]."""
    pos, _ = world.link_pose(world.link_index["panda_link2"])
    return pos


#: Distance from the shoulder (joint 2) to the grasp point that the Panda can reach [m] (datasheet 0.855).
PANDA_REACH_M = 0.855
