"""State checks per second of tamp's collision checkers (``bound`` and ``pybullet``, side by side), one core.

Workloads, each repeated; the median is reported:

* ``uniform``: ``is_valid`` on uniform random configurations within the joint bounds, one call per state;
* ``batched``: the same states in one ``valid_many`` call (the PyBullet checker loops over ``is_valid``;
  the bound-first checker decides the batch in one compiled call, PyBullet only for what it leaves);
* ``edges``: ``check_motion`` on short random edges (``--edge-length``) from valid states, counting every
  state the checker resolved;
* ``planner``: ``check_motion`` on the edges a psbirrt query checks in that scene (recorded once with the
  PyBullet checker), counting every state resolved.

Scenes: the scenario's (self-collision on and, unless ``--no-attach``, an object held in a top grasp),
and with ``--mbm-problems N`` the first N problems of each MotionBenchMaker set. Both checkers see the
same states in the same process, so the ``ratio`` column (bound / pybullet) is what the machine's load
does not change. Rates are given by wall clock and by process CPU time. ``--ablations`` also times the
raw pose + contact pass under alternative PyBullet set-ups, to justify the chosen one.

Example::

    nice -n 10 python benchmarks/collision_throughput.py --n 20000 --mbm-problems 3
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pybullet

from tamp_cli.scenario import Scenario, load_scenario
from tamp_cli.shipped import resolve_scenario
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.boundcheck import BoundChecker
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
    return n / max(wall, 1e-9), n / max(cpu, 1e-9), fraction


def uniform_rates(checker: CollisionChecker, states: np.ndarray) -> Rates:
    """``is_valid`` on ``states``; the fraction is of valid states."""

    def work() -> tuple[int, float]:
        return len(states), sum(checker.is_valid(q) for q in states) / len(states)

    return _timed(work)


def batched_rates(checker: CollisionChecker, states: np.ndarray) -> Rates:
    """One ``valid_many`` call on ``states``; the fraction is of valid states."""

    def work() -> tuple[int, float]:
        return len(states), float(np.mean(checker.valid_many(states)))

    return _timed(work)


def edge_rates(checker: CollisionChecker, edges: list[tuple[np.ndarray, np.ndarray]]) -> Rates:
    """``check_motion`` on ``edges``, counting the states resolved; the fraction is of free edges."""

    def work() -> tuple[int, float]:
        checker.reset_counters()
        free = sum(checker.check_motion(a, b) for a, b in edges)
        return checker.n_state_checks, free / max(1, len(edges))

    return _timed(work)


def random_edges(
    checker: CollisionChecker, n: int, rng: np.random.Generator, length: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Edges of ``length`` [rad] from valid uniform states, about ``n`` states in all."""
    per_edge = max(1, math.ceil(length / checker.resolution))
    edges = []
    while len(edges) * per_edge < n:
        q = rng.uniform(checker.lower, checker.upper)
        if checker.is_valid(q):
            d = rng.normal(size=7)
            edges.append((q, np.clip(q + length * d / np.linalg.norm(d), checker.lower, checker.upper)))
    return edges


class _EdgeRecorder(CollisionChecker):
    """The PyBullet checker, keeping every edge it is asked about."""

    edges: list[tuple[np.ndarray, np.ndarray]]

    def check_motion(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        self.edges.append((q_a.copy(), q_b.copy()))
        return super().check_motion(q_a, q_b)


def planner_edges(world: World, start: np.ndarray, goal: np.ndarray, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The edges a psbirrt query (PyBullet checker, 2 s, then simplification) checks."""
    from tamp_cli.motion.ompl_query import plan_motion

    recorder = _EdgeRecorder(world)
    recorder.edges = []
    plan_motion(recorder, start, goal, planner="psbirrt", time_limit_s=2.0, seed=seed)
    return recorder.edges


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


def _scenes(args: argparse.Namespace, rng: np.random.Generator) -> Iterator[tuple[str, World, np.ndarray, np.ndarray]]:
    """(label, world, start, goal) of every scene, each world closed after use."""
    scenario = load_scenario(resolve_scenario(args.scenario))
    held = None if args.no_attach else args.attach
    with World.from_scenario(scenario, merge_static=not args.no_merge_static) as world:
        start = world.joints()
        goal = np.array([1.2, 0.3, -0.4, -1.9, 0.2, 2.2, 0.3])
        if held is not None:
            start = grasp_object(world, CollisionChecker(world), held, rng)
            goal = start.copy()
            goal[0] += 1.5
        checker = CollisionChecker(world)
        while not checker.is_valid(goal):  # a valid goal about 2 rad away, the same for a given seed
            d = rng.normal(size=7)
            goal = np.clip(start + 2.0 * d / np.linalg.norm(d), world.lower, world.upper)
        yield f"{scenario.name}+{held or 'nothing'}", world, start, goal
    if args.mbm_problems:
        from tamp_cli.moveit import MBM_FINGER_OPENING_M, list_problems, load_mbm_problem, to_world_spec
        from tamp_cli.shipped import mbm_sample

        with mbm_sample(args.mbm) as root:
            for set_dir in sorted(p for p in root.iterdir() if p.is_dir()):
                for index in list_problems(set_dir)[: args.mbm_problems]:
                    problem = load_mbm_problem(set_dir, index)
                    with World.from_spec(to_world_spec(problem.scene)) as world:
                        world.set_fingers(MBM_FINGER_OPENING_M)
                        yield f"{set_dir.name}/{index}", world, np.array(problem.start), np.array(problem.goal)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenario", default="table_cleaning", help="a scenario file or a shipped name (default table_cleaning)"
    )
    parser.add_argument("--n", type=int, default=20000, help="state checks per workload and repeat")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--edge-length", type=float, default=0.3, help="edge length [rad, L2]")
    parser.add_argument("--resolution", type=float, default=0.01, help="edge resolution [rad]")
    parser.add_argument("--attach", default="tray1", help="object to hold in a grasp")
    parser.add_argument("--no-attach", action="store_true", help="hold nothing")
    parser.add_argument("--no-merge-static", action="store_true", help="one body per static part")
    parser.add_argument("--mbm-problems", type=int, default=0, help="also the first N problems of each MBM set")
    parser.add_argument("--mbm", type=Path, help="folder of MotionBenchMaker sets (default: the shipped sample)")
    parser.add_argument("--ablations", action="store_true", help="also time alternative PyBullet set-ups")
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    args = parser.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    scenes: dict[str, object] = {}
    print(f"{'scene':28s} {'workload':9s} {'checker':9s} {'wall checks/s':>14s} {'cpu checks/s':>13s} "
          f"{'valid':>7s} {'ratio':>6s}")  # fmt: skip
    for label, world, start, goal in _scenes(args, rng):
        checkers = {
            "bound": BoundChecker(world, resolution=args.resolution),
            "pybullet": CollisionChecker(world, resolution=args.resolution),
        }
        inputs: dict[str, object] = {
            "uniform": rng.uniform(world.lower, world.upper, size=(args.n, 7)),
            "batched": None,
            "edges": random_edges(checkers["pybullet"], args.n, rng, args.edge_length),
            "planner": planner_edges(world, start, goal, args.seed),
        }
        checkers["bound"].is_valid(start)  # build the model (and load the kernels) outside the timing
        checkers["bound"].valid_many(start[None])
        runs: dict[str, dict[str, list[Rates]]] = {k: {c: [] for c in checkers} for k in inputs}
        for rep in range(args.repeats):
            for name in list(checkers) if rep % 2 == 0 else list(checkers)[::-1]:
                checker = checkers[name]
                runs["uniform"][name].append(uniform_rates(checker, inputs["uniform"]))  # type: ignore[arg-type]
                runs["batched"][name].append(batched_rates(checker, inputs["uniform"]))  # type: ignore[arg-type]
                runs["edges"][name].append(edge_rates(checker, inputs["edges"]))  # type: ignore[arg-type]
                runs["planner"][name].append(edge_rates(checker, inputs["planner"]))  # type: ignore[arg-type]
        row: dict[str, object] = {"self_collision_pairs": len(world.self_pairs), "held": world.attached is not None}
        for workload, by_checker in runs.items():
            med = {c: [statistics.median(r[i] for r in rates) for i in range(3)] for c, rates in by_checker.items()}
            ratio = med["bound"][1] / med["pybullet"][1]
            row[workload] = {"median_wall_checks_per_s": {c: m[0] for c, m in med.items()},
                             "median_cpu_checks_per_s": {c: m[1] for c, m in med.items()},
                             "valid_fraction": med["pybullet"][2], "cpu_ratio": ratio}  # fmt: skip
            for c, m in med.items():
                shown = f"{ratio:6.1f}" if c == "bound" else ""
                print(f"{label:28s} {workload:9s} {c:9s} {m[0]:14,.0f} {m[1]:13,.0f} {m[2]:7.1%} {shown}")
        scenes[label] = row
    result: dict[str, object] = {
        "n": args.n,
        "repeats": args.repeats,
        "edge_length_rad": args.edge_length,
        "resolution_rad": args.resolution,
        "scenes": scenes,
        "python": platform.python_version(),
        "pybullet_api": pybullet.getAPIVersion(),
    }
    if args.ablations:
        held = None if args.no_attach else args.attach
        table = ablations(load_scenario(args.scenario), held, min(args.n, 5000), args.seed)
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
