"""The table suite: one experiment per start-goal distance in one scene, with seeded pairs.

The scene is a scenario's (default: the paper's table-cleaning scene with the arm holding tray1, see
:mod:`tamp_cli.bench.scenes`). For every distance the experiment records how open the scene is there: the
valid-state fraction of the scene, and the share of the valid pairs drawn whose straight segment is free.
"""

from __future__ import annotations

from pathlib import Path

from tamp_cli.bench.pairs import sample_pair_set
from tamp_cli.bench.scenes import ENDPOINT_MODES, grasp_for, valid_state_fraction, work_area
from tamp_cli.bench.spec import AUTO_HELD, DEFAULT_HELD, BenchConfig, Experiment, HeldObject, Query
from tamp_cli.errors import InputError

__all__ = ["distance_label", "resolve_held", "table_experiments"]


def distance_label(distance: float) -> str:
    """The group label of a distance: two decimals (``3.13``, ``4.00``)."""
    return f"{distance:.2f}"


def resolve_held(config: BenchConfig) -> str | None:
    """The object to hold: ``config.held``, with :data:`AUTO_HELD` resolved (tray1 in the default scene,
    nothing in a ``--scenario`` scene) and ``none`` meaning nothing."""
    if config.held == AUTO_HELD:
        return DEFAULT_HELD if config.scenario is None else None
    if config.held is None or config.held.lower() == "none":
        return None
    return config.held


def table_experiments(config: BenchConfig, path: Path) -> list[Experiment]:
    """One experiment per distance in the scene of the scenario at ``path``, ``config.trials`` pairs each.

    Raises:
        ScenarioError: the scenario does not load.
        InputError: the held object cannot be grasped; a distance no pair (or no non-trivial pair) reaches.
    """
    from tamp_cli.bench.worlds import cached_world
    from tamp_cli.scenario import load_scenario
    from tamp_cli.world.scene import scenario_to_world_spec

    scenario = load_scenario(path)
    spec = scenario_to_world_spec(scenario)
    labels = [distance_label(d) for d in config.distances]
    if len(set(labels)) != len(labels):
        raise InputError(f"--distances: distances must differ at two decimals, got {', '.join(labels)}")
    name = resolve_held(config)
    held: HeldObject | None = grasp_for(scenario, name, config.seed) if name is not None else None
    world, checker = cached_world(spec, "pybullet", held)
    valid = valid_state_fraction(checker, seed=config.seed)
    endpoint_ok = None
    valid_in_area = None
    if config.endpoints == "over-table":
        endpoint_ok = work_area(scenario).predicate(world)
        valid_in_area = valid_state_fraction(checker, seed=config.seed, where=endpoint_ok)
    elif config.endpoints != "anywhere":
        raise InputError(f"--endpoints {config.endpoints!r}: valid: {', '.join(ENDPOINT_MODES)}")
    scene = scenario.name + (f"_holding_{held.name}" if held is not None else "")
    experiments = []
    for distance, label in zip(config.distances, labels, strict=True):
        drawn = sample_pair_set(
            checker.is_valid,
            checker.check_motion,
            checker.lower,
            checker.upper,
            distance,
            config.trials,
            config.seed,
            config.pairs,
            endpoint_ok=endpoint_ok,
        )
        problem = f"d={label}"
        queries = tuple(
            Query(problem, k, s, g, free)
            for k, ((s, g), free) in enumerate(zip(drawn.pairs, drawn.straight_free, strict=True))
        )
        experiments.append(
            Experiment(
                key=f"table-d{label}",
                suite="table",
                group=label,
                name=f"{scene}_d{label}",
                world_spec=spec,
                queries=queries,
                distance=distance,
                held=held,
                parameters=(
                    ("start_goal_distance", "REAL", repr(float(distance))),
                    ("pairs", "INTEGER", str(config.trials)),
                    ("pair_seed", "INTEGER", str(config.seed)),
                    ("pair_mode", "VARCHAR(16)", config.pairs),
                    ("held_object", "VARCHAR(128)", held.name if held is not None else "none"),
                    ("valid_state_fraction", "REAL", repr(valid)),
                    ("endpoints", "VARCHAR(16)", config.endpoints),
                    ("valid_state_fraction_endpoints", "REAL", repr(valid if valid_in_area is None else valid_in_area)),
                    ("straight_free_fraction", "REAL", repr(drawn.free_fraction)),
                    ("candidate_pairs", "INTEGER", str(drawn.candidates)),
                ),
            )
        )
    return experiments
