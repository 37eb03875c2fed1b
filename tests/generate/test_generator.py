"""`tamp generate`: seeded, valid by construction, and as varied as the issue asks (checked over many scenes)."""

from __future__ import annotations

import math
from collections import Counter
from pathlib import Path

import pytest
import yaml

from tamp_cli.errors import InputError
from tamp_cli.generate import generate_scene, generate_scenes, parse_object_range, scene_yaml, write_scenes
from tamp_cli.generate.layout import GRASP_REACH_M, Footprint, overlaps, separated
from tamp_cli.main import app
from tamp_cli.scenario import load_scenario
from tamp_cli.scenario.relations import stacked_pairs

N_SCENES = 60


@pytest.fixture(scope="module")
def scenes(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[dict, Path]]:
    generated = generate_scenes(seed=3, count=N_SCENES)
    paths = write_scenes(generated, tmp_path_factory.mktemp("generated"))
    return [(g.data, p) for g, p in zip(generated, paths, strict=True)]


def test_the_same_seed_gives_the_same_files_and_a_scene_does_not_depend_on_count() -> None:
    a = [scene_yaml(s) for s in generate_scenes(seed=7, count=4)]
    b = [scene_yaml(s) for s in generate_scenes(seed=7, count=4)]
    assert a == b
    assert scene_yaml(generate_scene(7, 3)) == a[3]
    assert scene_yaml(generate_scene(8, 3)) != a[3]


def test_every_generated_scene_passes_the_scenario_checks(scenes: list[tuple[dict, Path]]) -> None:
    for data, path in scenes:
        scenario = load_scenario(path)  # raises on any invalid scene
        assert scenario.name == data["name"]
        assert set(scenario.goals.in_bin) == set(scenario.object_names())


def test_scenes_vary_as_a_user_would_write_them(scenes: list[tuple[dict, Path]]) -> None:
    counts = Counter(len(d["objects"]) for d, _ in scenes)
    assert set(counts) == set(range(1, 9))
    kinds = Counter(o["name"].split("_", 1)[1] for d, _ in scenes for o in d["objects"])
    assert all(kinds[k] >= 10 for k in ("box", "cylinder", "tray", "mug")), kinds
    assert {len(d["bins"]) for d, _ in scenes} == {1, 2, 3}
    floor_bins = sum(b["pose"]["position_m"][2] == 0.0 for d, _ in scenes for b in d["bins"])
    assert floor_bins >= 10
    assert sum("faults" in d for d, _ in scenes) >= 5
    assert sum(any("after" in o for o in d["objects"]) for d, _ in scenes) >= 20
    assert sum("wipe_area" in d["table"] for d, _ in scenes) >= 40
    yaws = [
        2 * math.atan2(d["robot"]["base_pose"]["quat_xyzw"][2], d["robot"]["base_pose"]["quat_xyzw"][3])
        for d, _ in scenes
    ]
    assert min(yaws) < -2.0 and max(yaws) > 2.0  # the base faces every way
    sponge_yaws = [
        abs(
            math.remainder(
                2
                * math.atan2(
                    d["tools"]["sponge"]["pose"]["quat_xyzw"][2], d["tools"]["sponge"]["pose"]["quat_xyzw"][3]
                ),
                math.pi / 2,
            )
        )
        for d, _ in scenes
    ]
    assert max(sponge_yaws) > 0.6  # sponges turned by ~45 degrees occur


def test_stacking_is_generated_and_never_contradicts_the_after_lists(scenes: list[tuple[dict, Path]]) -> None:
    stacked = 0
    for _, path in scenes:
        scenario = load_scenario(path)
        after = {o.name: set(o.after) for o in scenario.objects}

        for below, above in stacked_pairs(scenario):
            stacked += 1
            assert not _depends(after, above, below), (path, above, below)  # above must go first, and may
    assert stacked >= 3


def test_objects_are_within_reach_and_apart(scenes: list[tuple[dict, Path]]) -> None:
    for data, _ in scenes:
        bx, by, _ = data["robot"]["base_pose"]["position_m"]
        on_table = [o for o in data["objects"] if "rests_on" not in o]
        for o in data["objects"]:
            x, y, _ = o["pose"]["position_m"]
            assert GRASP_REACH_M[0] - 1e-6 <= math.hypot(x - bx, y - by) <= GRASP_REACH_M[1] + 1e-6
        boxes = [
            Footprint(tuple(o["pose"]["position_m"][:2]), (0.5 * _size(o)[0], 0.5 * _size(o)[1]), _yaw(o))
            for o in on_table
        ]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                if not overlaps(a, b):  # a box on another box shares its footprint
                    assert separated(a, b, 0.03)


def _depends(after: dict[str, set[str]], a: str, b: str, seen: frozenset[str] = frozenset()) -> bool:
    """Whether ``a`` waits for ``b`` through the ``after:`` lists."""
    return b in after[a] or any(_depends(after, d, b, seen | {a}) for d in after[a] if d not in seen)


def _size(o: dict) -> tuple[float, float]:
    shape = o["shape"]
    if shape["kind"] == "cylinder":
        return 2 * shape["radius_m"], 2 * shape["radius_m"]
    return shape["size_m"][0], shape["size_m"][1]


def _yaw(o: dict) -> float:
    q = o["pose"]["quat_xyzw"]
    return 2 * math.atan2(q[2], q[3])


def test_object_ranges_parse_and_bad_ones_are_refused() -> None:
    assert parse_object_range("4") == (4, 4)
    assert parse_object_range("1-8") == (1, 8)
    for bad in ("0", "9", "5-2", "x", "1-"):
        with pytest.raises(InputError, match="--objects"):
            parse_object_range(bad)


def test_cli_writes_valid_files(tmp_path: Path, runner) -> None:  # type: ignore[no-untyped-def]
    result = runner.invoke(app, ["generate", "--seed", "1", "--count", "3", "--objects", "2-3", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.stderr
    files = sorted(tmp_path.glob("*.yaml"))
    assert [f.name for f in files] == ["gen_s1_0000.yaml", "gen_s1_0001.yaml", "gen_s1_0002.yaml"]
    for f in files:
        assert 2 <= len(yaml.safe_load(f.read_text())["objects"]) <= 3
        assert runner.invoke(app, ["validate", str(f)]).exit_code == 0
    bad = runner.invoke(app, ["generate", "--objects", "0-3", "--out", str(tmp_path)])
    assert bad.exit_code == 2 and bad.stderr.startswith("error: --objects") and bad.stderr.count("\n") == 1


def test_faults_only_for_objects_bound_for_a_table_bin_and_graspable_however_they_land() -> None:
    from tamp_cli.generate.generator import graspable_however_it_lands
    from tamp_cli.generate.shapes import ObjectShape

    def a_box(*size: float) -> ObjectShape:
        return ObjectShape("box", size, {"kind": "box", "size_m": list(size)}, 0.1)

    assert graspable_however_it_lands(a_box(0.04, 0.05, 0.10))  # flat on its broad face: 5 cm across
    assert not graspable_however_it_lands(a_box(0.04, 0.104, 0.103))  # flat: 10.3 x 10.4 cm, no grasp
    kinds: Counter[str] = Counter()
    for seed in range(3):
        for scene in generate_scenes(seed=seed, count=80):
            for fault in scene.data.get("faults", []):
                kinds[fault["kind"]] += 1
                obj = next(o for o in scene.data["objects"] if o["name"] == fault["object"])
                target = scene.data["goals"]["in_bin"][obj["name"]]
                assert next(b for b in scene.data["bins"] if b["name"] == target)["pose"]["position_m"][2] > 0
                assert obj["shape"]["kind"] != "cylinder", scene.name
                if obj["shape"]["kind"] == "box":
                    assert sorted(obj["shape"]["size_m"])[1] <= 0.068, (scene.name, obj)
    assert kinds["slip"] >= 10 and kinds["release_offset"] >= 4, kinds
