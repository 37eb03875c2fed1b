"""Child processes that die with tamp: a process group per child, killed on every way out.

:func:`run_guarded` starts a command under :mod:`tamp_cli.task.process_guard`, in a session of its own,
with its output in a log file. The command and all its descendants share the guard's process group:

* when tamp returns normally the command has finished (the guard waited for it);
* when tamp is interrupted (Ctrl-C), times out or raises, the ``finally`` clause kills the group;
* when tamp is killed outright (SIGKILL, the OOM killer), the kernel's parent-death signal makes the
  guard kill the group.

A session of its own also means that a Ctrl-C typed in the terminal reaches tamp alone, which then
decides (and kills the group), instead of racing the child for the signal.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

#: The guard script, run by path (a plain file of this package).
GUARD_SCRIPT = Path(str(files("tamp_cli.task").joinpath("process_guard.py")))


class ChildTimeout(Exception):
    """The command ran past its time limit and was killed."""


@dataclass(frozen=True)
class ChildResult:
    """How a guarded command ended.

    Attributes:
        returncode: its exit code (128 + N when signal N ended it).
        elapsed_s: wall time from start to exit [s].
        log: the path of its combined stdout and stderr.
    """

    returncode: int
    elapsed_s: float
    log: Path


def run_guarded(cmd: Sequence[str], *, cwd: Path, log: Path, timeout_s: float | None = None) -> ChildResult:
    """Run ``cmd`` in ``cwd`` with stdout and stderr into ``log``; its process group dies with us.

    Raises:
        ChildTimeout: ``timeout_s`` passed; the command and its children were killed.
        OSError: the command could not be started.
    """
    start = time.perf_counter()
    with open(log, "wb") as out:
        proc = subprocess.Popen(
            [sys.executable, "-I", "-S", str(GUARD_SCRIPT), str(os.getpid()), *cmd],
            cwd=cwd,
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            code = proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise ChildTimeout(f"{cmd[0]} ran past {timeout_s} s") from None
        finally:
            if proc.returncode is None:
                # Not reaped yet, so the group id still belongs to the guard: safe to kill.
                kill_group(proc)
    return ChildResult(returncode=code, elapsed_s=time.perf_counter() - start, log=log)


def kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL ``proc``'s process group (it leads one) and reap ``proc``."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    # A second Ctrl-C must not leave a zombie behind: retry the reap until it succeeds.
    while proc.returncode is None:
        with contextlib.suppress(KeyboardInterrupt):
            proc.wait()
