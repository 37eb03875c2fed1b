"""Fuzz tamp's input boundary through the real CLI: generated abuses, by family, each in its own process.

For every case (benchmarks/fuzz_cases.py) the script writes the file, runs ``python -m tamp_cli ...``
with a time limit and checks four oracles:

* **internal**: exit code 70 (an internal error where the input is at fault);
* **hang**: no exit within ``--timeout`` seconds (the process group is killed). Such a case runs once
  more with ``--slow-timeout``: if it then succeeds (exit 0, a valid command that simply takes longer,
  such as a small but complete ``tamp bench``) it is counted as **slow**, not as a hang;
* **multi-line**: an error that is not exactly one ``error: ...`` line on stderr (Click's
  ``Usage: ... Error: ...`` box among them, also counted as **usage**);
* **out of range**: exit 0 for a number outside the range that docs/scenario-format.md documents.

A sample of the cases that validate also runs ``tamp plan FILE --task-only`` (``--task-sample``), under
its own time limit (``--task-timeout``). Results go to a JSON file; a table per family goes to stdout.
Usage (the long run of docs/cli.md)::

    nice -n 10 python benchmarks/fuzz_cli.py --cases 2200 --workers 2 --out fuzz-results.json
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fuzz_cases import FAMILIES, REPO, Case, generate, in_documented_range


def make_file(case: Case, tmp: Path) -> str:
    """Write the case's file (or make its special kind of file); return the path to pass."""
    special = case.special
    paper = (REPO / "scenarios" / "table_cleaning.yaml").read_text(encoding="utf-8")
    path = tmp / "scene.yaml"
    if special is None:
        if case.raw is not None:
            path.write_bytes(case.raw)
        elif case.text is not None:
            path.write_text(case.text, encoding="utf-8", errors="surrogatepass")
        return str(path)
    if special == "fifo":
        os.mkfifo(path)
    elif special == "dir":
        path.mkdir()
    elif special == "devnull":
        return "/dev/null"
    elif special == "devzero":
        return "/dev/zero"
    elif special == "long_name":
        return str(tmp / ("a" * 300 + ".yaml"))
    elif special == "newline_name":
        path = tmp / "my\nscene.yaml"
        path.write_text(paper.replace("mass_kg: 0.15", "mass_kg: heavy"))
    elif special == "missing":
        return str(tmp / "nothing" / "here.yaml")
    elif special == "symlink_loop":
        (tmp / "b.yaml").symlink_to(tmp / "scene.yaml")
        path.symlink_to(tmp / "b.yaml")
    elif special == "empty":
        path.write_text("")
    elif special == "big":
        path.write_text(paper + "#" * 1_500_000 + "\n")
    elif special == "utf16":
        path.write_bytes(paper.encode("utf-16"))
    elif special == "latin1":
        path.write_bytes(paper.replace("Panda", "Pand\xe4").encode("latin-1"))
    elif special == "nul_name":
        path.write_bytes(paper.encode().replace(b"table1", b"table\x001", 1))
    elif special == "dash":
        return "-"
    elif special == "proc":
        return "/proc/self/status"
    return str(path)


def run_one(
    case: Case, timeout: float, task_timeout: float, task_sample: float, seed: int, slow_timeout: float = 120.0
) -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="tamp-fuzz-") as tmp_name:
        tmp = Path(tmp_name)
        file = make_file(case, tmp)
        args = [a.replace("{file}", file).replace("{tmp}", tmp_name) for a in case.args]
        result = _run(args, tmp, timeout)
        result["slow"] = False
        if result["hang"] and slow_timeout > timeout:  # a hang, or a valid command that takes longer?
            with tempfile.TemporaryDirectory(prefix="tamp-fuzz-") as again_name:
                again = Path(again_name)
                file_again = make_file(case, again)
                args_again = [a.replace("{file}", file_again).replace("{tmp}", again_name) for a in case.args]
                rerun = _run(args_again, again, slow_timeout)
            if rerun["rc"] == 0 and not rerun["hang"]:
                result.update(hang=False, slow=True, rc=0, rerun_seconds=rerun["seconds"])
        result.update(family=case.family, name=case.name, args=args)
        if case.number is not None and result["rc"] == 0:
            path, value = case.number
            result["out_of_range"] = not in_documented_range(tuple(path), value)
        sampled = random.Random(f"{seed}:{case.family}:{case.name}").random() < task_sample
        if case.args[:1] == ["validate"] and result["rc"] == 0 and sampled:
            task = _run(["plan", file, "--task-only"], tmp, task_timeout)
            result["task_only"] = {k: task[k] for k in ("rc", "seconds", "hang", "lines", "internal", "stderr")}
        return result


def _run(args: list[str], cwd: Path, timeout: float) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "tamp_cli", *args]
    # No periodic progress lines (docs/cli.md, "Progress"): the oracle judges the error line alone.
    env = {**os.environ, "PYTHONPATH": str(REPO), "TAMP_PROGRESS_INTERVAL": "3600"}
    start = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
        start_new_session=True,
    )  # fmt: skip
    try:
        out, err = proc.communicate(timeout=timeout)
        hang = False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        hang = True
    seconds = time.perf_counter() - start
    stderr = err.decode("utf-8", errors="replace")
    lines = stderr.splitlines()
    rc = proc.returncode
    one_line = len(lines) == 1 and lines[0].startswith("error: ") and stderr.endswith("\n")
    return {
        "rc": rc,
        "seconds": round(seconds, 3),
        "hang": hang,
        "internal": rc == 70 or "internal error" in stderr,
        "lines": len(lines),
        "multi_line": not hang and rc != 0 and not one_line,
        # Click's four-line ``Usage: ... Error: ...`` box (also counted as multi-line): tamp prints none.
        "usage": "Usage:" in stderr,
        "stderr": stderr[:400],
        "stdout_bytes": len(out),
    }


def cases(total: int, seed: int, families: list[str]) -> list[Case]:
    per = max(1, total // len(families))
    return [generate(f, seed, i) for f in families for i in range(per)]


def summarize(results: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    by: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in results:
        by[r["family"]].append(r)
    by["all"] = list(results)
    table = {}
    for family, rows in by.items():
        tasks = [r["task_only"] for r in rows if "task_only" in r]
        table[family] = {
            "cases": len(rows),
            "exit_0": sum(r["rc"] == 0 for r in rows),
            "exit_2": sum(r["rc"] == 2 for r in rows),
            "other_exits": dict(Counter(r["rc"] for r in rows if r["rc"] not in (0, 2))),
            "internal": sum(r["internal"] for r in rows),
            "hangs": sum(r["hang"] for r in rows),
            "slow_valid": sum(r.get("slow", False) for r in rows),
            "multi_line": sum(r["multi_line"] for r in rows),
            "usage_errors": sum(r["usage"] for r in rows),
            "out_of_range_accepts": sum(r.get("out_of_range", False) for r in rows),
            "median_s": round(statistics.median(r["seconds"] for r in rows), 3),
            "max_s": round(max(r["seconds"] for r in rows), 3),
            "task_only_runs": len(tasks),
            "task_only_bad": sum(t["internal"] or t["hang"] or (t["rc"] != 0 and t["lines"] != 1) for t in tasks),
        }
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=2200, help="total cases, spread evenly over the families")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--families", nargs="+", default=list(FAMILIES), choices=list(FAMILIES))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=10.0, help="hang limit per command [s]")
    parser.add_argument("--task-timeout", type=float, default=60.0, help="hang limit of plan --task-only [s]")
    parser.add_argument(
        "--slow-timeout", type=float, default=120.0, help="limit of the second run of a case past --timeout [s]"
    )
    parser.add_argument("--task-sample", type=float, default=0.15, help="share of valid files also task-planned")
    parser.add_argument("--out", type=Path, default=Path("fuzz-results.json"))
    args = parser.parse_args()
    todo = cases(args.cases, args.seed, args.families)
    start = time.perf_counter()
    with ThreadPoolExecutor(args.workers) as pool:
        results = list(
            pool.map(
                lambda c: run_one(c, args.timeout, args.task_timeout, args.task_sample, args.seed, args.slow_timeout),
                todo,
            )
        )
    table = summarize(results)
    args.out.write_text(
        json.dumps({"args": vars(args) | {"out": str(args.out)}, "summary": table, "results": results}, indent=1)
    )
    print(f"{len(results)} cases in {time.perf_counter() - start:.0f} s (seed {args.seed}, {args.workers} workers)")
    columns = [("cases", "cases"), ("exit_0", "exit0"), ("exit_2", "exit2"), ("internal", "int."), ("hangs", "hang")]
    columns += [("slow_valid", "slow")]
    columns += [("multi_line", "multi"), ("usage_errors", "usage"), ("out_of_range_accepts", "range")]
    columns += [("median_s", "med s"), ("max_s", "max s"), ("task_only_runs", "task"), ("task_only_bad", "bad")]
    print(f"{'family':<11} " + " ".join(f"{label:>6}" for _, label in columns) + "  other exits")
    for family, row in table.items():
        print(f"{family:<11} " + " ".join(f"{row[key]:>6}" for key, _ in columns) + f"  {row['other_exits']}")
    for r in results:
        bad = r["internal"] or r["hang"] or r["multi_line"] or r.get("out_of_range")
        if bad:
            print(f"  {r['family']}: {r['name']}: rc={r['rc']} hang={r['hang']} {r['stderr'][:200]!r}")


if __name__ == "__main__":
    main()
