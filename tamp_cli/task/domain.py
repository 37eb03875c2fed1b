"""Build the Unified Planning problem of a scenario, generically for any objects, bins and dependencies.

The actions are declared once, in the action table (:mod:`tamp_cli.task.actions`): ``pick``, ``place`` and
``wipe``, plus the intermediate ordering actions ``allow_next_pick(o)`` (generated from each object's
``after:`` list) and ``allow_wiping(t)`` (from the wipe goal's ``after:``). Tool constraints are static
facts: only the gripper ``can_grasp`` objects, only the sponge ``can_wipe`` a table.

Geometric knowledge learned during execution (for example that one object blocks another) enters the
problem as extra facts through :class:`TaskFacts`; the encoding has the fluents for it from the start, so
replanning only changes the initial state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import unified_planning.model as upm
from unified_planning.shortcuts import (
    BoolType,
    Fluent,
    InstantaneousAction,
    Object,
    Problem,
    UserType,
    Variable,
)

from tamp_cli.scenario.model import Scenario
from tamp_cli.scenario.relations import stacked_pairs
from tamp_cli.task.actions import ACTIONS
from tamp_cli.task.sparse import SparseProblem


@dataclass(frozen=True)
class TaskFacts:
    """The symbolic state a problem starts from (defaults: the scenario's initial state).

    Attributes:
        in_bin: objects already in a bin (object -> bin).
        holding: the object in the gripper, if any.
        ready: objects whose ordering constraints were already released by ``allow_next_pick``.
        blocked: (object, blocker) pairs: ``object`` cannot be picked while ``blocker`` is on the table.
        wiping_allowed: ``allow_wiping`` already happened.
        clean: the table was already wiped.
    """

    in_bin: dict[str, str] = field(default_factory=dict)
    holding: str | None = None
    ready: frozenset[str] = frozenset()
    blocked: frozenset[tuple[str, str]] = frozenset()
    wiping_allowed: bool = False
    clean: bool = False


@dataclass
class TaskModel:
    """The UP problem plus handles to its parts, for callers that inspect or modify it."""

    problem: Problem
    objects: dict[str, upm.Object]
    fluents: dict[str, upm.Fluent]
    facts: TaskFacts


@dataclass(frozen=True)
class Encoding:
    """The domain's user types and fluents by name, for the action table's definitions."""

    types: dict[str, Any]
    fluents: dict[str, Any]

    def f(self, name: str) -> Any:
        """The fluent ``name``."""
        return self.fluents[name]

    def variable(self, name: str, type_name: str) -> Any:
        """A quantified variable of type ``type_name``."""
        return Variable(name, self.types[type_name])


def initial_facts(scenario: Scenario) -> TaskFacts:
    """The task state at the start: every object on the table; an object under another is blocked."""
    return TaskFacts(blocked=stacked_pairs(scenario))


def build_problem(scenario: Scenario, facts: TaskFacts | None = None) -> TaskModel:
    """Return the UP problem for ``scenario``, starting from ``facts`` (default: :func:`initial_facts`)."""
    facts = facts if facts is not None else initial_facts(scenario)
    movable = UserType("movable")
    container = UserType("container")
    surface = UserType("surface")
    tool = UserType("tool")

    on_table = Fluent("on_table", BoolType(), o=movable, t=surface)
    in_bin = Fluent("in_bin", BoolType(), o=movable, b=container)
    placed = Fluent("placed", BoolType(), o=movable)
    ready = Fluent("ready", BoolType(), o=movable)
    holding = Fluent("holding", BoolType(), g=tool, o=movable)
    hand_empty = Fluent("hand_empty", BoolType(), g=tool)
    can_grasp = Fluent("can_grasp", BoolType(), g=tool, o=movable)
    can_wipe = Fluent("can_wipe", BoolType(), s=tool, t=surface)
    depends = Fluent("depends", BoolType(), o=movable, d=movable)
    blocked = Fluent("blocked", BoolType(), o=movable, by=movable)
    needs_clearing = Fluent("needs_clearing", BoolType(), o=movable, t=surface)
    wiping_allowed = Fluent("wiping_allowed", BoolType(), t=surface)
    dirty = Fluent("dirty", BoolType(), t=surface)
    clean = Fluent("clean", BoolType(), t=surface)

    problem = SparseProblem(scenario.name)
    for fl in (
        on_table,
        in_bin,
        placed,
        ready,
        holding,
        hand_empty,
        can_grasp,
        can_wipe,
        depends,
        blocked,
        needs_clearing,
        wiping_allowed,
        dirty,
        clean,
    ):
        problem.add_fluent(fl, default_initial_value=False)
    encoding = Encoding(
        {ty.name: ty for ty in (movable, container, surface, tool)}, {fl.name: fl for fl in problem.fluents}
    )
    for spec in ACTIONS.values():  # every action as the action table declares it
        action = InstantaneousAction(spec.name.value, **{p: encoding.types[ty] for p, ty in spec.parameters})
        spec.define(encoding, action)
        problem.add_action(action)

    objs: dict[str, upm.Object] = {}
    table_obj = Object(scenario.table.name, surface)
    objs[scenario.table.name] = table_obj
    gripper = Object(scenario.tools.gripper, tool)
    sponge = Object(scenario.tools.sponge.name, tool)
    objs[gripper.name] = gripper
    objs[sponge.name] = sponge
    for bin_spec in scenario.bins:
        objs[bin_spec.name] = Object(bin_spec.name, container)
    for obj in scenario.objects:
        objs[obj.name] = Object(obj.name, movable)
    problem.add_objects(objs.values())

    problem.set_initial_value(can_wipe(sponge, table_obj), True)
    problem.set_initial_value(hand_empty(gripper), facts.holding is None)
    clear_first = set(scenario.wipe_after())
    for obj in scenario.objects:
        o_ = objs[obj.name]
        problem.set_initial_value(can_grasp(gripper, o_), True)
        done = obj.name in facts.in_bin
        if done:
            problem.set_initial_value(in_bin(o_, objs[facts.in_bin[obj.name]]), True)
            problem.set_initial_value(placed(o_), True)
        elif facts.holding == obj.name:
            problem.set_initial_value(holding(gripper, o_), True)
        else:
            problem.set_initial_value(on_table(o_, table_obj), True)
        problem.set_initial_value(ready(o_), not obj.after or obj.name in facts.ready)
        for dep in obj.after:
            problem.set_initial_value(depends(o_, objs[dep]), True)
        if obj.name in clear_first:
            problem.set_initial_value(needs_clearing(o_, table_obj), True)
    for obj_name, blocker in sorted(facts.blocked):
        problem.set_initial_value(blocked(objs[obj_name], objs[blocker]), True)
    problem.set_initial_value(wiping_allowed(table_obj), facts.wiping_allowed)
    problem.set_initial_value(dirty(table_obj), not facts.clean)
    problem.set_initial_value(clean(table_obj), facts.clean)

    for obj_name, bin_name in scenario.goals.in_bin.items():
        problem.add_goal(in_bin(objs[obj_name], objs[bin_name]))
    if scenario.goals.clean is not None:
        problem.add_goal(clean(table_obj))
    fluents = {f.name: f for f in problem.fluents}
    return TaskModel(problem=problem, objects=objs, fluents=fluents, facts=facts)


__all__ = ["TaskFacts", "TaskModel", "build_problem", "initial_facts"]
