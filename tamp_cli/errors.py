"""Error types of the tamp library and the exit codes the CLI maps them to.

Every error carries a one-line, self-contained message: what was wrong, where (file, key path or
object) and what would be valid. The CLI prints it to stderr and exits with :attr:`TampError.exit_code`.

Exit codes (documented in docs/cli.md):

* 0 — success (for ``tamp plan``: every goal verified in simulation)
* 1 — no plan: the task is unsolvable, or motion planning / execution / verification failed
* 2 — bad input: missing file, YAML syntax, schema violation, impossible geometry, unknown name, cycle
* 3 — output could not be written
* 70 — internal error (a bug: please report it with the TAMP_DEBUG=1 traceback)
* 130 — interrupted (Ctrl-C)
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_NO_PLAN = 1
EXIT_BAD_INPUT = 2
EXIT_OUTPUT = 3
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130


class TampError(Exception):
    """Base class: a failure the CLI reports as one line on stderr."""

    exit_code: int = EXIT_BAD_INPUT

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class InputError(TampError):
    """The user's input (file, option, scenario content) is invalid."""

    exit_code = EXIT_BAD_INPUT


class ScenarioError(InputError):
    """A scenario file is missing, unparsable, or violates the schema or geometry rules."""


class UnknownNameError(InputError):
    """A name (planner, object, bin, parameter) does not exist; the message lists the valid ones."""


class DependencyCycleError(ScenarioError):
    """The scenario's ``after:`` constraints form a cycle."""


class NoPlanError(TampError):
    """The task or motion problem has no solution within the given limits."""

    exit_code = EXIT_NO_PLAN


class OutputError(TampError):
    """An output file or folder cannot be written."""

    exit_code = EXIT_OUTPUT


def did_you_mean(name: str, valid: list[str] | set[str] | tuple[str, ...]) -> str:
    """Return ``"valid: a, b, c"`` (sorted), for error messages that list the known names."""
    return "valid: " + ", ".join(sorted(valid)) if valid else "none are defined"
