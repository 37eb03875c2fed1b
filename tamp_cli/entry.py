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
    app()
