"""Task-planning scaling: generated scenes with N objects, B bins and a dependency chain.

Two figures per size, each a median over ``--repeats``:

* ``solve_s``: :func:`tamp_cli.task.solve_task` in this process (UP problem, PDDL writing, Fast Downward
  with its process start);
* ``cli_s``: ``tamp plan FILE --task-only`` end to end in a fresh process (Python start, imports, loading
  and checking the file, the task plan), the figure the targets are stated in;
* ``cli_cpu_s``: the CPU time (user + system) of that process and its children (Fast Downward), which
  a loaded machine does not inflate: on an idle machine the wall time is close to it.

Usage (the figures of docs/cli.md, "Scale")::

    python benchmarks/task_scaling.py --objects 30 100 500 --bins 3 --repeats 3
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from tamp_cli.scenario.checks import check_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.task import solve_task

REPO = Path(__file__).resolve().parents[1]
#: Block edge and grid pitch [m].
BLOCK_M = 0.04
PITCH_M = 0.06


def scenario_data(n_objects: int, n_bins: int, chain: bool = True) -> dict[str, Any]:
    """A square grid of ``n_objects`` 4 cm blocks on a table sized to hold them, ``n_bins`` bins on the floor
    beside it, and a chain of ``after:`` (each block after the previous one)."""
    cols = max(1, math.ceil(math.sqrt(n_objects)))
    rows = max(1, math.ceil(n_objects / cols))
    # The robot stands at the table's -x edge; the grid starts 0.3 m in front of it.
    length = 0.3 + rows * PITCH_M + 0.2
    width = max(1.0, cols * PITCH_M + 0.2)
    objects: list[dict[str, Any]] = []
    for i in range(n_objects):
        row, col = divmod(i, cols)
        objects.append(
            {
                "name": f"block{i:02d}",
                "shape": {"kind": "box", "size_m": [BLOCK_M] * 3},
                "pose": {"position_m": [0.3 + PITCH_M * row, (col - (cols - 1) / 2) * PITCH_M, 0.6]},
                "mass_kg": 0.1,
                "after": [f"block{i - 1:02d}"] if chain and i > 0 else [],
            }
        )
    bins = [
        {"name": f"bin{j}", "size_m": [0.3, 0.3, 0.3], "pose": {"position_m": [-0.5, -0.6 + 0.4 * j, 0.0]}}
        for j in range(n_bins)
    ]
    return {
        "schema": 1,
        "name": f"generated_{n_objects}x{n_bins}",
        "robot": {"model": "franka_panda", "base_pose": {"position_m": [-0.05, width / 2 - 0.15, 0.6]}},
        "table": {
            "name": "table1",
            "size_m": [length, width, 0.05],
            "pose": {"position_m": [length / 2 - 0.2, 0.0, 0.6]},
        },
        "bins": bins,
        "objects": objects,
        "tools": {"sponge": {"pose": {"position_m": [0.1, -(width / 2 - 0.1), 0.6]}}},
        "goals": {
            "in_bin": {o["name"]: f"bin{i % n_bins}" for i, o in enumerate(objects)},
            "clean": {"table": "table1"},
        },
    }


def generated_scenario(n_objects: int, n_bins: int, chain: bool = True) -> Scenario:
    """:func:`scenario_data` as a checked :class:`Scenario`."""
    scenario = Scenario.model_validate(scenario_data(n_objects, n_bins, chain))
    check_scenario(scenario, lambda loc: " -> ".join(map(str, loc)))
    return scenario


def cli_seconds(path: Path) -> tuple[float, float]:
    """Wall time and CPU time (children's user + system) of ``tamp plan PATH --task-only`` [s]."""
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "tamp_cli", "plan", str(path), "--task-only"],
        check=True,
        stdout=subprocess.DEVNULL,
        env=env,
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", type=int, nargs="+", default=[3, 10, 30, 100, 500])
    parser.add_argument("--bins", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-cli", action="store_true", help="skip the end-to-end CLI timing")
    parser.add_argument("--json", action="store_true", help="print JSON rows instead of a table")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.objects:
            scenario = generated_scenario(n, args.bins)
            path = Path(tmp) / f"scaling_{n}.yaml"
            path.write_text(yaml.safe_dump(scenario_data(n, args.bins), sort_keys=False))
            solve, cli, cpu, length = [], [], [], 0
            for _ in range(args.repeats):
                start = time.perf_counter()
                length = len(solve_task(scenario))
                solve.append(time.perf_counter() - start)
                if not args.no_cli:
                    wall, used = cli_seconds(path)
                    cli.append(wall)
                    cpu.append(used)
            rows.append(
                {
                    "objects": n,
                    "bins": args.bins,
                    "plan_length": length,
                    "solve_s": statistics.median(solve),
                    "cli_s": statistics.median(cli) if cli else None,
                    "cli_cpu_s": statistics.median(cpu) if cpu else None,
                    "repeats": args.repeats,
                }
            )
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"{'objects':>7} {'bins':>4} {'steps':>5} {'solve [s]':>9} {'cli [s]':>8} {'cli cpu [s]':>11}")
    for r in rows:
        cli_text = f"{r['cli_s']:>8.2f} {r['cli_cpu_s']:>11.2f}" if r["cli_s"] is not None else f"{'-':>8} {'-':>11}"
        print(f"{r['objects']:>7} {r['bins']:>4} {r['plan_length']:>5} {r['solve_s']:>9.2f} {cli_text}")


if __name__ == "__main__":
    main()
