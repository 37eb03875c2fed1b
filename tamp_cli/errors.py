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


#: The longest error message [characters]; longer ones are cut, saying how much was left out.
MAX_MESSAGE_CHARS = 2000
#: The most names an error lists (``valid: ...``).
MAX_LISTED_NAMES = 20


class TampError(Exception):
    """Base class: a failure the CLI reports as one line on stderr.

    The message is made one line here, whatever it echoes: every character that is not printable
    (newlines, tabs, control characters, Unicode line separators) is escaped, and it is cut to
    :data:`MAX_MESSAGE_CHARS`.
    """

    exit_code: int = EXIT_BAD_INPUT

    def __init__(self, message: str) -> None:
        message = one_line(message)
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


class UnknownReferenceError(ScenarioError, UnknownNameError):
    """A scenario refers to an object, bin or table it does not define."""


class DependencyCycleError(ScenarioError):
    """The scenario's ``after:`` constraints form a cycle."""


class NoPlanError(TampError):
    """The task or motion problem has no solution within the given limits."""

    exit_code = EXIT_NO_PLAN


class OutputError(TampError):
    """An output file or folder cannot be written."""

    exit_code = EXIT_OUTPUT


def did_you_mean(name: str, valid: list[str] | set[str] | tuple[str, ...]) -> str:
    """Return ``"valid: a, b, c"`` (sorted, at most :data:`MAX_LISTED_NAMES`), for messages that list names."""
    if not valid:
        return "none are defined"
    names = sorted(valid)
    shown = ", ".join(clip(escape(n), 60) for n in names[:MAX_LISTED_NAMES])
    more = len(names) - MAX_LISTED_NAMES
    return f"valid: {shown}" + (f" (and {more} more)" if more > 0 else "")


def escape(text: str) -> str:
    """``text`` with every non-printable character written as its Python escape (``\\n``, ``\\x07``, ``\\u2028``)."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def clip(text: str, limit: int) -> str:
    """``text`` cut to about ``limit`` characters, saying how many were left out."""
    if len(text) <= limit:
        return text
    return f"{text[: max(0, limit - 30)]}... ({len(text) - max(0, limit - 30)} more characters)"


def echo(value: object, limit: int = 80) -> str:
    """A user-supplied value as an error shows it: its ``repr`` (``'1e308'`` is text, ``1e+308`` a number),
    one line, at most about ``limit`` characters. The ``repr`` of a huge value is never built in full.
    """
    return clip(escape(_bounded_repr(value, limit + 1)), limit)


def one_line(message: str) -> str:
    """An error message as one escaped line of at most :data:`MAX_MESSAGE_CHARS` characters."""
    return clip(escape(message), MAX_MESSAGE_CHARS)


def _bounded_repr(value: object, limit: int) -> str:
    import reprlib

    short = reprlib.Repr()
    short.maxstring = short.maxother = short.maxlong = limit
    short.maxlevel, short.maxlist, short.maxtuple, short.maxdict = 3, 8, 8, 8
    return short.repr(value)
