"""The task actions, declared once: their names, parameters, preconditions and effects in the task domain,
their symbolic effects on :class:`~tamp_cli.task.domain.TaskFacts`, their motion, and what their failures
can be explained by. The task domain (:func:`~tamp_cli.task.domain.build_problem`), the expected effects
of a step, the feedback from geometry and the motion dispatch all read this table (:data:`ACTIONS`), so
an action cannot mean one thing in one place and another elsewhere.

The encoding follows the source paper (§III-B): ``pick``, ``place`` and ``wipe``, plus the ordering
actions ``allow_next_pick(o)`` (released once every object in ``o``'s ``after:`` list is placed) and
``allow_wiping(t)`` (once every object the wipe waits for is placed).
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from tamp_cli.scenario.model import Scenario
    from tamp_cli.task.domain import Encoding, TaskFacts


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
        define: adds the action's preconditions and effects to the Unified Planning action built with
            ``parameters`` (``define(encoding, action)``).
    """

    name: ActionName
    parameters: tuple[tuple[str, str], ...]
    motion: MotionKind | None
    effect: Callable[[TaskFacts, Args], TaskFacts]
    grasps: Callable[[Args], str] | None
    goal: Callable[[Args, Scenario], str | None]
    define: Callable[[Encoding, Any], None]

    @property
    def symbolic(self) -> bool:
        return self.motion is None


def _in_bin_goal(args: Args, scenario: Scenario) -> str | None:
    bin_name = scenario.goals.in_bin.get(args[0])
    return f"in_bin({args[0]}, {bin_name})" if bin_name else None


def _clean_goal(args: Args, scenario: Scenario) -> str | None:
    return f"clean({args[0]})" if scenario.goals.clean is not None else None


# ------------------------------------------------------------------------------ the domain's definitions
def _define_pick(e: Encoding, a: Any) -> None:
    from unified_planning.shortcuts import Forall, Implies

    o, t, g = a.parameters
    other = e.variable("other", "movable")
    a.add_precondition(e.f("on_table")(o, t))
    a.add_precondition(e.f("ready")(o))
    a.add_precondition(e.f("can_grasp")(g, o))
    a.add_precondition(e.f("hand_empty")(g))
    a.add_precondition(Forall(Implies(e.f("blocked")(o, other), e.f("placed")(other)), other))
    a.add_effect(e.f("on_table")(o, t), False)
    a.add_effect(e.f("holding")(g, o), True)
    a.add_effect(e.f("hand_empty")(g), False)


def _define_place(e: Encoding, a: Any) -> None:
    o, b, g = a.parameters
    a.add_precondition(e.f("holding")(g, o))
    a.add_effect(e.f("holding")(g, o), False)
    a.add_effect(e.f("hand_empty")(g), True)
    a.add_effect(e.f("in_bin")(o, b), True)
    a.add_effect(e.f("placed")(o), True)


def _define_allow_next_pick(e: Encoding, a: Any) -> None:
    from unified_planning.shortcuts import Forall, Implies, Not

    (o,) = a.parameters
    other = e.variable("other", "movable")
    a.add_precondition(Not(e.f("ready")(o)))
    a.add_precondition(Forall(Implies(e.f("depends")(o, other), e.f("placed")(other)), other))
    a.add_effect(e.f("ready")(o), True)


def _define_allow_wiping(e: Encoding, a: Any) -> None:
    from unified_planning.shortcuts import Forall, Implies, Not

    (t,) = a.parameters
    other = e.variable("other", "movable")
    a.add_precondition(Not(e.f("wiping_allowed")(t)))
    a.add_precondition(Forall(Implies(e.f("needs_clearing")(other, t), e.f("placed")(other)), other))
    a.add_effect(e.f("wiping_allowed")(t), True)


def _define_wipe(e: Encoding, a: Any) -> None:
    from unified_planning.shortcuts import Forall, Not

    t, s = a.parameters
    other = e.variable("other", "movable")
    any_tool = e.variable("any_tool", "tool")
    a.add_precondition(e.f("dirty")(t))
    a.add_precondition(e.f("wiping_allowed")(t))
    a.add_precondition(e.f("can_wipe")(s, t))
    # The arm takes the sponge with its hand, so the gripper must be free.
    a.add_precondition(Forall(Not(e.f("holding")(any_tool, other)), any_tool, other))
    a.add_effect(e.f("dirty")(t), False)
    a.add_effect(e.f("clean")(t), True)


# ----------------------------------------------------------------------------------------- the table
ACTIONS: dict[ActionName, ActionSpec] = {
    ActionName.PICK: ActionSpec(
        ActionName.PICK,
        (("o", "movable"), ("t", "surface"), ("g", "tool")),
        MotionKind.PICK,
        lambda facts, args: replace(facts, holding=args[0]),
        lambda args: args[0],
        _in_bin_goal,
        _define_pick,
    ),
    ActionName.PLACE: ActionSpec(
        ActionName.PLACE,
        (("o", "movable"), ("b", "container"), ("g", "tool")),
        MotionKind.PLACE,
        lambda facts, args: replace(facts, holding=None, in_bin={**facts.in_bin, args[0]: args[1]}),
        None,
        _in_bin_goal,
        _define_place,
    ),
    ActionName.WIPE: ActionSpec(
        ActionName.WIPE,
        (("t", "surface"), ("s", "tool")),
        MotionKind.WIPE,
        lambda facts, args: replace(facts, clean=True),
        lambda args: args[1],
        _clean_goal,
        _define_wipe,
    ),
    ActionName.ALLOW_NEXT_PICK: ActionSpec(
        ActionName.ALLOW_NEXT_PICK,
        (("o", "movable"),),
        None,
        lambda facts, args: replace(facts, ready=facts.ready | {args[0]}),
        None,
        lambda args, scenario: None,
        _define_allow_next_pick,
    ),
    ActionName.ALLOW_WIPING: ActionSpec(
        ActionName.ALLOW_WIPING,
        (("t", "surface"),),
        None,
        lambda facts, args: replace(facts, wiping_allowed=True),
        None,
        lambda args, scenario: None,
        _define_allow_wiping,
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
