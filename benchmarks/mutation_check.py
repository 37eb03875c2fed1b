"""Mutation check of the planners' tests: break each mechanism on purpose and prove a test goes red.

Each mutation below replaces one exact snippet of the planners' source in a temporary copy of the
repository, then runs the planner tests there (``pytest -x tests/planners -k "not ompl."``: the cases of
OMPL's own planners test OMPL, and their wall-clock limits would make a loaded machine "catch" a mutation
by accident). A mutation is *caught* when the tests fail. The script exits 1 if any mutation survives,
and 2 if a snippet is no longer found exactly once (the list must follow the code: fix the snippet, never
delete the mutation to get green).

Usage::

    python benchmarks/mutation_check.py            # every mutation (~10 min on an idle core, ~30 loaded)
    python benchmarks/mutation_check.py --list     # what would be applied
    python benchmarks/mutation_check.py -k theta   # mutations whose id contains "theta"

A short script rather than a generic mutation tool (mutmut, cosmic-ray): the point is a fixed list of
meaningful breakages of each documented mechanism, not random operator swaps.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TESTS = "tests/planners"


@dataclass(frozen=True)
class Mutation:
    id: str
    file: str
    old: str
    new: str
    why: str


MUTATIONS: tuple[Mutation, ...] = (
    # ---- PSBi-RRT: each mechanism disabled inside the search, with its unit function left intact
    Mutation(
        "psbirrt-no-dual-target",
        "planners/psbirrt.py",
        "        if u < p_bias:\n",
        "        if u < 0.0:\n",
        "the dual-target bias never fires (the probability is still computed and reported)",
    ),
    Mutation(
        "psbirrt-retries-failed-target",
        "planners/psbirrt.py",
        "            if not (repeat and s.skip_failed_target):\n",
        "            if True:\n",
        "a biased draw aims again at the node the previous CONNECT just failed to reach",
    ),
    Mutation(
        "psbirrt-advancing-connect-counts-as-failed",
        "planners/birrt.py",
        "                failed = (1 - grow, i_new) if c_state is GrowState.TRAPPED else None\n",
        "                failed = (1 - grow, i_new)\n",
        "a single CONNECT step that advanced without joining counts as a failure, so the bias is redrawn",
    ),
    Mutation(
        "psbirrt-no-ellipse",
        "planners/psbirrt.py",
        "        if self._informed is not None and u < p_bias + s.ellipse_probability:\n",
        "        if False:\n",
        "restricted elliptical sampling is never used",
    ),
    Mutation(
        "psbirrt-no-correction-in-search",
        "planners/birrt.py",
        "        q_add = self._advance(q_near, q_new, extending)\n",
        "        q_add = self._advance(q_near, q_new, False)\n",
        "the search never asks for node correction (the correction function itself still works)",
    ),
    Mutation(
        "psbirrt-no-theta-cut-in-search",
        "planners/birrt.py",
        "                    path = self._postprocess(path)\n",
        "",
        "the joined path is returned without its θ-cut",
    ),
    Mutation(
        "psbirrt-frozen-bias",
        "planners/psbirrt.py",
        "        self._failures = 0 if connect_steps > 0 else self._failures + 1\n",
        "        self._failures = 0\n",
        "the bias schedule never sees a failure (the bias stays at bias_max)",
    ),
    Mutation(
        "birrt-no-alternation",
        "planners/birrt.py",
        "            if self._alternate:\n                grow = 1 - grow\n",
        "",
        "only the start tree ever runs EXTEND",
    ),
    Mutation(
        "birrt-missed-connection",
        "planners/birrt.py",
        "        if float(gap @ gap) <= 1e-24:\n            return GrowState.REACHED, i_near, 0\n",
        "",
        "an EXTEND that lands exactly on the other tree's node does not connect the trees",
    ),
    Mutation(
        "theta-cut-unchecked",
        "planners/smoothing.py",
        "check_motion(anchor, pts[i + 1])",
        "True",
        "θ-cut shortcuts are not collision-checked (the source project's defect)",
    ),
    Mutation(
        "theta-cut-original-neighbours",
        "planners/smoothing.py",
        "            anchor = pts[keep[-1]]\n",
        "            anchor = pts[i - 1]\n",
        "θ-cut angles measured against the original neighbours, not the kept anchor",
    ),
    # ---- samplers
    Mutation(
        "phs-radius-not-uniform",
        "planners/sampling.py",
        "        z *= self.rng.random((m, 1)) ** (1.0 / self.dim)\n",
        "        z *= self.rng.random((m, 1))\n",
        "PHS samples crowd the centre (radius drawn uniformly instead of as U^(1/d))",
    ),
    Mutation(
        "phs-directions-from-a-cube",
        "planners/sampling.py",
        "        z = self.rng.standard_normal((m, self.dim))\n",
        "        z = self.rng.random((m, self.dim)) - 0.5\n",
        "PHS directions drawn from a cube, not uniformly on the sphere",
    ),
    Mutation(
        "phs-not-rotated",
        "planners/sampling.py",
        "            self.rotation = rotation_to_world(diff / self.c_min)\n",
        "            self.rotation = np.eye(self.dim)\n",
        "the ellipse is axis-aligned instead of lying along the start-goal line",
    ),
    Mutation(
        "phs-box-not-enforced",
        "planners/sampling.py",
        "            ok = np.all((cand >= self.lower) & (cand <= self.upper), axis=1)\n",
        "            ok = np.ones(len(cand), dtype=bool)\n",
        "direct PHS samples may leave the joint box",
    ),
    # ---- Bi-RRT*
    Mutation(
        "birrtstar-informed-never-activated",
        "planners/birrtstar.py",
        "                    if informed is not None:\n                        informed.set_c_best(best)\n",
        "",
        "the informed sampler never learns c_best, so it keeps sampling the whole box",
    ),
    Mutation(
        "birrtstar-connect-nearest-only",
        "planners/birrtstar.py",
        "        j_near = other.nearest(q_new)\n",
        "        j_near = other.nearest(q_new)\n        nbrs, dist = nbrs[:0], dist[:0]\n",
        "the trees are connected only through the nearest node of the other tree",
    ),
    Mutation(
        "birrtstar-one-tree",
        "planners/birrtstar.py",
        "            grow = 1 - grow\n",
        "",
        "only the start tree is grown and rewired",
    ),
    Mutation(
        "birrtstar-stale-connection-costs",
        "planners/birrtstar.py",
        "            if changed and len(conns):\n",
        "            if link is not None:\n",
        "stored connections are not re-costed after rewiring lowered their cost",
    ),
    # ---- RRT* core (shared by both star planners)
    Mutation(
        "star-no-choose-parent",
        "planners/rrtstar.py",
        "    parent, cost = choose_parent(tree, q_new, nbrs, dist, i_near, min(d, step), check, cache, lazy=lazy)\n",
        "    parent, cost = i_near, float(tree.cost[i_near]) + min(d, step)\n",
        "a new node always hangs off its nearest node",
    ),
    Mutation(
        "star-no-rewire",
        "planners/rrtstar.py",
        "    return Extension(i_new, rewire(tree, i_new, nbrs, dist, check, cache), parent != i_near)\n",
        "    return Extension(i_new, 0, parent != i_near)\n",
        "neighbours are never rewired through the new node",
    ),
    Mutation(
        "star-rewire-unchecked",
        "planners/rrtstar.py",
        "            ok = check(q_new, tree.q[j])\n",
        "            ok = True\n",
        "a rewired edge is not collision-checked",
    ),
    Mutation(
        "star-no-subtree-update",
        "planners/tree.py",
        "        self.cost[np.asarray(subtree, dtype=np.int64)] -= delta\n",
        "",
        "a rewired node's descendants keep their old costs",
    ),
    Mutation(
        "star-radius-zero",
        "planners/rrtstar.py",
        "    radius = min(max_dist, r_rrt * (math.log(card) / card) ** (1.0 / d))\n",
        "    radius = 0.0\n",
        "the radius neighbourhood is empty",
    ),
    Mutation(
        "star-neighbourhood-capped-by-a-short-step",
        "planners/rrtstar.py",
        "max_dist=reach or step)",
        "max_dist=min(reach or step, 0.15))",
        "the rewiring neighbourhood is capped at 0.15 rad, as the old 0.15 rad default step capped it",
    ),
    Mutation(
        "star-k-one",
        "planners/rrtstar.py",
        "        k = math.ceil(k_rrt * math.log(card))\n",
        "        k = 1\n",
        "the k-nearest neighbourhood holds only the nearest node",
    ),
    Mutation(
        "rrtstar-no-goal-bias",
        "planners/rrtstar.py",
        "rng.random() < s.goal_bias",
        "rng.random() < 0.0",
        "RRT* never samples the goal",
    ),
)


def _copy_repo(dest: Path) -> None:
    """Copy the files git knows about (tracked and untracked, not ignored) into ``dest``; symlinks stay
    symlinks (``scenarios`` is one, to ``tamp_cli/data/scenarios``)."""
    listed = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
        cwd=REPO,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for raw in listed:
        if not raw:
            continue
        rel = Path(raw.decode())
        src = REPO / rel
        target = dest / rel
        if src.is_symlink():
            target.parent.mkdir(parents=True, exist_ok=True)
            target.symlink_to(os.readlink(src))
            continue
        if not src.is_file():
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, target)


_WARM_UP = """
import numpy as np
from tamp_cli.scenario import load_scenario
from tamp_cli.shipped import scenario_path
from tamp_cli.world.checkers import make_checker
from tamp_cli.world.world import World
with World.from_scenario(load_scenario(scenario_path("table_cleaning"))) as world:
    checker = make_checker(world, "bound")
    home = np.asarray(load_scenario(scenario_path("table_cleaning")).robot.home_joints_rad, dtype=float)
    rng = np.random.default_rng(0)
    for q in rng.uniform(checker.lower, checker.upper, size=(20, len(home))):
        checker.check_motion(home, q)
"""


def _copy_numba_cache(dest: Path) -> None:
    """Copy numba's on-disk cache (``__pycache__/*.nbi``, ``*.nbc``; git ignores them) into ``dest``. The
    cache is keyed by the source file's mtime and size, which ``copy2`` keeps, so the copy reuses it."""
    for pattern in ("*.nbi", "*.nbc"):
        for src in REPO.rglob(f"__pycache__/{pattern}"):
            target = dest / src.relative_to(REPO)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target)


def _warm_up(root: Path) -> None:
    """Compile the bound checker's numba kernels in ``root`` once (about 15 s on a loaded core), so that
    no copy made from it compiles inside a test with a wall-clock limit."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    subprocess.run(
        [sys.executable, "-c", "import sys; sys.path.insert(0, '.')\n" + _WARM_UP], cwd=root, env=env, check=True
    )


def _apply(root: Path, m: Mutation) -> None:
    path = root / m.file
    text = path.read_text(encoding="utf-8")
    count = text.count(m.old)
    if count != 1:
        raise LookupError(f"{m.id}: the snippet occurs {count} times in {m.file} (expected once): {m.old!r}")
    path.write_text(text.replace(m.old, m.new), encoding="utf-8")


def _run_tests(root: Path) -> tuple[bool, str]:
    """(passed, the first failing test or the last output line). The copy is first on sys.path because
    pytest's ``pythonpath = ["."]`` puts the rootdir there; the check below proves it."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    probe = subprocess.run(
        [sys.executable, "-c", "import sys; sys.path.insert(0, '.'); import planners; print(planners.__file__)"],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    if not Path(probe.stdout.strip()).resolve().is_relative_to(root.resolve()):
        raise RuntimeError(f"the copy's planners package is not the one imported: {probe.stdout.strip()}")
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-k", "not ompl.", TESTS],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    lines = done.stdout.splitlines()
    failed = [line for line in lines if line.startswith(("FAILED", "ERROR"))]
    return done.returncode == 0, (failed[0] if failed else (lines[-1] if lines else done.stderr.strip()))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("-k", dest="pattern", default="", help="only mutations whose id contains this")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    parser.add_argument("--no-baseline", action="store_true", help="skip the unmutated run")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if args.pattern in m.id]
    if args.list:
        for m in chosen:
            print(f"{m.id:38s} {m.file:24s} {m.why}")
        return 0
    os.nice(10)  # the machine is shared
    with tempfile.TemporaryDirectory(prefix="tamp-mutation-") as tmp:
        pristine = Path(tmp) / "pristine"
        _copy_repo(pristine)
        _copy_numba_cache(pristine)
        _warm_up(pristine)
        for m in chosen:  # every snippet must still be in the code before anything runs
            try:
                _apply(Path(shutil.copytree(pristine, Path(tmp) / "probe", dirs_exist_ok=True)), m)
            except LookupError as exc:
                print(f"stale mutation: {exc}", file=sys.stderr)
                return 2
        if not args.no_baseline:
            t0 = time.perf_counter()
            ok, last = _run_tests(pristine)
            print(f"{'baseline (no mutation)':38s} {'passes' if ok else 'FAILS'} {time.perf_counter() - t0:6.1f} s")
            if not ok:
                print(f"the unmutated tests fail: {last}", file=sys.stderr)
                return 2
        survivors = []
        for m in chosen:
            work = Path(tmp) / "work"
            shutil.rmtree(work, ignore_errors=True)
            shutil.copytree(pristine, work)
            _apply(work, m)
            t0 = time.perf_counter()
            ok, detail = _run_tests(work)
            verdict = "SURVIVED" if ok else "caught"
            print(f"{m.id:38s} {verdict:8s} {time.perf_counter() - t0:6.1f} s  {detail if not ok else m.why}")
            sys.stdout.flush()
            if ok:
                survivors.append(m.id)
    if survivors:
        print(f"{len(survivors)} of {len(chosen)} mutations survived: {', '.join(survivors)}", file=sys.stderr)
        return 1
    print(f"all {len(chosen)} mutations caught")
    return 0


if __name__ == "__main__":
    sys.exit(main())
