"""Task-planning scaling: generated scenes with N objects, B bins and a dependency chain.

Measures the wall time of `solve_task` (UP problem build + Fast Downward, including its process start)
as a median over repeats. Usage::

    python benchmarks/task_scaling.py --objects 30 --bins 3 --repeats 5
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

from tamp_cli.scenario.checks import check_scenario
from tamp_cli.scenario.model import Scenario
from tamp_cli.task import solve_task


def generated_scenario(n_objects: int, n_bins: int, chain: bool = True) -> Scenario:
    """A table with ``n_objects`` 4 cm blocks in a grid, ``n_bins`` bins on the floor, a chain of `after:`."""
    cols = 6
    objects: list[dict[str, Any]] = []
    for i in range(n_objects):
        row, col = divmod(i, cols)
        objects.append(
            {
                "name": f"block{i:02d}",
                "shape": {"kind": "box", "size_m": [0.04, 0.04, 0.04]},
                "pose": {"position_m": [0.3 + 0.08 * row, -0.25 + 0.1 * col, 0.6]},
                "mass_kg": 0.1,
                "after": [f"block{i - 1:02d}"] if chain and i > 0 else [],
            }
        )
    bins = [
        {"name": f"bin{j}", "size_m": [0.3, 0.3, 0.3], "pose": {"position_m": [-0.5, -0.6 + 0.4 * j, 0.0]}}
        for j in range(n_bins)
    ]
    data = {
        "schema": 1,
        "name": f"generated_{n_objects}x{n_bins}",
        "robot": {"model": "franka_panda", "base_pose": {"position_m": [0.0, 0.0, 0.6]}},
        "table": {"name": "table1", "size_m": [1.6, 1.4, 0.05], "pose": {"position_m": [0.6, 0.0, 0.6]}},
        "bins": bins,
        "objects": objects,
        "tools": {"sponge": {"pose": {"position_m": [0.2, 0.5, 0.6]}}},
        "goals": {
            "in_bin": {o["name"]: f"bin{i % n_bins}" for i, o in enumerate(objects)},
            "clean": {"table": "table1"},
        },
    }
    scenario = Scenario.model_validate(data)
    check_scenario(scenario, lambda loc: " -> ".join(map(str, loc)))
    return scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--objects", type=int, nargs="+", default=[3, 10, 30, 60])
    parser.add_argument("--bins", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", action="store_true", help="print JSON rows instead of a table")
    args = parser.parse_args()
    rows = []
    for n in args.objects:
        scenario = generated_scenario(n, args.bins)
        times, length = [], 0
        for _ in range(args.repeats):
            start = time.perf_counter()
            plan = solve_task(scenario)
            times.append(time.perf_counter() - start)
            length = len(plan)
        rows.append(
            {
                "objects": n,
                "bins": args.bins,
                "plan_length": length,
                "median_s": statistics.median(times),
                "max_s": max(times),
                "repeats": args.repeats,
            }
        )
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print(f"{'objects':>7} {'bins':>4} {'steps':>5} {'median [s]':>10} {'max [s]':>8}")
    for r in rows:
        print(f"{r['objects']:>7} {r['bins']:>4} {r['plan_length']:>5} {r['median_s']:>10.3f} {r['max_s']:>8.3f}")


if __name__ == "__main__":
    main()
