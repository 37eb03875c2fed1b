"""Read a YAML file and walk it with a cursor that knows where it is, for one-line located errors.

Every error is an :class:`~tamp_cli.errors.InputError` of the form
``FILE:LINE: key -> path -> 3 -> type: what is wrong``, like the scenario loader's.
"""

from __future__ import annotations

import math
import re
from collections.abc import Collection, Iterator
from pathlib import Path
from typing import Any, NoReturn

import yaml

from tamp_cli.errors import InputError

# libyaml is ~8x faster; MotionBenchMaker sets are hundreds of files.
_Loader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

# PyYAML follows YAML 1.1, which reads `1e-05` (no dot) as a string; ROS tools write such numbers.
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")

Key = str | int


class Document:
    """A parsed YAML file: its path, node tree (for line numbers) and plain data."""

    def __init__(self, path: Path, root: yaml.Node | None, data: Any) -> None:
        self.path = path
        self.root = root
        self.data = data

    def line(self, loc: tuple[Key, ...]) -> int | None:
        """1-based line of the deepest node reached along ``loc`` (None for an empty file)."""
        node = self.root
        for key in loc:
            child: yaml.Node | None = None
            if isinstance(node, yaml.MappingNode):
                child = next((v for k, v in node.value if getattr(k, "value", None) == str(key)), None)
            elif isinstance(node, yaml.SequenceNode) and isinstance(key, int) and key < len(node.value):
                child = node.value[key]
            if child is None:
                break
            node = child
        return None if node is None else int(node.start_mark.line) + 1

    def where(self, loc: tuple[Key, ...]) -> str:
        """``FILE:LINE: key -> path`` for messages."""
        line = self.line(loc)
        at = f"{self.path}:{line}" if line is not None else str(self.path)
        return f"{at}: {' -> '.join(str(k) for k in loc) if loc else '(top level)'}"


def read_document(path: Path | str, what: str) -> Document:
    """Read and parse the YAML file at ``path``; ``what`` names the expected content in messages.

    Raises:
        InputError: the file is missing, unreadable, not YAML, or not a mapping at the top level.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file (expected {what})")
    if path.is_dir():
        raise InputError(f"{path}: is a folder, expected {what}")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read ({exc})") from exc
    loader = _Loader(text)
    try:
        root = loader.get_single_node()
        data = loader.construct_document(root) if root is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        at = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.problem and exc.context and exc.context_mark is not None:  # where the construct began
            problem += f" ({exc.context} at line {exc.context_mark.line + 1})"
        raise InputError(f"{at}: YAML syntax error: {problem}") from exc
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: YAML error: {' '.join(str(exc).split())}") from exc
    finally:
        loader.dispose()
    doc = Document(path, root, data)
    _reject_duplicate_keys(doc, root, ())
    if not isinstance(data, dict):
        Field(doc, data, ()).fail(f"expected a mapping (a {what}), got {_kind(data)}")
    return doc


def _reject_duplicate_keys(doc: Document, node: yaml.Node | None, loc: tuple[Key, ...]) -> None:
    """PyYAML keeps the last of two equal keys silently; a repeated key is almost always a mistake."""
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for key_node, value_node in node.value:
            key = str(key_node.value)
            if key in seen:
                line = int(key_node.start_mark.line) + 1
                raise InputError(f"{doc.path}:{line}: {' -> '.join(str(k) for k in (*loc, key))}: duplicate key")
            seen.add(key)
            _reject_duplicate_keys(doc, value_node, (*loc, key))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _reject_duplicate_keys(doc, item, (*loc, i))


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (empty)"
    if isinstance(value, bool):
        return f"a boolean ({value})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, str):
        return f"the text {value!r}"
    return f"{type(value).__name__} {value!r}"


class Field:
    """A value inside a :class:`Document` and the key path that leads to it."""

    __slots__ = ("doc", "loc", "value")

    def __init__(self, doc: Document, value: Any, loc: tuple[Key, ...]) -> None:
        self.doc = doc
        self.value = value
        self.loc = loc

    def fail(self, message: str) -> NoReturn:
        """Raise an :class:`InputError` located at this field."""
        raise InputError(f"{self.doc.where(self.loc)}: {message}")

    # --- mappings -------------------------------------------------------------------------------------

    def _mapping(self) -> dict[Any, Any]:
        if not isinstance(self.value, dict):
            self.fail(f"expected a mapping, got {_kind(self.value)}")
        return self.value

    def check_keys(self, known: Collection[str], message: str) -> None:
        """Reject keys that are not in ``known`` (``message`` names the MoveIt type)."""
        for key in self._mapping():
            if key not in known:
                Field(self.doc, None, (*self.loc, str(key))).fail(
                    f"unknown field of {message} (known: {', '.join(sorted(known))})"
                )

    def has(self, key: str) -> bool:
        """True if this mapping has ``key``."""
        return key in self._mapping()

    def get(self, key: str) -> Field:
        """The required field ``key`` of this mapping."""
        mapping = self._mapping()
        if key not in mapping:
            Field(self.doc, None, (*self.loc, key)).fail("required field is missing")
        return Field(self.doc, mapping[key], (*self.loc, key))

    def opt(self, key: str) -> Field | None:
        """The optional field ``key`` of this mapping (None if absent or null)."""
        mapping = self._mapping()
        if mapping.get(key) is None:
            return None
        return Field(self.doc, mapping[key], (*self.loc, key))

    # --- sequences ------------------------------------------------------------------------------------

    def items(self) -> Iterator[Field]:
        """The elements of this list."""
        if not isinstance(self.value, list):
            self.fail(f"expected a list, got {_kind(self.value)}")
        for i, item in enumerate(self.value):
            yield Field(self.doc, item, (*self.loc, i))

    def length(self) -> int:
        """Number of elements of this list."""
        if not isinstance(self.value, list):
            self.fail(f"expected a list, got {_kind(self.value)}")
        return len(self.value)

    def numbers(self, count: int | None = None, what: str = "") -> tuple[float, ...]:
        """This list as finite floats; ``count`` (if given) is the required length, ``what`` explains it."""
        n = self.length()
        if count is not None and n != count:
            self.fail(f"expected {count} values{f' ({what})' if what else ''}, got {n}")
        return tuple(item.number() for item in self.items())

    def strings(self) -> tuple[str, ...]:
        """This list as strings."""
        return tuple(item.string() for item in self.items())

    # --- scalars --------------------------------------------------------------------------------------

    def number(self) -> float:
        """This value as a finite float (YAML 1.1 exponent-only strings such as ``1e-05`` accepted)."""
        value = self.value
        if isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
            value = float(value)
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(f"expected a number, got {_kind(value)}")
        if not math.isfinite(value):
            self.fail(f"expected a finite number, got {value}")
        return float(value)

    def integer(self) -> int:
        """This value as an int."""
        if isinstance(self.value, bool) or not isinstance(self.value, int):
            self.fail(f"expected an integer, got {_kind(self.value)}")
        return self.value

    def string(self) -> str:
        """This value as a string."""
        if not isinstance(self.value, str):
            self.fail(f"expected a string, got {_kind(self.value)}")
        return self.value

    def boolean(self) -> bool:
        """This value as a real YAML boolean (the strings ``"False"``/``"True"`` are rejected)."""
        if not isinstance(self.value, bool):
            self.fail(f"expected true or false, got {_kind(self.value)}")
        return self.value
