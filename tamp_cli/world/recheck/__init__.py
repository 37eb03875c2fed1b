"""The independent re-check of every path before it is executed, fenced off from the planners' checker.

* :mod:`.validate` — :func:`~.validate.validate_path`: stateless ``getClosestPoints``, pair by pair, at
  every state of every edge;
* :mod:`.prefilter` — which of those queries a proven lower bound lets it skip.

What it shares with the planners' checker (the world, the proven bounding volumes of
:mod:`tamp_cli.world.bounds`) and why it stays independent: ``docs/safety.md``. Import the submodules
directly.
"""
