"""Shared fixtures: repository paths and a CLI runner."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"
DATA = Path(__file__).resolve().parent / "data"
PAPER_SCENARIO = SCENARIOS / "table_cleaning.yaml"


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture()
def paper_yaml() -> str:
    return PAPER_SCENARIO.read_text(encoding="utf-8")
