"""Random scenarios from a seed: the ordering constraints, goals and faults around :mod:`.scene`'s layout.

Scene ``i`` of seed ``s`` depends only on ``(s, i)`` (``numpy.random.SeedSequence([s, i])``), so a
scene can be regenerated alone and a larger ``count`` only adds scenes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp_cli.errors import InputError
from tamp_cli.generate.scene import DrawFailed, SceneDraw, can_carry
from tamp_cli.generate.shapes import GRASPABLE_WIDTH_M, ObjectShape, draw_shape

#: Objects per scene when not given.
DEFAULT_OBJECTS = (1, 8)
#: Chance that a scene stacks one object in a tray or on a box (when it has a carrier).
STACK_PROBABILITY = 0.4
#: Chance that a scene injects one fault.
FAULT_PROBABILITY = 0.2
#: Chance that a scene has a wipe goal.
WIPE_PROBABILITY = 0.85
#: Draws of one scene before giving up (each is fast; a failure means a crowded table).
_MAX_DRAWS = 200


@dataclass(frozen=True)
class GeneratedScene:
    """A generated scenario: its file stem, its mapping (the YAML document) and what makes it special."""

    name: str
    data: dict[str, Any]
    notes: tuple[str, ...]


def parse_object_range(text: str) -> tuple[int, int]:
    """``"5"`` -> (5, 5); ``"1-8"`` -> (1, 8). Each bound must be within 1..8."""
    lo_text, sep, hi_text = text.partition("-")
    try:
        lo = int(lo_text)
        hi = int(hi_text) if sep else lo
    except ValueError:
        raise InputError(f"--objects {text!r}: expected N or MIN-MAX, e.g. 4 or 1-8") from None
    if not 1 <= lo <= hi <= 8:
        raise InputError(f"--objects {text!r}: needs 1 <= MIN <= MAX <= 8")
    return lo, hi


def generate_scenes(seed: int, count: int, objects: tuple[int, int] = DEFAULT_OBJECTS) -> list[GeneratedScene]:
    """``count`` scenes of seed ``seed`` with between ``objects[0]`` and ``objects[1]`` objects each."""
    if count < 1:
        raise InputError(f"--count must be >= 1, got {count}")
    if seed < 0:
        raise InputError(f"--seed must be >= 0, got {seed}")
    return [generate_scene(seed, i, objects) for i in range(count)]


def generate_scene(seed: int, index: int, objects: tuple[int, int] = DEFAULT_OBJECTS) -> GeneratedScene:
    """Scene ``index`` of seed ``seed`` (see the module docstring)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    n = int(rng.integers(objects[0], objects[1] + 1))
    name = f"gen_s{seed}_{index:04d}"
    for _ in range(_MAX_DRAWS):
        try:
            data, notes = _draw(rng, n, name, seed, index)
        except DrawFailed:
            continue
        return GeneratedScene(name, data, tuple(notes))
    raise InputError(f"scene {index} of seed {seed}: no layout of {n} objects found in {_MAX_DRAWS} draws")


def _draw(rng: np.random.Generator, n: int, name: str, seed: int, index: int) -> tuple[dict[str, Any], list[str]]:
    draw = SceneDraw(rng, n, name)
    table, robot = draw.table_and_robot()
    names = [f"o{i + 1}_{k}" for i, k in enumerate(_kinds(rng, n))]
    shapes = {nm: draw_shape(rng, nm.split("_", 1)[1]) for nm in names}  # type: ignore[arg-type]
    stacked = _choose_stack(rng, names, shapes)
    n_bins = int(rng.integers(1, min(3, n) + 1))
    # Every bin gets at least one object: a random first n_bins objects go one to each bin.
    shuffled = [str(nm) for nm in rng.permutation(names)]
    assignment = {nm: f"bin{k + 1 if k < n_bins else int(rng.integers(n_bins)) + 1}" for k, nm in enumerate(shuffled)}
    per_bin = [[shapes[nm] for nm in names if assignment[nm] == f"bin{b + 1}"] for b in range(n_bins)]
    bins = draw.bins(per_bin)
    wipe = rng.random() < WIPE_PROBABILITY
    if wipe:
        table["wipe_area"] = draw.wipe_area()
    sponge = draw.sponge()
    objects: dict[str, dict[str, Any]] = {}
    for nm in names:
        if nm in stacked:
            continue
        objects[nm] = draw.place_object(nm, shapes[nm])
    for above, below in stacked.items():
        objects[above] = draw.stack_on(above, shapes[above], objects[below], shapes[below])
    ordered = [objects[nm] for nm in names]
    _add_after(rng, names, stacked, objects)
    goals: dict[str, Any] = {"in_bin": {nm: assignment[nm] for nm in names}}
    if wipe:
        goals["clean"] = {"table": "table1", "after": _wipe_after(rng, draw, names, objects, shapes)}
    data: dict[str, Any] = {
        "schema": 1,
        "name": name,
        "description": "",
        "robot": robot,
        "table": table,
        "bins": bins,
        "objects": ordered,
        "tools": {"gripper": "l_gripper", "sponge": sponge},
        "goals": goals,
    }
    notes = list(draw.notes)
    fault = _fault(rng, names, shapes, assignment, bins, draw) if rng.random() < FAULT_PROBABILITY else None
    if fault is not None:
        data["faults"] = [fault]
        notes.append(f"{fault['kind']} fault on {fault['object']}")
    kinds = ", ".join(f"{sum(nm.endswith(k) for nm in names)} {k}" for k in ("box", "cylinder", "tray", "mug"))
    data["description"] = (
        f"generated by `tamp generate --seed {seed}` (scene {index}): {n} objects ({kinds}), {n_bins} bin(s)"
        + ("" if wipe else ", no wiping")
        + (f"; {'; '.join(notes)}" if notes else "")
    )
    return data, notes


def graspable_however_it_lands(shape: ObjectShape) -> bool:
    """Whether an object dropped on the table keeps a side the gripper takes from above, on any face.

    A cylinder that lands on its side rolls (off the table, often), so cylinders never qualify. A box lying
    on a face shows the other two dimensions from above; on its broad face that is its middle and largest
    one, so its middle dimension must fit the open gripper. A box 4 x 10 x 10 cm that falls flat is
    10 x 10 cm across, and no top-down grasp takes it. Trays and mugs land on their bottom or their side and
    keep a wall or a body to hold.
    """
    if shape.kind == "cylinder":
        return False
    if shape.kind == "box":
        return sorted(shape.size_m)[1] <= GRASPABLE_WIDTH_M
    return True


def _kinds(rng: np.random.Generator, n: int) -> list[str]:
    from tamp_cli.generate.shapes import KIND_WEIGHTS, KINDS

    return [KINDS[int(rng.choice(len(KINDS), p=KIND_WEIGHTS))] for _ in range(n)]


def _choose_stack(rng: np.random.Generator, names: list[str], shapes: dict[str, ObjectShape]) -> dict[str, str]:
    """At most one pair {above: below} where ``above`` fits in or on ``below``."""
    if rng.random() >= STACK_PROBABILITY:
        return {}
    pairs = [(a, b) for a in names for b in names if a != b and can_carry(shapes[b], shapes[a])]
    if not pairs:
        return {}
    above, below = pairs[int(rng.integers(len(pairs)))]
    return {above: below}


def _add_after(
    rng: np.random.Generator, names: list[str], stacked: dict[str, str], objects: dict[str, dict[str, Any]]
) -> None:
    """A random DAG: a random order in which every stacked object comes before its carrier; each object may
    wait for one or two objects earlier in that order."""
    order = list(rng.permutation(names))
    for above, below in stacked.items():
        ia, ib = order.index(above), order.index(below)
        if ia > ib:
            order[ia], order[ib] = order[ib], order[ia]
    for k, nm in enumerate(order):
        if k == 0 or rng.random() >= 0.5:
            continue
        n_deps = int(rng.integers(1, min(2, k) + 1))
        deps = sorted(str(d) for d in rng.choice(order[:k], size=n_deps, replace=False))
        objects[nm]["after"] = deps


def _wipe_after(
    rng: np.random.Generator,
    draw: SceneDraw,
    names: list[str],
    objects: dict[str, dict[str, Any]],
    shapes: dict[str, ObjectShape],
) -> str | list[str]:
    """``all``, or the objects that stand in (or near) the wipe area plus a random few."""
    if rng.random() < 0.6:
        return "all"
    from tamp_cli.generate.layout import separated

    must = []
    for nm in names:
        x, y, _ = objects[nm]["pose"]["position_m"]
        yaw = 2 * math.atan2(objects[nm]["pose"]["quat_xyzw"][2], objects[nm]["pose"]["quat_xyzw"][3])
        near = draw.area is not None and not separated(shapes[nm].footprint((x, y), yaw), draw.area, 0.12)
        if near or rng.random() < 0.3:
            must.append(nm)
    return must or "all"


def _fault(
    rng: np.random.Generator,
    names: list[str],
    shapes: dict[str, ObjectShape],
    assignment: dict[str, str],
    bins: list[dict[str, Any]],
    draw: SceneDraw,
) -> dict[str, Any] | None:
    """A slip early in a transfer, or a first release that lands on a free spot of the table.

    Faults are there to exercise replanning, so they are drawn to leave the task feasible. The object must
    be bound for a bin on the table: the transfer to a floor bin leaves the table early, and what drops
    there lands on the floor, out of reach. And it must stay graspable from above however it lands
    (:func:`graspable_however_it_lands`), since a slipped object, or one released from above a bin's rim
    onto the table, may land on any face. A missed release lands well inside the table.
    """
    candidates = [
        nm
        for nm in names
        if next(b for b in bins if b["name"] == assignment[nm])["pose"]["position_m"][2] > 0
        and graspable_however_it_lands(shapes[nm])
    ]
    if not candidates:
        return None
    if rng.random() < 0.5:
        obj = candidates[int(rng.integers(len(candidates)))]
        return {"kind": "slip", "object": obj, "at_fraction": round(float(rng.uniform(0.05, 0.25)), 2)}
    on_table = candidates
    obj = on_table[int(rng.integers(len(on_table)))]
    spec = next(b for b in bins if b["name"] == assignment[obj])
    bx, by, _ = spec["pose"]["position_m"]
    from tamp_cli.generate.layout import Footprint, inside

    for _ in range(200):
        spot = draw.point_in_reach(0.38, 0.58)
        probe = Footprint(spot, (0.06, 0.06), 0.0)
        if inside(probe, draw.top_lo, draw.top_hi, 0.1) and draw.free(probe, 0.06, 0.08):
            offset = [round(spot[0] - bx, 3), round(spot[1] - by, 3), 0.0]
            return {"kind": "release_offset", "object": obj, "offset_m": offset}
    return None
