"""Generated abuse cases for tamp's input boundary, by family (used by fuzz_cli.py and the tests).

Each case is a scenario file (a mutation of a shipped scenario) or a command line, plus what an honest
tool must do with it. The families: keys, types, numbers, names, references, geometry, yaml (syntax),
tags (and aliases), files, counts and cli (option abuses). Every case is a pure function of the family,
the seed and the index, so a run is reproducible.

The oracles, checked by the runner on every case: no exit 70 (internal error), no hang, at most one line
on stderr, and for the cases that carry a ``number`` (a value set at a key path) no exit 0 unless the
value lies in the documented range of that key (:func:`in_documented_range`).
"""

from __future__ import annotations

import copy
import math
import random
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from tamp_cli.scenario import limits
from tamp_cli.scenario.reserved import ENCODING_NAMES

REPO = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p for p in (REPO / "scenarios").glob("*.yaml") if p.stem != "dependency_cycle")
PLACEHOLDER = "@@FUZZ@@"

#: Franka datasheet joint limits [rad] (joint 4's upper bound per the datasheet).
JOINT_LIMITS = [
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
]
PDDL_WORDS = ["object", "and", "or", "not", "either", "define", "domain", "problem", "forall", "exists", "when"]
PDDL_WORDS += ["at", "over", "start", "end", "all", "imply", "number", "types", "action", "increase"]


@dataclass
class Case:
    """One abuse: a file to write (``text`` or ``raw``) and the command to run on it.

    Attributes:
        family / name: what kind of abuse, and which.
        text / raw: the scenario file's content (text, or bytes); None for cases that make their own file.
        args: the command after ``tamp``; ``{file}`` stands for the written file.
        special: a file kind the runner makes instead (``fifo``, ``dir``, ``devnull``, ``long_name``, ...).
        number: ``(key path, value)`` set by a numbers case, for the range oracle.
    """

    family: str
    name: str
    text: str | None = None
    raw: bytes | None = None
    args: list[str] = field(default_factory=lambda: ["validate", "{file}"])
    special: str | None = None
    number: tuple[tuple[Any, ...], Any] | None = None


def base(rng: random.Random) -> tuple[Path, dict[str, Any]]:
    path = rng.choice(SHIPPED)
    return path, yaml.safe_load(path.read_text(encoding="utf-8"))


def dump(data: Any, raw_token: str | None = None) -> str:
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=10_000)
    if raw_token is not None:
        text = text.replace(f"'{PLACEHOLDER}'", raw_token).replace(PLACEHOLDER, raw_token)
    return text


def leaves(node: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], Any]]:
    """Every (key path, value) of scalars in a loaded document."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from leaves(v, (*path, i))
    else:
        yield path, node


def mappings(node: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[tuple[Any, ...], dict[str, Any]]]:
    if isinstance(node, dict):
        yield path, node
        for k, v in node.items():
            yield from mappings(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from mappings(v, (*path, i))


def get_at(data: Any, path: tuple[Any, ...]) -> Any:
    """The value at ``path``, or None when the path does not exist."""
    node = data
    for key in path:
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            return None
    return node


def set_at(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    out = copy.deepcopy(data)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


# --- the range oracle -------------------------------------------------------------------------------


def documented_range(path: tuple[Any, ...]) -> tuple[float, float, bool, bool] | None:
    """(lo, hi, integer, open ends) documented for the number at ``path``, or None when none is."""
    keys = [k for k in path if isinstance(k, str)]
    last = keys[-1] if keys else ""
    m = limits
    if last in ("position_m", "center_xy_m"):
        return -m.MAX_COORDINATE_M, m.MAX_COORDINATE_M, False, False
    if (last == "size_m" and keys[0] == "table") or last == "size_xy_m":
        return m.MIN_LENGTH_M, m.MAX_TABLE_SIZE_M, False, False
    if last in ("size_m", "radius_m", "height_m", "wall_thickness_m"):
        return m.MIN_LENGTH_M, m.MAX_BODY_SIZE_M, False, False
    if last == "mass_kg":
        return m.MIN_MASS_KG, m.MAX_MASS_KG, False, False
    if last == "scale":
        return m.MIN_URDF_SCALE, m.MAX_URDF_SCALE, False, False
    if last == "time_limit_s":
        return 0.0, m.MAX_TIME_LIMIT_S, False, True
    if last == "seed":
        return 0, m.MAX_SEED, True, False
    if last == "at_fraction":
        return 0.0, 1.0, False, True
    if last == "offset_m":
        return -m.MAX_FAULT_OFFSET_M, m.MAX_FAULT_OFFSET_M, False, False
    if last == "home_joints_rad":
        lo, hi = JOINT_LIMITS[int(path[-1])]
        return lo, hi, False, False
    if last in ("plan_length", "replans"):
        return 0, m.MAX_EXPECTED_COUNT, True, False
    if last == "schema":
        return 1, 1, True, False
    if last == "quat_xyzw":
        return -math.inf, math.inf, False, False  # finite; the unit norm is checked as a whole
    return None


def in_documented_range(path: tuple[Any, ...], value: Any) -> bool:
    """Whether an accepted ``value`` at ``path`` respects what the format documents."""
    spec = documented_range(path)
    if spec is None:
        return True
    lo, hi, integer, open_lo = spec
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    if integer and not isinstance(value, int):
        return False
    if not math.isfinite(value):
        return False
    return (lo < value if open_lo else lo <= value) and value <= hi


# --- the families --------------------------------------------------------------------------------------

ODD_KEYS = ["colour", "Mass_kg", "size", "position", "a\nb", "tab\there", "\u2028", "x" * 500, "", " ", "é"]
ODD_VALUES: list[Any] = [None, True, False, [], {}, [1, 2], {"a": 1}, "", "text", 0, -1, 1.5, "\x00", "a" * 5000]


def keys_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    maps = list(mappings(data))
    path, node = rng.choice(maps)
    kind = rng.choice(["unknown", "delete", "typo", "duplicate", "nonstring"])
    if kind == "delete" and node:
        key = rng.choice(list(node))
        out = copy.deepcopy(data)
        target = out
        for k in path:
            target = target[k]
        del target[key]
        return Case("keys", f"{src.stem}: delete {(*path, key)}", dump(out))
    if kind == "duplicate" and node:
        key = rng.choice(list(node))
        text = dump(data)
        line = f"{key}: 0\n"
        return Case(
            "keys",
            f"{src.stem}: duplicate {key}",
            text + line if not path else text.replace(f"\n{key}:", f"\n{key}: 1\n{key}:", 1),
        )
    if kind == "nonstring":
        token = rng.choice(["1", "null", "true", "1.5", ".nan", "[a]", "{a: 1}"])
        return Case(
            "keys",
            f"{src.stem}: key {token}",
            dump(data) + f"{token}: 1\n" if token[0] not in "[{" else dump(data) + f"? {token}\n: 1\n",
        )
    key = rng.choice(ODD_KEYS) if kind == "unknown" else (rng.choice(list(node)) + "s" if node else "x")
    out = copy.deepcopy(data)
    target = out
    for k in path:
        target = target[k]
    target[key] = rng.choice(ODD_VALUES[:10])
    return Case("keys", f"{src.stem}: {kind} key {key[:20]!r} at {path}", dump(out))


def types_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    path, _value = rng.choice(list(leaves(data)))
    if rng.random() < 0.3 and isinstance(path[-1], int):  # change a vector's length
        parent = path[:-1]
        node = data
        for k in parent:
            node = node[k]
        vec = (
            list(node) + [0.1] * rng.randint(1, 3)
            if rng.random() < 0.5
            else list(node)[: rng.randint(0, len(node) - 1)]
        )
        return Case("types", f"{src.stem}: length {len(vec)} at {parent}", dump(set_at(data, parent, vec)))
    new = rng.choice(ODD_VALUES)
    return Case("types", f"{src.stem}: {type(new).__name__} at {path}", dump(set_at(data, path, new)))


NUMBER_TOKENS = [
    ".nan",
    ".NaN",
    ".inf",
    "-.inf",
    "1.0e+308",
    "-1.0e+308",
    "1.0e-308",
    "0",
    "-0.0",
    "-1",
    "99999999999999999999",
    "-99999999999999999999",
    "true",
    "false",
    "'0.5'",
    "0x1F",
    "0o17",
    "1_000",
    "1:30",
    "1e308",
    "1e-3",
    "4294967296",
    "4294967295",
    "3601",
    "3600",
    "0.0005",
    "2.9",
    "3.1",
    "10.5",
    "1.001",
    "0.999",
    "-3.0",
    "6.3",
    "50.5",
    "-50.5",
    "12.0",
    "0.5",
]


def numbers_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    numeric = [(p, v) for p, v in leaves(data) if isinstance(v, int | float) and not isinstance(v, bool)]
    if rng.random() < 0.3:
        data.setdefault("faults", []).append(
            {"kind": "release_offset", "object": data["objects"][0]["name"], "offset_m": [0.05, 0.0, 0.0]}
        )
        numeric.append((("faults", len(data["faults"]) - 1, "offset_m", 0), 0.05))
    path, _ = rng.choice(numeric)
    token = rng.choice(NUMBER_TOKENS) if rng.random() < 0.7 else repr(rng.uniform(-100, 100))
    value = yaml.safe_load(f"v: {token}")["v"]
    return Case(
        "numbers", f"{src.stem}: {token} at {path}", dump(set_at(data, path, PLACEHOLDER), token), number=(path, value)
    )


NAME_PLACES = [("table", "name"), ("bins", 0, "name"), ("objects", 0, "name"), ("tools", "gripper"), ("name",)]


def names_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    choices = (
        sorted(ENCODING_NAMES)
        + PDDL_WORDS
        + ["", "Tray", "1tray", "tray 1", "tray\n1", "tray-1", "é", "a" * 200, "x" * 64, "_x", "tray1\n"]
    )
    name = rng.choice(choices)
    path = rng.choice([p for p in NAME_PLACES if get_at(data, p) is not None])
    if rng.random() < 0.5 and path != ("name",):
        old = data
        for k in path:
            old = old[k]
        text = dump(data)
        # rename every occurrence, so references follow
        new_text = yaml.safe_dump(_rename(data, str(old), name), sort_keys=False, allow_unicode=True, width=10_000)
        return Case("names", f"{src.stem}: rename {old} -> {name!r}", new_text if new_text else text)
    return Case("names", f"{src.stem}: {name!r} at {path}", dump(set_at(data, path, name)))


def _rename(node: Any, old: str, new: str) -> Any:
    if isinstance(node, dict):
        return {(new if k == old else k): _rename(v, old, new) for k, v in node.items()}
    if isinstance(node, list):
        return [_rename(v, old, new) for v in node]
    return new if node == old else node


def references_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    objs = [o["name"] for o in data.get("objects", [])]
    kind = rng.choice(
        [
            "after_unknown",
            "after_cycle",
            "self",
            "rests_cycle",
            "rests_unknown",
            "goal_bin",
            "goal_obj",
            "fault_obj",
            "deadlock",
            "clean_after",
        ]
    )
    out = copy.deepcopy(data)
    o = out["objects"]
    if kind == "after_unknown":
        o[0]["after"] = ["nobody"]
    elif kind == "after_cycle" and len(o) > 1:
        k = rng.randint(2, len(o))
        for j in range(k):
            o[j]["after"] = [o[(j + 1) % k]["name"]]
    elif kind == "self":
        o[0]["after"] = [o[0]["name"]]
    elif kind == "rests_cycle" and len(o) > 1:
        o[0]["rests_on"], o[1]["rests_on"] = o[1]["name"], o[0]["name"]
    elif kind == "rests_unknown":
        o[0]["rests_on"] = rng.choice(["ghost", o[0]["name"], out["bins"][0]["name"]])
    elif kind == "goal_bin":
        out["goals"].setdefault("in_bin", {})[o[0]["name"]] = "bin_nowhere"
    elif kind == "goal_obj":
        out["goals"].setdefault("in_bin", {})["ghost"] = out["bins"][0]["name"]
    elif kind == "fault_obj":
        out.setdefault("faults", []).append({"kind": "slip", "object": "ghost"})
    elif kind == "deadlock" and len(o) > 1:
        a, b = o[0], o[1]
        b["pose"]["position_m"] = [
            a["pose"]["position_m"][0],
            a["pose"]["position_m"][1],
            a["pose"]["position_m"][2] + 0.04,
        ]
        b["rests_on"] = a["name"]
        b["after"] = [a["name"]]
    elif kind == "clean_after" and out["goals"].get("clean"):
        out["goals"]["clean"]["after"] = [rng.choice([*objs, "ghost"])]
    return Case("references", f"{src.stem}: {kind}", dump(out))


def geometry_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    out = copy.deepcopy(data)
    kind = rng.choice(["move", "lift", "sink", "tilt", "yaw", "scale", "base", "base_yaw", "home", "bin_floor"])
    bodies = [("objects", j) for j in range(len(out["objects"]))] + [("bins", j) for j in range(len(out["bins"]))]
    where, j = rng.choice(bodies)
    body = out[where][j]
    pos = body["pose"]["position_m"]
    if kind == "move":
        pos[0] += rng.uniform(-1, 1)
        pos[1] += rng.uniform(-1, 1)
    elif kind == "lift":
        pos[2] += rng.choice([0.001, 0.004, 0.006, 0.1, 1.0])
    elif kind == "sink":
        pos[2] -= rng.choice([0.001, 0.006, 0.1, 0.6])
    elif kind == "tilt":
        a = rng.uniform(0.01, 3.0)
        body["pose"]["quat_xyzw"] = [math.sin(a / 2), 0.0, 0.0, math.cos(a / 2)]
    elif kind == "yaw":
        a = rng.uniform(-math.pi, math.pi)
        body["pose"]["quat_xyzw"] = [0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]
    elif kind == "scale":
        f = rng.choice([0.01, 0.1, 0.5, 2.0, 5.0, 10.0])
        shape = body.get("shape", body)
        for key in ("size_m",):
            if key in shape:
                shape[key] = [min(4.9, max(0.002, s * f)) for s in shape[key]]
        if "radius_m" in shape:
            shape["radius_m"] = min(2.0, max(0.002, shape["radius_m"] * f))
    elif kind == "base":
        out["robot"]["base_pose"]["position_m"] = [
            rng.uniform(-1, 1.5),
            rng.uniform(-1, 1),
            rng.choice([0.0, 0.6, 0.62, 0.3, 1.0]),
        ]
    elif kind == "base_yaw":
        a = rng.uniform(-math.pi, math.pi)
        out["robot"]["base_pose"]["quat_xyzw"] = [0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]
    elif kind == "home":
        out["robot"]["home_joints_rad"] = [rng.uniform(lo - 0.3, hi + 0.3) for lo, hi in JOINT_LIMITS]
    elif kind == "bin_floor":
        b = out["bins"][0]
        b["pose"]["position_m"] = [rng.uniform(-1, 1.5), rng.uniform(-1, 1), 0.0]
    return Case("geometry", f"{src.stem}: {kind} {where}[{j}]", dump(out))


def yaml_case(rng: random.Random, i: int) -> Case:
    src, _ = base(rng)
    text = src.read_text(encoding="utf-8")
    kind = rng.choice(
        ["insert", "delete", "control", "truncate", "brackets", "tabs", "crlf", "bom", "separators", "unicode", "quote"]
    )
    pos = rng.randrange(len(text))
    if kind == "insert":
        text = (
            text[:pos]
            + rng.choice(
                [":", "-", "[", "]", "{", "}", "&", "*", "!", "|", ">", "%", "@", "`", "#", "'", '"', "?", ","]
            )
            + text[pos:]
        )
    elif kind == "delete":
        text = text[:pos] + text[pos + rng.randint(1, 20) :]
    elif kind == "control":
        text = text[:pos] + chr(rng.choice([0, 1, 7, 8, 11, 12, 27, 127, 0x85, 0xFEFF, 0xFFFE])) + text[pos:]
    elif kind == "truncate":
        text = text[:pos]
    elif kind == "brackets":
        text = text[:pos] + "[" * rng.randint(1, 50) + text[pos:]
    elif kind == "tabs":
        text = text.replace("  ", "\t", rng.randint(1, 10))
    elif kind == "crlf":
        text = text.replace("\n", "\r\n")
    elif kind == "bom":
        text = "\ufeff" + text
    elif kind == "separators":
        text = text[:pos] + rng.choice(["\u2028", "\u2029", "\x85", "\r"]) + text[pos:]
    elif kind == "unicode":
        text = text[:pos] + rng.choice(["é", "名", "😀", "\u200b", "\ud7ff", "\U0010ffff"]) + text[pos:]
    elif kind == "quote":
        text = text[:pos] + '"' + text[pos:]
    return Case("yaml", f"{src.stem}: {kind} at {pos}", text)


TAGS = [
    "!!python/object/apply:os.system ['true']",
    "!!python/name:os.system",
    "!!python/tuple [a]",
    "!mine x",
    "!<tag:x.org,2000:y> x",
    "!!binary aGVsbG8=",
    "!!timestamp 2001-12-14",
    "!!set {a}",
    "!!omap [a: 1]",
    "!!pairs [a: 1]",
    "!!str tray9",
    "!!int 3",
    "!!float 0.5",
    "! text",
    "!!null ''",
    "!!bool yes",
    "!!merge x",
]


def tags_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    kind = rng.choice(["tag", "tag", "bomb", "recursive", "undefined", "anchor_reuse", "deep"])
    if kind == "tag":
        path, _ = rng.choice(list(leaves(data)))
        tag = rng.choice(TAGS)
        return Case("tags", f"{src.stem}: {tag[:30]} at {path}", dump(set_at(data, path, PLACEHOLDER), tag))
    if kind == "bomb":
        levels, width = rng.randint(2, 12), rng.randint(2, 12)
        lines = ["a0: &a0 [" + ",".join(["x"] * width) + "]"]
        lines += [f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * width) + "]" for k in range(1, levels)]
        return Case("tags", f"bomb {levels}x{width}", "\n".join(lines) + "\n" + dump(data))
    if kind == "recursive":
        return Case(
            "tags", "recursive alias", rng.choice(["a: &a [*a]\n", "a: &a {b: *a}\n", "&a [*a, 1]\n"]) + dump(data)
        )
    if kind == "undefined":
        return Case("tags", "undefined alias", dump(data).replace("schema: 1", "schema: *nowhere", 1))
    if kind == "deep":
        depth = rng.choice([10, 19, 21, 100, 999, 1001, 5000, 50000])
        return Case("tags", f"nesting {depth}", "a: " + "[" * depth + "]" * depth + "\n")
    return Case("tags", "anchor reuse", "x: &a 1\ny: &a 2\n" + dump(data))


SPECIALS = [
    "fifo",
    "dir",
    "devnull",
    "devzero",
    "long_name",
    "newline_name",
    "missing",
    "symlink_loop",
    "empty",
    "big",
    "utf16",
    "latin1",
    "nul_name",
    "dash",
    "proc",
]


def files_case(rng: random.Random, i: int) -> Case:
    special = SPECIALS[i % len(SPECIALS)] if i < len(SPECIALS) else rng.choice(SPECIALS)
    return Case("files", special, special=special)


def counts_case(rng: random.Random, i: int) -> Case:
    src, data = base(rng)
    kind = rng.choice(["objects", "objects", "bins", "faults", "after", "params", "in_bin"])
    out = copy.deepcopy(data)
    n = rng.choice([0, 1, 50, 99, 100, 101, 500, 999, 1000, 1001, 3000])
    if kind == "objects":
        proto = out["objects"][0] if out.get("objects") else None
        objs = []
        for k in range(n):
            r, c = divmod(k, 30)
            objs.append(
                {
                    "name": f"o{k}",
                    "shape": {"kind": "box", "size_m": [0.01, 0.01, 0.01]},
                    "pose": {"position_m": [0.3 + 0.015 * r, -0.3 + 0.02 * c, out["table"]["pose"]["position_m"][2]]},
                    "mass_kg": 0.01,
                }
            )
        out["objects"] = objs if proto is not None or n else []
        out["goals"] = {"in_bin": {o["name"]: out["bins"][0]["name"] for o in objs[: rng.choice([0, n])]}}
    elif kind == "bins":
        out["bins"] = [dict(copy.deepcopy(out["bins"][0]), name=f"b{k}") for k in range(n)]
    elif kind == "faults":
        out["faults"] = [{"kind": "slip", "object": out["objects"][0]["name"]} for _ in range(n)]
    elif kind == "after":
        out["objects"][0]["after"] = [out["objects"][-1]["name"]] * n
    elif kind == "params":
        out.setdefault("planning", {})["params"] = {f"p{k}": k for k in range(n)}
    elif kind == "in_bin":
        out["goals"]["in_bin"] = {f"ghost{k}": out["bins"][0]["name"] for k in range(n)}
    return Case("counts", f"{src.stem}: {n} {kind}", dump(out))


def cli_case(rng: random.Random, i: int) -> Case:
    paper = str(REPO / "scenarios" / "table_cleaning.yaml")
    odd = [
        "-1",
        "-5",
        "0",
        "1e308",
        "nan",
        "inf",
        "-inf",
        "100000000000000000000",
        "4294967296",
        "",
        " ",
        "x",
        "1.5",
        "\n",
        "0x10",
        "1e-9",
    ]
    options = {
        "plan": ["--seed", "--time-limit", "--max-replans", "--planner", "--param", "--out"],
        "bench": [
            "--seed",
            "--time-limit",
            "--trials",
            "--max-iter",
            "--workers",
            "--distances",
            "--simplify",
            "--suite",
            "--problems",
            "--planner",
            "--param",
        ],
        "pddl": ["--out"],
        "validate": [],
    }
    command = rng.choice(list(options))
    args: list[str] = [command]
    if command != "bench":
        args.append(rng.choice([paper, "{file}", "table_cleaning", "nope.yaml", "/dev/null", "/", ""]))
    if options[command] and rng.random() < 0.95:
        opt = rng.choice(options[command])
        params = ["a=b", "=", "a=", "=b", "range=nan", "range=1e308", "range=-1", "x=y=z"]
        value = rng.choice([*odd, *params, "/proc/x", "/dev/null/x", "nope"])
        args += [opt, value]
    if command == "plan":
        args.append("--task-only")
    if command == "bench":  # a small benchmark; given before the abused option so that the abuse wins
        args[1:1] = ["--trials", "1", "--distances", "3.13", "-p", "birrt", "--out", "{tmp}/bench"]
    if rng.random() < 0.1:
        args.append(rng.choice(["--unknown", "--json", "--json --json", "extra"]))
    return Case(
        "cli",
        " ".join(a if a.strip() else repr(a) for a in args)[:120],
        text=(REPO / "scenarios" / "two_bins.yaml").read_text(),
        args=args,
    )


FAMILIES: dict[str, Callable[[random.Random, int], Case]] = {
    "keys": keys_case,
    "types": types_case,
    "numbers": numbers_case,
    "names": names_case,
    "references": references_case,
    "geometry": geometry_case,
    "yaml": yaml_case,
    "tags": tags_case,
    "files": files_case,
    "counts": counts_case,
    "cli": cli_case,
}


def generate(family: str, seed: int, index: int) -> Case:
    """Case ``index`` of ``family`` for ``seed`` (deterministic)."""
    rng = random.Random(f"{seed}:{family}:{index}")
    return FAMILIES[family](rng, index)
