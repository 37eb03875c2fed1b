"""The record of a run (report.json, trajectory.json) and the library versions it ran with."""

from __future__ import annotations

import enum
import platform
import sys
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

from tamp_cli import __version__
from tamp_cli.atomic import write_json
from tamp_cli.motion.trajectory import Segment, SegmentKind
from tamp_cli.run.events import RunStatus, StepStatus
from tamp_cli.world.acm import Allowance, grasp

REPORT_SCHEMA = 1


def command_line() -> str:
    """The command line of this process, as the user typed it (``tamp plan ...``)."""
    if not sys.argv:
        return ""
    program = Path(sys.argv[0]).name
    return " ".join(["tamp" if program == "__main__.py" else program, *sys.argv[1:]])  # python -m tamp_cli


def versions() -> dict[str, str]:
    """Versions of Python, tamp and the libraries that decide the results."""
    out = {"python": platform.python_version(), "tamp": __version__}
    for dist in ("unified-planning", "up-fast-downward", "ompl", "pybullet", "numpy"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    out["platform"] = f"{platform.system()} {platform.machine()}"
    return out


@dataclass
class ActionReport:
    """One executed (or failed) task-plan step."""

    attempt: int
    index: int
    action: str
    status: StepStatus
    message: str = ""
    planner: str = ""
    planning_time_s: float = 0.0
    path_length_rad: float = 0.0
    collision_checks: int = 0
    queries: list[dict[str, Any]] = field(default_factory=list)
    #: joint-space queries planned again with a new seed because the independent check rejected a path
    recheck_retries: int = 0
    segments: list[dict[str, Any]] = field(default_factory=list)
    unplanned_contacts: int = 0
    where_after: dict[str, str] = field(default_factory=dict)


@dataclass
class AttemptReport:
    """One call of the task planner and what became of its plan."""

    attempt: int
    reason: str
    plan: list[str]
    task_time_s: float
    added_facts: list[str] = field(default_factory=list)
    outcome: str = ""


@dataclass
class RunReport:
    """Everything report.json holds; see docs/outputs.md for the meaning of each field."""

    scenario: str
    scenario_file: str
    seed: int
    options: dict[str, Any]
    versions: dict[str, str] = field(default_factory=versions)
    status: RunStatus = RunStatus.RUNNING
    message: str = ""
    attempts: list[AttemptReport] = field(default_factory=list)
    actions: list[ActionReport] = field(default_factory=list)
    goals: list[dict[str, Any]] = field(default_factory=list)
    contacts: list[dict[str, Any]] = field(default_factory=list)
    coverage: float | None = None
    times_s: dict[str, float] = field(default_factory=lambda: {"task": 0.0, "motion": 0.0, "execution": 0.0})
    outputs: dict[str, str] = field(default_factory=dict)
    faults: list[str] = field(default_factory=list)
    allowed_collisions: dict[str, Any] = field(default_factory=dict)
    verification: dict[str, int] = field(default_factory=dict)
    #: What the audit measured after execution (:class:`~tamp_cli.execution.audit.AuditResult`), or None.
    audit: dict[str, Any] | None = None
    #: The last failure when the run does not succeed: the step, its action, the cause
    #: (``stage:kind`` of a motion failure, ``diverged:...``, ``lost``) and the class ``action:cause``.
    failure: dict[str, str] | None = None

    @property
    def replans(self) -> int:
        return max(0, len(self.attempts) - 1)

    @property
    def succeeded(self) -> bool:
        return self.status is RunStatus.SUCCESS

    def as_dict(self) -> dict[str, Any]:
        """The report as plain JSON values (enums by their values)."""
        data = _plain(asdict(self))
        data = {"report_schema": REPORT_SCHEMA, **data, "replans": self.replans}
        data["command"] = command_line()
        return data


def _plain(value: Any) -> Any:
    """``value`` with every enum replaced by its value, recursively."""
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def segment_dict(seg: Segment) -> dict[str, Any]:
    """A segment for trajectory.json: its label, kind, object and joint waypoints [rad]."""
    return {
        "action_index": seg.action_index,
        "action": seg.action,
        "label": seg.label,
        "kind": seg.kind.value,
        "object": seg.obj,
        "waypoints_rad": [[round(float(v), 6) for v in q] for q in seg.path],
    }


def allowed_collisions(
    executed: list[Segment], model_pairs: tuple[tuple[str, str], ...], planned: Iterable[Allowance] = ()
) -> dict[str, Any]:
    """Every allowed-collision-matrix entry in force during an executed segment (the grasp of every object
    grasped included), in first-use order, the robot model's exempt link pairs, and every other entry in
    force while planning (``planned``: e.g. for a grasp candidate that was not taken), for report.json."""
    used: dict[Allowance, None] = {}
    for seg in executed:
        used.update(dict.fromkeys(seg.allowances))
        if seg.kind is SegmentKind.CLOSE and seg.obj is not None:
            used[grasp(seg.obj)] = None
    return {
        "entries": [e.as_dict() for e in used],
        "robot_model_pairs": [list(p) for p in model_pairs],
        "planning_only": [e.as_dict() for e in dict.fromkeys(planned) if e not in used],
    }


def write_report(path: Path, report: RunReport) -> Path:
    """Write report.json atomically."""
    return write_json(path, report.as_dict())


def write_trajectory(path: Path, scenario: str, executed: list[Segment]) -> Path:
    """Write trajectory.json atomically: the executed segments in order, grouped by action."""
    # One entry per run of consecutive segments of one step: indices restart after a replan, and a step
    # executed twice (a re-pick) must appear twice, in execution order.
    actions: list[dict[str, Any]] = []
    for seg in executed:
        if not actions or (actions[-1]["index"], actions[-1]["action"]) != (seg.action_index, seg.action):
            actions.append({"index": seg.action_index, "action": seg.action, "segments": []})
        actions[-1]["segments"].append(segment_dict(seg))
    payload = {
        "scenario": scenario,
        "joint_names": [f"panda_joint{i}" for i in range(1, 8)],
        "units": "rad",
        "actions": actions,
    }
    return write_json(path, payload)
