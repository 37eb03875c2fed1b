"""Build the experiments of a suite: the table scene at fixed start-goal distances, or MotionBenchMaker
problems read from their MoveIt files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tamp_cli.bench.pairs import sample_pairs
from tamp_cli.bench.spec import BenchConfig, Experiment, Query
from tamp_cli.errors import InputError
from tamp_cli.shipped import mbm_sample, resolve_scenario, scenario_path

__all__ = [
    "DEFAULT_SCENARIO",
    "default_scenario",
    "distance_label",
    "find_mbm_sets",
    "mbm_experiments",
    "table_experiments",
]

#: The shipped scenario whose scene the table suite uses by default.
DEFAULT_SCENARIO = "table_cleaning"


def default_scenario() -> Path:
    """The file of the shipped table-cleaning scenario (package data)."""
    return scenario_path(DEFAULT_SCENARIO)


def distance_label(distance: float) -> str:
    """The group label of a distance: two decimals (``3.13``, ``4.00``)."""
    return f"{distance:.2f}"


def table_experiments(config: BenchConfig) -> list[Experiment]:
    """One experiment per distance in the scenario's scene, with ``config.trials`` seeded pairs each.

    Raises:
        ScenarioError: the scenario does not load.
        NoPairError: a distance that no valid pair reaches.
    """
    from tamp_cli.scenario import load_scenario
    from tamp_cli.world.collision import CollisionChecker
    from tamp_cli.world.scene import scenario_to_world_spec
    from tamp_cli.world.world import World

    path = resolve_scenario(config.scenario) if config.scenario is not None else default_scenario()
    scenario = load_scenario(path)
    spec = scenario_to_world_spec(scenario)
    labels = [distance_label(d) for d in config.distances]
    if len(set(labels)) != len(labels):
        raise InputError(f"--distances: distances must differ at two decimals, got {', '.join(labels)}")
    experiments = []
    with World(spec) as world:
        checker = CollisionChecker(world)
        for distance, label in zip(config.distances, labels, strict=True):
            pairs = sample_pairs(checker.is_valid, checker.lower, checker.upper, distance, config.trials, config.seed)
            problem = f"d={label}"
            queries = tuple(Query(problem, k, s, g) for k, (s, g) in enumerate(pairs))
            experiments.append(
                Experiment(
                    key=f"table-d{label}",
                    suite="table",
                    group=label,
                    name=f"{scenario.name}_d{label}",
                    world_spec=spec,
                    queries=queries,
                    distance=distance,
                    parameters=(
                        ("start_goal_distance", "REAL", repr(float(distance))),
                        ("pairs", "INTEGER", str(config.trials)),
                        ("pair_seed", "INTEGER", str(config.seed)),
                    ),
                )
            )
    return experiments


def find_mbm_sets(path: Path) -> list[Path]:
    """``path`` itself if it is a MotionBenchMaker set folder, else its sub-folders that are sets (sorted).

    Raises:
        InputError: ``path`` is not a folder, or neither it nor any sub-folder holds problems.
    """
    if not path.is_dir():
        raise InputError(f"{path}: no such folder (expected a MotionBenchMaker set or a folder of sets)")
    if _has_problems(path):
        return [path]
    sets = sorted(p for p in path.iterdir() if p.is_dir() and _has_problems(p))
    if not sets:
        raise InputError(
            f"{path}: no MotionBenchMaker problems (sceneNNNN.yaml + requestNNNN.yaml) in it or its sub-folders"
        )
    return sets


def _has_problems(folder: Path) -> bool:
    return any(folder.glob("scene[0-9][0-9][0-9][0-9]*.yaml")) or any(folder.glob("request[0-9][0-9][0-9][0-9]*.yaml"))


def mbm_experiments(config: BenchConfig) -> list[Experiment]:
    """One experiment per MotionBenchMaker problem (``config.trials`` runs each), grouped by set. The
    problems come from ``config.mbm_path``, else ``$TAMP_MBM_DIR``, else the shipped sample.

    Raises:
        InputError: a missing folder, or an unreadable or unsupported MoveIt file (the loader names the file
            and the field).
    """
    with mbm_sample(config.mbm_path) as root:
        return [e for set_dir in find_mbm_sets(root) for e in _set_experiments(set_dir, config)]


def _set_experiments(set_dir: Path, config: BenchConfig) -> list[Experiment]:
    from tamp_cli.moveit import list_problems, load_mbm_problem, to_world_spec

    indices = list_problems(set_dir)
    if config.max_problems is not None:
        indices = indices[: config.max_problems]
    experiments = []
    for index in indices:
        problem = load_mbm_problem(set_dir, index)
        spec = to_world_spec(problem.scene)
        name = f"{problem.set_name}/{index:04d}"
        start = np.array(problem.start, dtype=np.float64)
        goal = np.array(problem.goal, dtype=np.float64)
        queries = tuple(Query(name, k, start, goal) for k in range(config.trials))
        experiments.append(
            Experiment(
                key=f"mbm-{problem.set_name}-{index:04d}",
                suite="mbm",
                group=problem.set_name,
                name=f"mbm_{problem.set_name}_{index:04d}",
                world_spec=spec,
                queries=queries,
                parameters=(
                    ("problem_set", "VARCHAR(128)", problem.set_name),
                    ("problem_index", "INTEGER", str(index)),
                    ("start_goal_distance", "REAL", repr(float(np.linalg.norm(goal - start)))),
                ),
            )
        )
    return experiments
