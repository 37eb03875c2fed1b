"""The console script's entry point, kept free of heavy imports so that a Ctrl-C while Python imports the
CLI's modules ends like every other interrupt: ``error: interrupted`` on stderr and exit 130."""

from __future__ import annotations

import sys


def run() -> None:
    """Console-script entry point (``tamp``) and ``python -m tamp_cli``."""
    try:
        from tamp_cli.main import app
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        raise SystemExit(130) from None
    try:
        app()
    finally:
        _quiet_teardown()


def _quiet_teardown() -> None:
    """After the command has said everything it had to say, send what the interpreter's shutdown writes
    to stderr to ``/dev/null``: nanobind's "leaked instances" report for objects that OMPL's C++ side
    still holds (BIT* inside ``ompl.tools.Benchmark`` keeps its SpaceInformation). Kept with ``-v`` or
    ``TAMP_DEBUG=1``."""
    import os

    from tamp_cli.console import debug_enabled, verbose

    if verbose() or debug_enabled():
        return
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
    except (OSError, ValueError):  # no real stderr (a test runner's capture): nothing to quieten
        return
