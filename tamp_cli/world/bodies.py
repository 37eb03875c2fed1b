"""Create PyBullet bodies from :class:`~tamp_cli.geometry.Primitive` descriptions."""

from __future__ import annotations

from collections.abc import Sequence

import pybullet

from tamp_cli.errors import InputError
from tamp_cli.geometry import Primitive
from tamp_cli.world import pb


def create_body(parts: Sequence[Primitive], client: int) -> int:
    """One body from one primitive, or one static compound body from several boxes and cylinders.

    A compound's base frame is the world origin and each part keeps its own pose, so Bullet tests the
    parts through one body (its compound AABB tree skips the parts that are far away).
    """
    if not parts:
        raise ValueError("`parts` must not be empty")
    if len(parts) == 1:
        return _single(parts[0], client)
    for p in parts:
        if p.movable or p.kind == "urdf":
            raise InputError(f"{p.name!r}: only static boxes and cylinders can be merged into one body")
        _check_dimensions(p)
    kinds = [pybullet.GEOM_BOX if p.kind == "box" else pybullet.GEOM_CYLINDER for p in parts]
    half = [[s / 2 for s in p.size_m] if p.size_m is not None else [0.0, 0.0, 0.0] for p in parts]
    radii = [p.radius_m or 0.0 for p in parts]
    lengths = [p.height_m or 0.0 for p in parts]
    positions = [list(p.position_m) for p in parts]
    orientations = [list(p.quat_xyzw) for p in parts]
    shape = pybullet.createCollisionShapeArray(
        shapeTypes=kinds,
        halfExtents=half,
        radii=radii,
        lengths=lengths,
        collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
        physicsClientId=client,
    )
    visual = pybullet.createVisualShapeArray(
        shapeTypes=kinds,
        halfExtents=half,
        radii=radii,
        lengths=lengths,
        rgbaColors=[list(p.rgba) for p in parts],
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
        physicsClientId=client,
    )
    return int(
        pybullet.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=shape, baseVisualShapeIndex=visual, physicsClientId=client
        )
    )


def _check_dimensions(p: Primitive) -> None:
    if p.kind == "box" and (p.size_m is None or min(p.size_m) <= 0):
        raise InputError(f"{p.name!r}: a box needs `size_m` with three positive extents")
    if p.kind == "cylinder" and (not p.radius_m or not p.height_m or p.radius_m <= 0 or p.height_m <= 0):
        raise InputError(f"{p.name!r}: a cylinder needs positive `radius_m` and `height_m`")


def _single(p: Primitive, client: int) -> int:
    mass = p.mass_kg if p.movable else 0.0
    if p.kind == "urdf":
        if not p.urdf_path:
            raise InputError(f"{p.name!r}: a urdf primitive needs `urdf_path`")
        try:
            body = int(
                pybullet.loadURDF(
                    p.urdf_path,
                    p.position_m,
                    p.quat_xyzw,
                    globalScaling=p.scale,
                    useFixedBase=not p.movable,
                    physicsClientId=client,
                )
            )
        except pybullet.error as exc:
            raise InputError(f"{p.name!r}: cannot load {p.urdf_path!r} from pybullet_data ({exc})") from exc
        info = pybullet.getDynamicsInfo(body, pb.BASE_LINK, physicsClientId=client)
        if p.movable and info[pb.DYNAMICS_MASS] == 0.0:
            # e.g. tray/traybox.urdf ships with a massless (static) base: give it the scenario's mass.
            pybullet.changeDynamics(body, pb.BASE_LINK, mass=p.mass_kg, physicsClientId=client)
        return body
    _check_dimensions(p)
    if p.kind == "box":
        assert p.size_m is not None
        half = [s / 2 for s in p.size_m]
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pybullet.createVisualShape(
            pybullet.GEOM_BOX, halfExtents=half, rgbaColor=p.rgba, physicsClientId=client
        )
    else:
        shape = pybullet.createCollisionShape(
            pybullet.GEOM_CYLINDER, radius=p.radius_m, height=p.height_m, physicsClientId=client
        )
        visual = pybullet.createVisualShape(
            pybullet.GEOM_CYLINDER, radius=p.radius_m, length=p.height_m, rgbaColor=p.rgba, physicsClientId=client
        )
    return int(
        pybullet.createMultiBody(
            baseMass=mass,
            baseCollisionShapeIndex=shape,
            baseVisualShapeIndex=visual,
            basePosition=p.position_m,
            baseOrientation=p.quat_xyzw,
            physicsClientId=client,
        )
    )
