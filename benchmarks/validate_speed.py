"""Speed and soundness of :func:`tamp_cli.world.recheck.validate.validate_path`'s prefilter.

Scenes: the table scene holding nothing, holding tray1 and holding the mug, and the first problems of
each MotionBenchMaker set in ``--mbm`` (default ``$TAMP_MBM_DIR``, else the sample shipped in
``tamp_cli/data/motionbenchmaker``). Paths per scene (seeded):

* ``free``: random walks of short edges that the planners' checker accepts (at 0.01 rad), from a valid
  start (MotionBenchMaker's start; the home or grasp configuration on the table);
* ``colliding``: straight edges from a valid state to a uniform random one (most of them collide);
* ``states``: single uniform random states (``--verify`` only).

``--verify`` checks soundness state by state, on the single states and every state of the paths: every
query the prefilter skips is re-run with a search distance just under the prefilter margin and must
report nothing (the bound claimed the pair is farther apart than that), and the first colliding pair
and distance found from the needed queries must be the reference's; and every path gets the same
verdict, failing state, pair, distance and state count with and without the prefilter.

Timing interleaves the two modes ``--repeats`` times and reports the median µs per checked state (wall
clock; the machine may be shared).

Example::

    python benchmarks/validate_speed.py --verify --states 20000
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet

from tamp_cli.moveit import MBM_FINGER_OPENING_M, list_problems, load_mbm_problem, to_world_spec
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import mbm_sample
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.bounds import PREFILTER_MARGIN_M
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKStatus, solve_ik
from tamp_cli.world.recheck.prefilter import Prefilter
from tamp_cli.world.recheck.queries import _first, _relevant_queries, _split
from tamp_cli.world.recheck.validate import PathCheck, _batches, _first_of, validate_path
from tamp_cli.world.world import World

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table_cleaning.yaml"
_DOWN = pybullet.getQuaternionFromEuler((np.pi, 0.0, np.pi / 2))


def table_world(held: str | None) -> tuple[World, np.ndarray]:
    """The table scene, optionally holding ``held`` in a top grasp; returns it and a valid start."""
    world = World.from_scenario(load_scenario(SCENARIO))
    start = world.joints()
    if held is not None:
        checker = CollisionChecker(world)
        lo, hi = pybullet.getAABB(world.body_id(held), physicsClientId=world.client)
        target = (
            (hi[0] - 0.01, 0.5 * (lo[1] + hi[1]), hi[2] - 0.005)
            if held.startswith("tray")
            else (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), hi[2] - 0.02)
        )
        with world.acm.allowing(gripper_touch(held, "grasp IK", "the fingers reach around it")):
            result = solve_ik(world, checker, target, _DOWN, seeds=20, rng=np.random.default_rng(0))
        if result.status is not IKStatus.OK or result.q is None:
            raise SystemExit(f"no grasp of {held}: {result.status}")
        world.attach(held, at_q=result.q)
        start = result.q.copy()
    return world, start


def scenes(mbm: Path, problems: int) -> Iterator[tuple[str, World, np.ndarray]]:
    """(label, world, valid start) for every scene; each world is closed after use."""
    for held in (None, "tray1", "mug"):
        world, start = table_world(held)
        try:
            yield f"table+{held or 'nothing'}", world, start
        finally:
            world.close()
    for set_dir in sorted(p for p in mbm.iterdir() if p.is_dir()) if mbm.is_dir() else []:
        for index in list_problems(set_dir)[:problems]:
            problem = load_mbm_problem(set_dir, index)
            with World.from_spec(to_world_spec(problem.scene)) as world:
                world.set_fingers(MBM_FINGER_OPENING_M)
                yield f"{set_dir.name}/{index}", world, np.array(problem.start)


def free_walks(world: World, start: np.ndarray, rng: np.random.Generator, n: int, steps: int) -> list[np.ndarray]:
    """Random walks of accepted edges of 0.05-0.4 rad from ``start`` (the fast checker's verdict)."""
    checker = CollisionChecker(world)
    paths = []
    for _ in range(n):
        path = [start]
        for _ in range(steps * 5):
            d = rng.normal(size=7)
            q = np.clip(path[-1] + rng.uniform(0.05, 0.4) * d / np.linalg.norm(d), world.lower, world.upper)
            if checker.check_motion(path[-1], q):
                path.append(q)
            if len(path) > steps:
                break
        paths.append(np.array(path))
    return paths


def colliding_edges(world: World, start: np.ndarray, rng: np.random.Generator, n: int) -> list[np.ndarray]:
    """Straight edges from ``start`` to uniform random states."""
    return [np.stack([start, rng.uniform(world.lower, world.upper)]) for _ in range(n)]


def same(a: PathCheck, b: PathCheck) -> bool:
    """Identical verdicts, failing states, pairs, distances and counts."""
    same_q = (a.q is None and b.q is None) or (a.q is not None and b.q is not None and np.array_equal(a.q, b.q))
    return (a.ok, a.n_states, a.edge_index, a.pair, a.distance_m, a.reason) == (
        b.ok,
        b.n_states,
        b.edge_index,
        b.pair,
        b.distance_m,
        b.reason,
    ) and same_q


def verify_states(world: World, states: np.ndarray) -> tuple[int, int, int, int]:
    """(states, skipped queries, violations, verdict mismatches) over ``states``.

    A violation is a skipped query that finds points within the margin; a mismatch is a state whose
    first colliding pair and distance, from the prefilter's needed queries, differ from the reference's.
    """
    queries = _relevant_queries(world, 1e-4, 2e-3)
    subs = _split(world, queries)
    c = world.client
    held = world.attached.body if world.attached is not None else None
    # The fixed base against obstacles is decided exactly (measured once per re-check), not bounded.
    exact = [q.body_a == world.robot and q.link_a == -1 and q.body_b not in (world.robot, held) for _, q in subs]
    static = {int(j): subs[j][1].collision(c) for j in np.flatnonzero(exact)}
    plan = Prefilter(world, [q.key for _, q in subs], frozenset(j for j, h in static.items() if h is not None))
    if not plan.calibrate(states[0]):
        raise SystemExit("the kinematics did not calibrate")
    parents = [i for i, _ in subs]
    skipped = violations = mismatches = 0
    search = PREFILTER_MARGIN_M - 1e-4
    for start in range(0, len(states), 512):
        chunk = states[start : start + 512]
        needed = plan.needed(chunk)
        for k, q in enumerate(chunk):
            world.set_joints(q)
            mismatches += _first_of(c, subs, parents, static, np.flatnonzero(needed[k])) != _first(c, queries)
            for j in np.flatnonzero(~needed[k]):
                if exact[j]:
                    continue
                query = subs[j][1]
                skipped += 1
                if pybullet.getClosestPoints(query.body_a, query.body_b, search, physicsClientId=c, **query.kwargs):
                    violations += 1
    return len(states), skipped, violations, mismatches


def path_states(world: World, paths: list[np.ndarray]) -> np.ndarray:
    """Every state the re-check visits on ``paths``."""
    return np.concatenate([qs for p in paths for qs, _ in _batches(p, 0.005)])


def timed(world: World, paths: list[np.ndarray], prefilter: bool) -> tuple[float, int, list[PathCheck]]:
    """(seconds, states checked, verdicts) of re-checking ``paths``."""
    t0 = time.perf_counter()
    checks = [validate_path(world, p, prefilter=prefilter) for p in paths]
    return time.perf_counter() - t0, sum(c.n_states for c in checks), checks


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--mbm",
        type=Path,
        default=None,
        help="folder of MotionBenchMaker sets (default: $TAMP_MBM_DIR, else the shipped sample)",
    )
    parser.add_argument("--problems", type=int, default=3, help="problems per MotionBenchMaker set")
    parser.add_argument("--paths", type=int, default=20, help="paths per kind and scene")
    parser.add_argument("--states", type=int, default=2000, help="random single states per scene (--verify)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--verify", action="store_true", help="check soundness instead of (before) timing")
    parser.add_argument("--no-timing", action="store_true")
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    results: dict[str, dict[str, float]] = {}
    mismatches = violations = 0
    with mbm_sample(args.mbm) as mbm_root:
        for label, world, start in scenes(mbm_root, args.problems):
            free = free_walks(world, start, rng, args.paths, 8)
            colliding = colliding_edges(world, start, rng, args.paths)
            row: dict[str, float] = {}
            if args.verify:
                singles = rng.uniform(world.lower, world.upper, size=(args.states, 7))
                states = np.concatenate([singles, path_states(world, free + colliding)])
                n, skipped, bad, wrong = verify_states(world, states)
                violations += bad
                for p in free + colliding:
                    a = validate_path(world, p, prefilter=True)
                    b = validate_path(world, p, prefilter=False)
                    wrong += not same(a, b)
                mismatches += wrong
                row.update(
                    verified_states=n,
                    skipped_queries=skipped,
                    violations=bad,
                    mismatches=wrong,
                    paths=len(free) + len(colliding),
                )
            if not args.no_timing:
                for kind, paths in (("free", free), ("colliding", colliding)):
                    per: dict[bool, list[float]] = {True: [], False: []}
                    for rep in range(args.repeats):
                        for mode in (True, False) if rep % 2 == 0 else (False, True):
                            seconds, n_states, _ = timed(world, paths, mode)
                            per[mode].append(seconds / n_states * 1e6)
                    fast, slow = statistics.median(per[True]), statistics.median(per[False])
                    row[f"{kind}_us_per_state_prefilter"] = round(fast, 2)
                    row[f"{kind}_us_per_state_reference"] = round(slow, 2)
                    row[f"{kind}_speedup"] = round(slow / fast, 2)
                    row[f"{kind}_states"] = sum(validate_path(world, p).n_states for p in paths)
            results[label] = row
            print(label, json.dumps(row), flush=True)
    summary = {"mismatches": mismatches, "violations": violations}
    print(json.dumps(summary))
    if args.out:
        args.out.write_text(json.dumps({"scenes": results, **summary}, indent=2) + "\n", encoding="utf-8")
    return 1 if mismatches or violations else 0


if __name__ == "__main__":
    sys.exit(main())
