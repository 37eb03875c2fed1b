"""Worker processes and a Dask cluster give exactly the serial results for the same seed."""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import pytest

from tamp_cli.bench import TIMING_COLUMNS, BenchConfig, Budget, run_bench

CONFIG = BenchConfig(
    planners=("psbirrt",), distances=(3.13, 4.0), trials=2, seed=11, budget=Budget(time_limit_s=2.0, max_iterations=200)
)


def untimed(config: BenchConfig) -> list[dict[str, Any]]:
    """The records without their timing columns, NaN as None (NaN never equals itself)."""
    result = run_bench(config)
    assert not result.interrupted and len(result.records) == 8
    return [
        {
            k: None if isinstance(v, float) and math.isnan(v) else v
            for k, v in asdict(r).items()
            if k not in TIMING_COLUMNS
        }
        for r in result.records
    ]


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, Any]]:
    return untimed(replace(CONFIG, out=tmp_path_factory.mktemp("serial")))


def test_workers_match_serial(serial: list[dict[str, Any]], tmp_path: Path) -> None:
    assert untimed(replace(CONFIG, workers=2, out=tmp_path)) == serial


def test_dask_matches_serial(serial: list[dict[str, Any]], tmp_path: Path) -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        assert untimed(replace(CONFIG, scheduler=cluster.scheduler_address, out=tmp_path)) == serial


def test_serial_rerun_is_identical(serial: list[dict[str, Any]], tmp_path: Path) -> None:
    assert untimed(replace(CONFIG, distances=(4.0, 3.13), out=tmp_path)) == (serial[4:] + serial[:4])
