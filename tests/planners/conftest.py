"""Shared set-up of the planners tests. The toy worlds live in ``planner_toyworlds.py``; pytest runs with
``--import-mode=importlib``, so this directory is put on ``sys.path`` to make that helper importable."""

from __future__ import annotations

import sys
from pathlib import Path

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)

import pytest  # noqa: E402
from ompl import util as ou  # noqa: E402


@pytest.fixture(autouse=True, scope="session")
def _quiet_ompl() -> None:
    ou.setLogLevel(ou.LOG_WARN)
