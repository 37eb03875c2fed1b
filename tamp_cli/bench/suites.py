"""Build the experiments of a suite: the table scene at fixed start-goal distances, or MotionBenchMaker
problems read from their MoveIt files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tamp_cli.bench import table
from tamp_cli.bench.spec import BenchConfig, Experiment, Query
from tamp_cli.bench.table import distance_label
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


def table_experiments(config: BenchConfig) -> list[Experiment]:
    """The table suite's experiments (:func:`tamp_cli.bench.table.table_experiments`) in the scene of
    ``config.scenario`` or of the shipped table-cleaning scenario."""
    path = resolve_scenario(config.scenario) if config.scenario is not None else default_scenario()
    return table.table_experiments(config, path)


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
