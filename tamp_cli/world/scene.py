"""Scenario -> :class:`~tamp_cli.geometry.WorldSpec`: the table, bins, objects and sponge as primitives.

Scenario poses are the centres of bottom faces (objects, bins, sponge) or of the top surface (table);
primitives want geometric centres (box, cylinder) or URDF frame origins, so this module converts.

Static bodies made of several boxes are named ``owner/part`` (``table1/top``, ``bin1/wall_-x``); the
world merges the parts of one owner into one body and reports collisions with the owner's name.
"""

from __future__ import annotations

import functools

import pybullet
import pybullet_data

from tamp_cli.errors import ScenarioError
from tamp_cli.geometry import Primitive, Quat, Vec3, WorldSpec
from tamp_cli.scenario.model import BinSpec, BoxShape, CylinderShape, ObjectSpec, Scenario, TableSpec
from tamp_cli.world import pb

#: Table legs: square section [m] and inset of their outer faces from the slab's edges [m].
LEG_SIZE_M = 0.05
LEG_INSET_M = 0.03

_TABLE_RGBA = (0.55, 0.4, 0.25, 1.0)
_BIN_RGBA = (0.2, 0.35, 0.7, 1.0)
_OBJECT_RGBA = (0.8, 0.3, 0.2, 1.0)
_SPONGE_RGBA = (0.95, 0.85, 0.2, 1.0)


def rotate(quat_xyzw: Quat, v: Vec3) -> Vec3:
    """Rotate vector ``v`` by the unit quaternion ``quat_xyzw``."""
    x, y, z, w = quat_xyzw
    # v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]
    ccx, ccy, ccz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (v[0] + 2 * (w * cx + ccx), v[1] + 2 * (w * cy + ccy), v[2] + 2 * (w * cz + ccz))


def _offset(position: Vec3, quat_xyzw: Quat, local: Vec3) -> Vec3:
    d = rotate(quat_xyzw, local)
    return (position[0] + d[0], position[1] + d[1], position[2] + d[2])


def scenario_to_world_spec(scenario: Scenario) -> WorldSpec:
    """Build the world description of a validated scenario.

    Raises:
        ScenarioError: a URDF object's file is not in pybullet_data or has no collision geometry.
    """
    bodies: list[Primitive] = []
    bodies += table_primitives(scenario.table)
    for b in scenario.bins:
        bodies += bin_primitives(b)
    bodies += [object_primitive(o) for o in scenario.objects]
    sponge = scenario.tools.sponge
    bodies.append(
        Primitive(
            name=sponge.name,
            kind="box",
            position_m=_offset(sponge.pose.position_m, sponge.pose.quat_xyzw, (0.0, 0.0, sponge.size_m[2] / 2)),
            quat_xyzw=sponge.pose.quat_xyzw,
            size_m=sponge.size_m,
            movable=True,
            mass_kg=sponge.mass_kg,
            rgba=_SPONGE_RGBA,
        )
    )
    base = scenario.robot.base_pose
    return WorldSpec(base_position_m=base.position_m, base_quat_xyzw=base.quat_xyzw, bodies=tuple(bodies))


def table_primitives(table: TableSpec) -> list[Primitive]:
    """The top slab and four legs reaching down to the floor (z = 0)."""
    sx, sy, thick = table.size_m
    pos, quat = table.pose.position_m, table.pose.quat_xyzw
    top_z = pos[2]
    parts = [
        Primitive(
            name=f"{table.name}/top",
            kind="box",
            position_m=_offset(pos, quat, (0.0, 0.0, -thick / 2)),
            quat_xyzw=quat,
            size_m=(sx, sy, thick),
            rgba=_TABLE_RGBA,
        )
    ]
    leg_h = top_z - thick
    dx = sx / 2 - LEG_INSET_M - LEG_SIZE_M / 2
    dy = sy / 2 - LEG_INSET_M - LEG_SIZE_M / 2
    for i, (fx, fy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        parts.append(
            Primitive(
                name=f"{table.name}/leg_{i}",
                kind="box",
                position_m=_offset(pos, quat, (fx * dx, fy * dy, -thick - leg_h / 2)),
                quat_xyzw=quat,
                size_m=(LEG_SIZE_M, LEG_SIZE_M, leg_h),
                rgba=_TABLE_RGBA,
            )
        )
    return parts


def bin_primitives(spec: BinSpec) -> list[Primitive]:
    """An open box: a bottom plate and four walls of ``wall_thickness_m`` on top of its rim."""
    sx, sy, sz = spec.size_m
    t = spec.wall_thickness_m
    pos, quat = spec.pose.position_m, spec.pose.quat_xyzw
    wall_h = sz - t
    wall_z = t + wall_h / 2
    layout: list[tuple[str, Vec3, Vec3]] = [
        ("bottom", (0.0, 0.0, t / 2), (sx, sy, t)),
        ("wall_+x", (sx / 2 - t / 2, 0.0, wall_z), (t, sy, wall_h)),
        ("wall_-x", (-sx / 2 + t / 2, 0.0, wall_z), (t, sy, wall_h)),
        ("wall_+y", (0.0, sy / 2 - t / 2, wall_z), (sx - 2 * t, t, wall_h)),
        ("wall_-y", (0.0, -sy / 2 + t / 2, wall_z), (sx - 2 * t, t, wall_h)),
    ]
    return [
        Primitive(
            name=f"{spec.name}/{part}",
            kind="box",
            position_m=_offset(pos, quat, centre),
            quat_xyzw=quat,
            size_m=size,
            rgba=_BIN_RGBA,
        )
        for part, centre, size in layout
    ]


def object_primitive(obj: ObjectSpec) -> Primitive:
    """A movable object whose bottom face rests at ``obj.pose``."""
    pos, quat = obj.pose.position_m, obj.pose.quat_xyzw
    shape = obj.shape
    if isinstance(shape, BoxShape):
        return Primitive(
            name=obj.name,
            kind="box",
            position_m=_offset(pos, quat, (0.0, 0.0, shape.size_m[2] / 2)),
            quat_xyzw=quat,
            size_m=shape.size_m,
            movable=True,
            mass_kg=obj.mass_kg,
            rgba=_OBJECT_RGBA,
        )
    if isinstance(shape, CylinderShape):
        return Primitive(
            name=obj.name,
            kind="cylinder",
            position_m=_offset(pos, quat, (0.0, 0.0, shape.height_m / 2)),
            quat_xyzw=quat,
            radius_m=shape.radius_m,
            height_m=shape.height_m,
            movable=True,
            mass_kg=obj.mass_kg,
            rgba=_OBJECT_RGBA,
        )
    # The URDF's frame origin goes where its lowest collision point rests on the bottom face's plane.
    lowest = urdf_lowest_point_m(shape.path, shape.scale)
    return Primitive(
        name=obj.name,
        kind="urdf",
        position_m=_offset(pos, quat, (0.0, 0.0, -lowest)),
        quat_xyzw=quat,
        urdf_path=shape.path,
        scale=shape.scale,
        movable=True,
        mass_kg=obj.mass_kg,
        rgba=_OBJECT_RGBA,
    )


@functools.lru_cache(maxsize=64)
def urdf_lowest_point_m(path: str, scale: float) -> float:
    """Height [m] of a pybullet_data URDF's lowest collision point above its frame origin (upright).

    Measured as the signed distance to a slab whose top is at the origin's height, so it includes
    Bullet's collision margins: ``tray/traybox.urdf`` at scale 0.3 gives -0.0024 (its slanted walls
    reach 2.4 mm below the frame), ``objects/mug.urdf`` at 0.7 gives -0.001 (the hull margin).
    """
    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        try:
            body = pybullet.loadURDF(path, [0, 0, 1.0], globalScaling=scale, physicsClientId=client)
        except pybullet.error as exc:
            raise ScenarioError(f"{path}: cannot load this URDF from pybullet_data ({exc})") from exc
        slab_shape = pybullet.createCollisionShape(
            pybullet.GEOM_BOX, halfExtents=[10.0, 10.0, 0.5], physicsClientId=client
        )
        slab = pybullet.createMultiBody(0, slab_shape, basePosition=[0, 0, 0.5], physicsClientId=client)
        points = pybullet.getClosestPoints(body, slab, 2.0, physicsClientId=client)
        if not points:
            raise ScenarioError(f"{path}: the URDF has no collision geometry")
        # The slab's top is at the frame origin's height, so the gap is the lowest point's height.
        return min(float(p[pb.CONTACT_DISTANCE]) for p in points)
    finally:
        pybullet.disconnect(physicsClientId=client)
