"""Options of a run, resolved from the scenario's ``planning:`` section and the CLI."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tamp_cli.execution.settings import ExecutionSettings
from tamp_cli.scenario.limits import DEFAULT_CLEARANCE_M, check_seed, check_time_limit
from tamp_cli.scenario.model import Scenario
from tamp_cli.world.checkers import DEFAULT_CHECKER


@dataclass(frozen=True)
class RunOptions:
    """How ``tamp plan`` runs a scenario.

    Attributes:
        planner: motion planner registry name.
        time_limit_s: budget per joint-space motion query [s].
        seed: seed of every random generator.
        params: planner settings (``--param NAME=VALUE``).
        max_replans: how many times a geometric failure or a divergence may send the run back to the task
            planner before it gives up.
        out_dir: where report.json and the other outputs go.
        record: also write an animation of the execution in this format (``gif`` or ``mp4``); None: none.
        render: write final.png.
        checker: the planners' collision checker (:data:`tamp_cli.world.checkers.CHECKER_NAMES`).
        execution: physics settings (None: the defaults of :class:`ExecutionSettings`).
        audit: replay the executed motion after execution and measure every penetration (docs/safety.md).
        clearance_m: planning clearance of the planners' checker [m] (docs/safety.md, "The planning
            clearance"); the scenario's ``planning.clearance_m`` unless ``--clearance`` is given.
    """

    planner: str
    time_limit_s: float
    seed: int
    params: dict[str, Any] = field(default_factory=dict)
    max_replans: int = 5
    out_dir: Path | None = None
    record: str | None = None
    render: bool = True
    checker: str = DEFAULT_CHECKER
    execution: ExecutionSettings | None = None
    audit: bool = True
    clearance_m: float = DEFAULT_CLEARANCE_M

    @classmethod
    def resolve(
        cls,
        scenario: Scenario,
        *,
        planner: str | None = None,
        time_limit_s: float | None = None,
        seed: int | None = None,
        params: dict[str, Any] | None = None,
        **rest: Any,
    ) -> RunOptions:
        """Scenario settings, overridden by every option that is not None; ``params`` are merged.

        Raises:
            InputError: ``seed`` or ``time_limit_s`` is outside its documented range; an unknown ``record``
                format, or ``mp4`` without imageio-ffmpeg.
        """
        if rest.get("record") is not None:
            from tamp_cli.execution.render import check_record_format

            rest["record"] = check_record_format(str(rest["record"]))
        p = scenario.planning
        merged = dict(p.params) | dict(params or {})
        rest.setdefault("clearance_m", None)
        if rest["clearance_m"] is None:
            rest["clearance_m"] = p.clearance_m
        return cls(
            planner=planner if planner is not None else p.planner,
            time_limit_s=check_time_limit(time_limit_s) if time_limit_s is not None else p.time_limit_s,
            seed=check_seed(seed) if seed is not None else p.seed,
            params=merged,
            **{k: v for k, v in rest.items() if v is not None},
        )
