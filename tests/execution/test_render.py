"""Rendering with TinyRenderer: PNG snapshots and GIF recordings, written atomically."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from tamp_cli.errors import InputError, OutputError
from tamp_cli.execution.executor import PhysicsExecutor
from tamp_cli.execution.render import Camera, Recorder, render_png
from tamp_cli.world.world import World

from .conftest import PickPlan


def test_render_png_writes_an_image_of_the_right_size(exec_world: World, tmp_path: Path) -> None:
    path = render_png(exec_world, tmp_path / "out" / "scene.png", width=320, height=200)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = iio.imread(path)
    assert image.shape == (200, 320, 3)
    assert image.std() > 10  # a scene, not a blank frame
    assert sorted(p.name for p in path.parent.iterdir()) == ["scene.png"]


def test_default_size_and_camera(exec_world: World, tmp_path: Path) -> None:
    cam = Camera.framing(exec_world)
    eye = cam.eye()
    assert eye[0] > cam.target_m[0] and eye[1] < cam.target_m[1] and eye[2] > cam.target_m[2]  # front-side, above
    image = iio.imread(render_png(exec_world, tmp_path / "scene.png"))
    assert image.shape == (720, 960, 3)


def test_recorder_writes_a_gif_of_the_execution(pick_plan: PickPlan, exec_world: World, tmp_path: Path) -> None:
    recorder = Recorder(exec_world, every_steps=60, width=64, height=48, max_frames=6)
    result = PhysicsExecutor(exec_world, pick_plan.scenario).execute(pick_plan.segments[:2], on_frame=recorder)
    # 2 segments of about 480 steps: frames every 60 steps, thinned to every 120 at the 6-frame cap
    assert 480 <= result.steps < 600
    assert recorder.every_steps == 120 and len(recorder.frames) == 4
    assert recorder.fps == pytest.approx(2.0)
    path = recorder.write(tmp_path / "run.gif")
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == len(recorder.frames) and frames.shape[1:3] == (48, 64)
    assert not np.array_equal(frames[0], frames[-1])  # the arm moved


def test_recorder_errors(exec_world: World, tmp_path: Path) -> None:
    recorder = Recorder(exec_world, width=32, height=24)
    with pytest.raises(OutputError, match="nothing was recorded"):
        recorder.write(tmp_path / "run.gif")
    recorder.capture()
    with pytest.raises(InputError, match=r"unsupported animation format '\.avi'"):
        recorder.write(tmp_path / "run.avi")
    if importlib.util.find_spec("imageio_ffmpeg") is None:
        with pytest.raises(InputError, match="needs the imageio-ffmpeg package"):
            recorder.write(tmp_path / "run.mp4")
    with pytest.raises(InputError, match="`every_steps` must be >= 1"):
        Recorder(exec_world, every_steps=0)
