"""Tables that fit the terminal: a wide table is split into several, each as wide as the console allows.

Only the CLI imports this module.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

from rich.console import Console
from rich.table import Table

T = TypeVar("T")


def table_width(console: Console, table: Table) -> int:
    """The width [characters] ``table`` needs to show every cell unwrapped."""
    return console.measure(table, options=console.options.update(max_width=100_000)).maximum


def split_to_width(console: Console, units: list[T], make: Callable[[list[T]], Table]) -> list[Table]:
    """Tables ``make(part)`` over consecutive parts of ``units``, each part as long as still fits
    ``console.width`` (at least one unit per table, so a single unit wider than the console still shows)."""
    tables: list[Table] = []
    rest = list(units)
    while rest:
        take = 1
        while take < len(rest) and table_width(console, make(rest[: take + 1])) <= console.width:
            take += 1
        tables.append(make(rest[:take]))
        rest = rest[take:]
    return tables
