"""A Unified Planning problem whose initial state is read sparsely, so that writing it scales.

``Problem.initial_values`` enumerates every grounding of every fluent to fill in defaults: for the
binary relations over objects (``depends``, ``blocked``) that is n² expressions, 500,000 of them for a
500-object scene, and UP's ``PDDLWriter`` spent 30 s there. Every fluent of the task encoding defaults to
False and PDDL's initial state lists only what is true, so the explicitly set values are the whole
state: this subclass returns them, and writing becomes linear in the scene.
"""

from __future__ import annotations

from typing import Any

from unified_planning.model import Problem


class SparseProblem(Problem):  # type: ignore[misc]
    """A :class:`~unified_planning.model.Problem` whose fluents all default to False."""

    @property
    def initial_values(self) -> dict[Any, Any]:
        """The explicitly set initial values: with every default False, they are the whole state."""
        defaults = self._fluent_set.fluents_defaults
        if any(not value.is_false() for value in defaults.values()) or len(defaults) != len(self.fluents):
            return super().initial_values  # type: ignore[no-any-return]
        return dict(self.explicit_initial_values)
