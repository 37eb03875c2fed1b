"""``tamp bench``: benchmark motion planners and print a table shaped like the source paper's Table I."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from tamp_cli.console import cli_errors, print_json, stderr, stdout
from tamp_cli.errors import EXIT_INTERRUPTED, InputError
from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M, MAX_CLEARANCE_M, check_seed
from tamp_cli.world.checkers import DEFAULT_CHECKER, check_checker_name

if TYPE_CHECKING:
    from tamp_cli.bench import BenchResult


def _distances(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise InputError(f"--distances {text!r}: expected a comma-separated list of numbers [rad]") from None
    if not values:
        raise InputError("--distances: give at least one distance")
    return values


def bench_command(
    path: Annotated[
        Path | None,
        typer.Argument(
            help="--suite mbm: a MotionBenchMaker set folder or a folder of sets (default: $TAMP_MBM_DIR, else the "
            "shipped sample of three Panda sets); --suite scenes: a folder of scenario files.",
            show_default=False,
        ),
    ] = None,
    suite: Annotated[
        str,
        typer.Option(
            "--suite", metavar="SUITE", help="table (fixed start-goal distances), mbm, or scenes (tamp plan on scenes)."
        ),
    ] = "table",
    planner: Annotated[
        list[str] | None,
        typer.Option(
            "--planner",
            "-p",
            metavar="NAME",
            help="Planner to compare (repeatable; 'all' = the whole registry). Default: birrt, "
            "rrtstar, birrtstar, psbirrt. ompl.RRTConnect always runs as the reference.",
        ),
    ] = None,
    ablate: Annotated[
        bool, typer.Option("--ablate", help="Also run each tamp planner with each of its mechanisms switched off.")
    ] = False,
    param: Annotated[
        list[str] | None,
        typer.Option(
            "--param",
            metavar="PLANNER:NAME=VALUE",
            help="Planner parameter PLANNER:NAME=VALUE (repeatable), e.g. rrtstar:range=0.5.",
        ),
    ] = None,
    scenario: Annotated[
        Path | None,
        typer.Option(
            "--scenario",
            metavar="FILE",
            help="Scene of the table suite: a file or a shipped name (default table_cleaning).",
        ),
    ] = None,
    distances: Annotated[
        str | None,
        typer.Option(
            "--distances",
            metavar="D,D,...",
            help="Comma-separated start-goal distances [rad] (default: the paper's 3.13-3.35 plus 4, 5, 6).",
        ),
    ] = None,
    trials: Annotated[
        int | None,
        typer.Option(
            "--trials",
            min=1,
            metavar="N",
            help="Pairs per distance (table, default 100) or runs per problem (mbm, default 1).",
        ),
    ] = None,
    problems: Annotated[
        int | None, typer.Option("--problems", metavar="N", help="mbm: the first N problems of each set.")
    ] = None,
    seed: Annotated[
        int, typer.Option("--seed", metavar="N", help="Benchmark seed: the same seed gives the same pairs.")
    ] = 0,
    max_iter: Annotated[
        int | None,
        typer.Option(
            "--max-iter",
            metavar="N",
            help="Iteration budget of tamp planners (table default 1000, the paper's; mbm default none; 0 = none).",
        ),
    ] = None,
    time_limit: Annotated[float, typer.Option("--time-limit", metavar="S", help="Time limit per run [s].")] = 5.0,
    workers: Annotated[int, typer.Option("--workers", metavar="N", help="Local worker processes.")] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler", metavar="ADDRESS", help="Dask scheduler address (needs the extra tamp[distributed])."
        ),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", metavar="DIR", help="Output folder (default bench-out/<suite>-<timestamp>).")
    ] = None,
    simplify: Annotated[
        str, typer.Option("--simplify", metavar="MODE", help="Path simplification: light or max.")
    ] = "light",
    check_simplified: Annotated[
        bool, typer.Option("--check-simplified", help="Also re-check simplified paths independently.")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json instead of tables.")] = False,
    force: Annotated[
        bool, typer.Option("--force", "-f", help="--out may hold an earlier benchmark: remove its outputs first.")
    ] = False,
    checker: Annotated[
        str, typer.Option("--checker", metavar="NAME", help="Collision checker of the planners: bound or pybullet.")
    ] = DEFAULT_CHECKER,
    clearance: Annotated[
        float,
        typer.Option(
            "--clearance",
            metavar="M",
            min=0.0,
            max=MAX_CLEARANCE_M,
            help="Planning clearance [m] unallowed pairs keep during a run (table, mbm; docs/safety.md).",
        ),
    ] = DEFAULT_CLEARANCE_M,
    pairs: Annotated[
        str,
        typer.Option(
            "--pairs",
            metavar="MODE",
            help="table: nontrivial (the straight start-goal segment collides) or any (the paper's protocol).",
        ),
    ] = "nontrivial",
    endpoints: Annotated[
        str,
        typer.Option(
            "--endpoints",
            metavar="MODE",
            help="table: over-table (the hand over the work area between bins and objects) or anywhere.",
        ),
    ] = "over-table",
    held: Annotated[
        str | None,
        typer.Option(
            "--held",
            metavar="NAME",
            help="table: object the arm holds (default tray1 in the default scene, none with --scenario).",
            show_default=False,
        ),
    ] = None,
    paper_settings: Annotated[
        bool,
        typer.Option(
            "--paper-settings",
            help="The source paper's planner settings: 0.1 rad steps, trees joined within 0.025 rad, "
            "1000 iterations (unless --max-iter).",
        ),
    ] = False,
    generate: Annotated[
        int | None,
        typer.Option("--generate", metavar="N", help="scenes: generate N scenes (seed --seed) instead of a PATH."),
    ] = None,
    objects: Annotated[
        str, typer.Option("--objects", metavar="N|MIN-MAX", help="scenes: objects per generated scene, N or MIN-MAX.")
    ] = "1-8",
    max_replans: Annotated[
        int, typer.Option("--max-replans", min=0, metavar="N", help="scenes: as tamp plan --max-replans.")
    ] = 5,
    paper_runs: Annotated[
        int,
        typer.Option("--paper-runs", min=0, metavar="N", help="scenes: runs of the paper scene, the time reference."),
    ] = 3,
) -> None:
    """Benchmark planners: Table I of the source paper (path length, successful paths) and more.

    Exit codes: 0 done, 2 bad input, 3 output folder not writable, 130 interrupted (outputs written).
    """
    with cli_errors():
        from tamp_cli.bench import PAPER_MAX_ITERATIONS, BenchConfig, Budget, default_out_dir, run_bench
        from tamp_cli.bench.spec import SUITE_MAX_ITERATIONS, SUITE_TRIALS

        if suite not in SUITE_TRIALS:
            raise InputError(f"--suite {suite!r}: valid: mbm, scenes, table")
        out = out or default_out_dir(suite)
        if suite == "scenes":
            from tamp_cli.commands.bench_scenes import run_scenes_suite
            from tamp_cli.outdir import BENCH_OUTPUTS, claim_output_dir

            claim_output_dir(out, BENCH_OUTPUTS, force=force)

            run_scenes_suite(
                path=path, generate=generate, objects=objects, seed=seed, planner=planner,
                time_limit=time_limit if time_limit != 5.0 else None, max_replans=max_replans,
                workers=workers, scheduler=scheduler, out=out, as_json=as_json,
                paper_runs=paper_runs,
            )  # fmt: skip
            return
        if path is not None and suite != "mbm":
            raise InputError(f"{path}: a PATH argument is only used with --suite mbm (use --scenario FILE)")
        check_seed(seed)
        default_iterations = PAPER_MAX_ITERATIONS if paper_settings else SUITE_MAX_ITERATIONS[suite]
        iterations = default_iterations if max_iter is None else (max_iter or None)
        config_kwargs: dict[str, Any] = {}
        parsed = _distances(distances)
        if parsed is not None:
            config_kwargs["distances"] = parsed
        if held is not None:
            config_kwargs["held"] = held
        config = BenchConfig(
            suite="mbm" if suite == "mbm" else "table",
            planners=tuple(planner or ()),
            params=tuple(param or ()),
            ablate=ablate,
            scenario=scenario,
            mbm_path=path,
            trials=trials or SUITE_TRIALS[suite],
            max_problems=problems,
            seed=seed,
            budget=Budget(time_limit, iterations),
            workers=workers,
            scheduler=scheduler,
            out=out,
            check_simplified=check_simplified,
            simplify=simplify,
            checker=check_checker_name(checker),
            clearance_m=clearance,
            pairs=pairs,
            endpoints=endpoints,
            paper_settings=paper_settings,
            replace_outputs=force,
            **config_kwargs,
        )
        result = _run_with_progress(run_bench, config)
        if as_json:
            print_json(result.summary)
        else:
            _render(result)
        for warning in result.written.warnings:
            stderr().print(f"warning: {warning}")
        if result.interrupted:
            stderr().print(
                f"interrupted: {len(result.records)} of {result.total_runs} runs finished; "
                f"outputs written to {result.out}"
            )
            raise typer.Exit(EXIT_INTERRUPTED)


def _run_with_progress(run_bench: Any, config: Any) -> BenchResult:
    from tamp_cli.bench import BenchHooks
    from tamp_cli.progress import BenchProgress

    with BenchProgress(stderr()) as progress:
        result: BenchResult = run_bench(config, BenchHooks(progress.on_start, progress.on_record))
        return result


def _fmt(value: Any, spec: str, scale: float = 1.0) -> str:
    return "-" if value is None else format(value * scale, spec)


def _render(result: BenchResult) -> None:
    from rich.table import Table
    from rich.text import Text

    from tamp_cli.tables import split_to_width

    console = stdout()  # as wide as the terminal ($COLUMNS, else 80 when stdout is not a terminal)
    summary = result.summary
    planners = result.planners
    groups = summary["groups"]
    cells = summary["results"]
    first = "distance" if summary["suite"] == "table" else "set"
    scene = summary.get("scene", {})
    free = scene.get("straight_free_fraction", {})
    if "valid_state_fraction" in scene:
        console.print(
            f"scene: holding {scene.get('held_object') or 'nothing'}; valid: "
            f"{100 * scene['valid_state_fraction']:.0f}% of uniform joint states, "
            f"{100 * scene['valid_state_fraction_endpoints']:.0f}% with the endpoints' constraint "
            f"({scene.get('endpoints')}); pairs: {summary.get('pairs')}"
            + (", paper settings" if summary.get("paper_settings") else "")
        )
    from tamp_cli.bench.titles import table_title

    def table_one(chosen: list[str]) -> Table:
        table = Table()
        table.add_column(first)
        if free:
            table.add_column("straight\nfree", justify="right")
        for p in chosen:
            table.add_column(f"{p}\navg path", justify="right")
            table.add_column("succ", justify="right")
        for g in groups:
            row = [g] + ([_fmt(free.get(g), ".0%")] if free else [])
            for p in chosen:
                c = cells[g][p]
                row += [_fmt(c["mean_path_length"], ".3f"), f"{c['solved']}/{c['runs']}"]
            table.add_row(*row)
        return table

    console.print(Text(table_title(summary)))  # one line however wide: the terminal wraps text, not tables
    for table in split_to_width(console, list(planners), table_one):
        console.print(table)
    effort = {
        "med time ms": lambda c: _fmt(c["median_time_s"], ".1f", 1e3),
        "x": lambda c: _fmt(c["median_time_ratio"], ".2f"),
        "mean time ms": lambda c: _fmt(c["mean_time_s"], ".1f", 1e3),
        "med checks": lambda c: _fmt(c["median_collision_checks"], ".0f"),
        "x ": lambda c: _fmt(c["median_collision_checks_ratio"], ".2f"),
        "med iter": lambda c: _fmt(c["median_iterations"], ".0f"),
        "θ-cut len": lambda c: _fmt(c["mean_postprocessed_length"], ".3f"),
        "simpl. len": lambda c: _fmt(c["mean_simplified_length"], ".3f"),
        "rewires": lambda c: _fmt(c["mean_rewires"], ".0f"),
        "invalid": lambda c: str(c["invalid_paths"]),
        "certified": lambda c: f"{c['certified_paths']}/{c['solved']}",
    }

    def effort_table(chosen: list[str]) -> Table:
        detail = Table()
        detail.add_column(first, no_wrap=True)
        detail.add_column("planner", no_wrap=True)
        for name in chosen:
            detail.add_column(name.strip(), justify="right", no_wrap=True)
        for g in [*groups, "all"]:
            for p in planners:
                detail.add_row(g, p, *(effort[name](cells[g][p]) for name in chosen))
        return detail

    console.print("Effort per run (times over all runs; x = ratio to ompl.RRTConnect)")
    for detail in split_to_width(console, list(effort), effort_table):
        console.print(detail)
    db = result.written.database
    console.print(
        f"outputs: {result.out} ({len(result.written.logs)} OMPL logs"
        + (f", {db.name} with {result.written.database_runs} runs" if db else "")
        + ")"
    )
