"""Disagreements between the bound-first checker and the PyBullet checker, state by state and edge by edge.

Scenes: the table scene holding nothing, tray1 and the mug, and every MotionBenchMaker problem (the
shipped sample, ``$TAMP_MBM_DIR`` or ``--mbm``; ``--problems`` per set). States per scene:

* ``random``: uniform random states within the joint bounds;
* ``edges``: every state (at the 0.01 rad resolution) of the edges a psbirrt query checks in that scene
  with the PyBullet checker, and the edges themselves (verdict and first failing state).

Each state gets ``is_valid`` from both checkers, and the bound-first checker's ``valid_many`` on all of a
scene's states at once, once by the tolerance rule and once by the clearance rule of a motion from the
scene's start to its goal (docs/safety.md, "The planning clearance"), and every edge ``check_motion`` the
same two ways; any difference is a disagreement (``disagreements``, ``batched_disagreements``; states and
edges count twice). The inner bound's proofs are checked against PyBullet directly too: on every random
state, each pair the inner volumes prove penetrating is measured with ``getClosestPoints``, and
``proof_excess_max_m`` is the largest amount by which a proven depth exceeded PyBullet's (it must stay
below the proof slack, 1 mm; it is what the slack is for). The stale-contact
pitfall is checked too: on every random state, the PyBullet checker is compared with a stateless
reference that measures every tested pair with ``getClosestPoints`` (``reference_disagreements``), and its
``n_unconfirmed_contacts`` (contacts the confirmation removed) is reported.

Example (the issue's 1,000,000 states)::

    nice -n 10 python benchmarks/checker_agreement.py --random 2500 --out agreement.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Iterator
from contextlib import ExitStack
from pathlib import Path

import numpy as np
import pybullet

from tamp_cli.motion.ompl_query import plan_motion
from tamp_cli.moveit import MBM_FINGER_OPENING_M, list_problems, load_mbm_problem, to_world_spec
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import mbm_sample
from tamp_cli.world import pb
from tamp_cli.world.acm import gripper_touch
from tamp_cli.world.boundcheck import BoundChecker
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.ik import IKStatus, solve_ik
from tamp_cli.world.inscribed import PROOF_SLACK_M, inner_arrays
from tamp_cli.world.modelcache import model_for
from tamp_cli.world.proofkernels import inner_depths
from tamp_cli.world.world import World

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "table_cleaning.yaml"
_DOWN = pybullet.getQuaternionFromEuler((np.pi, 0.0, np.pi / 2))


def table_scene(held: str | None) -> tuple[World, np.ndarray, np.ndarray]:
    """The table scene holding ``held`` in a top grasp: (world, a valid start, a valid goal)."""
    world = World.from_scenario(load_scenario(SCENARIO))
    start = world.joints()
    goal = np.array([1.2, 0.3, -0.4, -1.9, 0.2, 2.2, 0.3])
    if held is not None:
        checker = CollisionChecker(world)
        lo, hi = pybullet.getAABB(world.body_id(held), physicsClientId=world.client)
        target = (hi[0] - 0.01, 0.5 * (lo[1] + hi[1]), hi[2] - 0.005) if held.startswith("tray") else (
            0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), hi[2] - 0.02)  # fmt: skip
        with world.acm.allowing(gripper_touch(held, "grasp IK", "the fingers reach around it")):
            result = solve_ik(world, checker, target, _DOWN, seeds=20, rng=np.random.default_rng(0))
        if result.status is not IKStatus.OK or result.q is None:
            raise SystemExit(f"no grasp of {held}: {result.status}")
        world.attach(held, at_q=result.q)
        start = result.q.copy()
        lift = start.copy()
        lift[1] -= 0.3
        goal = lift
    return world, start, goal


def scenes(mbm: Path | None, problems: int) -> Iterator[tuple[str, World, np.ndarray, np.ndarray]]:
    """(label, world, start, goal) for every scene; each world is closed after use."""
    for held in (None, "tray1", "mug"):
        world, start, goal = table_scene(held)
        try:
            yield f"table+{held or 'nothing'}", world, start, goal
        finally:
            world.close()
    with mbm_sample(mbm) as root:
        for set_dir in sorted(p for p in root.iterdir() if p.is_dir()):
            for index in list_problems(set_dir)[:problems]:
                problem = load_mbm_problem(set_dir, index)
                with World.from_spec(to_world_spec(problem.scene)) as world:
                    world.set_fingers(MBM_FINGER_OPENING_M)
                    yield f"{set_dir.name}/{index}", world, np.array(problem.start), np.array(problem.goal)


class _Recorder(CollisionChecker):
    """The PyBullet checker, keeping every edge it is asked about."""

    def __init__(self, world: World) -> None:
        super().__init__(world)
        self.edges: list[tuple[np.ndarray, np.ndarray]] = []

    def check_motion(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        self.edges.append((q_a.copy(), q_b.copy()))
        return super().check_motion(q_a, q_b)


def planner_edges(
    world: World, start: np.ndarray, goal: np.ndarray, seed: int, limit: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """The edges a psbirrt query (PyBullet checker, 2 s) checks, at most ``limit``."""
    recorder = _Recorder(world)
    plan_motion(recorder, start, goal, planner="psbirrt", time_limit_s=2.0, seed=seed, simplify=True)
    return recorder.edges[:limit]


def edge_states(edges: list[tuple[np.ndarray, np.ndarray]], resolution: float) -> np.ndarray:
    """Every state the checkers examine on ``edges`` (the end states included)."""
    out = []
    for q_a, q_b in edges:
        n = max(1, int(np.ceil(np.linalg.norm(q_b - q_a) / resolution)))
        out.append(q_a + np.outer(np.arange(1, n + 1) / n, q_b - q_a))
    return np.concatenate(out) if out else np.zeros((0, 7))


def stateless_free(world: World, q: np.ndarray, tolerance: float) -> bool:
    """Every tested pair measured with ``getClosestPoints`` (and the base against obstacles)."""
    model = model_for(world)
    world.set_joints(q)
    c = world.client
    for body_a, link_a, body_b, link_b in model.test_keys:
        points = pybullet.getClosestPoints(
            body_a, body_b, 1e-5, linkIndexA=link_a, linkIndexB=link_b, physicsClientId=c
        )
        if any(p[pb.CONTACT_DISTANCE] < -tolerance for p in points):
            return False
    return True


def proof_excess(world: World, states: np.ndarray) -> tuple[float, int]:
    """The largest excess [m] of a proven penetration depth over PyBullet's depth of that pair, and the number
    of pairs compared (every pair with a positive proven depth, on every state)."""
    model = model_for(world)
    inner = tuple(inner_arrays(world, model.part_keys, model.unit_keys))
    out = np.zeros(model.n_tests)
    worst, n = -np.inf, 0
    for q in states:
        inner_depths(np.ascontiguousarray(q, dtype=np.float64), model.args, model.scratch, inner, out)
        world.set_joints(q)
        for t in np.flatnonzero(out > 0.0).tolist():
            body_a, link_a, body_b, link_b = model.test_keys[t]
            points = pybullet.getClosestPoints(
                body_a, body_b, 1e-5, linkIndexA=link_a, linkIndexB=link_b, physicsClientId=world.client
            )
            depth = -min((p[pb.CONTACT_DISTANCE] for p in points), default=np.inf)
            worst, n = max(worst, float(out[t]) - depth), n + 1
    return worst, n


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mbm", type=Path, help="folder of MotionBenchMaker sets (default: the shipped sample)")
    parser.add_argument("--problems", type=int, default=100, help="problems per MotionBenchMaker set")
    parser.add_argument("--random", type=int, default=2500, help="uniform random states per scene")
    parser.add_argument("--edges", type=int, default=400, help="planner edges per scene")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, help="write the results as JSON here")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    totals = {"states": 0, "random_states": 0, "edge_states": 0, "edges": 0, "disagreements": 0,
              "edge_disagreements": 0, "reference_disagreements": 0, "unconfirmed_contacts": 0,
              "pybullet_states": 0, "batched_disagreements": 0, "proven_collisions": 0, "proofs_compared": 0,
              "proof_excess_max_m": -np.inf}  # fmt: skip
    rows = {}
    t0 = time.perf_counter()
    for label, world, start, goal in scenes(args.mbm, args.problems):
        edges = planner_edges(world, start, goal, args.seed, args.edges)
        reference, bound = CollisionChecker(world), BoundChecker(world)
        random_states = rng.uniform(world.lower, world.upper, (args.random, 7))
        states = np.concatenate([random_states, edge_states(edges, reference.resolution)])
        excess, compared = proof_excess(world, random_states)
        stale = sum(reference.is_valid(q) != stateless_free(world, q, reference.tolerance_m) for q in random_states)
        wrong = wrong_batched = wrong_edges = 0
        for inside in (False, True):  # the tolerance rule, then the clearance rule of a motion start -> goal
            with ExitStack() as motion:
                if inside:
                    motion.enter_context(reference.motion(start, goal))
                    motion.enter_context(bound.motion(start, goal))
                verdicts = np.array([reference.is_valid(q) for q in states])
                wrong += int(sum(v != bound.is_valid(q) for q, v in zip(states, verdicts, strict=True)))
                wrong_batched += int((bound.valid_many(states) != verdicts).sum())
                for q_a, q_b in edges:
                    reference.n_state_checks = bound.n_state_checks = 0
                    same = reference.check_motion(q_a, q_b) == bound.check_motion(q_a, q_b)
                    wrong_edges += not (same and reference.n_state_checks == bound.n_state_checks)
        row = {"states": 2 * len(states), "edges": 2 * len(edges), "disagreements": wrong,
               "edge_disagreements": wrong_edges, "reference_disagreements": stale,
               "unconfirmed_contacts": reference.n_unconfirmed_contacts,
               "pybullet_states": bound.n_pybullet_states, "batched_disagreements": wrong_batched,
               "proven_collisions": bound.n_proven_collisions, "proofs_compared": compared,
               "proof_excess_max_m": excess}  # fmt: skip
        rows[label] = row
        for k in ("states", "edges", "disagreements", "edge_disagreements", "reference_disagreements",
                  "unconfirmed_contacts", "pybullet_states", "batched_disagreements", "proven_collisions",
                  "proofs_compared"):  # fmt: skip
            totals[k] += row[k]
        totals["proof_excess_max_m"] = max(totals["proof_excess_max_m"], excess)
        totals["random_states"] += len(random_states)
        totals["edge_states"] += len(states) - len(random_states)
        print(label, json.dumps(row), flush=True)
    totals["seconds"] = round(time.perf_counter() - t0, 1)
    print(json.dumps(totals))
    if args.out:
        args.out.write_text(json.dumps({"totals": totals, "scenes": rows}, indent=2) + "\n", encoding="utf-8")
    failed = totals["disagreements"] or totals["edge_disagreements"] or totals["batched_disagreements"]
    return 1 if failed or totals["proof_excess_max_m"] >= PROOF_SLACK_M else 0


if __name__ == "__main__":
    sys.exit(main())
