"""Names that the task encoding (:mod:`tamp_cli.task.domain`) gives to its own symbols.

Unified Planning keeps types, fluents, actions and objects in one namespace, so a table, bin, object or
tool named like one of them cannot enter the task problem. The loader refuses such names with the
reason. They are listed here, not imported from the domain, so that ``tamp validate`` does not import
Unified Planning; a test builds the domain and checks that this list is exactly its names.
"""

from __future__ import annotations

#: Kind of each name of the encoding, for the error message.
ENCODING_NAMES: dict[str, str] = {
    # types
    "movable": "type",
    "container": "type",
    "surface": "type",
    "tool": "type",
    # fluents
    "on_table": "fluent",
    "in_bin": "fluent",
    "placed": "fluent",
    "ready": "fluent",
    "holding": "fluent",
    "hand_empty": "fluent",
    "can_grasp": "fluent",
    "can_wipe": "fluent",
    "depends": "fluent",
    "blocked": "fluent",
    "needs_clearing": "fluent",
    "wiping_allowed": "fluent",
    "dirty": "fluent",
    "clean": "fluent",
    # actions
    "pick": "action",
    "place": "action",
    "allow_next_pick": "action",
    "allow_wiping": "action",
    "wipe": "action",
}


def reserved_reason(name: str) -> str | None:
    """Why ``name`` cannot name a body (``"the task encoding's action 'pick'"``), or None when it can."""
    kind = ENCODING_NAMES.get(name)
    return None if kind is None else f"the task encoding's {kind} {name!r}"
