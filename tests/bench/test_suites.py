"""MotionBenchMaker grouping, ablation variants, Ctrl-C, and Benchmark's own check count."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import numpy as np
import pytest

from tamp_cli.bench import BenchConfig, BenchHooks, Budget, run_bench
from tamp_cli.bench.selection import resolve_planners
from tamp_cli.bench.suites import table_experiments
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.world import World


def test_table_pairs_are_valid_in_the_scene_and_reproducible() -> None:
    config = BenchConfig(distances=(3.2,), trials=4, seed=5)
    first, again = table_experiments(config)[0], table_experiments(config)[0]
    other = table_experiments(BenchConfig(distances=(3.2,), trials=4, seed=6))[0]
    with World(first.world_spec) as world:
        checker = CollisionChecker(world)
        for q, r, o in zip(first.queries, again.queries, other.queries, strict=True):
            np.testing.assert_array_equal(q.start, r.start)
            np.testing.assert_array_equal(q.goal, r.goal)
            assert not np.array_equal(q.start, o.start)
            assert abs(q.distance - 3.2) < 1e-12
            assert checker.is_valid(q.start) and checker.is_valid(q.goal)


def test_ablation_variants_switch_off_one_mechanism_each() -> None:
    specs = resolve_planners(["psbirrt"], ablate=True)
    labels = [s.label for s in specs]
    assert labels[:2] == ["ompl.RRTConnect", "psbirrt"]
    assert "psbirrt-no_elliptical_sampling" in labels and "psbirrt-no_theta_cut" in labels
    for spec in specs[2:]:
        flag = spec.label.removeprefix("psbirrt-no_")
        assert dict(spec.params) == {flag: "false"}


def test_mbm_results_are_grouped_per_set(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("TAMP_MBM_DIR", raising=False)  # no path, no variable: the shipped sample
    config = BenchConfig(
        suite="mbm",
        planners=("psbirrt",),
        trials=1,
        max_problems=1,
        budget=Budget(time_limit_s=1.0, max_iterations=None),
        out=tmp_path,
    )
    result = run_bench(config)
    assert result.summary["groups"] == ["bookshelf_small_panda", "box_panda", "table_pick_panda"]
    assert len(result.records) == 6 and len(result.written.logs) == 3
    assert {r.problem for r in result.records} == {
        "bookshelf_small_panda/0001",
        "box_panda/0001",
        "table_pick_panda/0001",
    }
    assert "problem_set VARCHAR(128) = box_panda" in (tmp_path / "logs" / "mbm-box_panda-0001.log").read_text()


def test_ctrl_c_keeps_the_finished_runs(tmp_path: Path) -> None:
    config = BenchConfig(
        planners=("psbirrt",),
        distances=(3.13, 4.0),
        trials=3,
        budget=Budget(time_limit_s=1.0, max_iterations=100),
        out=tmp_path,
    )
    result = run_bench(config, BenchHooks(on_record=lambda r: signal.raise_signal(signal.SIGINT)))
    assert result.interrupted and result.total_runs == 12
    assert len(result.records) == 1 and result.written.logs == []
    assert (tmp_path / "results.csv").read_text().count("\n") == 2
    assert json.loads((tmp_path / "summary.json").read_text())["interrupted"] is True


def test_the_default_sweep_draws_every_pair_it_asks_for() -> None:
    """`tamp bench` with no options: every default distance gets its default number of pairs in the default
    scene (the pair search's budget once ran out at 6 rad, pair 49 of 100, and the whole sweep stopped)."""
    config = BenchConfig()
    experiments = table_experiments(config)
    assert [e.distance for e in experiments] == list(config.distances)
    assert [len(e.queries) for e in experiments] == [config.trials] * len(config.distances)
