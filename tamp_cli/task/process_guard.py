"""Run one command so that it, and everything it starts, dies with the process that asked for it.

Started by :func:`tamp_cli.task.process.run_guarded` as ``python -I -S process_guard.py PARENT_PID CMD...``
in a session of its own, so this guard leads a process group that holds the command and all of its
children (Fast Downward's driver starts the translator and the search as children). The guard:

* asks Linux to send it SIGTERM when its parent dies (``prctl(PR_SET_PDEATHSIG)``), even when the parent
  is killed with SIGKILL and can run no cleanup of its own; elsewhere it polls the parent's pid;
* on SIGTERM, SIGINT or SIGHUP kills its whole process group with SIGKILL, itself included;
* otherwise waits for the command and exits with its exit code (128 + N when signal N ended it).

This file uses the standard library only and imports nothing from tamp, so it starts in milliseconds.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
from types import FrameType

#: ``PR_SET_PDEATHSIG`` of <linux/prctl.h>.
_PR_SET_PDEATHSIG = 1
#: How often the guard checks that its parent still lives [s] (where prctl is unavailable).
_PARENT_POLL_S = 0.25


def _kill_group(_signum: int = 0, _frame: FrameType | None = None) -> None:
    os.killpg(os.getpgrp(), signal.SIGKILL)


def _signal_on_parent_death(signum: int) -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signum, 0, 0, 0)
    except (OSError, AttributeError):  # no libc symbol: the poll below still notices
        pass


def main(argv: list[str]) -> int:
    """``argv`` = [script, PARENT_PID, CMD...]; return the command's exit code."""
    if len(argv) < 3:
        sys.stderr.write("usage: process_guard.py PARENT_PID CMD...\n")
        return 2
    parent = int(argv[1])
    for signum in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(signum, _kill_group)
    _signal_on_parent_death(signal.SIGTERM)
    if os.getppid() != parent:  # the parent died before prctl took effect
        _kill_group()
    child = subprocess.Popen(argv[2:])
    while True:
        try:
            code = child.wait(_PARENT_POLL_S)
            break
        except subprocess.TimeoutExpired:
            if os.getppid() != parent:
                _kill_group()
    return code if code >= 0 else 128 - code


if __name__ == "__main__":
    sys.exit(main(sys.argv))
