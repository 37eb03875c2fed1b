"""The edges a star planner checks in the Table-I suite, replayed through both checkers, one core.

A ``tamp bench`` run of one planner (default Bi-RRT*, 2 pairs at 4 rad, the default scene with the tray
held) records every ``check_motion`` call of the bound-first checker, with the planning clearance of its
query. The calls are then replayed, in order, through a fresh ``bound`` and ``pybullet`` checker of the
same world, and the CPU time per edge is reported for the free and the colliding edges apart, with the
bound checker's evaluations and PyBullet states per edge. Every verdict must be the recorded one.

Example::

    nice -n 10 python benchmarks/star_edges.py --planner birrtstar --trials 2
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
import time
from typing import Any

import numpy as np

from tamp_cli.bench import worlds
from tamp_cli.main import app
from tamp_cli.world.boundcheck import BoundChecker
from tamp_cli.world.collision import CollisionChecker

Edge = tuple[np.ndarray, np.ndarray, bool, tuple[np.ndarray, ...] | None]


def record(planner: str, distance: float, trials: int, seed: int) -> tuple[Any, list[Edge]]:
    """Run the benchmark and return its world key and the bound checker's edges, in call order."""
    edges: list[Edge] = []
    ends: list[tuple[np.ndarray, ...] | None] = [None]
    check, begin = BoundChecker.check_motion, CollisionChecker.begin_motion

    def recorded(self: BoundChecker, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        verdict = check(self, q_a, q_b)
        edges.append((q_a.copy(), q_b.copy(), verdict, ends[0] if self.in_motion else None))
        return verdict

    def began(self: CollisionChecker, *endpoints: np.ndarray) -> None:
        ends[0] = tuple(np.array(e) for e in endpoints)
        begin(self, *endpoints)

    BoundChecker.check_motion = recorded  # type: ignore[method-assign]
    CollisionChecker.begin_motion = began  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as out:
            args = ["bench", "-p", planner, "--distances", str(distance), "--trials", str(trials), "--seed",
                    str(seed), "--workers", "1", "--out", out, "--force"]  # fmt: skip
            with contextlib.suppress(SystemExit):  # the CLI's exit after writing its outputs
                app(args, standalone_mode=False)
    finally:
        BoundChecker.check_motion = check  # type: ignore[method-assign]
        CollisionChecker.begin_motion = begin  # type: ignore[method-assign]
    keys = [k for k in worlds._CACHE if k[1] == "bound"]
    return keys[0], edges


def replay(checker: CollisionChecker, edges: list[Edge]) -> dict[bool, list[float]]:
    """CPU time, states resolved, bound evaluations and PyBullet states, summed per verdict."""
    totals = {True: [0.0, 0.0, 0.0, 0.0, 0.0], False: [0.0, 0.0, 0.0, 0.0, 0.0]}
    current: tuple[np.ndarray, ...] | None = None
    for q_a, q_b, verdict, ends in edges:
        if ends is not current:
            if checker.in_motion:
                checker.end_motion()
            if ends is not None:
                checker.begin_motion(*ends)
            current = ends
        checker.reset_counters()
        t0 = time.process_time()
        if checker.check_motion(q_a, q_b) != verdict:
            raise SystemExit("a replayed verdict differs from the recorded one")
        row = totals[verdict]
        row[0] += 1
        row[1] += time.process_time() - t0
        row[2] += checker.n_state_checks
        row[3] += getattr(checker, "n_bound_evaluations", 0)
        row[4] += getattr(checker, "n_pybullet_states", checker.n_state_checks)
    if checker.in_motion:
        checker.end_motion()
    return totals


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="birrtstar")
    parser.add_argument("--distance", type=float, default=4.0, help="start-goal distance [rad]")
    parser.add_argument("--trials", type=int, default=2, help="pairs")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=2, help="replays per checker (the fastest is shown)")
    args = parser.parse_args(argv)
    key, edges = record(args.planner, args.distance, args.trials, args.seed)
    world, _ = worlds.cached_world(*key)
    print(f"{len(edges)} edges, {sum(e[2] for e in edges)} free")
    print(f"{'checker':9s} {'edges':6s} {'n':>6s} {'us/edge':>8s} {'states':>7s} {'evals':>6s} {'pybullet':>8s}")
    for name, checker in (("bound", BoundChecker(world)), ("pybullet", CollisionChecker(world))):
        runs = [replay(checker, edges) for _ in range(args.repeats)]
        for verdict in (True, False):
            n, cpu, states, evals, pyb = min((r[verdict] for r in runs), key=lambda row: row[1])
            kind = "free" if verdict else "coll."
            print(
                f"{name:9s} {kind:6s} {n:6.0f} {cpu / n * 1e6:8.1f} {states / n:7.1f} {evals / n:6.1f} {pyb / n:8.2f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
