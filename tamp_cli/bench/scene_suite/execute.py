"""Where the scene runs happen: in this process, in local worker processes (spawned), or on Dask.

Every path gives the same records for the same scenes, since each run is seeded by its scenario. The first
Ctrl-C stops the benchmark and keeps every finished scene (worker processes are terminated, Dask futures
cancelled); the second aborts at once (see :func:`tamp_cli.bench.execute.stop_on_sigint`). Planners added
with :func:`planners.plugins.register` are installed in each worker before its first scene.
"""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable
from typing import Any

from planners.plugins import PlannerPlugin, install, registrations
from tamp_cli.bench.execute import StopFlag
from tamp_cli.bench.scene_suite.run_one import run_scene_job, warm_up
from tamp_cli.bench.scene_suite.spec import SceneJob, SceneRecord
from tamp_cli.errors import InputError

__all__ = ["run_jobs"]

OnRecord = Callable[[SceneRecord], None]
_POLL_S = 0.2


def run_jobs(
    jobs: list[SceneJob],
    *,
    workers: int = 1,
    scheduler: str | None = None,
    stop: StopFlag | None = None,
    on_record: OnRecord | None = None,
) -> list[SceneRecord]:
    """Run every job; returns the finished records in job order (fewer when stopped)."""
    stop = stop or StopFlag()
    if scheduler is not None:
        records = _on_dask(jobs, scheduler, stop, on_record)
    elif workers > 1:
        records = _in_pool(jobs, workers, stop, on_record)
    else:
        warm_up()
        records = {}
        for job in jobs:
            if stop.is_set():
                break
            records[job.key] = run_scene_job(job)
            if on_record is not None:
                on_record(records[job.key])
    return [records[j.key] for j in jobs if j.key in records]


def _worker_init(plugins: tuple[PlannerPlugin, ...] = ()) -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a terminal's Ctrl-C reaches the whole process group
    install(plugins)
    warm_up()


def _dask_job(job: SceneJob, plugins: tuple[PlannerPlugin, ...]) -> SceneRecord:
    install(plugins)
    return run_scene_job(job)


def _in_pool(jobs: list[SceneJob], workers: int, stop: StopFlag, on_record: OnRecord | None) -> dict[str, SceneRecord]:
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")  # fresh interpreters: no inherited PyBullet/OMPL state
    records: dict[str, SceneRecord] = {}
    pool = ctx.Pool(
        min(workers, len(jobs)) or 1, initializer=_worker_init, initargs=(registrations(),), maxtasksperchild=20
    )
    try:
        pending = {job.key: pool.apply_async(run_scene_job, (job,)) for job in jobs}
        while pending and not stop.is_set():
            time.sleep(_POLL_S)
            for key in [k for k, result in pending.items() if result.ready()]:
                records[key] = pending.pop(key).get()
                if on_record is not None:
                    on_record(records[key])
        if stop.is_set():
            pool.terminate()
        else:
            pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()
    return records


def _connect(address: str) -> Any:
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


def _on_dask(jobs: list[SceneJob], address: str, stop: StopFlag, on_record: OnRecord | None) -> dict[str, SceneRecord]:
    client = _connect(address)
    tag = uuid.uuid4().hex[:8]
    records: dict[str, SceneRecord] = {}
    try:
        plugins = registrations()
        futures = {
            client.submit(_dask_job, job, plugins, key=f"tamp-scenes-{tag}-{job.key}", pure=False): job.key
            for job in jobs
        }
        pending = list(futures)
        while pending and not stop.is_set():
            done = [f for f in pending if f.done()]
            if not done:
                time.sleep(_POLL_S)
                continue
            pending = [f for f in pending if f not in done]
            for future in done:
                records[futures[future]] = future.result()
                if on_record is not None:
                    on_record(records[futures[future]])
        if pending:
            client.cancel(list(pending))
    finally:
        client.close()
    return records
