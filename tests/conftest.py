"""Shared fixtures: repository paths and a CLI runner."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

# Plain progress lines appear on stderr after a wall-clock interval, so on a loaded machine a slow run would
# print one where a test asserts that stderr holds nothing else. The tests of the progress lines set their
# own short interval (tests/cli/test_verbose_progress.py, tests/bench/test_interrupt.py).
os.environ.setdefault("TAMP_PROGRESS_INTERVAL", "3600")

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"
DATA = Path(__file__).resolve().parent / "data"
PAPER_SCENARIO = SCENARIOS / "table_cleaning.yaml"
#: The source paper's ten-step plan for its scene, in its order.
PAPER_PLAN = [
    "pick(tray1, table1, l_gripper)",
    "place(tray1, bin1, l_gripper)",
    "allow_next_pick(tray2)",
    "pick(tray2, table1, l_gripper)",
    "place(tray2, bin1, l_gripper)",
    "allow_next_pick(mug)",
    "pick(mug, table1, l_gripper)",
    "place(mug, bin1, l_gripper)",
    "allow_wiping(table1)",
    "wipe(table1, sponge)",
]


@pytest.fixture(scope="session")
def mbm_dir() -> Iterator[Path]:
    """The shipped MotionBenchMaker sample (three Panda sets), extracted once per test session."""
    from tamp_cli.shipped import extract_mbm_sample

    with extract_mbm_sample() as root:
        yield root


@pytest.fixture()
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture()
def paper_yaml() -> str:
    return PAPER_SCENARIO.read_text(encoding="utf-8")
