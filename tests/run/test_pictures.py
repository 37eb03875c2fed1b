"""The pictures and the HTML page of real `tamp plan` runs: final.png's caption and failure ring,
coverage.png, the labelled recording (GIF and MP4), and report.html."""

from __future__ import annotations

import base64
import importlib.util
import io
import re
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
from scipy import ndimage

from tamp_cli.execution.annotate import FAIL_RED
from tamp_cli.execution.render import RECORD_SIZE_PX, check_record_format
from tamp_cli.run.events import RunStatus
from tamp_cli.run.pictures import FINAL_SIZE_PX, goal_names
from tamp_cli.run.report import RunReport
from tamp_cli.scenario import load_scenario
from tests.conftest import PAPER_SCENARIO, SCENARIOS
from tests.run.conftest import PlanRun, PlanRunner, assert_one_line_error

UNREACHABLE = SCENARIOS / "unreachable_object.yaml"


def red_pixels(image: np.ndarray) -> np.ndarray:
    """(row, column) of the pixels painted in the failure colour."""
    return np.argwhere(np.all(image == np.array(FAIL_RED, dtype=np.uint8), axis=-1))


@pytest.fixture(scope="module")
def failed(plan_run: PlanRunner) -> PlanRun:
    run = plan_run(UNREACHABLE, "--record", "gif")
    assert run.result.exit_code == 1, run.result.output
    return run


@pytest.fixture(scope="module")
def paper(plan_run: PlanRunner) -> PlanRun:
    run = plan_run(PAPER_SCENARIO)
    assert run.result.exit_code == 0, run.result.output
    return run


# ------------------------------------------------------------------------------------------ final.png
def test_final_png_has_a_caption_band_below_the_scene(paper: PlanRun) -> None:
    image = iio.imread(paper.out / "final.png")
    width, height = FINAL_SIZE_PX
    assert image.shape[1] == width and image.shape[0] > height + 60  # a line per goal, and the title
    band = image[height:]
    assert (band.mean(axis=-1) > 200).mean() > 0.8  # a light band ...
    assert (band.min(axis=-1) < 80).any()  # ... with dark text on it
    assert len(red_pixels(image)) == 0  # nothing is marked after a success


def test_a_failed_run_rings_the_object_that_failed(failed: PlanRun) -> None:
    report = failed.json("report.json")
    assert "far_block" in report["failure"]["step"]
    image = iio.imread(failed.out / "final.png")
    scene = image[: FINAL_SIZE_PX[1]].astype(int)
    # far_block is the only red-brown body of the scene (the table is brown, the bin blue, the sponge yellow).
    r, g, b = scene[..., 0], scene[..., 1], scene[..., 2]
    parts, n = ndimage.label((r - g > 90) & (b < 80) & ~np.all(scene == FAIL_RED, axis=-1))
    sizes = ndimage.sum_labels(np.ones_like(parts), parts, index=range(1, n + 1))
    block = np.argwhere(parts == 1 + int(np.argmax(sizes)))  # the largest blob; the label's letters are small
    assert len(block) > 50
    centre = block.mean(axis=0)
    ring = red_pixels(image[: FINAL_SIZE_PX[1]])
    near = ring[np.linalg.norm(ring - centre, axis=1) < 80]
    assert len(near) > 150  # a ring around the block ...
    assert np.linalg.norm(near.mean(axis=0) - centre) < 10  # ... centred on it
    assert len(red_pixels(image[FINAL_SIZE_PX[1] :])) > 100  # the failure and the unchecked goals, in red


# ---------------------------------------------------------------------------------------- coverage.png
def test_coverage_png_is_a_plot_in_metres(paper: PlanRun) -> None:
    image = iio.imread(paper.out / "coverage.png")
    assert image.shape == (550, 1100, 4) or image.shape == (550, 1100, 3)
    rgb = image[..., :3].astype(int)
    outline = np.all(np.abs(rgb - [0x1F, 0x3A, 0x93]) < 8, axis=-1)
    assert outline.sum() > 200  # the wipe area's dashed outline
    wiped = (rgb[..., 1] > 150) & (rgb[..., 2] < 100)
    assert wiped.sum() > 2000  # green-to-yellow wiped cells


# ------------------------------------------------------------------------------------------ recording
def test_recording_frames_are_labelled_with_the_step(failed: PlanRun) -> None:
    frames = iio.imread(failed.out / "execution.gif", index=None)
    assert frames.shape[1:3] == (RECORD_SIZE_PX[1], RECORD_SIZE_PX[0])
    strip, below = frames[:, :20].astype(float), frames[:, 40:60].astype(float)
    assert strip.mean() < below.mean() - 60  # the dark label strip across the top of every frame
    assert (frames[:, :20].min(axis=-1) > 200).sum(axis=(1, 2)).min() > 50  # white text on it, in every frame


@pytest.mark.skipif(importlib.util.find_spec("imageio_ffmpeg") is None, reason="needs tamp[video]")
def test_record_mp4_writes_a_video(plan_run: PlanRunner) -> None:
    run = plan_run(UNREACHABLE, "--record", "mp4")
    assert run.result.exit_code == 1, run.result.output
    path = run.out / "execution.mp4"
    assert run.json("report.json")["outputs"]["recording"] == str(path)
    frames = iio.imread(path, index=None)
    assert frames.shape[0] > 10 and frames.shape[1:3] == (RECORD_SIZE_PX[1], RECORD_SIZE_PX[0])


def test_an_unknown_record_format_is_bad_input(plan_run: PlanRunner) -> None:
    run = plan_run(UNREACHABLE, "--record", "avi")
    assert_one_line_error(run.result, 2, "--record 'avi'", "valid: gif, mp4")


def test_mp4_without_imageio_ffmpeg_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None if name == "imageio_ffmpeg" else real(name))
    with pytest.raises(Exception, match=r"pip install 'tamp\[video\]'"):
        check_record_format("mp4")
    assert check_record_format("GIF") == "gif"


# ----------------------------------------------------------------------------------------- report.html
def embedded_pngs(page: str) -> list[np.ndarray]:
    return [iio.imread(io.BytesIO(base64.b64decode(b))) for b in re.findall(r"data:image/png;base64,([^\"]+)", page)]


def test_report_html_shows_every_goal_step_and_picture(paper: PlanRun) -> None:
    report = paper.json("report.json")
    assert report["outputs"]["report_html"] == str(paper.out / "report.html")
    page = (paper.out / "report.html").read_text(encoding="utf-8")
    assert 'id="status">success<' in page
    for goal in report["goals"]:
        assert f"<code>{goal['goal']}</code>" in page
    start = page.index('id="steps"')
    steps = page[start : page.index("</table>", start)]
    for action in report["actions"]:
        assert f"<code>{action['action']}</code>" in steps
    assert steps.count("<tr>") == len(report["actions"]) + 1
    pictures = embedded_pngs(page)
    assert [p.shape[:2] for p in pictures] == [
        iio.imread(paper.out / n).shape[:2] for n in ("final.png", "coverage.png")
    ]
    segments = page[page.index('id="segments"') :]
    executed = [(a["action"], g["label"]) for a in report["actions"] for g in a["segments"]]
    assert executed and all(f"<td><code>{a}</code></td><td>{g}</td>" in segments for a, g in executed)
    assert f"{report['audit']['n_states']} executed physics states replayed" in page
    assert 'id="contacts"' in page and 'src="http' not in page  # self-contained


def test_report_html_of_a_failure_names_it_and_the_unchecked_goals(failed: PlanRun) -> None:
    page = (failed.out / "report.html").read_text(encoding="utf-8")
    assert 'id="status">failed<' in page
    assert "pick:grasp:unreachable" in page and "far_block" in page
    assert page.count("not checked") >= 2  # in_bin(tray1, bin1) and in_bin(far_block, bin1)
    assert '<a href="execution.gif">' in page


def test_report_html_escapes_what_it_shows(tmp_path: Path) -> None:
    from tamp_cli.report_html import write_plan_html

    scenario = load_scenario(PAPER_SCENARIO)
    report = RunReport(scenario.name, "<b>file</b>.yaml", 0, {"planner": "psbirrt", "time_limit_s": 1, "checker": "x"})
    report.status, report.message = RunStatus.FAILED, "<script>alert(1)</script>"
    page = write_plan_html(tmp_path / "report.html", report, scenario).read_text(encoding="utf-8")
    assert "<script>" not in page and "&lt;script&gt;alert(1)&lt;/script&gt;" in page
    assert "&lt;b&gt;file&lt;/b&gt;.yaml" in page
    assert all(f"<code>{g}</code>" in page for g in goal_names(scenario))


def test_the_objects_a_failure_names() -> None:
    from tamp_cli.run.pictures import failed_objects

    scenario = load_scenario(PAPER_SCENARIO)
    report = RunReport(scenario.name, "", 0, {"planner": "psbirrt"})
    report.status = RunStatus.FAILED
    report.failure = {"step": "place(tray2, bin1, l_gripper)", "action": "place", "cause": "diverged:missed_bin"}
    assert failed_objects(report, scenario) == ["tray2"]
    report.failure = {"step": "", "action": "goal", "cause": "clean"}
    report.goals = [
        {"goal": "in_bin(mug, bin1)", "passed": False, "left_on_table": []},
        {"goal": "in_bin(tray1, bin1)", "passed": True, "left_on_table": []},
        {"goal": "clean(table1)", "passed": False, "left_on_table": ["tray2", "mug"]},
    ]
    assert failed_objects(report, scenario) == ["mug", "tray2"]  # the table is not an object to ring
    report.failure = {"step": "home", "action": "home", "cause": "motion"}
    report.goals = []
    assert failed_objects(report, scenario) == []
    report.status = RunStatus.SUCCESS
    assert failed_objects(report, scenario) == []
