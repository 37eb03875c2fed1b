"""Failure classes of a ``tamp plan`` run, read off its report: what broke, in a few stable words.

A class is ``<step>:<cause>``, where ``step`` is the task action that failed last (``pick``, ``place``,
``wipe``, ``home``, or ``task`` when Fast Downward found no plan, ``goal`` when every step ran but a goal
did not hold) and ``cause`` is the motion layer's or the monitor's reason (``no_grasp``, ``unreachable``,
``blocked``, ``timeout``, ``start_in_collision``, ``failed_check``, ``diverged``, ``lost``, ...).
"""

from __future__ import annotations

import re
from typing import Any

__all__ = ["failed_goals", "failure_class", "served_goal"]

#: Message fragments -> cause, tried in order (the first that matches wins).
_CAUSES: tuple[tuple[str, str], ...] = (
    (r"start configuration is invalid|start in collision", "start_in_collision"),
    (r"failed the independent check|independent check", "failed_check"),
    (r"no exact path within", "timeout"),
    (r"wipe strokes cannot be followed", "wipe_strokes"),
    (r"lowering the sponge|raising the sponge", "wipe_contact_line"),
    (r"cannot reach above the wipe area", "wipe_unreachable"),
    (r"no grasp fits", "no_grasp"),
    (r"cannot be grasped|in the way", "blocked"),
    (r"cannot release", "release_unreachable"),
    (r"goes back|put .* down|carry .* back|retreat from", "put_back"),
    (r"still moving", "not_at_rest"),
    (r"expected the hand to hold", "grasp_lost"),
    (r"expected in .*observed", "missed_bin"),
    (r"not cover enough|wiped \(needs", "coverage"),
    (r"out of the arm's reach|on the floor", "lost"),
    (r"did not settle", "not_settled"),
    (r"the fingers closed", "grasp_failed"),
    (r"joint_limits|no_convergence|IK", "unreachable"),
)


def _cause(message: str) -> str:
    for pattern, cause in _CAUSES:
        if re.search(pattern, message):
            return cause
    return "other"


def _last_failed_action(report: dict[str, Any]) -> dict[str, Any] | None:
    bad = [a for a in report.get("actions", []) if a.get("status") not in ("ok", "symbolic")]
    return bad[-1] if bad else None


def failure_class(report: dict[str, Any]) -> tuple[str, str]:
    """(class, failed step) of a failed run; ("", "") on success."""
    if report.get("status") == "success":
        return "", ""
    failure = report.get("failure")
    if isinstance(failure, dict) and failure.get("cls"):
        return str(failure["cls"]), str(failure.get("step", ""))
    message = str(report.get("message", ""))
    if "found no plan" in message:
        return "task:no_plan", ""
    if message.startswith("goal not verified"):
        goals = [g for g in report.get("goals", []) if not g.get("passed")]
        kind = goals[0].get("kind", "goal") if goals else "goal"
        return f"goal:{kind}:{_cause(message)}", ""
    last = _last_failed_action(report)
    if last is None:
        return f"run:{_cause(message)}", ""
    step = str(last.get("action", ""))
    name = step.split("(", 1)[0] or "run"
    detail = " ".join(str(s.get("message", "")) for s in last.get("segments", []) if s.get("status") != "ok")
    return f"{name}:{_cause(message + ' ' + str(last.get('message', '')) + ' ' + detail)}", step


def served_goal(step: str, scenario_goals: dict[str, Any]) -> str:
    """The goal a task step works towards: ``in_bin(o, b)`` for pick(o)/place(o, b), ``clean(t)`` for wipe."""
    match = re.match(r"(\w+)\(([^,)]+)", step)
    if not match:
        return ""
    name, first = match.group(1), match.group(2).strip()
    if name in ("pick", "place") and first in scenario_goals.get("in_bin", {}):
        return f"in_bin({first}, {scenario_goals['in_bin'][first]})"
    if name == "wipe" and scenario_goals.get("clean"):
        return f"clean({scenario_goals['clean']['table']})"
    return ""


def failed_goals(report: dict[str, Any], all_goals: list[str]) -> tuple[str, ...]:
    """Goals not verified; every goal when the run stopped before the final check."""
    goals = report.get("goals") or []
    if not goals:
        return tuple(all_goals) if report.get("status") != "success" else ()
    return tuple(str(g["goal"]) for g in goals if not g.get("passed"))
