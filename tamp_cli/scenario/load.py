"""Load a scenario file: YAML -> pydantic model -> semantic checks, with errors that name the place.

Every error is a :class:`~tamp_cli.errors.ScenarioError` whose message starts with
``FILE:LINE: key -> path:`` so that editors can jump to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from tamp_cli.errors import ScenarioError
from tamp_cli.scenario.checks import check_scenario
from tamp_cli.scenario.model import Scenario


def load_scenario(path: Path | str) -> Scenario:
    """Read, validate and check the scenario at ``path``.

    Raises:
        ScenarioError: the file is missing or unreadable, is not valid YAML, violates the schema,
            references unknown names, has cyclic ``after:`` constraints, or has impossible geometry.
    """
    path = Path(path)
    text = _read(path)
    root = _compose(path, text)
    data = yaml.safe_load(text)
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: expected a mapping of scenario keys at the top level")
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_describe_validation_error(path, root, exc)) from exc
    check_scenario(scenario, lambda loc: _locate(path, root, loc))
    return scenario


def _read(path: Path) -> str:
    if not path.exists():
        raise ScenarioError(f"{path}: no such file")
    if path.is_dir():
        raise ScenarioError(f"{path}: is a folder, expected a scenario YAML file")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read ({exc})") from exc


def _compose(path: Path, text: str) -> yaml.Node | None:
    """Parse to a node tree (for line numbers); YAML syntax errors name their line and column."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError(f"{where}: YAML syntax error: {problem}") from exc
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: YAML error: {exc}") from exc
    if root is not None:
        _reject_duplicate_keys(path, root)
    return root


def _reject_duplicate_keys(path: Path, node: yaml.Node) -> None:
    """PyYAML silently keeps the last of two equal keys; a scenario must not say a thing twice."""
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key, value in node.value:
            name = str(getattr(key, "value", ""))
            if name in seen:
                raise ScenarioError(
                    f"{path}:{key.start_mark.line + 1}: duplicate key {name!r} (first given on line {seen[name]})"
                )
            seen[name] = key.start_mark.line + 1
            _reject_duplicate_keys(path, value)
    elif isinstance(node, yaml.SequenceNode):
        for item in node.value:
            _reject_duplicate_keys(path, item)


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
        label = str(key)
        if isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
            node = node.value[key]
            name = _mapping_value(node, "name")
            if name:
                label = f"{key} ({name})"
        elif isinstance(node, yaml.MappingNode):
            node = next((v for k, v in node.value if getattr(k, "value", None) == str(key)), None)
        else:
            node = None
        parts.append(label)
    return " -> ".join(parts) if parts else "(top level)"


def _mapping_value(node: yaml.Node | None, key: str) -> str | None:
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            if getattr(k, "value", None) == key and isinstance(v, yaml.ScalarNode):
                return str(v.value)
    return None


def _locate(path: Path, root: yaml.Node | None, loc: Sequence[int | str]) -> str:
    """``FILE:LINE: key path`` for a location in the scenario."""
    node = _node_at(root, loc)
    line = f":{node.start_mark.line + 1}" if node is not None else ""
    return f"{path}{line}: {_key_path(loc, root)}"


def _describe_validation_error(path: Path, root: yaml.Node | None, exc: ValidationError) -> str:
    """One line for the first schema error (and a count of the others)."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    # A failed list item also makes its parent list fail (e.g. "too short"): count only other places.
    errors = [e for e in errors if e is first or tuple(e["loc"]) != tuple(first["loc"])[: len(e["loc"])]]
    loc = _clean_loc(first["loc"])
    message = _message(first)
    extra = f" (and {len(errors) - 1} more error{'s' if len(errors) > 2 else ''})" if len(errors) > 1 else ""
    return f"{_locate(path, root, loc)}: {message}{extra}"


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
        return f"invalid value {error.get('input')!r}; expected {expected}"
    if kind == "union_tag_invalid":
        expected = error.get("ctx", {}).get("expected_tags", "")
        return f"unknown shape kind {error.get('ctx', {}).get('tag')!r}; expected one of {expected}"
    if kind == "union_tag_not_found":
        return "missing `kind:` (one of 'box', 'cylinder', 'urdf')"
    msg = str(error["msg"])
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    return f"{msg} (got {error.get('input')!r})" if "input" in error and kind != "value_error" else msg
