"""Error types of the :mod:`planners` package.

Every message is one self-contained line: what was wrong and, where it applies, the valid choices.
"""

from __future__ import annotations


class PlannerError(Exception):
    """Base class of every error raised by :mod:`planners`."""


class PlannerSettingsError(PlannerError, ValueError):
    """A planner setting or parameter is unknown, has the wrong type, or lies outside its declared range."""


class UnknownPlannerError(PlannerError, KeyError, ValueError):
    """A planner name is not registered; the message lists the registered names (sorted)."""

    def __init__(self, name: str, valid: list[str]) -> None:
        self.name = name
        self.valid = sorted(valid)
        self.message = f"unknown planner {name!r}; valid: {', '.join(self.valid)}"
        super().__init__(self.message)

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return self.message

    def __reduce__(self) -> tuple[type, tuple[str, list[str]]]:
        # Pickled by its own arguments: a worker process's error must reach the parent (the default would
        # call __init__ with the message alone, and a multiprocessing pool would wait forever for the result).
        return (type(self), (self.name, self.valid))


class UnsupportedProblemError(PlannerError, ValueError):
    """The OMPL problem cannot be handled by a numpy planner (state space or goal type)."""
