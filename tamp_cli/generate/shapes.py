"""The objects a generated scene may hold: boxes, cylinders, trays and mugs of random graspable sizes.

Sizes are drawn so that the Panda's parallel gripper (8 cm between the open pads, 6.8 cm once a
clearance is kept on both sides) can take each object in at least one way: boxes and cylinders across
their narrow side, mugs across their body, trays by one wall. URDF models (pybullet_data's tray and mug)
get their ``size_m`` from PyBullet's bounding box of the scaled model, so it is exact.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from tamp_cli.generate.layout import Footprint, Vec2

Kind = Literal["box", "cylinder", "tray", "mug"]
KINDS: tuple[Kind, ...] = ("box", "cylinder", "tray", "mug")
#: How often each kind is drawn.
KIND_WEIGHTS = (0.32, 0.30, 0.18, 0.20)

#: The widest side the gripper can straddle with its clearance [m] (2 x (0.04 - 0.006)).
GRASPABLE_WIDTH_M = 0.068
TRAY_URDF = "tray/traybox.urdf"
MUG_URDF = "objects/mug.urdf"
#: Tray scales: 12-21 cm wide, 2.7-4.9 cm deep.
TRAY_SCALE = (0.2, 0.35)
#: Mug scales: the body stays narrower than :data:`GRASPABLE_WIDTH_M` (8.8 cm x scale).
MUG_SCALE = (0.5, 0.72)
#: A tray's floor is this fraction of its scale above its bottom (pybullet_data's traybox) [m per unit].
TRAY_FLOOR_PER_SCALE = 0.0254
#: A tray's flat floor reaches this far from its centre per unit of scale [m per unit].
TRAY_FLOOR_HALF_PER_SCALE = 0.235


@dataclass(frozen=True)
class ObjectShape:
    """A drawn object shape.

    Attributes:
        kind: box, cylinder, tray or mug.
        size_m: bounding box of the object in its own frame [m].
        shape: the scenario ``shape:`` mapping.
        mass_kg: its mass [kg].
        offset_m: centre of the bounding box relative to the object's frame in x y [m] (the mug's handle
            makes its box off-centre).
    """

    kind: Kind
    size_m: tuple[float, float, float]
    shape: dict[str, Any]
    mass_kg: float
    offset_m: Vec2 = (0.0, 0.0)

    def footprint(self, center: Vec2, yaw: float) -> Footprint:
        """A rectangle centred on the object's frame at ``center`` with ``yaw`` that covers both what the
        object covers on the table and the box the scenario checks assume (``size_m`` centred on the frame)."""
        ox, oy = self.offset_m
        return Footprint(center, (self.size_m[0] / 2 + abs(ox), self.size_m[1] / 2 + abs(oy)), yaw)


def _r(value: float, digits: int = 3) -> float:
    return round(float(value), digits)


def draw_shape(rng: np.random.Generator, kind: Kind | None = None) -> ObjectShape:
    """A random object of ``kind`` (drawn by :data:`KIND_WEIGHTS` when None)."""
    if kind is None:
        kind = KINDS[int(rng.choice(len(KINDS), p=KIND_WEIGHTS))]
    if kind == "box":
        narrow = _r(rng.uniform(0.025, 0.06))
        long = _r(rng.uniform(narrow, 0.12))
        height = _r(rng.uniform(0.03, 0.12))
        sx, sy = (narrow, long) if rng.random() < 0.5 else (long, narrow)
        mass = _r(float(np.clip(600.0 * sx * sy * height, 0.03, 0.5)))
        return ObjectShape("box", (sx, sy, height), {"kind": "box", "size_m": [sx, sy, height]}, mass)
    if kind == "cylinder":
        radius = _r(rng.uniform(0.015, 0.033))
        height = _r(rng.uniform(0.04, 0.15))
        mass = _r(float(np.clip(600.0 * math.pi * radius**2 * height, 0.03, 0.5)))
        shape = {"kind": "cylinder", "radius_m": radius, "height_m": height}
        return ObjectShape("cylinder", (2 * radius, 2 * radius, height), shape, mass)
    path, scale_range = (TRAY_URDF, TRAY_SCALE) if kind == "tray" else (MUG_URDF, MUG_SCALE)
    scale = _r(rng.uniform(*scale_range), 2)
    size, offset = urdf_box(path, scale)
    mass = _r(rng.uniform(0.1, 0.3) if kind == "tray" else rng.uniform(0.08, 0.25))
    shape = {"kind": "urdf", "path": path, "scale": scale, "size_m": list(size)}
    return ObjectShape(kind, size, shape, mass, offset)


@functools.lru_cache(maxsize=128)
def urdf_box(path: str, scale: float) -> tuple[tuple[float, float, float], Vec2]:
    """Bounding-box size of a pybullet_data URDF at ``scale`` (rounded up to mm) and its x y offset [m]."""
    import pybullet
    import pybullet_data

    client = pybullet.connect(pybullet.DIRECT)
    try:
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
        body = pybullet.loadURDF(path, globalScaling=scale, physicsClientId=client)
        lo, hi = pybullet.getAABB(body, physicsClientId=client)
    finally:
        pybullet.disconnect(physicsClientId=client)
    size = tuple(math.ceil((hi[i] - lo[i]) * 1000) / 1000 for i in range(3))
    offset = (round((lo[0] + hi[0]) / 2, 4), round((lo[1] + hi[1]) / 2, 4))
    return (size[0], size[1], size[2]), offset


def fits_in_tray(item: ObjectShape, tray: ObjectShape) -> bool:
    """Whether ``item`` can stand on ``tray``'s floor with room for the fingers around it."""
    if tray.kind != "tray" or item.kind not in ("box", "cylinder"):
        return False
    scale = float(tray.shape["scale"])
    floor_half = TRAY_FLOOR_HALF_PER_SCALE * scale
    # The fingers straddle the item's narrow side: each reaches 5 cm from its axis.
    return min(item.size_m[:2]) <= 0.05 and floor_half >= 0.055 and max(item.size_m[:2]) / 2 <= floor_half - 0.01
