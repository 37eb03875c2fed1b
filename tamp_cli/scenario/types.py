"""The value types of the scenario format: strict, finite numbers within physical ranges, bounded names.

Numbers are *strict*: ``true`` is not 1 and ``"0.5"`` is not 0.5 (pydantic's lax mode would take both),
and integers are accepted where decimals are. Every decimal is finite (``.inf`` and ``.nan`` are refused)
and lies in the range of :mod:`~tamp_cli.scenario.limits` that its key documents.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import Field, PlainValidator, Strict, WithJsonSchema

from tamp_cli.scenario import limits


def within(lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False, unit: str = "") -> Any:
    """The range (and finiteness) of a strict float: ``Annotated[float, Strict(), within(0, 1)]``."""
    lo_text = f"{'>' if lo_open else '>='} {lo:g}"
    hi_text = f"{'<' if hi_open else '<='} {hi:g}"
    return Field(
        gt=lo if lo_open else None,
        ge=None if lo_open else lo,
        lt=hi if hi_open else None,
        le=None if hi_open else hi,
        allow_inf_nan=False,
        description=f"{unit + ', ' if unit else ''}{lo_text} and {hi_text}",
    )


_M = limits.MAX_COORDINATE_M
Coordinate = Annotated[float, Strict(), within(-_M, _M, unit="m")]
BodyLength = Annotated[float, Strict(), within(limits.MIN_LENGTH_M, limits.MAX_BODY_SIZE_M, unit="m")]
TableLength = Annotated[float, Strict(), within(limits.MIN_LENGTH_M, limits.MAX_TABLE_SIZE_M, unit="m")]
Mass = Annotated[float, Strict(), within(limits.MIN_MASS_KG, limits.MAX_MASS_KG, unit="kg")]
#: A quaternion component: any finite number (the unit-norm check follows and names the norm).
QuatComponent = Annotated[float, Strict(), Field(allow_inf_nan=False)]
#: A joint value [rad] before the check against the robot's joint limits.
JointValue = Annotated[float, Strict(), within(-2 * math.pi, 2 * math.pi, unit="rad")]
Fraction = Annotated[float, Strict(), within(0.0, 1.0, lo_open=True, hi_open=True)]
_F = limits.MAX_FAULT_OFFSET_M
FaultOffset = Annotated[float, Strict(), within(-_F, _F, unit="m")]
UrdfScale = Annotated[float, Strict(), within(limits.MIN_URDF_SCALE, limits.MAX_URDF_SCALE)]
TimeLimit = Annotated[float, Strict(), within(0.0, limits.MAX_TIME_LIMIT_S, lo_open=True, unit="s")]
Clearance = Annotated[float, Strict(), within(0.0, limits.MAX_CLEARANCE_M, unit="m")]
#: Integers are strict: ``true`` and ``1.0`` are not integers.
Seed = Annotated[int, Strict(), Field(ge=0, le=limits.MAX_SEED)]
Count = Annotated[int, Strict(), Field(ge=0, le=limits.MAX_EXPECTED_COUNT)]

Vec3 = tuple[Coordinate, Coordinate, Coordinate]
BodySize3 = tuple[BodyLength, BodyLength, BodyLength]
TableSize3 = tuple[TableLength, TableLength, TableLength]

Name = Annotated[
    str,
    Strict(),
    Field(
        pattern=r"^[a-z][a-z0-9_]*$",
        max_length=limits.MAX_NAME_CHARS,
        description=f"identifier: lower-case letters, digits and '_', starting with a letter, "
        f"at most {limits.MAX_NAME_CHARS} characters",
    ),
]
Text = Annotated[str, Strict(), Field(max_length=limits.MAX_TEXT_CHARS)]


def _param_value(value: Any) -> bool | int | float | str:
    """A planner setting: a boolean, an integer, a finite number or short text."""
    if isinstance(value, bool | int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"a planner setting must be a finite number; got {value}")
        return value
    if isinstance(value, str):
        if len(value) > limits.MAX_TEXT_CHARS:
            raise ValueError(f"a planner setting has at most {limits.MAX_TEXT_CHARS} characters")
        return value
    raise ValueError(f"a planner setting is a number, a boolean or text, not a {type(value).__name__}")


ParamValue = Annotated[
    bool | int | float | str,
    PlainValidator(_param_value),
    WithJsonSchema({"type": ["boolean", "integer", "number", "string"]}),
]
ParamName = Annotated[str, Strict(), Field(min_length=1, max_length=limits.MAX_NAME_CHARS)]
