"""Read a scenario file and parse its YAML within fixed limits, so that no file can hang or crash tamp.

What is refused, each with one line that names the file (and line):

* anything that is not a regular file (a folder, a FIFO, a device), names the OS cannot open, files
  over :data:`~tamp_cli.scenario.limits.MAX_FILE_BYTES`, text that is not UTF-8;
* YAML syntax errors, characters YAML does not allow (NUL, bell, escape, ...), several documents;
* tags other than YAML's core ones (``!!python/object``, ``!local``, ``!<verbatim>``, ``!!binary``,
  ``!!timestamp``, ...): ``yaml.safe_load`` refuses most of them too, but as an internal error;
* nesting deeper than :data:`~tamp_cli.scenario.limits.MAX_DEPTH`, aliases that contain themselves,
  documents over :data:`~tamp_cli.scenario.limits.MAX_NODES` nodes once aliases are expanded (the
  "billion laughs" bomb: a few kilobytes that expand to gigabytes);
* mapping keys that are lists or mappings (``? [a, b]``), duplicate keys, numbers longer than
  :data:`~tamp_cli.scenario.limits.MAX_NUMBER_CHARS` characters.

Every walk over the document is iterative, and each node is visited once however many aliases point
at it, so the cost is linear in the file's size. Dates and ``=`` are read as plain text (PyYAML would
turn ``2024-02-30`` into a crash and ``=`` into an unconstructible value): the format has neither.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import yaml

from tamp_cli.errors import ScenarioError, clip, echo, escape
from tamp_cli.scenario import limits

_Loader: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_CORE = "tag:yaml.org,2002:"
#: Tags a file may write explicitly (``!!str 007``): YAML's core schema, plus ``!`` (plain text).
ALLOWED_TAGS = frozenset({"!", *(_CORE + t for t in ("str", "int", "float", "bool", "null", "seq", "map"))})
_NUMBER_TAGS = frozenset({_CORE + "int", _CORE + "float"})


class ScenarioYamlLoader(_Loader):  # type: ignore[misc,valid-type]
    """PyYAML's safe loader without the implicit ``!!timestamp`` and ``!!value`` types."""

    yaml_implicit_resolvers: ClassVar[dict[Any, list[tuple[str, Any]]]] = {
        first: [(tag, rx) for tag, rx in resolvers if tag not in (_CORE + "timestamp", _CORE + "value")]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }


@dataclass(frozen=True)
class Document:
    """A parsed scenario file.

    Attributes:
        label: the file name as messages show it (escaped, one line).
        root: the composed node tree, for line numbers (None for an empty file).
        data: the constructed Python value.
    """

    label: str
    root: yaml.Node | None
    data: Any


def display_path(path: Path | str) -> str:
    """A file name as messages show it: escaped and at most about 200 characters."""
    return clip(escape(str(path)), 200)


def read_document(path: Path) -> Document:
    """Read and parse ``path`` within the limits.

    Raises:
        ScenarioError: see the module docstring.
    """
    label = display_path(path)
    text = _read_text(path, label)
    _scan_events(text, label)
    root = _compose(text, label)
    if root is not None:
        _check_nodes(root, label)
    return Document(label=label, root=root, data=_construct(root, label))


def _read_text(path: Path, label: str) -> str:
    """The file's text. Opened without blocking, so a FIFO is refused instead of waited on."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ScenarioError(f"{label}: no such file") from None
    except IsADirectoryError:
        raise ScenarioError(f"{label}: is a folder, expected a scenario YAML file") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the name
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ScenarioError(f"{label}: cannot open ({escape(reason)})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise ScenarioError(f"{label}: is a folder, expected a scenario YAML file")
        if not stat.S_ISREG(info.st_mode):
            raise ScenarioError(f"{label}: is not a regular file (a FIFO, socket or device); give a YAML file")
        if info.st_size > limits.MAX_FILE_BYTES:
            raise ScenarioError(
                f"{label}: the file has {info.st_size} bytes; scenario files have at most {limits.MAX_FILE_BYTES}"
            )
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=True) as handle:
            fd = -1
            raw = handle.read(limits.MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{label}: cannot read ({escape(exc.strerror or str(exc))})") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(raw) > limits.MAX_FILE_BYTES:  # it grew after the size check, or reports no size (/proc)
        raise ScenarioError(f"{label}: the file has more than {limits.MAX_FILE_BYTES} bytes, the limit")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError(
            f"{label}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})"
        ) from None


def _syntax_error(label: str, exc: yaml.YAMLError, text: str) -> ScenarioError:
    """One line for any PyYAML error: ``FILE:LINE:COLUMN: YAML syntax error: problem``."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = f"{label}:{mark.line + 1}:{mark.column + 1}" if mark else label
        problem = exc.problem or exc.context or "invalid YAML"
        return ScenarioError(f"{where}: YAML syntax error: {escape(problem)}")
    if isinstance(exc, yaml.reader.ReaderError):
        position = min(max(int(exc.position), 0), len(text))
        line = text.count("\n", 0, position) + 1
        column = position - (text.rfind("\n", 0, position) + 1) + 1
        char = exc.character if isinstance(exc.character, int) else ord(str(exc.character)[:1] or "?")
        return ScenarioError(
            f"{label}:{line}:{column}: YAML syntax error: character U+{char:04X} is not allowed in YAML "
            f"(control characters other than tab and newline)"
        )
    return ScenarioError(f"{label}: YAML syntax error: {escape(str(exc))}")


def _scan_events(text: str, label: str) -> None:
    """One pass over the parser's events (iterative): depth, tags, anchors and expanded size."""
    depth = 0
    expanded = 0  # nodes so far, every alias counted as the size of what it points at
    open_sizes: list[int] = []  # expanded size of each open collection so far
    open_anchors: list[str | None] = []
    sizes: dict[str, int] = {}  # anchor -> expanded size of its node
    try:
        for event in yaml.parse(text, Loader=ScenarioYamlLoader):
            if isinstance(event, yaml.NodeEvent) and not isinstance(event, yaml.AliasEvent):
                tag = getattr(event, "tag", None)
                if tag is not None and tag not in ALLOWED_TAGS:
                    raise ScenarioError(
                        f"{_at(label, event)}: YAML tag {echo(tag)} is not allowed; a scenario holds plain "
                        "text, numbers, booleans, lists and mappings"
                    )
            if isinstance(event, yaml.AliasEvent):
                anchor = event.anchor
                if anchor in open_anchors:
                    raise ScenarioError(f"{_at(label, event)}: alias *{echo(anchor)[1:-1]} refers to itself")
                if anchor not in sizes:
                    raise ScenarioError(f"{_at(label, event)}: alias *{echo(anchor)[1:-1]} has no anchor before it")
                size = sizes[anchor]
            elif isinstance(event, yaml.ScalarEvent):
                size = 1
                if event.anchor is not None:
                    sizes[event.anchor] = 1
            elif isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > limits.MAX_DEPTH:
                    raise ScenarioError(
                        f"{_at(label, event)}: lists and mappings nest deeper than {limits.MAX_DEPTH} levels"
                    )
                open_sizes.append(1)
                open_anchors.append(event.anchor)
                continue
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
                size = open_sizes.pop()
                anchor = open_anchors.pop()
                if anchor is not None:
                    sizes[anchor] = size
                if open_sizes:
                    open_sizes[-1] += size
                else:
                    expanded = max(expanded, size)
                continue
            else:
                continue
            if open_sizes:
                open_sizes[-1] += size
            expanded = max(expanded, size, sum(open_sizes))
            if expanded > limits.MAX_NODES:
                raise ScenarioError(
                    f"{_at(label, event)}: the document expands to more than {limits.MAX_NODES} nodes "
                    "(aliases count as copies of what they point at)"
                )
    except yaml.YAMLError as exc:
        raise _syntax_error(label, exc, text) from None


def _at(label: str, event: yaml.Event) -> str:
    mark = event.start_mark
    return f"{label}:{mark.line + 1}" if mark is not None else label


def _compose(text: str, label: str) -> yaml.Node | None:
    try:
        node: yaml.Node | None = yaml.compose(text, Loader=ScenarioYamlLoader)
    except yaml.YAMLError as exc:
        raise _syntax_error(label, exc, text) from None
    return node


def _check_nodes(root: yaml.Node, label: str) -> None:
    """Keys are scalars and unique in each mapping; numbers are short. Iterative, each node once."""
    seen: set[int] = set()
    stack: list[yaml.Node] = [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode):
            first_line: dict[str, int] = {}
            for key, value in node.value:
                line = key.start_mark.line + 1
                if not isinstance(key, yaml.ScalarNode):
                    kind = "list" if isinstance(key, yaml.SequenceNode) else "mapping"
                    raise ScenarioError(f"{label}:{line}: a mapping key must be plain text, not a {kind}")
                name = str(key.value)
                if name in first_line and key.tag != _CORE + "merge":
                    raise ScenarioError(
                        f"{label}:{line}: duplicate key {echo(name)} (first given on line {first_line[name]})"
                    )
                first_line[name] = line
                stack.append(key)
                stack.append(value)
        elif isinstance(node, yaml.SequenceNode):
            stack.extend(node.value)
        elif node.tag in _NUMBER_TAGS and len(str(node.value)) > limits.MAX_NUMBER_CHARS:
            raise ScenarioError(
                f"{label}:{node.start_mark.line + 1}: a number of {len(str(node.value))} characters; "
                f"numbers have at most {limits.MAX_NUMBER_CHARS}"
            )


def _construct(root: yaml.Node | None, label: str) -> Any:
    if root is None:
        return None
    loader = ScenarioYamlLoader("")
    try:
        return loader.construct_document(root)
    except yaml.YAMLError as exc:
        raise _syntax_error(label, exc, "") from None
    except (ValueError, TypeError, OverflowError) as exc:  # a scalar PyYAML resolved but cannot build
        raise ScenarioError(f"{label}: cannot read a value ({escape(str(exc))})") from None
    finally:
        loader.dispose()
