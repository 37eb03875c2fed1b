"""Usage errors as one line: the option, what was wrong and what is valid, exit 2.

Click prints a four-line ``Usage: ... Try ... Error: ...`` box for an option it rejects. :class:`TampGroup`
runs the command tree with ``standalone_mode=False`` and reports those errors the way tamp reports every
bad input (docs/cli.md, "Exit codes").
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any, NoReturn

import typer
from typer.core import TyperGroup

try:  # Typer 0.2x vendors Click as typer._click; older Typer uses Click itself
    from typer._click import exceptions as cx
except ImportError:  # pragma: no cover
    from click import exceptions as cx  # type: ignore[no-redef]

from tamp_cli.errors import EXIT_BAD_INPUT, EXIT_INTERRUPTED, did_you_mean, one_line


def usage_message(exc: cx.ClickException, where: str = "tamp") -> str:
    """``exc`` as one self-contained line: which command, which option or argument, what is valid.

    ``where`` names the command when Click did not attach its context to the error.
    """
    ctx = getattr(exc, "ctx", None)
    where = ctx.command_path if ctx is not None else where
    message = exc.format_message().rstrip(".")
    if isinstance(exc, cx.NoSuchOption) and ctx is not None:
        flags = [o for p in ctx.command.params for o in [*p.opts, *getattr(p, "secondary_opts", [])]]
        options = sorted({o for o in flags if o.startswith("-")} | {"--help"})
        message = f"no such option {exc.option_name!r}; {did_you_mean(exc.option_name, options)}"
    elif isinstance(exc, cx.UsageError) and ctx is not None and message.startswith("No such command"):
        commands = ctx.command.list_commands(ctx) if hasattr(ctx.command, "list_commands") else []
        message = f"{message}; valid: {', '.join(commands)}"
    elif isinstance(exc, cx.UsageError) and message.startswith("Got unexpected extra argument") and ctx:
        arguments = " ".join(str(p.name).upper() for p in ctx.command.params if p.param_type_name == "argument")
        message = f"{message}; {where} takes {arguments or 'no arguments'} (see '{where} --help')"
    return one_line(f"{where}: {message}")


def _fail(message: str, code: int) -> NoReturn:
    sys.stderr.write(f"error: {message}\n")
    sys.stderr.flush()
    sys.exit(code)


class TampGroup(TyperGroup):
    """The ``tamp`` command group: Click's usage errors become one ``error:`` line and exit 2."""

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        prog_name = prog_name or "tamp"
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        words = list(sys.argv[1:] if args is None else args)
        command = next((w for w in words if not w.startswith("-")), "")
        where = f"{prog_name} {command}" if command in self.commands else prog_name
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except cx.NoArgsIsHelpError as exc:
            exc.show()  # ``tamp`` alone: the help, as before
            sys.exit(exc.exit_code)
        except cx.ClickException as exc:
            _fail(usage_message(exc, where), exc.exit_code if not isinstance(exc, cx.UsageError) else EXIT_BAD_INPUT)
        except typer.Abort:
            _fail("interrupted", EXIT_INTERRUPTED)
        except KeyboardInterrupt:
            _fail("interrupted", EXIT_INTERRUPTED)
        sys.exit(code if isinstance(code, int) else 0)
