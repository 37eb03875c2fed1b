"""Between geometry and the task planner: symbolic effects, facts observed in simulation, failure facts.

This is the planner-independent interface of Srivastava et al. (ICRA 2014, "Combined task and motion
planning through an extensible planner-independent interface layer"): a motion failure is explained in
geometry and turned into a predicate the task planner understands (``blocked(tray2, mug)``), and what the
simulation shows after an action replaces what the plan expected, so the next plan starts from the truth.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from tamp_cli.execution.verify import Relation, locate
from tamp_cli.motion.context import MotionFailure
from tamp_cli.scenario.model import Scenario
from tamp_cli.task.actions import spec_of
from tamp_cli.task.domain import TaskFacts
from tamp_cli.task.solve import TaskAction
from tamp_cli.world.world import World

#: Coverage above which the table counts as clean when observed.
CLEAN_COVERAGE = 0.95


def apply_effects(facts: TaskFacts, action: TaskAction) -> TaskFacts:
    """The facts after ``action`` as the task plan expects them (the action table's effect)."""
    return spec_of(action.name).effect(facts, action.args)


@dataclass(frozen=True)
class Observation:
    """What the simulation shows: object placements and the task facts they imply.

    Attributes:
        facts: the observed facts (ordering releases and blocked pairs kept from before).
        where: one phrase per object, e.g. ``tray2 is on table1 at (0.55, 0.07, 0.60)``.
        lost: objects that left the reachable workspace (on the floor).
    """

    facts: TaskFacts
    where: dict[str, str]
    lost: tuple[str, ...]


def observe(
    world: World, scenario: Scenario, previous: TaskFacts, held: str | None, coverage: float, wiped: bool
) -> Observation:
    """Read the task state off the execution world.

    Args:
        previous: the facts before (keeps ``ready``, ``blocked`` and ``wiping_allowed``).
        held: the object the gripper holds in the simulation.
        coverage: wiped fraction of the wipe area so far.
        wiped: a wipe has been executed.
    """
    in_bin: dict[str, str] = {}
    where: dict[str, str] = {}
    lost: list[str] = []
    holding = None
    for obj in scenario.objects:
        place = locate(world, scenario, obj.name, held=held)
        where[obj.name] = place.describe()
        if place.relation is Relation.IN_BIN and place.support is not None:
            in_bin[obj.name] = place.support
        elif place.relation is Relation.IN_HAND:
            holding = obj.name
        elif place.relation is Relation.ON_FLOOR:
            lost.append(obj.name)
    clean = wiped and coverage >= CLEAN_COVERAGE
    facts = TaskFacts(
        in_bin=in_bin,
        holding=holding,
        ready=previous.ready,
        blocked=previous.blocked,
        wiping_allowed=previous.wiping_allowed and all(n in in_bin for n in scenario.wipe_after()),
        clean=clean,
    )
    return Observation(facts, where, tuple(lost))


def diverges(expected: TaskFacts, observed: TaskFacts) -> list[str]:
    """Differences that matter to the task planner, as readable lines (empty when none)."""
    out = []
    for obj in sorted(set(expected.in_bin) | set(observed.in_bin)):
        e, o = expected.in_bin.get(obj), observed.in_bin.get(obj)
        if e != o:
            out.append(f"{obj} expected in {e}, observed " + (f"in {o}" if o else "not in a bin"))
    if expected.holding != observed.holding:
        out.append(f"expected the hand to hold {expected.holding}, it holds {observed.holding}")
    if expected.clean and not observed.clean:
        out.append("the table was expected clean, but the wipe did not cover enough of it")
    return out


@dataclass(frozen=True)
class Explanation:
    """Why an action failed, in predicates: new ``blocked(object, blocker)`` pairs (may be empty)."""

    facts: TaskFacts
    added: tuple[str, ...]
    reason: str


def explain_failure(
    failure: MotionFailure, action: TaskAction, facts: TaskFacts, scenario: Scenario
) -> Explanation | None:
    """Turn a pick failure caused by other objects into ``blocked`` facts; None when geometry offers none.

    A blocker counts only while it is still on the table (not in a bin) and the pair is new: the same
    explanation twice would send the task planner round in circles.
    """
    grasps = spec_of(action.name).grasps
    if grasps is None or not failure.blockers:
        return None
    target = grasps(action.args)
    movable = {o.name for o in scenario.objects}
    if target not in movable:
        return None
    new = [
        (target, b)
        for b in failure.blockers
        if b in movable and b not in facts.in_bin and b != target and (target, b) not in facts.blocked
    ]
    if not new:
        return None
    added = tuple(f"blocked({t}, {b})" for t, b in new)
    return Explanation(
        replace(facts, blocked=facts.blocked | frozenset(new)),
        added,
        f"{', '.join(b for _, b in new)} in the way of {target}",
    )
