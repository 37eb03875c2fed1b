"""``tamp bench --suite scenes``: the scene benchmark's progress display and terminal summary."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from tamp_cli.console import print_json, stderr, stdout
from tamp_cli.errors import EXIT_INTERRUPTED


def run_scenes_suite(
    *,
    path: Path | None,
    generate: int | None,
    objects: str,
    seed: int,
    planner: list[str] | None,
    time_limit: float | None,
    max_replans: int,
    workers: int,
    scheduler: str | None,
    out: Path,
    as_json: bool,
    paper_runs: int = 3,
) -> None:
    """Run the scene benchmark and print its summary (see :mod:`tamp_cli.bench.scene_suite`)."""
    from tamp_cli.bench.scene_suite import SceneBenchConfig, run_scene_bench
    from tamp_cli.errors import InputError
    from tamp_cli.generate import parse_object_range

    if planner and len(planner) > 1:
        raise InputError("--suite scenes runs one motion planner; give --planner once")
    config = SceneBenchConfig(
        out=out,
        scenes=path,
        generate=generate,
        seed=seed,
        objects=parse_object_range(objects),
        planner=planner[0] if planner else None,
        time_limit_s=time_limit,
        max_replans=max_replans,
        workers=workers,
        scheduler=scheduler,
        paper_runs=paper_runs,
    )
    result = _with_progress(run_scene_bench, config)
    if as_json:
        print_json(result.summary)
    else:
        _render(result.summary, result.out)
    if result.summary["interrupted"]:
        stderr().print(
            f"interrupted: {len(result.records)} of {result.total} runs finished; outputs written to {result.out}"
        )
        raise typer.Exit(EXIT_INTERRUPTED)


def _with_progress(run: Any, config: Any) -> Any:
    from tamp_cli.progress import BenchProgress

    with BenchProgress(stderr()) as progress:
        done = {"ok": 0, "n": 0}

        def on_start(total: int) -> None:
            progress.on_start(total, total)

        def on_record(record: Any) -> None:
            done["n"] += 1
            done["ok"] += int(record.success)
            progress.advance(f"scenes ({done['ok']}/{done['n']} ok) {record.key}")

        return run(config, on_start, on_record)


def _render(summary: dict[str, Any], out: Path) -> None:
    from rich.table import Table

    console = stdout()
    rate = summary["success_rate"]
    t = summary["time"]
    console.print(
        f"scenes: {summary['succeeded']}/{summary['scenes']} succeeded"
        + (f" ({rate * 100:.1f} %)" if rate is not None else "")
        + f"; {summary['replans']['total']} replans in {summary['replans']['scenes_with_replans']} scenes"
    )
    if t["paper_median_wall_s"] is not None:
        console.print(
            f"time: median scene {t['median_wall_s']:.1f} s (median {t['median_objects']:.0f} objects); "
            f"paper scene {t['paper_median_wall_s']:.1f} s; median time / ((objects / 3) x paper) = "
            f"{t['median_budget_ratio']:.2f}"
        )
    if summary["failures"]:
        table = Table(title="failures by class")
        for name in ("class", "scenes", "goals not verified", "example"):
            table.add_column(name, overflow="fold")
        for cls, entry in summary["failures"].items():
            goals = ", ".join(f"{g} ({n})" if n > 1 else g for g, n in list(entry["failed_goals"].items())[:3])
            table.add_row(cls, str(entry["count"]), goals, entry["example"][:160])
        console.print(table)
    console.print(f"outputs: {out}")
