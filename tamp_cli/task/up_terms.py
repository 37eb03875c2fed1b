"""The Unified Planning constructors the task encoding uses, without importing ``unified_planning.shortcuts``.

``shortcuts`` also imports UP's engine layer, and with it ConfigSpace: 2-4 s at the start of every
``tamp plan``, about half of a 100-object ``--task-only`` run, for constructors that are one line each
over UP's global environment. These are those lines; the model classes come from
``unified_planning.model`` itself.
"""

from __future__ import annotations

from typing import Any

from unified_planning.environment import get_environment
from unified_planning.model import Fluent, InstantaneousAction, Object, Problem, Variable

__all__ = ["BoolType", "Fluent", "Forall", "Implies", "InstantaneousAction", "Not", "Object", "Problem"]
__all__ += ["UserType", "Variable"]


def BoolType() -> Any:
    """The Boolean type of UP's global environment."""
    return get_environment().type_manager.BoolType()


def UserType(name: str) -> Any:
    """The user type ``name`` of UP's global environment (created on first use)."""
    return get_environment().type_manager.UserType(name)


def Forall(expression: Any, *variables: Any) -> Any:
    """``forall variables: expression``."""
    return get_environment().expression_manager.Forall(expression, *variables)


def Implies(left: Any, right: Any) -> Any:
    """``left -> right``."""
    return get_environment().expression_manager.Implies(left, right)


def Not(expression: Any) -> Any:
    """``not expression``."""
    return get_environment().expression_manager.Not(expression)
