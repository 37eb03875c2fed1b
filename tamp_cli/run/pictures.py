"""The pictures of a ``tamp plan`` run: final.png with its caption and failure marks, and coverage.png.

final.png is the execution world at the end, with a caption band below it: the scenario, the status and
every goal of the scenario (verified, not verified, or not checked because the run stopped first). When
the run failed, the objects the failure names are ringed in red and labelled.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tamp_cli.atomic import write_with
from tamp_cli.run.events import RunStatus

if TYPE_CHECKING:
    from tamp_cli.execution.annotate import Mark
    from tamp_cli.execution.coverage import CoverageGrid
    from tamp_cli.execution.render import Camera
    from tamp_cli.run.report import RunReport
    from tamp_cli.scenario.model import Scenario
    from tamp_cli.world.world import World

__all__ = ["FINAL_SIZE_PX", "caption_lines", "failed_objects", "goal_names", "write_coverage", "write_final"]

#: Size of final.png's rendered scene (width, height) [px]; the caption band is added below it.
FINAL_SIZE_PX = (960, 720)
_ARGS = re.compile(r"^\s*\w+\s*\((?P<args>[^)]*)\)")


def goal_names(scenario: Scenario) -> list[str]:
    """The scenario's goals as report.json names them: ``in_bin(obj, bin)`` ..., then ``clean(table)``."""
    names = [f"in_bin({obj}, {bin_})" for obj, bin_ in scenario.goals.in_bin.items()]
    if scenario.goals.clean is not None:
        names.append(f"clean({scenario.goals.clean.table})")
    return names


def _args(call: str) -> list[str]:
    match = _ARGS.match(call)
    return [a.strip() for a in match.group("args").split(",")] if match else []


def failed_objects(report: RunReport, scenario: Scenario) -> list[str]:
    """The scenario objects a failed run's failure names: the object of the failed step, or those of the
    goals that were not verified (an ``in_bin`` goal's object, what a ``clean`` goal found left on the
    table). Empty for a successful run or a failure that names no object."""
    if report.status is RunStatus.SUCCESS:
        return []
    known = {o.name for o in scenario.objects} | {scenario.tools.sponge.name}
    names: list[str] = []
    if report.failure and report.failure.get("step"):
        names += [a for a in _args(report.failure["step"]) if a in known][:1]
    for goal in report.goals:
        if not goal["passed"]:
            names += [a for a in _args(goal["goal"])[:1] if a in known] + list(goal.get("left_on_table") or [])
    return [n for n in dict.fromkeys(names) if n in known]


def caption_lines(report: RunReport, scenario: Scenario) -> list[tuple[str, bool]]:
    """final.png's caption, ``(text, alarm)`` per line: scenario and status, the failure, then each goal."""
    ok = report.status is RunStatus.SUCCESS
    head = f"{scenario.name}: {report.status.value.upper()} (seed {report.seed}, {report.options['planner']})"
    lines = [(head, not ok)]
    if not ok and report.message:
        lines.append((report.message, True))
    checked = {g["goal"]: g for g in report.goals}
    for name in goal_names(scenario):
        goal = checked.get(name)
        if goal is None:
            lines.append((f"goal {name}: not checked (the run stopped before the end)", True))
        else:
            mark = "verified" if goal["passed"] else "NOT verified"
            lines.append((f"goal {name}: {mark}: {goal['message']}", not goal["passed"]))
    return lines


def _marks(world: World, names: list[str], camera: Camera, width: int, height: int) -> list[Mark]:
    """A ring and a label around each named body, from its bounding box projected into the picture."""
    from tamp_cli.execution.annotate import Mark
    from tamp_cli.execution.render import body_corners, project

    marks = []
    for name in names:
        px = project(world, camera, width, height, body_corners(world, name))
        if np.isnan(px).any():
            continue
        lo, hi = px.min(axis=0), px.max(axis=0)
        center = (lo + hi) / 2
        radius = max(18.0, 0.5 * float(np.linalg.norm(hi - lo)) + 10.0)
        inside = 0 <= center[0] < width and 0 <= center[1] < height
        label = f"failed: {name}" + ("" if inside else " (out of view)")
        center = np.clip(center, radius, [width - radius, height - radius]) if not inside else center
        marks.append(Mark(label, (float(center[0]), float(center[1])), radius))
    return marks


def write_final(world: World, report: RunReport, scenario: Scenario, path: Path) -> Path:
    """Render final.png with its caption and failure marks (see the module docstring), atomically."""
    import imageio.v3 as iio

    from tamp_cli.execution.annotate import caption_image
    from tamp_cli.execution.render import Camera, render_image

    width, height = FINAL_SIZE_PX
    camera = Camera.framing(world)
    scene = render_image(world, width, height, camera)
    marks = _marks(world, failed_objects(report, scenario), camera, width, height)
    picture = caption_image(scene, caption_lines(report, scenario), marks)
    return write_with(path, lambda tmp: iio.imwrite(tmp, picture, extension=".png"))


def write_coverage(grid: CoverageGrid, scenario: Scenario, path: Path) -> Path:
    """Write coverage.png: the wipe area on the table top, in metres (:mod:`tamp_cli.execution.coverage_plot`)."""
    from tamp_cli.execution.coverage_plot import write_coverage_png
    from tamp_cli.execution.verify import MIN_COVERAGE
    from tamp_cli.scenario.checks import table_top_box

    top = table_top_box(scenario)
    return write_coverage_png(
        grid,
        path,
        table_lo_xy_m=(top.lo[0], top.lo[1]),
        table_hi_xy_m=(top.hi[0], top.hi[1]),
        required_fraction=MIN_COVERAGE,
        title=f"{scenario.name}: wipe coverage of {scenario.table.name}",
    )
