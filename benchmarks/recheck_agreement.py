"""Do two versions of the independent re-check and the edge certificate give the same verdicts?

Run it once per tree (``PYTHONPATH=<tree>``, from a folder outside the repositories), then compare::

    PYTHONPATH=/path/to/main   python benchmarks/recheck_agreement.py record --out main.pkl
    PYTHONPATH=/path/to/branch python benchmarks/recheck_agreement.py record --out branch.pkl
    python benchmarks/recheck_agreement.py compare main.pkl branch.pkl

``record`` builds the table scene (nothing held, ``tray1`` held as in ``tamp bench``, the mug held), makes
seeded paths in it (random walks the planners' checker accepts, straight edges to random states, the walks
with their waypoints jittered, and *grazes*: a walk pulled towards its straight chord by a fraction
bisected to the border between accepted and rejected, ten steps), and records for each path every field
of ``validate_path``, of ``certify_path`` (computed from scratch, as before, and from the re-check's
samples), the arm's pose each leaves the world at, and their CPU times. ``compare`` reports every
difference (exit 1 if any) and the times. The paths depend on ``--seed`` alone as long as the planners'
checker and the re-check give the same verdicts in both trees.
"""

from __future__ import annotations

import argparse
import pickle
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from validate_speed import colliding_edges, free_walks, table_world

from tamp_cli.world.recheck.certify import PathCertificate, certify_path
from tamp_cli.world.recheck.validate import PathCheck, validate_path, validate_path_with_bounds
from tamp_cli.world.world import World


def _check(c: PathCheck) -> tuple[Any, ...]:
    return (c.ok, c.n_states, c.edge_index, None if c.q is None else c.q.tobytes(), c.pair, c.distance_m, c.reason)


def _cert(c: PathCertificate | None) -> tuple[Any, ...] | None:
    if c is None:
        return None
    edges = [(e.edge, e.intervals, e.dense, e.added_samples) for e in c.edges]
    return (c.ok, c.certified, c.summary(), edges, None if c.failure is None else _check(c.failure))


def _grazes(world: World, walk: np.ndarray, steps: int) -> list[np.ndarray]:
    """The walk pulled towards its chord by fractions bisected to the accepted/rejected border."""
    chord = walk[0] + np.linspace(0.0, 1.0, len(walk))[:, None] * (walk[-1] - walk[0])
    if validate_path(world, chord).ok:
        return []
    out, lo, hi = [], 0.0, 1.0
    for _ in range(steps):
        mid = (lo + hi) / 2
        path = walk + mid * (chord - walk)
        lo, hi = (mid, hi) if validate_path(world, path).ok else (lo, mid)
        out.append(path)
    return out


def paths_for(world: World, start: np.ndarray, rng: np.random.Generator, n: int) -> list[tuple[str, np.ndarray]]:
    """The seeded paths of one scene (see the module docstring)."""
    walks = free_walks(world, start, rng, n, 8)
    cases = [("walk", w) for w in walks] + [("straight", e) for e in colliding_edges(world, start, rng, n)]
    for w in walks:
        jittered = w.copy()
        jittered[1:] = np.clip(jittered[1:] + rng.normal(0.0, 0.05, jittered[1:].shape), world.lower, world.upper)
        cases.append(("jitter", jittered))
        cases += [("graze", g) for g in _grazes(world, w, 10)]
    return cases


def record(args: argparse.Namespace) -> int:
    rng = np.random.default_rng(args.seed)
    results: dict[str, list[dict[str, Any]]] = {}
    for held in (None, "tray1", "mug"):
        world, start = table_world(held)
        try:
            rows = []
            for kind, path in paths_for(world, start, rng, args.paths):
                t0 = time.process_time()
                check = validate_path(world, path)
                t1 = time.process_time()
                after_check = world.joints().tobytes()
                cert = certify_path(world, path) if check.ok else None
                t2 = time.process_time()
                after_cert = world.joints().tobytes()
                check2, samples = validate_path_with_bounds(world, path)
                t3 = time.process_time()
                cert2 = certify_path(world, path, samples=samples) if check2.ok else None
                t4 = time.process_time()
                rows.append(
                    {
                        "kind": kind,
                        "check": _check(check),
                        "after_check": after_check,
                        "cert": _cert(cert),
                        "after_cert": after_cert,
                        "check_with_bounds": _check(check2),
                        "cert_from_samples": _cert(cert2),
                        "times": (t1 - t0, t2 - t1, t3 - t2, t4 - t3),
                    }
                )
            results[held or "nothing"] = rows
            passed = sum(r["check"][0] for r in rows)
            print(f"{held or 'nothing'}: {len(rows)} paths, {passed} pass the re-check", flush=True)
        finally:
            world.close()
    args.out.write_bytes(pickle.dumps(results))
    return 0


def compare(args: argparse.Namespace) -> int:
    a, b = (pickle.loads(Path(p).read_bytes()) for p in (args.a, args.b))
    differences = 0
    for scene in a:
        rows_a, rows_b = a[scene], b.get(scene, [])
        if len(rows_a) != len(rows_b):
            print(f"{scene}: {len(rows_a)} vs {len(rows_b)} paths")
            differences += 1
            continue
        for k, (x, y) in enumerate(zip(rows_a, rows_b, strict=True)):
            for field in x:
                if field != "times" and x[field] != y[field]:
                    differences += 1
                    print(f"{scene} path {k} ({x['kind']}): {field} differs")
        kinds = sorted({r["kind"] for r in rows_a})
        ta, tb = (np.sum([r["times"] for r in rows], axis=0) for rows in (rows_a, rows_b))
        rejected = sum(not r["check"][0] for r in rows_a)
        print(
            f"{scene}: {len(rows_a)} paths ({', '.join(kinds)}; {rejected} rejected); CPU s, first vs second: "
            f"validate {ta[0]:.2f} vs {tb[0]:.2f}, certify {ta[1]:.2f} vs {tb[1]:.2f}, "
            f"with bounds {ta[2]:.2f} vs {tb[2]:.2f}, certify from samples {ta[3]:.2f} vs {tb[3]:.2f}"
        )
    print(f"differences: {differences}")
    return 1 if differences else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="record verdicts and times with the tamp_cli on the path")
    rec.add_argument("--out", type=Path, required=True)
    rec.add_argument("--paths", type=int, default=20, help="walks and straight edges per scene")
    rec.add_argument("--seed", type=int, default=0)
    cmp = sub.add_parser("compare", help="compare two recordings")
    cmp.add_argument("a")
    cmp.add_argument("b")
    args = parser.parse_args(argv)
    return record(args) if args.command == "record" else compare(args)


if __name__ == "__main__":
    sys.exit(main())
