"""How much of OMPL's own console log (``Info:``, ``Warning:``, ``Error:`` lines on stderr) is shown.

OMPL writes its messages straight to stderr, outside Python's logging. tamp reports every outcome that
matters itself (a failed query's message, a benchmark's records), so OMPL's lines are off by default;
``$TAMP_OMPL_LOG`` (``none``, ``error``, ``warn``, ``info``, ``debug``) turns them on, and ``tamp -v``
sets it to ``warn``. An environment variable rather than a setting, so that benchmark worker processes,
which are spawned, inherit it.
"""

from __future__ import annotations

import os

#: Environment variable naming OMPL's log level.
OMPL_LOG_ENV = "TAMP_OMPL_LOG"
_LEVELS = {"none": "LOG_NONE", "error": "LOG_ERROR", "warn": "LOG_WARN", "info": "LOG_INFO", "debug": "LOG_DEBUG"}


def apply_ompl_log_level() -> None:
    """Set OMPL's log level from ``$TAMP_OMPL_LOG`` (default ``none``; an unknown value counts as ``none``)."""
    from ompl import util as ou

    name = _LEVELS.get(os.environ.get(OMPL_LOG_ENV, "none").strip().lower(), "LOG_NONE")
    ou.setLogLevel(getattr(ou, name))
