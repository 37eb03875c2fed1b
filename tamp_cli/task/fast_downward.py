"""Fast Downward (the build that ``up-fast-downward`` ships), run in a private temporary folder.

Fast Downward's driver writes its intermediate task (``output.sas``) into the folder it runs in. Each run
here gets a fresh temporary folder of its own for the PDDL files, that intermediate file, the plan and
the log, so runs started from one folder at the same time (two terminals, a CI matrix, parallel
workers) never read each other's files, and whatever lies in the caller's folder does not matter. The
driver runs as a guarded child (:mod:`tamp_cli.task.process`): it dies with tamp.

Reference: M. Helmert, "The Fast Downward Planning System", JAIR 26, 2006, doi:10.1613/jair.1705.
"""

from __future__ import annotations

import enum
import sys
import tempfile
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from tamp_cli.task.process import ChildTimeout, run_guarded

#: The search: LAMA's first iteration (lazy greedy best-first search with preferred operators, unit
#: costs) with the FF heuristic alone. LAMA's landmark heuristic is left out: on this encoding (whose
#: universal preconditions become axioms) its landmark graph took 2.3 s of 2.3 s for 100 objects and
#: more than 600 s for 500, while the search itself takes milliseconds (docs/cli.md, "Scale").
#: S. Richter and M. Westphal, "The LAMA planner", JAIR 39, 2010, doi:10.1613/jair.3075.
SEARCH = (
    "let(hff, eval_modify_costs(ff(), cost_type=one), "
    "lazy_greedy([hff], preferred=[hff], cost_type=one, reopen_closed=false))"
)


class Outcome(enum.Enum):
    """How a Fast Downward run ended (from its documented exit codes)."""

    SOLVED = "solved"
    UNSOLVABLE_PROVEN = "unsolvable proven"
    UNSOLVABLE_INCOMPLETELY = "unsolvable incompletely"
    OUT_OF_MEMORY = "out of memory"
    OUT_OF_TIME = "timeout"


#: Fast Downward's exit codes (https://www.fast-downward.org/latest/documentation/exit-codes/).
_OUTCOMES = {
    0: Outcome.SOLVED,
    1: Outcome.SOLVED,
    2: Outcome.SOLVED,
    3: Outcome.SOLVED,
    10: Outcome.UNSOLVABLE_PROVEN,
    11: Outcome.UNSOLVABLE_PROVEN,
    12: Outcome.UNSOLVABLE_INCOMPLETELY,
    13: Outcome.UNSOLVABLE_INCOMPLETELY,
    20: Outcome.OUT_OF_MEMORY,
    21: Outcome.OUT_OF_TIME,
    22: Outcome.OUT_OF_MEMORY,
    23: Outcome.OUT_OF_TIME,
    24: Outcome.OUT_OF_MEMORY,
}


class FastDownwardError(RuntimeError):
    """Fast Downward failed in a way that says nothing about the task (a crash, a bad input file)."""


@dataclass(frozen=True)
class FastDownwardRun:
    """The result of one run.

    Attributes:
        outcome: see :class:`Outcome`.
        steps: the plan as token lists, ``["pick", "tray1", "table1", "l_gripper"]`` (PDDL names), when solved.
        elapsed_s: wall time of the driver [s].
    """

    outcome: Outcome
    steps: tuple[tuple[str, ...], ...] | None
    elapsed_s: float


def driver_path() -> Path:
    """The ``fast-downward.py`` driver inside the installed ``up_fast_downward`` package."""
    return Path(str(files("up_fast_downward").joinpath("downward/fast-downward.py")))


def run_fast_downward(domain_pddl: str, problem_pddl: str, *, time_limit_s: float | None = None) -> FastDownwardRun:
    """Solve a PDDL task in a fresh temporary folder, which is removed afterwards.

    Raises:
        FastDownwardError: the driver crashed or rejected its input (a bug, not a property of the task).
        OSError: no temporary folder can be created, or the driver cannot be started.
    """
    with tempfile.TemporaryDirectory(prefix="tamp-fast-downward-") as tmp:
        folder = Path(tmp)
        (folder / "domain.pddl").write_text(domain_pddl, encoding="utf-8")
        (folder / "problem.pddl").write_text(problem_pddl, encoding="utf-8")
        cmd = [
            sys.executable,
            str(driver_path()),
            "--plan-file",
            "plan.txt",
            "domain.pddl",
            "problem.pddl",
            "--search",
            SEARCH,
        ]
        try:
            result = run_guarded(cmd, cwd=folder, log=folder / "log.txt", timeout_s=time_limit_s)
        except ChildTimeout:
            return FastDownwardRun(Outcome.OUT_OF_TIME, None, float(time_limit_s or 0.0))
        outcome = _OUTCOMES.get(result.returncode)
        if outcome is None:
            raise FastDownwardError(
                f"Fast Downward failed with exit code {result.returncode}: {_last_line(result.log)!r}"
            )
        plan = folder / "plan.txt"
        steps = _read_plan(plan) if outcome is Outcome.SOLVED and plan.is_file() else None
        if outcome is Outcome.SOLVED and steps is None:
            raise FastDownwardError("Fast Downward reported a plan but wrote no plan file")
        return FastDownwardRun(outcome, steps, result.elapsed_s)


def _read_plan(path: Path) -> tuple[tuple[str, ...], ...]:
    """``(pick tray1 table1 l_gripper)`` lines -> token tuples; ``;`` lines are comments (the cost)."""
    steps = []
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if line.startswith("(") and line.endswith(")"):
            steps.append(tuple(line[1:-1].split()))
    return tuple(steps)


def _last_line(log: Path) -> str:
    """The last non-empty line of the log, at most 200 characters."""
    try:
        lines = [ln.strip() for ln in log.read_text(encoding="utf-8", errors="replace").splitlines() if ln.strip()]
    except OSError:
        return ""
    return lines[-1][:200] if lines else ""
