"""The task actions, declared once: their names, parameters, symbolic effects, motion, and what their failures
can be explained by. The task domain, the expected effects of a step, the feedback from geometry and the
motion dispatch all read this table (:data:`ACTIONS`), so an action cannot mean one thing in one place
and another elsewhere.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tamp_cli.scenario.model import Scenario
    from tamp_cli.task.domain import TaskFacts


class ActionName(enum.Enum):
    """The task domain's actions (their PDDL names are the values)."""

    PICK = "pick"
    PLACE = "place"
    WIPE = "wipe"
    ALLOW_NEXT_PICK = "allow_next_pick"
    ALLOW_WIPING = "allow_wiping"


class MotionKind(enum.Enum):
    """Which motion primitive turns an action into motion (None for the symbolic ordering actions)."""

    PICK = "pick"
    PLACE = "place"
    WIPE = "wipe"


Args = tuple[str, ...]


@dataclass(frozen=True)
class ActionSpec:
    """One task action.

    Attributes:
        name: the action.
        parameters: (parameter, type) pairs in PDDL order; the types are the domain's user types.
        motion: the motion primitive, or None for a symbolic action.
        effect: the facts after the action as the task plan expects them.
        grasps: the object whose grasp the action needs (``pick(o)``: o; ``wipe(t, s)``: the sponge s), so
            that objects found in its way can be explained as ``blocked`` facts; None for other actions.
        goal: the scenario goal the action works towards, e.g. ``in_bin(o, b)`` (None for ordering actions).
    """

    name: ActionName
    parameters: tuple[tuple[str, str], ...]
    motion: MotionKind | None
    effect: Callable[[TaskFacts, Args], TaskFacts]
    grasps: Callable[[Args], str] | None
    goal: Callable[[Args, Scenario], str | None]

    @property
    def symbolic(self) -> bool:
        return self.motion is None


def _in_bin_goal(args: Args, scenario: Scenario) -> str | None:
    bin_name = scenario.goals.in_bin.get(args[0])
    return f"in_bin({args[0]}, {bin_name})" if bin_name else None


def _clean_goal(args: Args, scenario: Scenario) -> str | None:
    return f"clean({args[0]})" if scenario.goals.clean is not None else None


ACTIONS: dict[ActionName, ActionSpec] = {
    ActionName.PICK: ActionSpec(
        ActionName.PICK,
        (("o", "movable"), ("t", "surface"), ("g", "tool")),
        MotionKind.PICK,
        lambda facts, args: replace(facts, holding=args[0]),
        lambda args: args[0],
        _in_bin_goal,
    ),
    ActionName.PLACE: ActionSpec(
        ActionName.PLACE,
        (("o", "movable"), ("b", "container"), ("g", "tool")),
        MotionKind.PLACE,
        lambda facts, args: replace(facts, holding=None, in_bin={**facts.in_bin, args[0]: args[1]}),
        None,
        _in_bin_goal,
    ),
    ActionName.WIPE: ActionSpec(
        ActionName.WIPE,
        (("t", "surface"), ("s", "tool")),
        MotionKind.WIPE,
        lambda facts, args: replace(facts, clean=True),
        lambda args: args[1],
        _clean_goal,
    ),
    ActionName.ALLOW_NEXT_PICK: ActionSpec(
        ActionName.ALLOW_NEXT_PICK,
        (("o", "movable"),),
        None,
        lambda facts, args: replace(facts, ready=facts.ready | {args[0]}),
        None,
        lambda args, scenario: None,
    ),
    ActionName.ALLOW_WIPING: ActionSpec(
        ActionName.ALLOW_WIPING,
        (("t", "surface"),),
        None,
        lambda facts, args: replace(facts, wiping_allowed=True),
        None,
        lambda args, scenario: None,
    ),
}


def spec_of(name: str | ActionName) -> ActionSpec:
    """The spec of the action ``name`` (its PDDL name or the enum).

    Raises:
        KeyError: not an action of the task domain.
    """
    key = name if isinstance(name, ActionName) else ActionName(name)
    return ACTIONS[key]


__all__ = ["ACTIONS", "ActionName", "ActionSpec", "MotionKind", "spec_of"]
