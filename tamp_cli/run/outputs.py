"""The files a run leaves in its output folder, each written atomically.

report.json is written last and always (even when the run failed, and even when another output could not
be produced), so a failed run still says what was done. report.html, written just before it, shows the
same run for a person (:mod:`tamp_cli.report_html`).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

from tamp_cli.atomic import ensure_dir
from tamp_cli.errors import TampError
from tamp_cli.motion.trajectory import Segment
from tamp_cli.run.options import RunOptions
from tamp_cli.run.report import RunReport, write_report, write_trajectory
from tamp_cli.scenario.model import Scenario

if TYPE_CHECKING:
    from tamp_cli.execution.coverage import CoverageGrid
    from tamp_cli.execution.render import Recorder
    from tamp_cli.world.world import World

log = logging.getLogger(__name__)


def write_outputs(
    scenario: Scenario,
    options: RunOptions,
    report: RunReport,
    executed: list[Segment],
    world: World,
    *,
    recorder: Recorder | None = None,
    coverage: CoverageGrid | None = None,
) -> None:
    """Write every output of the run into ``options.out_dir`` (nothing when it is None)."""
    if options.out_dir is None:
        return
    out = ensure_dir(options.out_dir)
    produced: dict[str, Path] = {}
    try:
        from tamp_cli.task import build_problem, write_pddl

        produced["domain"], produced["problem"] = write_pddl(build_problem(scenario), out)
        produced["trajectory"] = write_trajectory(out / "trajectory.json", scenario.name, executed)
        if options.render and not world.closed:
            from tamp_cli.run.pictures import write_final

            produced["final_png"] = write_final(world, report, scenario, out / "final.png")
        if coverage is not None and scenario.goals.clean is not None:
            from tamp_cli.run.pictures import write_coverage

            produced["coverage_png"] = write_coverage(coverage, scenario, out / "coverage.png")
        if recorder is not None and recorder.frames:
            produced["recording"] = recorder.write(out / f"execution.{options.record or 'gif'}")
    except TampError as exc:
        log.warning("an output could not be written: %s", exc)
        report.outputs["error"] = exc.message
    finally:
        report.outputs.update({k: str(v) for k, v in produced.items()})
        report.outputs["report_html"] = str(out / "report.html")
        report.outputs["report"] = str(out / "report.json")
        try:
            from tamp_cli.report_html import write_plan_html

            write_plan_html(out / "report.html", report, scenario)
        except TampError as exc:
            log.warning("report.html could not be written: %s", exc)
            report.outputs.pop("report_html")
            report.outputs["error"] = exc.message
        write_report(out / "report.json", report)
