"""tamp from Python: load a scenario, plan and run it, benchmark planners, generate scenes, add planners.

>>> import tamp
>>> report = tamp.plan("table_cleaning", seed=0)  # doctest: +SKIP
>>> report.succeeded  # doctest: +SKIP
True

The same library the ``tamp`` command uses, without its printing: functions return typed results and raise
:class:`TampError` subclasses (:class:`InputError` for bad input). See docs/api.md.
"""

from __future__ import annotations

from tamp import planners
from tamp.api import bench, copy_scenario, generate, load_scenario, plan, scenarios, task_plan
from tamp_cli import __version__
from tamp_cli.errors import InputError, NoPlanError, OutputError, ScenarioError, TampError, UnknownNameError

__all__ = [
    "InputError",
    "NoPlanError",
    "OutputError",
    "ScenarioError",
    "TampError",
    "UnknownNameError",
    "__version__",
    "bench",
    "copy_scenario",
    "generate",
    "load_scenario",
    "plan",
    "planners",
    "scenarios",
    "task_plan",
]
