"""``tamp plan``: plan a scenario's task, turn it into motion, execute it under physics, verify the goals."""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Annotated, Any

import typer

from tamp_cli.commands.args import ScenarioArg
from tamp_cli.console import abort, cli_errors, print_json, stderr, stdout, verbose
from tamp_cli.errors import EXIT_NO_PLAN, InputError
from tamp_cli.progress import StageSpinner
from tamp_cli.scenario.limits import MAX_CLEARANCE_M


def parse_params(pairs: list[str] | None) -> dict[str, str]:
    """``["range=0.3", "goal_bias=0.1"]`` -> ``{"range": "0.3", ...}``; a malformed pair is bad input."""
    params: dict[str, str] = {}
    for pair in pairs or []:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"--param {pair!r}: expected NAME=VALUE, e.g. --param range=0.3")
        params[name.strip()] = value.strip()
    return params


def default_out_dir(scenario_name: str) -> Path:
    """``runs/<scenario>-<YYYYmmdd-HHMMSS>``."""
    return Path("runs") / f"{scenario_name}-{dt.datetime.now().strftime('%Y%m%d-%H%M%S')}"


def plan_command(
    scenario: ScenarioArg,
    planner: Annotated[
        str | None,
        typer.Option(
            "--planner", "-p", metavar="NAME", help="Motion planner (see `tamp planners`); default: the scenario's."
        ),
    ] = None,
    time_limit: Annotated[
        float | None,
        typer.Option("--time-limit", min=0.001, metavar="S", help="Seconds per motion query; default: the scenario's."),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", min=0, metavar="N", help="Seed of every random generator.")
    ] = None,
    param: Annotated[
        list[str] | None, typer.Option("--param", metavar="NAME=VALUE", help="Planner setting NAME=VALUE (repeatable).")
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", metavar="DIR", help="Output folder; default runs/<scenario>-<timestamp>/."),
    ] = None,
    record: Annotated[
        str | None,
        typer.Option(
            "--record", metavar="gif|mp4", help="Also write execution.gif or execution.mp4 (mp4 needs tamp[video])."
        ),
    ] = None,
    max_replans: Annotated[
        int, typer.Option("--max-replans", min=0, metavar="N", help="Task replans allowed after geometric failures.")
    ] = 5,
    task_only: Annotated[bool, typer.Option("--task-only", help="Stop after the task plan (no motion).")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON instead of text.")] = False,
    force: Annotated[
        bool, typer.Option("--force", "-f", help="--out may hold an earlier run: remove its outputs first.")
    ] = False,
    checker: Annotated[
        str | None,
        typer.Option(
            "--checker", metavar="NAME", help="Collision checker of the planners: bound or pybullet (default bound)."
        ),
    ] = None,
    clearance: Annotated[
        float | None,
        typer.Option(
            "--clearance",
            metavar="M",
            min=0.0,
            max=MAX_CLEARANCE_M,
            help="Planning clearance [m] unallowed pairs keep in motion queries (docs/safety.md); "
            "default: the scenario's (0.002).",
        ),
    ] = None,
    audit: Annotated[
        bool,
        typer.Option(
            "--audit/--no-audit",
            help="Replay the executed motion and measure every penetration (docs/safety.md); ~12% of a run.",
        ),
    ] = True,
) -> None:
    """Plan and run SCENARIO: task plan (Fast Downward), motions (OMPL), physics (PyBullet), verified goals."""
    with cli_errors(), StageSpinner(stderr(), "tamp plan", enabled=not verbose()) as spinner:
        from tamp_cli.scenario import load_scenario
        from tamp_cli.shipped import resolve_scenario

        scenario_file = resolve_scenario(scenario)
        loaded = load_scenario(scenario_file)
        if task_only:
            _task_only(loaded, as_json, spinner)
            return
        from planners import planner_names
        from tamp_cli.errors import UnknownNameError, did_you_mean
        from tamp_cli.run.options import RunOptions
        from tamp_cli.run.pipeline import run_scenario
        from tamp_cli.world.checkers import check_checker_name

        options = RunOptions.resolve(
            loaded, planner=planner, time_limit_s=time_limit, seed=seed, params=parse_params(param),
            max_replans=max_replans, out_dir=out or default_out_dir(loaded.name), record=record,
            checker=None if checker is None else check_checker_name(checker), audit=audit, clearance_m=clearance,
        )  # fmt: skip
        if options.planner not in planner_names():
            raise UnknownNameError(
                f"unknown planner {options.planner!r}; {did_you_mean(options.planner, planner_names())}"
            )
        from tamp_cli.motion.ompl_query import check_planner_params

        _check_params_apply(options.planner, parse_params(param))
        check_planner_params(options.planner, options.params)  # a bad --param fails now, not mid-run
        if options.out_dir is not None:
            from tamp_cli.outdir import PLAN_OUTPUTS, claim_output_dir

            claim_output_dir(options.out_dir, PLAN_OUTPUTS, force=force)
        view = _TerminalView(enabled=not as_json, spinner=spinner)
        report = run_scenario(loaded, options, scenario_file=str(scenario_file), on_event=view.on_event)
        spinner.pause()
        if as_json:
            print_json(report.as_dict())
        else:
            view.summary(report)
        if not report.succeeded:
            raise abort(report.message, EXIT_NO_PLAN)


def _check_params_apply(planner: str, given: dict[str, str]) -> None:
    """A ``--param`` the chosen planner does not have is bad input naming the planners that have it."""
    from planners import list_planners

    infos = list_planners()
    own = {p.name for i in infos if i.name == planner for p in i.params}
    for name, value in given.items():
        if name in own:
            continue
        owners = [i.name for i in infos if any(p.name == name for p in i.params)]
        applies = f"it is a setting of {', '.join(owners)}" if owners else "no planner has it"
        raise InputError(
            f"--param {name}={value}: unknown parameter {name!r} for planner {planner} ({applies}); "
            f"valid: {', '.join(sorted(own)) or 'none'}"
        )


class _TerminalView:
    """Live text output: the plan, one line per action, replans, goals."""

    def __init__(self, enabled: bool, spinner: StageSpinner) -> None:
        self.enabled, self.spinner = enabled, spinner
        self.out = stdout()

    def on_event(self, event: Any) -> None:
        if not self.enabled:
            return
        self.spinner.pause()  # the spinner shares the terminal: hide it while a line is printed
        try:
            self._print(event)
        finally:
            self.spinner.resume()

    def _print(self, event: Any) -> None:
        from tamp_cli.run.events import ActionEvent, FaultEvent, GoalEvent, PlanEvent, ReplanEvent, StepStatus

        match event:
            case PlanEvent(attempt=attempt, plan=plan):
                title = "task plan" if attempt == 0 else f"new task plan (attempt {attempt + 1})"
                self.out.print(f"{title}: {len(plan)} steps, {plan.planner}, {plan.time_s:.2f} s")
                for i, action in enumerate(plan.actions, start=1):
                    self.out.print(f"  {i:>2}. {action}")
            case ActionEvent(entry=a) if a.status is StepStatus.SYMBOLIC:
                self.out.print(f"  [{a.index + 1:>2}] {a.action:<34} symbolic")
            case ActionEvent(entry=a):
                line = (
                    f"  [{a.index + 1:>2}] {a.action:<34} {a.planner:<14} {a.planning_time_s:6.2f} s "
                    f"{a.path_length_rad:6.2f} rad {a.collision_checks:>7} checks  {a.status.value}"
                )
                if a.unplanned_contacts:
                    line += f"  ({a.unplanned_contacts} unplanned contacts)"
                self.out.print(line)
                if a.message and a.status is not StepStatus.OK:
                    self.out.print(f"       {a.message}")
            case ReplanEvent(reason=reason, added=added):
                extra = f"; added {', '.join(added)}" if added else ""
                self.out.print(f"replanning: {reason}{extra}")
            case FaultEvent(object=obj, action=action):
                self.out.print(f"  injected fault: {obj} slipped out of the gripper during {action}")
            case GoalEvent(check=check):
                mark = "verified" if check.passed else "NOT verified"
                self.out.print(f"  goal {check.goal:<24} {mark}: {check.message}")

    def summary(self, report: Any) -> None:
        t = report.times_s
        audit = f"; {report.audit['summary']}" if report.audit is not None else ""
        self.out.print(
            f"{report.status.value}: {report.message} (task {t['task']:.1f} s, motion {t['motion']:.1f} s, "
            f"execution {t['execution']:.1f} s; {len(report.contacts)} unplanned contacts; "
            f"{report.replans} replans{audit})"
        )
        if "report" in report.outputs:
            self.out.print(f"outputs: {Path(report.outputs['report']).parent}")


def _task_only(loaded: Any, as_json: bool, spinner: StageSpinner) -> None:
    from tamp_cli.task import solve_task

    plan = solve_task(loaded)
    spinner.pause()
    if as_json:
        print_json(
            {"scenario": loaded.name, "planner": plan.planner, "plan": plan.as_strings(), "task_time_s": plan.time_s}
        )
        return
    out = stdout()
    out.print(f"task plan for {loaded.name!r} ({len(plan)} steps, {plan.planner}):")
    for i, action in enumerate(plan.actions, start=1):
        out.print(f"  {i:>2}. {action}")
