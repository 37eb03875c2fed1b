"""Fixtures of the benchmark tests: one tiny end-to-end sweep shared by several tests."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from tamp_cli.main import app

#: 2 distances x 3 pairs x (RRTConnect + 2 planners), iteration budgets: about 3 s.
SMALL_SWEEP = [
    "bench",
    "-p",
    "psbirrt",
    "-p",
    "birrt",
    "--distances",
    "3.13,4",
    "--trials",
    "3",
    "--max-iter",
    "300",
    "--time-limit",
    "2",
    "--seed",
    "3",
]


@pytest.fixture(scope="session")
def small_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """Output folder and stdout of :data:`SMALL_SWEEP` run through the CLI."""
    out = tmp_path_factory.mktemp("bench") / "sweep"
    result = CliRunner().invoke(app, [*SMALL_SWEEP, "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out, result.stdout
