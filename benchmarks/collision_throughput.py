"""State checks per second of tamp's collision checker in a scenario's scene, on one core.

Two workloads, each repeated; the median is reported:

* ``uniform``: ``is_valid`` on uniform random configurations within the joint bounds;
* ``edges``: ``check_motion`` on short random edges (``--edge-length``) from valid states, as inside a
  planner, counting every state the checker examined.

Both run with self-collision on and, unless ``--no-attach``, with an object held in a top grasp.
Rates are given by wall clock and by process CPU time (the machine is shared: CPU time is what one
core delivers when the other processes are not counted). ``--ablations`` also times the raw
pose + contact pass under alternative PyBullet set-ups, to justify the chosen one.

Example::

    python benchmarks/collision_throughput.py --scenario scenarios/table_cleaning.yaml --n 20000
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet

from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.filters import GROUP_ALL
from tamp_cli.world.ik import IKStatus, solve_ik
from tamp_cli.world.world import World

Rates = tuple[float, float, float]  # (wall checks/s, cpu checks/s, fraction valid)


def grasp_object(world: World, checker: CollisionChecker, name: str, rng: np.random.Generator) -> np.ndarray:
    """Attach ``name`` in a top grasp on the +x side of its bounding box; return the grasp config."""
    lo, hi = pybullet.getAABB(world.body_id(name), physicsClientId=world.client)
    target = (hi[0] - 0.01, 0.5 * (lo[1] + hi[1]), hi[2] - 0.005)
    # Gripper pointing down, fingers closing along world x (across the object's +x wall).
    quat = pybullet.getQuaternionFromEuler((math.pi, 0.0, math.pi / 2))
    with world.acm.allowing(gripper_touch(name, "grasp IK", "the fingers reach around it")):
        result = solve_ik(world, checker, target, quat, seeds=20, rng=rng)
    if result.status is not IKStatus.OK or result.q is None:
        raise SystemExit(f"no grasp of {name!r} found: {result.status.value} {result.colliding_pair}")
    world.attach(name, at_q=result.q)
    return result.q


def _timed(work: Callable[[], tuple[int, float]]) -> Rates:
    """Run ``work`` (returning the number of state checks and a fraction) under both clocks."""
    wall, cpu = time.perf_counter(), time.process_time()
    n, fraction = work()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return n / wall, n / max(cpu, 1e-9), fraction


def uniform_rates(checker: CollisionChecker, n: int, rng: np.random.Generator) -> Rates:
    """``is_valid`` on ``n`` uniform states; the fraction is of valid states."""
    states = rng.uniform(checker.lower, checker.upper, size=(n, 7))

    def work() -> tuple[int, float]:
        return n, sum(checker.is_valid(q) for q in states) / n

    return _timed(work)


def edge_rates(checker: CollisionChecker, n: int, rng: np.random.Generator, length: float) -> Rates:
    """``check_motion`` on edges until ``n`` states are checked; the fraction is of free edges."""
    starts = []
    while len(starts) < max(64, n // 20):
        q = rng.uniform(checker.lower, checker.upper)
        if checker.is_valid(q):
            starts.append(q)
    ends = []
    for q in starts:
        d = rng.normal(size=7)
        ends.append(np.clip(q + length * d / np.linalg.norm(d), checker.lower, checker.upper))

    def work() -> tuple[int, float]:
        checker.reset_counters()
        free = edges = 0
        while checker.n_state_checks < n:
            i = edges % len(starts)
            free += checker.check_motion(starts[i], ends[i])
            edges += 1
        return checker.n_state_checks, free / edges

    return _timed(work)


# ------------------------------------------------------------------------------------------ ablations
def _raw_pass_us(world: World, states: np.ndarray, per_body: bool = False) -> float:
    """CPU µs per state of pose + performCollisionDetection + reading the contacts (no confirmation)."""
    c, r = world.client, world.robot
    held = world.attached.body if world.attached else None
    t0 = time.process_time()
    for q in states:
        world.set_joints(q)
        pybullet.performCollisionDetection(physicsClientId=c)
        if per_body:
            pybullet.getContactPoints(bodyA=r, physicsClientId=c)
            if held is not None:
                pybullet.getContactPoints(bodyA=held, physicsClientId=c)
        else:
            pybullet.getContactPoints(physicsClientId=c)
    return (time.process_time() - t0) / len(states) * 1e6


def _all_pairs_collide(world: World) -> None:
    """Drop the group/mask filtering: every body pair is computed (Python filtering only)."""
    c = world.client
    for body in (world.robot, *(world.body_id(n) for n in world.body_names)):
        for link in range(-1, pybullet.getNumJoints(body, physicsClientId=c)):
            pybullet.setCollisionFilterGroupMask(body, link, GROUP_ALL, GROUP_ALL, physicsClientId=c)


def ablations(scenario: Scenario, held: str | None, n: int, seed: int) -> dict[str, float]:
    """CPU µs per state of the raw contact pass under alternative set-ups (same states for all)."""
    variants: list[tuple[str, bool, Callable[[World], None] | None, bool]] = [
        ("chosen: merged static bodies, group+pair filters, getContactPoints()", True, None, False),
        ("getContactPoints per body (robot, held object)", True, None, True),
        ("one body per static part (no merging)", False, None, False),
        ("no group/mask filters (every pair computed)", True, _all_pairs_collide, False),
        (
            "contactBreakingThreshold 0.005 (default 0.02)",
            True,
            lambda w: pybullet.setPhysicsEngineParameter(contactBreakingThreshold=0.005, physicsClientId=w.client),
            False,
        ),
        (
            "deterministicOverlappingPairs 0 (default 1)",
            True,
            lambda w: pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=0, physicsClientId=w.client),
            False,
        ),
    ]
    out: dict[str, float] = {}
    for label, merge, tweak, per_body in variants:
        rng = np.random.default_rng(seed)
        with World.from_scenario(scenario, merge_static=merge) as world:
            checker = CollisionChecker(world)
            if held is not None:
                grasp_object(world, checker, held, rng)
            if tweak is not None:
                tweak(world)
            states = rng.uniform(checker.lower, checker.upper, size=(n, 7))
            out[label] = min(_raw_pass_us(world, states, per_body) for _ in range(2))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=Path("scenarios/table_cleaning.yaml"))
    parser.add_argument("--n", type=int, default=20000, help="state checks per workload and repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--edge-length", type=float, default=0.3, help="edge length [rad, L2]")
    parser.add_argument("--resolution", type=float, default=0.01, help="edge resolution [rad]")
    parser.add_argument("--attach", default="tray1", help="object to hold in a grasp")
    parser.add_argument("--no-attach", action="store_true", help="hold nothing")
    parser.add_argument("--no-merge-static", action="store_true", help="one body per static part")
    parser.add_argument("--ablations", action="store_true", help="also time alternative PyBullet set-ups")
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    scenario = load_scenario(args.scenario)
    held = None if args.no_attach else args.attach
    runs: dict[str, list[Rates]] = {"uniform": [], "edges": []}
    with World.from_scenario(scenario, merge_static=not args.no_merge_static) as world:
        checker = CollisionChecker(world, resolution=args.resolution)
        if held is not None:
            grasp_object(world, checker, held, rng)
        for _ in range(args.repeats):
            runs["uniform"].append(uniform_rates(checker, args.n, rng))
            runs["edges"].append(edge_rates(checker, args.n, rng, args.edge_length))
        unconfirmed = checker.n_unconfirmed_contacts
        n_self_pairs = len(world.self_pairs)

    def median(k: str, i: int) -> float:
        return statistics.median(r[i] for r in runs[k])

    result: dict[str, object] = {
        "scenario": str(args.scenario),
        "n": args.n,
        "repeats": args.repeats,
        "held_object": held,
        "merge_static": not args.no_merge_static,
        "edge_length_rad": args.edge_length,
        "resolution_rad": args.resolution,
        "self_collision_pairs": n_self_pairs,
        "median_wall_checks_per_s": {k: median(k, 0) for k in runs},
        "median_cpu_checks_per_s": {k: median(k, 1) for k in runs},
        "valid_fraction": {k: median(k, 2) for k in runs},
        "runs": {k: [list(r) for r in v] for k, v in runs.items()},
        "unconfirmed_contacts_last_repeat": unconfirmed,
        "python": platform.python_version(),
        "pybullet_api": pybullet.getAPIVersion(),
    }
    print(f"held: {held or 'nothing'}; self-collision pairs: {n_self_pairs}; n = {args.n} x {args.repeats}")
    print(f"{'workload':9s} {'wall checks/s':>14s} {'cpu checks/s':>13s} {'valid':>7s}")
    for k in runs:
        print(f"{k:9s} {median(k, 0):14,.0f} {median(k, 1):13,.0f} {median(k, 2):7.1%}")
    if args.ablations:
        table = ablations(scenario, held, min(args.n, 5000), args.seed)
        result["ablations_cpu_us_per_state"] = table
        print("\nraw pose + contact pass, CPU µs/state (uniform states):")
        for label, us in table.items():
            print(f"  {us:6.1f}  {label}")
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
