"""Validated, frozen planner settings with declared ranges (the role of OMPL's ``declareParam``).

Every field of a settings dataclass is declared with :func:`setting`, which stores its allowed range and a
one-line doc in the field metadata. ``__post_init__`` checks each value against its declared type and range
and raises :class:`~planners.errors.PlannerSettingsError` with a message such as
``"`goal_bias` must be within [0, 1], got 1.5"``. :meth:`PlannerSettings.from_params` builds settings from
``--param name=value`` style strings and rejects unknown names, listing the valid ones.

Units: lengths are in radians of joint space (L2 norm over all joints), angles in radians.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

from planners.errors import PlannerSettingsError

__all__ = ["ParamInfo", "ParamValue", "PlannerSettings", "Range", "parse_bool", "setting"]

ParamValue = str | int | float | bool | None
_S = TypeVar("_S", bound="PlannerSettings")
_TRUE = frozenset({"1", "true", "yes", "on"})
_FALSE = frozenset({"0", "false", "no", "off"})
_NONE = frozenset({"none", "null", ""})


@dataclass(frozen=True)
class Range:
    """A closed or half-open interval ``[low, high]``; ``None`` bounds are unbounded."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        if self.low is not None and (value < self.low or (self.low_open and value == self.low)):
            return False
        return not (self.high is not None and (value > self.high or (self.high_open and value == self.high)))

    def __str__(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        return f"{left}{lo}, {hi}{right}"


@dataclass(frozen=True)
class ParamInfo:
    """Description of one planner parameter, as listed by :func:`planners.list_planners`."""

    name: str
    type: str  # "float", "int", "bool", optionally suffixed by " | None"
    default: ParamValue
    range: Range | None
    doc: str


def setting(
    default: ParamValue,
    doc: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> Any:
    """Declare a settings field with its default, its allowed range and a one-line doc."""
    rng = None if low is None and high is None else Range(low, high, low_open, high_open)
    return dataclasses.field(default=default, metadata={"range": rng, "doc": doc})


def parse_bool(name: str, text: str) -> bool:
    """Parse ``true/false/1/0/yes/no/on/off`` (case-insensitive)."""
    low = text.strip().lower()
    if low in _TRUE:
        return True
    if low in _FALSE:
        return False
    raise PlannerSettingsError(f"`{name}` must be a boolean (true/false), got {text!r}")


def _base_type(hint: Any) -> tuple[type, bool]:
    """Return ``(float|int|bool, optional)`` of a field type hint."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = (a for a in args if a is not type(None))
        return inner, True
    return hint, False


@dataclass(frozen=True)
class PlannerSettings:
    """Settings shared by every tamp planner. Subclasses add their own fields (all with defaults)."""

    range: float | None = setting(
        None,
        "maximum length of one tree edge [rad]; None = 0.2 x the space's maximum extent "
        "(OMPL's rule: 2.61 rad on the Panda)",
        low=0.0,
        low_open=True,
    )
    max_iterations: int | None = setting(
        None, "iteration budget (one sample per iteration); None = stop only on the termination condition", low=1
    )
    seed: int | None = setting(
        None, "seed of the planner's numpy Generator; None = fresh entropy", low=0, high=2**63 - 1
    )
    connection_threshold: float | None = setting(
        None,
        "None = join the trees by the planner's own rule (greedy CONNECT, or the cheapest collision-free "
        "edge); a distance [rad] = the source project's rule: the other tree takes one step toward the new "
        "node, and the trees join (RRT*: the goal is reached) only within this distance, by a checked edge",
        low=0.0,
        low_open=True,
    )

    #: ``range = None`` resolves to this fraction of the space's maximum extent (OMPL's
    #: ``magic::MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION``) ...
    RANGE_FRACTION: ClassVar[float] = 0.2
    #: ... or, when set, to this many edge-checking resolutions (the star planners; see rrtstar.py).
    RANGE_CHECKS: ClassVar[int | None] = None
    _hints_cache: ClassVar[dict[type, dict[str, Any]]] = {}

    @classmethod
    def _hints(cls) -> dict[str, Any]:
        if cls not in PlannerSettings._hints_cache:
            PlannerSettings._hints_cache[cls] = typing.get_type_hints(cls)
        return PlannerSettings._hints_cache[cls]

    def __post_init__(self) -> None:
        hints = self._hints()
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            kind, optional = _base_type(hints[f.name])
            if value is None:
                if not optional:
                    raise PlannerSettingsError(f"`{f.name}` must not be None")
                continue
            if kind is bool:
                if not isinstance(value, bool):
                    raise PlannerSettingsError(f"`{f.name}` must be a boolean, got {value!r}")
                continue
            if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
                raise PlannerSettingsError(f"`{f.name}` must be an integer, got {value!r}")
            if kind is float:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise PlannerSettingsError(f"`{f.name}` must be a number, got {value!r}")
                if not math.isfinite(value):
                    raise PlannerSettingsError(f"`{f.name}` must be finite, got {value!r}")
                object.__setattr__(self, f.name, float(value))
            rng: Range | None = f.metadata.get("range")
            if rng is not None and not rng.contains(float(value)):
                raise PlannerSettingsError(f"`{f.name}` must be within {rng}, got {value!r}")
        self._check_consistency()

    def resolve_range(self, extent: float, resolution: float) -> float:
        """The edge length in use [rad]: ``range`` if set, else ``RANGE_CHECKS * resolution`` or
        ``RANGE_FRACTION * extent`` (``extent``: the space's maximum extent [rad]; ``resolution``: the
        checker's edge-checking resolution [rad])."""
        if self.range is not None:
            return self.range
        if self.RANGE_CHECKS is not None:
            return self.RANGE_CHECKS * resolution
        return self.RANGE_FRACTION * extent

    def _check_consistency(self) -> None:
        """Cross-field checks; subclasses override (and raise PlannerSettingsError)."""

    @classmethod
    def describe(cls) -> list[ParamInfo]:
        """One :class:`ParamInfo` per field, in declaration order."""
        hints = cls._hints()
        out = []
        for f in dataclasses.fields(cls):
            kind, optional = _base_type(hints[f.name])
            type_name = kind.__name__ + (" | None" if optional else "")
            default = typing.cast(ParamValue, f.default)
            out.append(ParamInfo(f.name, type_name, default, f.metadata.get("range"), f.metadata.get("doc", "")))
        return out

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def from_params(cls: type[_S], params: Mapping[str, ParamValue] | None = None, **overrides: Any) -> _S:
        """Build settings from ``name -> value`` pairs, where values may be strings (``"0.3"``, ``"true"``,
        ``"none"``) or Python numbers/booleans. Keyword ``overrides`` are applied last (already typed).

        Raises:
            PlannerSettingsError: an unknown name (the message lists the valid names), a value that does not
                parse, or a value outside its range.
        """
        hints = cls._hints()
        valid = cls.names()
        values: dict[str, Any] = {}
        for name, raw in (params or {}).items():
            if name not in hints or name.startswith("_"):
                raise PlannerSettingsError(
                    f"unknown parameter {name!r} for {cls.__name__}; valid: {', '.join(sorted(valid))}"
                )
            values[name] = cls._parse(name, raw, hints[name])
        for name, value in overrides.items():
            if name not in valid:
                raise PlannerSettingsError(
                    f"unknown parameter {name!r} for {cls.__name__}; valid: {', '.join(sorted(valid))}"
                )
            values[name] = value
        return cls(**values)

    @staticmethod
    def _parse(name: str, raw: ParamValue, hint: Any) -> Any:
        kind, optional = _base_type(hint)
        if not isinstance(raw, str):
            if raw is None or isinstance(raw, bool) or kind is not int or not isinstance(raw, float):
                return raw
            if raw.is_integer():
                return int(raw)
            raise PlannerSettingsError(f"`{name}` must be an integer, got {raw!r}")
        text = raw.strip()
        if optional and text.lower() in _NONE:
            return None
        if kind is bool:
            return parse_bool(name, text)
        try:
            number = float(text)
        except ValueError:
            raise PlannerSettingsError(f"`{name}` must be a number, got {raw!r}") from None
        if kind is int:
            if not number.is_integer():
                raise PlannerSettingsError(f"`{name}` must be an integer, got {raw!r}")
            return int(number)
        return number

    def replace(self: _S, **changes: Any) -> _S:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)
