"""The functions of :mod:`tamp`: thin wrappers over the library the CLI uses (:mod:`tamp_cli`).

Each returns the typed result the CLI prints and raises :class:`~tamp_cli.errors.TampError` subclasses for
bad input (:class:`~tamp_cli.errors.InputError`, exit code 2 in the CLI) and unwritable outputs
(:class:`~tamp_cli.errors.OutputError`). Nothing here prints. See docs/api.md.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, overload

from tamp_cli.errors import InputError

if TYPE_CHECKING:
    from tamp_cli.bench import BenchHooks, BenchResult
    from tamp_cli.bench.scene_suite import SceneBenchResult
    from tamp_cli.generate import GeneratedScene
    from tamp_cli.run.events import RunEvent
    from tamp_cli.run.report import RunReport
    from tamp_cli.scenario.model import Scenario
    from tamp_cli.task.solve import TaskPlan

__all__ = ["bench", "copy_scenario", "generate", "load_scenario", "plan", "scenarios", "task_plan"]

#: ``bench()``'s default for ``max_iterations``: the suite's own (1000 for ``table``, none otherwise).
SUITE_DEFAULT = "suite default"


@contextmanager
def _planner_errors_as_input() -> Iterator[None]:
    """Errors of the planners library (unknown name, bad setting) are bad input, like every other."""
    from planners.errors import PlannerError

    try:
        yield
    except PlannerError as exc:
        raise InputError(str(exc)) from exc


def scenarios() -> list[str]:
    """The names of the shipped scenarios, sorted (each is accepted wherever a scenario file is)."""
    from tamp_cli.shipped import scenario_names

    return scenario_names()


def copy_scenario(name: str, dest: Path | str, *, force: bool = False) -> Path:
    """Copy the shipped scenario ``name`` to ``dest`` (a file, or a folder); returns the file written.

    Raises:
        UnknownNameError: no such shipped scenario. OutputError: ``dest`` exists (without ``force``).
    """
    from tamp_cli.shipped import copy_scenario as copy

    return copy(name, Path(dest), force=force)


def load_scenario(scenario: Path | str) -> Scenario:
    """Load and check a scenario: a file path, or the name of a shipped scenario (see :func:`scenarios`).

    Raises:
        ScenarioError: missing file, YAML syntax, schema or geometry errors (the message names the key path).
    """
    from tamp_cli.scenario import load_scenario as load
    from tamp_cli.shipped import resolve_scenario

    return load(resolve_scenario(scenario))


def _scenario_and_file(scenario: Scenario | Path | str) -> tuple[Scenario, str]:
    from tamp_cli.scenario.model import Scenario
    from tamp_cli.shipped import resolve_scenario

    if isinstance(scenario, Scenario):
        return scenario, ""
    path = resolve_scenario(scenario)
    return load_scenario(path), str(path)


def task_plan(scenario: Scenario | Path | str) -> TaskPlan:
    """The task plan alone (Fast Downward through Unified Planning), as ``tamp plan --task-only``.

    Raises:
        ScenarioError: the scenario does not load. NoPlanError: the task has no plan.
    """
    from tamp_cli.task import solve_task

    return solve_task(_scenario_and_file(scenario)[0])


def plan(
    scenario: Scenario | Path | str,
    *,
    planner: str | None = None,
    seed: int | None = None,
    time_limit: float | None = None,
    params: Mapping[str, Any] | None = None,
    out: Path | str | None = None,
    max_replans: int = 5,
    record: str | None = None,
    checker: str | None = None,
    on_event: Callable[[RunEvent], None] | None = None,
) -> RunReport:
    """Plan and run a scenario end to end, as ``tamp plan``: task plan, motions, physics, verified goals.

    Args:
        scenario: a loaded :class:`~tamp_cli.scenario.model.Scenario`, a file, or a shipped name.
        planner / seed / time_limit / params: override the scenario's ``planning:`` section (``time_limit``
            per motion query [s]; ``params`` the planner's settings, merged over the scenario's).
        out: write report.json, trajectory.json, the PDDL and the pictures there; None writes nothing.
        max_replans: task replans allowed after geometric failures.
        record: also write an animation of the execution, ``gif`` or ``mp4`` (needs ``out``; mp4 needs the
            extra tamp[video]).
        checker: the planners' collision checker (``bound`` or ``pybullet``; default ``bound``).
        on_event: receives each :data:`~tamp_cli.run.events.RunEvent` (plan, action, replan, goal) as it
            happens.

    Returns:
        The run's :class:`~tamp_cli.run.report.RunReport`; ``report.succeeded`` is True only when every
        goal was verified in simulation. Planning and execution failures are in the report, not raised.

    Raises:
        InputError: a bad scenario, planner, setting, seed or time limit. OutputError: ``out`` not writable.
    """
    from tamp_cli.motion.ompl_query import check_planner_params
    from tamp_cli.run.options import RunOptions
    from tamp_cli.run.pipeline import run_scenario
    from tamp_cli.world.checkers import check_checker_name

    loaded, scenario_file = _scenario_and_file(scenario)
    if record is not None and out is None:
        raise InputError(f"record={record!r} needs an output folder (out=...)")
    options = RunOptions.resolve(
        loaded, planner=planner, time_limit_s=time_limit, seed=seed, params=dict(params or {}),
        max_replans=max_replans, out_dir=None if out is None else Path(out), record=record,
        checker=None if checker is None else check_checker_name(checker),
    )  # fmt: skip
    with _planner_errors_as_input():
        check_planner_params(options.planner, options.params)  # a bad setting fails now, not mid-run
        return run_scenario(loaded, options, scenario_file=scenario_file, on_event=on_event)


@overload
def generate(
    *, seed: int = 0, count: int = 1, objects: int | str | tuple[int, int] = ..., out: None = None
) -> list[GeneratedScene]: ...
@overload
def generate(
    *, seed: int = 0, count: int = 1, objects: int | str | tuple[int, int] = ..., out: Path | str
) -> list[Path]: ...
def generate(
    *, seed: int = 0, count: int = 1, objects: int | str | tuple[int, int] | None = None, out: Path | str | None = None
) -> list[GeneratedScene] | list[Path]:
    """Random table-cleaning scenes, as ``tamp generate``: scene ``i`` of ``seed`` is always the same.

    Args:
        objects: objects per scene: ``4``, ``(1, 8)`` or ``"1-8"`` (each bound within 1..8; default 1-8).
        out: a folder to write ``<name>.yaml`` files into; then the written paths are returned, else the
            scenes themselves (``scene.data`` is the scenario mapping).

    Raises:
        InputError: a bad seed, count or object range. OutputError: ``out`` not writable.
    """
    from tamp_cli.generate import DEFAULT_OBJECTS, generate_scenes, parse_object_range, write_scenes

    if objects is None:
        bounds = DEFAULT_OBJECTS
    elif isinstance(objects, tuple):
        bounds = parse_object_range(f"{objects[0]}-{objects[1]}")
    else:
        bounds = parse_object_range(str(objects))
    scenes = generate_scenes(seed, count, bounds)
    return scenes if out is None else write_scenes(scenes, Path(out))


def _param_strings(params: Mapping[str, Mapping[str, Any]] | Sequence[str]) -> tuple[str, ...]:
    """``{"psbirrt": {"range": 0.5}}`` or ``["psbirrt:range=0.5"]`` -> ``("psbirrt:range=0.5",)``."""
    if isinstance(params, Mapping):
        return tuple(f"{p}:{k}={v}" for p, settings in params.items() for k, v in settings.items())
    return tuple(params)


def _fields(cls: type, given: Mapping[str, Any], what: str) -> None:
    valid = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(given) - valid)
    if unknown:
        raise InputError(f"bench(suite={what!r}): unknown option {unknown[0]!r}; valid: {', '.join(sorted(valid))}")


@overload
def bench(
    suite: Literal["table", "mbm"] = "table",
    *,
    planners: Sequence[str] = (),
    params: Mapping[str, Mapping[str, Any]] | Sequence[str] = (),
    time_limit: float | None = None,
    max_iterations: int | str | None = SUITE_DEFAULT,
    out: Path | str | None = None,
    hooks: BenchHooks | None = None,
    **options: Any,
) -> BenchResult: ...
@overload
def bench(
    suite: Literal["scenes"],
    *,
    planners: Sequence[str] = (),
    params: Mapping[str, Mapping[str, Any]] | Sequence[str] = (),
    time_limit: float | None = None,
    max_iterations: int | str | None = SUITE_DEFAULT,
    out: Path | str | None = None,
    hooks: BenchHooks | None = None,
    **options: Any,
) -> SceneBenchResult: ...
def bench(
    suite: str = "table",
    *,
    planners: Sequence[str] = (),
    params: Mapping[str, Mapping[str, Any]] | Sequence[str] = (),
    time_limit: float | None = None,
    max_iterations: int | str | None = SUITE_DEFAULT,
    out: Path | str | None = None,
    hooks: BenchHooks | None = None,
    **options: Any,
) -> BenchResult | SceneBenchResult:
    """Benchmark planners, as ``tamp bench``, and write its outputs (results.csv, summary.json, plots).

    Args:
        suite: ``table`` (fixed start-goal distances in the table scene), ``mbm`` (MotionBenchMaker
            problems; the shipped sample unless ``mbm_path``) or ``scenes`` (``tamp plan`` on scenes).
        planners: registry names (see :func:`tamp.planners.available`); ``table``/``mbm`` always add
            ``ompl.RRTConnect`` as the reference; ``scenes`` takes at most one.
        params: planner settings, ``{"psbirrt": {"range": 0.5}}`` (``table``/``mbm``).
        time_limit: per run [s] (default 5 s; ``scenes``: the scenarios' own per query).
        max_iterations: iteration budget of tamp planners (``table``/``mbm``; default: 1000 for ``table``,
            none for ``mbm``; None = none).
        out: the output folder (default ``bench-out/<suite>-<timestamp>`` in the current folder).
        hooks: progress callbacks (``table``/``mbm``; :class:`~tamp_cli.bench.BenchHooks`).
        options: the other fields of :class:`~tamp_cli.bench.BenchConfig` (``distances``, ``trials``,
            ``problems`` for ``max_problems``, ``seed``, ``workers``, ``scheduler``, ``scenario``,
            ``mbm_path``, ...) or, for ``scenes``, of :class:`~tamp_cli.bench.scene_suite.SceneBenchConfig`
            (``generate``, ``objects``, ``scenes``, ``seed``, ``workers``, ...).

    Returns:
        A :class:`~tamp_cli.bench.BenchResult` (``scenes``: a ``SceneBenchResult``) with the records and
        the summary.json document.

    Raises:
        InputError: an unknown suite, option, planner or setting. OutputError: ``out`` not writable.
    """
    from tamp_cli.bench import default_out_dir

    folder = Path(out) if out is not None else default_out_dir(suite)
    if suite == "scenes":
        return _bench_scenes(folder, planners, params, time_limit, max_iterations, options)
    if suite not in ("table", "mbm"):
        raise InputError(f"bench(suite={suite!r}): valid: mbm, scenes, table")
    from tamp_cli.bench import BenchConfig, Budget, run_bench
    from tamp_cli.bench.spec import SUITE_MAX_ITERATIONS, SUITE_TRIALS

    if "problems" in options:
        options["max_problems"] = options.pop("problems")
    _fields(BenchConfig, options, suite)
    iterations = SUITE_MAX_ITERATIONS[suite] if max_iterations == SUITE_DEFAULT else max_iterations
    if isinstance(iterations, str):
        raise InputError(f"bench(max_iterations={iterations!r}): give an integer or None")
    budget = Budget(5.0 if time_limit is None else time_limit, iterations)
    options.setdefault("trials", SUITE_TRIALS[suite])
    if "distances" in options:
        options["distances"] = tuple(options["distances"])
    for key in ("scenario", "mbm_path"):
        if isinstance(options.get(key), str):
            options[key] = Path(options[key])
    config = BenchConfig(
        suite="mbm" if suite == "mbm" else "table",
        planners=tuple(planners),
        params=_param_strings(params),
        budget=budget,
        out=folder,
        **options,
    )
    with _planner_errors_as_input():
        return run_bench(config, hooks)


def _bench_scenes(
    out: Path,
    planners: Sequence[str],
    params: Mapping[str, Mapping[str, Any]] | Sequence[str],
    time_limit: float | None,
    max_iterations: int | str | None,
    options: dict[str, Any],
) -> SceneBenchResult:
    from tamp_cli.bench.scene_suite import SceneBenchConfig, run_scene_bench

    if len(planners) > 1:
        raise InputError("bench(suite='scenes') runs one motion planner; give at most one in planners")
    if params or max_iterations != SUITE_DEFAULT:
        raise InputError("bench(suite='scenes'): params and max_iterations come from the scenarios")
    _fields(SceneBenchConfig, options, "scenes")
    if isinstance(options.get("scenes"), str):
        options["scenes"] = Path(options["scenes"])
    if "objects" in options and not isinstance(options["objects"], tuple):
        from tamp_cli.generate import parse_object_range

        options["objects"] = parse_object_range(str(options["objects"]))
    config = SceneBenchConfig(out=out, planner=planners[0] if planners else None, time_limit_s=time_limit, **options)
    with _planner_errors_as_input():
        return run_scene_bench(config)
