"""Load a scenario file: YAML -> pydantic model -> semantic checks, with errors that name the place.

Every error is a :class:`~tamp_cli.errors.ScenarioError` whose message starts with
``FILE:LINE: key -> path:`` so that editors can jump to it.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from tamp_cli.errors import ScenarioError, clip, echo, escape
from tamp_cli.scenario.checks import check_scenario
from tamp_cli.scenario.document import read_document
from tamp_cli.scenario.model import Scenario, ValidationContext
from tamp_cli.scenario.startcheck import check_start

log = logging.getLogger(__name__)


def load_scenario(path: Path | str) -> Scenario:
    """Read, validate and check the scenario at ``path``.

    Raises:
        ScenarioError: the file is missing, unreadable or not a regular file, is over a limit of
            :mod:`~tamp_cli.scenario.limits`, is not valid YAML, violates the schema or a range,
            references unknown names, has cyclic ``after:`` or ``rests_on:`` constraints, or has
            impossible geometry.
    """
    path = Path(path)
    log.info("reading and checking the scenario %s", path)
    document = read_document(path)
    label, root = document.label, document.root
    if not isinstance(document.data, dict):
        raise ScenarioError(f"{label}: expected a mapping of scenario keys at the top level")
    try:
        scenario = Scenario.model_validate(document.data, context=ValidationContext(scenario_dir=path.parent))
    except ValidationError as exc:
        raise ScenarioError(_describe_validation_error(label, root, exc)) from exc
    locate = functools.partial(_locate, label, root)
    check_scenario(scenario, locate)
    check_start(scenario, locate)
    log.info(
        "scenario %r: %d object(s), %d bin(s), %d goal(s)", scenario.name, len(scenario.objects),
        len(scenario.bins), len(scenario.goals.in_bin) + (scenario.goals.clean is not None),
    )  # fmt: skip
    return scenario


def _node_at(root: yaml.Node | None, loc: Sequence[int | str]) -> yaml.Node | None:
    """Walk the node tree along a pydantic location; return the deepest node reached."""
    node = root
    for key in loc:
        if isinstance(node, yaml.MappingNode):
            child = next((v for k, v in node.value if getattr(k, "value", None) == str(key)), None)
            if child is None:
                key_node = next((k for k, _ in node.value if getattr(k, "value", None) == str(key)), None)
                return key_node or node
            node = child
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            node = node.value[key]
        else:
            return node
    return node


def _key_path(loc: Sequence[int | str], root: yaml.Node | None) -> str:
    """Render a location as ``objects -> 2 (mug) -> pose``; list items show their ``name``."""
    parts: list[str] = []
    node = root
    for key in loc:
        label = _shown_key(key)
        if isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            node = node.value[key]
            name = _mapping_value(node, "name")
            if name:
                label = f"{key} ({_shown_key(name)})"
        elif isinstance(node, yaml.MappingNode):
            node = next((v for k, v in node.value if getattr(k, "value", None) == str(key)), None)
        else:
            node = None
        parts.append(label)
    return " -> ".join(parts) if parts else "(top level)"


def _shown_key(key: int | str) -> str:
    """A key or name from the file, as a key path shows it: escaped, at most 60 characters."""
    return clip(escape(str(key)), 60)


def _mapping_value(node: yaml.Node | None, key: str) -> str | None:
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            if getattr(k, "value", None) == key and isinstance(v, yaml.ScalarNode):
                return str(v.value)
    return None


def _locate(label: str, root: yaml.Node | None, loc: Sequence[int | str]) -> str:
    """``FILE:LINE: key path`` for a location in the scenario (``label`` is the file as messages show it)."""
    node = _node_at(root, loc)
    line = f":{node.start_mark.line + 1}" if node is not None else ""
    return f"{label}{line}: {_key_path(loc, root)}"


def _describe_validation_error(label: str, root: yaml.Node | None, exc: ValidationError) -> str:
    """One line for the first schema error (and a count of the others)."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    # A failed list item also makes its parent list fail (e.g. "too short"): count only other places.
    errors = [e for e in errors if e is first or tuple(e["loc"]) != tuple(first["loc"])[: len(e["loc"])]]
    loc = _clean_loc(first["loc"])
    message = _message(first)
    extra = f" (and {len(errors) - 1} more error{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
    return f"{_locate(label, root, loc)}: {message}{extra}"


def _clean_loc(loc: Sequence[int | str]) -> list[int | str]:
    """Drop pydantic's union-tag segments (e.g. ``box``) that are not keys of the file."""
    cleaned: list[int | str] = []
    for i, part in enumerate(loc):
        if i > 0 and loc[i - 1] == "shape" and part in ("box", "cylinder", "urdf"):
            continue
        if i > 1 and loc[i - 2] == "faults" and part in ("slip", "release_offset"):
            continue
        if isinstance(part, str) and part.startswith("function-"):
            continue
        cleaned.append(part)
    return cleaned


def _message(error: Any) -> str:
    kind = error["type"]
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; `tamp schema` lists the valid keys)"
    if kind == "missing" and isinstance(error["loc"][-1], int):
        return f"too few values: item {error['loc'][-1]} is missing"
    if kind == "missing":
        return "required key is missing"
    if kind == "literal_error":
        expected = error.get("ctx", {}).get("expected", "")
        return f"invalid value {echo(error.get('input'))}; expected {expected}"
    if kind == "union_tag_invalid":
        expected = error.get("ctx", {}).get("expected_tags", "")
        return f"unknown shape kind {echo(error.get('ctx', {}).get('tag'))}; expected one of {expected}"
    if kind == "union_tag_not_found":
        return "missing `kind:` (one of 'box', 'cylinder', 'urdf')"
    msg = str(error["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if "input" not in error or kind == "value_error":
        return msg
    value = error.get("input")
    return f"{msg} (got {echo(value)}{_text_number_hint(value)})"


def _text_number_hint(value: Any) -> str:
    """For text that reads as a number elsewhere: PyYAML takes ``1e5`` as text (YAML 1.1 wants ``1.0e5``)."""
    if not isinstance(value, str) or len(value) > 40:
        return ""
    try:
        number = float(value)
    except ValueError:
        return ""
    if value.strip() != value:
        return ""
    mantissa, e, exponent = repr(number).partition("e")
    if e and "." not in mantissa:
        mantissa += ".0"  # YAML 1.1 floats need a point and a signed exponent: 1.0e+308
    return f", which YAML reads as text; write {mantissa}{e}{exponent} for a number"
