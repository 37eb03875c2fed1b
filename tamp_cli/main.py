"""The ``tamp`` command: a Typer app whose commands are thin wrappers over the library.

Heavy imports (Unified Planning, PyBullet, OMPL) happen inside the commands, so ``tamp --help`` answers
at once.
"""

from __future__ import annotations

import typer

from tamp_cli import __version__
from tamp_cli.commands.bench import bench_command
from tamp_cli.commands.generate import generate_command
from tamp_cli.commands.pddl import pddl_command
from tamp_cli.commands.plan import plan_command
from tamp_cli.commands.scenarios import app as scenarios_app
from tamp_cli.commands.schema import schema_command
from tamp_cli.commands.validate import validate_command
from tamp_cli.console import set_verbose
from tamp_cli.usage import TampGroup

app = typer.Typer(
    name="tamp",
    help="Task-and-motion planning for a Franka Panda: YAML scenario -> PDDL plan -> OMPL motions -> PyBullet.",
    cls=TampGroup,
    no_args_is_help=True,
    add_completion=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"tamp {__version__}")
        raise typer.Exit(0)


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    verbose: bool = typer.Option(False, "--verbose", "-v", help="Log what the library does to stderr."),
) -> None:
    """Exit codes: 0 success, 1 no plan or failed goal, 2 bad input, 3 output not writable, 70 internal error."""
    set_verbose(verbose)


app.command("plan")(plan_command)
app.command("pddl")(pddl_command)
app.command("validate")(validate_command)
app.command("schema")(schema_command)
app.command("bench")(bench_command)
app.add_typer(scenarios_app)
app.command("generate")(generate_command)


def _register_optional() -> None:
    """Commands whose modules are added by later layers register here when present."""
    from tamp_cli.commands.planners import planners_command

    app.command("planners")(planners_command)


_register_optional()


def run() -> None:
    """Run the app (the console script is :func:`tamp_cli.entry.run`, which also catches a Ctrl-C during
    the imports of this module)."""
    from tamp_cli.entry import run as entry_run

    entry_run()
