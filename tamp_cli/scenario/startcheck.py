"""The start of every run, checked in the simulator at load: the Panda at its home configuration is free.

Loading builds the scene in a private PyBullet client (as ``tamp plan`` does) and asks the planners'
collision checker about the home configuration: robot links against each other, the table, the bins,
the objects and the sponge. A colliding home is refused with the pair that collides. Building the scene
also loads every URDF, so a file that PyBullet cannot load is refused here too.

The verdict is cached per scenario content, so loading the same scenario again in one process is free.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Sequence

from tamp_cli.errors import ScenarioError
from tamp_cli.scenario.model import Scenario

Locator = Callable[[Sequence[int | str]], str]


#: Verdicts by scenario content (its JSON), the most recent :data:`_CACHE_SIZE` kept.
_CACHE: OrderedDict[str, tuple[list[int | str], str] | None] = OrderedDict()
_CACHE_SIZE = 64


def check_start(scenario: Scenario, locate: Locator) -> None:
    """Raise :class:`ScenarioError` when the home configuration collides (or a URDF cannot be loaded)."""
    key = scenario.model_dump_json(by_alias=True)
    if key in _CACHE:
        _CACHE.move_to_end(key)
        problem = _CACHE[key]
    else:
        problem = _start_problem(scenario)
        _CACHE[key] = problem
        if len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    if problem is not None:
        loc, message = problem
        raise ScenarioError(f"{locate(loc)}: {message}")


def _start_problem(scenario: Scenario) -> tuple[list[int | str], str] | None:
    import numpy as np

    from tamp_cli.world.collision import CollisionChecker
    from tamp_cli.world.world import World

    try:
        world = World.from_scenario(scenario)
    except ScenarioError as exc:
        return [], exc.message
    try:
        home = np.asarray(scenario.robot.home_joints_rad, dtype=float)
        checker = CollisionChecker(world)
        if checker.is_valid(home):
            return None
        pairs = checker.colliding_pairs(home)
        what = ", ".join(f"{a} with {b}" for a, b in pairs[:3]) or "(no pair reported)"
        return ["robot", "home_joints_rad"], f"the robot collides at its home configuration: {what}"
    finally:
        world.close()
