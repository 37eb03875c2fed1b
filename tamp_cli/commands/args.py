"""Arguments that several commands share."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

#: A scenario: a YAML file, or the name of a shipped one (resolved by :func:`tamp_cli.shipped.resolve_scenario`).
ScenarioArg = Annotated[
    Path,
    typer.Argument(
        metavar="SCENARIO",
        help="Scenario YAML file, or the name of a shipped one (`tamp scenarios`).",
        show_default=False,
    ),
]
