"""Steps that hit something: marked ``collided`` after execution (docs/safety.md, "The audit").

A step is executed and its task-level effects observed before the audit runs, so a collision that did
not change the facts (a held box pressed into the table on its way to the bin) leaves it ``ok``.
:func:`mark_collided` then marks every such ``ok`` step whose segments the audit found penetrating deeper
than the tolerance where the ACM allowed nothing, or whose unplanned contacts pushed harder than
:data:`HARD_CONTACT_N`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from tamp_cli.execution.audit import AuditPair
from tamp_cli.execution.contacts import ContactEvent
from tamp_cli.run.events import StepStatus
from tamp_cli.run.report import ActionReport

#: An unplanned contact pushing harder than this [N] marks its step: the grip force of one Panda finger
#: (the URDF's effort limit, ``ExecutionSettings.finger_force_n``). A brush of a neighbour stays below it
#: (0.3 N measured); the box pressed into the table in the scene that motivated this pushed with 222 N.
HARD_CONTACT_N = 20.0


def mark_collided(
    steps: Mapping[int, ActionReport], unallowed: Sequence[AuditPair], contacts: Sequence[ContactEvent]
) -> list[ActionReport]:
    """Mark each ``ok`` step (``steps``: by executed segment position) with an unallowed penetration or a hard
    unplanned contact as ``collided``, its message saying what; returns the steps marked."""
    why: dict[int, tuple[ActionReport, list[str]]] = {}
    for pair in unallowed:
        entry = steps.get(pair.segment_index)
        if entry is not None:
            why.setdefault(id(entry), (entry, []))[1].append(
                f"{pair.part} {pair.deepest_m * 1000:.2f} mm into {pair.other} during {pair.label}"
            )
    for event in contacts:
        entry = steps.get(event.segment_index)
        if entry is not None and event.max_normal_force_n > HARD_CONTACT_N:
            why.setdefault(id(entry), (entry, []))[1].append(
                f"{event.robot_part} pushed {event.other} with {event.max_normal_force_n:.0f} N during {event.label}"
            )
    marked = []
    for entry, reasons in why.values():
        if entry.status is StepStatus.OK:
            entry.status, entry.message = StepStatus.COLLIDED, "; ".join(reasons)
            marked.append(entry)
    return marked
