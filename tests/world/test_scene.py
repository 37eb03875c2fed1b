"""Scenario -> WorldSpec -> bodies: bottom-face poses become resting bodies at the right height."""

from __future__ import annotations

import math

import pybullet
import pytest

from tamp_cli.scenario import Scenario
from tamp_cli.world.collision import CLOSEST_QUERY_M
from tamp_cli.world.scene import scenario_to_world_spec, urdf_lowest_point_m
from tamp_cli.world.world import FLOOR_NAME, World


def _aabb(world: World, name: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    lo, hi = pybullet.getAABB(world.body_id(name), physicsClientId=world.client)
    return tuple(lo), tuple(hi)


def _gap(world: World, a: str, b: str) -> float:
    points = pybullet.getClosestPoints(world.body_id(a), world.body_id(b), 0.05, physicsClientId=world.client)
    return min(p[8] for p in points)


def test_spec_parts(scenario: Scenario) -> None:
    spec = scenario_to_world_spec(scenario)
    names = [b.name for b in spec.bodies]
    assert [n for n in names if n.startswith("table1/")] == ["table1/top"] + [f"table1/leg_{i}" for i in range(4)]
    assert len([n for n in names if n.startswith("bin1/")]) == 5
    assert {"tray1", "tray2", "mug", "sponge"} <= set(names)
    assert spec.base_position_m == (0.0, 0.0, 0.6)
    top = next(b for b in spec.bodies if b.name == "table1/top")
    assert top.size_m is not None
    assert top.position_m[2] + top.size_m[2] / 2 == pytest.approx(0.6)
    legs = [b for b in spec.bodies if b.name.startswith("table1/leg")]
    for leg in legs:
        assert leg.size_m is not None
        assert leg.position_m[2] - leg.size_m[2] / 2 == pytest.approx(0.0)  # on the floor
        assert leg.position_m[2] + leg.size_m[2] / 2 == pytest.approx(0.6 - 0.05)  # under the slab


def test_bodies_rest_on_the_table(world: World) -> None:
    for name in ("tray1", "tray2", "mug", "sponge", "bin1"):
        # Touching (within 0.1 mm), not floating and not sunk in.
        assert _gap(world, name, "table1") == pytest.approx(0.0, abs=1e-4), name
    lo, hi = _aabb(world, "bin1")
    assert (lo[0], lo[1], hi[0], hi[1]) == pytest.approx((-0.05, 0.35, 0.25, 0.65))
    assert hi[2] == pytest.approx(0.74)
    assert _gap(world, "table1", FLOOR_NAME) == pytest.approx(0.0, abs=1e-6)


def test_urdf_frame_origins_sit_above_their_lowest_point() -> None:
    # Measured against getAABB too: the tray's slanted walls reach 2.4 mm below its frame origin.
    assert urdf_lowest_point_m("tray/traybox.urdf", 0.3) == pytest.approx(-0.0024, abs=2e-4)
    assert urdf_lowest_point_m("objects/mug.urdf", 0.7) == pytest.approx(-0.001, abs=2e-4)
    client = pybullet.connect(pybullet.DIRECT)
    try:
        import pybullet_data

        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        body = pybullet.loadURDF("tray/traybox.urdf", [0, 0, 0], globalScaling=0.3, physicsClientId=client)
        lo, _ = pybullet.getAABB(body, physicsClientId=client)
        assert -0.005 < lo[2] < 0.0  # the frame origin is (almost) at the bottom, as the brief says
    finally:
        pybullet.disconnect(physicsClientId=client)


def test_massless_urdf_gets_the_scenario_mass(world: World) -> None:
    info = pybullet.getDynamicsInfo(world.body_id("tray1"), -1, physicsClientId=world.client)
    assert info[0] == pytest.approx(0.2)
    assert world.movable == {"tray1", "tray2", "mug", "sponge"}


def test_unmerged_world_has_one_body_per_part(scenario: Scenario) -> None:
    with World.from_scenario(scenario, merge_static=False) as w:
        assert "table1/top" in w.body_names and "bin1/wall_-y" in w.body_names
        assert _gap(w, "tray1", "table1/top") == pytest.approx(0.0, abs=1e-4)
    assert CLOSEST_QUERY_M > 0


def test_yawed_poses_rotate_about_the_bottom_face_centre(scenario: Scenario) -> None:
    quat = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))  # 90 degrees about z
    sponge = scenario.tools.sponge.model_copy(
        update={"pose": scenario.tools.sponge.pose.model_copy(update={"quat_xyzw": quat})}
    )
    rotated = scenario.model_copy(update={"tools": scenario.tools.model_copy(update={"sponge": sponge})})
    with World.from_scenario(rotated) as w:
        lo, hi = _aabb(w, "sponge")
        x, y, z = scenario.tools.sponge.pose.position_m
        sx, sy, sz = scenario.tools.sponge.size_m
        assert lo == pytest.approx((x - sy / 2, y - sx / 2, z), abs=1e-6)
        assert hi == pytest.approx((x + sy / 2, y + sx / 2, z + sz), abs=1e-6)
