"""Terminal output of the CLI: results to stdout, diagnostics to stderr, JSON for scripts.

Only the CLI (``tamp_cli.main`` and ``tamp_cli.commands``) imports this module; the library returns
values or raises.
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import traceback
from collections.abc import Iterator
from typing import Any

import typer
from rich.console import Console

from tamp_cli.errors import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, TampError, one_line


def stdout() -> Console:
    """Console for results. Created per call so Typer's test runner captures it."""
    return Console(file=sys.stdout, highlight=False, soft_wrap=True, markup=False)


def stderr() -> Console:
    """Console for diagnostics."""
    return Console(file=sys.stderr, highlight=False, soft_wrap=True, markup=False)


_VERBOSE = [False]


class _StderrHandler(logging.StreamHandler):  # type: ignore[type-arg]
    """Writes to whatever ``sys.stderr`` is at the time (Typer's test runner swaps it per call)."""

    def emit(self, record: logging.LogRecord) -> None:
        self.stream = sys.stderr
        super().emit(record)


_HANDLER = _StderrHandler()
_HANDLER.setFormatter(logging.Formatter("%(levelname)s %(name)s: %(message)s"))
#: The loggers ``-v`` shows: the pipeline's and the planners'.
LIBRARY_LOGGERS = ("tamp_cli", "planners")


def set_verbose(on: bool) -> None:
    """``tamp -v``: the library's log (INFO and up) goes to stderr, and replaces the spinner."""
    _VERBOSE[0] = on
    from tamp_cli.motion.ompl_log import OMPL_LOG_ENV

    if on and OMPL_LOG_ENV not in os.environ:
        os.environ[OMPL_LOG_ENV] = "warn"  # spawned benchmark workers inherit it
        _VERBOSE.append(True)  # remember that -v set it
    elif not on and len(_VERBOSE) > 1:
        os.environ.pop(OMPL_LOG_ENV, None)
        del _VERBOSE[1:]
    for name in LIBRARY_LOGGERS:
        logger = logging.getLogger(name)
        logger.removeHandler(_HANDLER)
        if on:
            logger.addHandler(_HANDLER)
        logger.setLevel(logging.INFO if on else logging.NOTSET)


def verbose() -> bool:
    """Whether ``-v`` was given."""
    return _VERBOSE[0]


def debug_enabled() -> bool:
    """``TAMP_DEBUG=1`` shows tracebacks instead of one-line errors."""
    return os.environ.get("TAMP_DEBUG", "") not in ("", "0", "false", "no")


def print_json(payload: Any) -> None:
    """Write ``payload`` as JSON to stdout."""
    from tamp_cli.atomic import to_json

    sys.stdout.write(to_json(payload))


def abort(message: str, code: int) -> typer.Exit:
    """Print ``error: message`` as one line on stderr and return the Exit to raise.

    Whatever the message echoes, it stays one line: non-printable characters are escaped, and it is cut.
    """
    sys.stderr.write(f"error: {one_line(message)}\n")
    sys.stderr.flush()
    return typer.Exit(code)


@contextlib.contextmanager
def cli_errors() -> Iterator[None]:
    """Map library errors to one line on stderr and the documented exit code.

    Under ``TAMP_DEBUG=1`` the traceback comes first; the error line and the exit code stay the same.
    """
    try:
        yield
    except TampError as exc:
        _traceback()
        raise abort(exc.message, exc.exit_code) from None
    except _planner_errors() as exc:  # bad planner name or setting, raised by the planners library
        _traceback()
        # args[0], not str(): some are KeyErrors, whose str() wraps the message in quotes.
        raise abort(str(exc.args[0]) if exc.args else str(exc), EXIT_BAD_INPUT) from None
    except KeyboardInterrupt:
        _traceback()
        raise abort("interrupted", EXIT_INTERRUPTED) from None
    except (typer.Exit, typer.Abort):
        raise
    except Exception as exc:
        _traceback()
        raise abort(
            f"internal error: {type(exc).__name__}: {exc} (run with TAMP_DEBUG=1 for the traceback)",
            EXIT_INTERNAL,
        ) from None


def _traceback() -> None:
    """Under ``TAMP_DEBUG=1``, print the exception being handled with its traceback to stderr."""
    if debug_enabled():
        traceback.print_exc(file=sys.stderr)
        sys.stderr.flush()


def _planner_errors() -> tuple[type[BaseException], ...]:
    """The planners package's user-facing error types (it does not depend on tamp_cli)."""
    from planners.errors import PlannerError

    return (PlannerError,)
