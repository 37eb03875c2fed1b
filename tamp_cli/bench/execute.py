"""Where experiments run: in this process, in local worker processes, or on a Dask cluster.

Every path gives the same records for the same seed, because a run's seed depends only on
``(seed, planner, problem, trial)`` (:func:`~tamp_cli.bench.spec.run_seed`) and each experiment is one
``Benchmark`` in one process. The first Ctrl-C stops the benchmark: in this process the current run
finishes (at most the time limit) and the experiment ends without a log; worker processes are terminated;
Dask futures are cancelled. Finished runs are kept in every case; a second Ctrl-C aborts at once.

Worker processes are fresh interpreters: planners added with :func:`planners.plugins.register` in this
process travel with each task (:func:`planners.plugins.registrations`) and are installed before it runs;
entry-point planners load in each worker by themselves.
"""

from __future__ import annotations

import contextlib
import queue as queue_mod
import signal
import threading
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from types import FrameType
from typing import Any

from planners.plugins import PlannerPlugin, install, registrations
from tamp_cli.bench.records import RunRecord
from tamp_cli.bench.runner import ExperimentOutcome, RunOptions, run_experiment
from tamp_cli.bench.spec import Experiment, PlannerSpec
from tamp_cli.errors import InputError

__all__ = ["Execution", "StopFlag", "execute", "stop_on_sigint"]

OnRecord = Callable[[RunRecord], None]
OnExperiment = Callable[[ExperimentOutcome], None]
_POLL_S = 0.1


class StopFlag:
    """Set once to ask the benchmark to stop (thread-safe)."""

    def __init__(self) -> None:
        self._event = threading.Event()

    def set(self) -> None:
        self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()


@contextlib.contextmanager
def stop_on_sigint(flag: StopFlag) -> Iterator[StopFlag]:
    """Within the block, the first SIGINT sets ``flag`` and the second raises KeyboardInterrupt. Only in
    the main thread (elsewhere signals cannot be handled and the block does nothing)."""
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        if flag.is_set():
            raise KeyboardInterrupt
        flag.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def ignore_sigint() -> Iterator[None]:
    """Within the block (main thread only), SIGINT is ignored: the outputs of what finished get written."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@dataclass
class Execution:
    """The outcome of every experiment that ran (fully or partly), by key; ``interrupted`` if stopped."""

    outcomes: dict[str, ExperimentOutcome] = field(default_factory=dict)
    interrupted: bool = False


def execute(
    experiments: list[Experiment],
    planners: list[PlannerSpec],
    options: RunOptions,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    stop: StopFlag | None = None,
    on_record: OnRecord | None = None,
    on_experiment: OnExperiment | None = None,
) -> Execution:
    """Run every experiment and return their outcomes.

    Args:
        workers: local processes (1 = this process).
        scheduler: a Dask scheduler address (takes precedence over ``workers``).
        stop: polled between runs; once set, the benchmark stops and keeps what finished.
        on_record: called in this process for each finished run (progress).
        on_experiment: called in this process for each finished experiment.
    """
    stop = stop or StopFlag()
    if scheduler is not None:
        return _on_dask(experiments, planners, options, scheduler, stop, on_record, on_experiment)
    if workers > 1:
        return _in_pool(experiments, planners, options, workers, stop, on_record, on_experiment)
    execution = Execution()
    for exp in experiments:
        if stop.is_set():
            break
        outcome = run_experiment(exp, planners, options, on_run=on_record, should_stop=stop.is_set)
        execution.outcomes[exp.key] = outcome
        if outcome.interrupted:
            break
        if on_experiment is not None:
            on_experiment(outcome)
    execution.interrupted = stop.is_set()
    return execution


# ---------------------------------------------------------------------------------- worker processes
def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _worker_init(plugins: tuple[PlannerPlugin, ...]) -> None:
    """Initializer of a spawned worker: ignore Ctrl-C (the parent handles it) and install the plugins."""
    _ignore_sigint()
    install(plugins)


def _pool_task(exp: Experiment, planners: list[PlannerSpec], options: RunOptions, records: Any) -> ExperimentOutcome:
    return run_experiment(exp, planners, options, on_run=lambda r: records.put((exp.key, r)))


def _in_pool(
    experiments: list[Experiment],
    planners: list[PlannerSpec],
    options: RunOptions,
    workers: int,
    stop: StopFlag,
    on_record: OnRecord | None,
    on_experiment: OnExperiment | None,
) -> Execution:
    import multiprocessing
    from multiprocessing.managers import SyncManager

    ctx = multiprocessing.get_context("spawn")  # fresh interpreters: no inherited PyBullet/OMPL state
    execution = Execution()
    partial: dict[str, list[RunRecord]] = {}
    manager = SyncManager(ctx=ctx)
    manager.start(_ignore_sigint)  # a terminal's Ctrl-C reaches the whole process group
    try:
        records = manager.Queue()
        pool = ctx.Pool(min(workers, len(experiments)) or 1, initializer=_worker_init, initargs=(registrations(),))
        try:
            pending = {exp.key: pool.apply_async(_pool_task, (exp, planners, options, records)) for exp in experiments}

            def drain(timeout: float | None) -> None:
                while True:
                    try:
                        key, record = records.get(timeout=timeout) if timeout else records.get_nowait()
                    except queue_mod.Empty:
                        return
                    timeout = None
                    partial.setdefault(key, []).append(record)
                    if on_record is not None:
                        on_record(record)

            while pending and not stop.is_set():
                drain(_POLL_S)
                for key in [k for k, result in pending.items() if result.ready()]:
                    outcome = pending.pop(key).get()
                    execution.outcomes[key] = outcome
                    if on_experiment is not None:
                        on_experiment(outcome)
            if stop.is_set():
                pool.terminate()
                drain(None)
                for key in pending:
                    execution.outcomes[key] = ExperimentOutcome(key, partial.get(key, []), None)
            else:
                drain(None)
                pool.close()
        except BaseException:
            pool.terminate()
            raise
        finally:
            pool.join()
    finally:
        manager.shutdown()
    execution.interrupted = stop.is_set()
    return execution


# ---------------------------------------------------------------------------------- Dask
def _dask_task(
    exp: Experiment, planners: list[PlannerSpec], options: RunOptions, plugins: tuple[PlannerPlugin, ...] = ()
) -> ExperimentOutcome:
    install(plugins)
    return run_experiment(exp, planners, options)


def _client(address: str) -> Any:
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError(
            "--scheduler needs Dask: install the optional extra tamp[distributed] (pip install 'tamp[distributed]')"
        ) from None
    try:
        return Client(address, timeout=10, set_as_default=False)  # type: ignore[no-untyped-call]
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect to the Dask scheduler ({exc})") from None


def _on_dask(
    experiments: list[Experiment],
    planners: list[PlannerSpec],
    options: RunOptions,
    address: str,
    stop: StopFlag,
    on_record: OnRecord | None,
    on_experiment: OnExperiment | None,
) -> Execution:
    execution = Execution()
    client = _client(address)
    tag = uuid.uuid4().hex[:8]
    try:
        plugins = registrations()
        futures = {
            client.submit(
                _dask_task, exp, planners, options, plugins, key=f"tamp-bench-{tag}-{exp.key}", pure=False
            ): exp.key
            for exp in experiments
        }
        pending = list(futures)
        while pending and not stop.is_set():
            done = [f for f in pending if f.done()]
            if not done:
                time.sleep(_POLL_S)
                continue
            pending = [f for f in pending if f not in done]
            for future in done:
                outcome = future.result()
                execution.outcomes[futures[future]] = outcome
                for record in outcome.records:
                    if on_record is not None:
                        on_record(record)
                if on_experiment is not None:
                    on_experiment(outcome)
        if pending:
            client.cancel(list(pending))
    finally:
        client.close()
    execution.interrupted = stop.is_set()
    return execution
