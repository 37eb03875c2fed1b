"""The benchmark's plots and report.html, from real runs: overlapping planners stay visible, MBM sets are
bars, every figure names n, the time limit and the seed, success and length carry intervals."""

from __future__ import annotations

import base64
import html
import io
import json
import re
from pathlib import Path

import imageio.v3 as iio
import pytest

from tamp_cli.bench import BenchConfig, BenchResult, Budget, run_bench
from tamp_cli.bench.intervals import wilson_interval
from tamp_cli.bench.plots import PLOT_FILES, figure_note, planner_colors, pyplot, write_plots
from tamp_cli.bench.titles import table_title


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> BenchResult:
    """The small sweep of tests/bench/conftest.py, through the Python API (for its records)."""
    config = BenchConfig(
        planners=("psbirrt", "birrt"), distances=(3.13, 4.0), trials=3, seed=3,
        budget=Budget(time_limit_s=2.0, max_iterations=300), out=tmp_path_factory.mktemp("sweep"),
    )  # fmt: skip
    return run_bench(config)


@pytest.fixture(scope="module")
def mbm(tmp_path_factory: pytest.TempPathFactory) -> BenchResult:
    config = BenchConfig(
        suite="mbm", planners=("psbirrt",), trials=1, max_problems=1,
        budget=Budget(time_limit_s=1.0, max_iterations=None), out=tmp_path_factory.mktemp("mbm"),
    )  # fmt: skip
    return run_bench(config)


def test_planner_colours_do_not_repeat_up_to_twenty() -> None:
    for n in (1, 5, 10, 11, 20, 25):
        colors = planner_colors(n)
        assert len(colors) == n and len(set(colors)) == n


def test_figure_note_names_n_the_time_limit_and_the_seed(sweep: BenchResult) -> None:
    assert (
        figure_note(sweep.summary, sweep.records)
        == "n = 3 runs per planner and distance; time limit 2 s; at most 300 iterations; seed 3"
    )


def test_success_points_of_equal_planners_do_not_overlap(
    sweep: BenchResult, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    records, summary, planners = sweep.records, sweep.summary, sweep.planners
    figures = capture_figures(monkeypatch)
    write_plots(records, summary, planners, tmp_path)
    ax = figures[0].axes[0]
    bars = list(ax.containers)  # one ErrorbarContainer per planner: data line, caps, bars
    assert [c.get_label() for c in bars] == planners
    lines = [c.lines[0] for c in bars]
    xs = [tuple(line.get_xdata()) for line in lines]
    assert len(set(xs)) == len(planners)  # each planner sideways at its own place
    assert len({line.get_marker() for line in lines}) == len(planners)
    assert "seed 3" in ax.get_title() and "n = 3" in ax.get_title() and "time limit 2 s" in ax.get_title()
    legend = ax.get_legend()
    figures[0].canvas.draw()
    assert legend is not None and legend.get_window_extent().x0 >= ax.get_window_extent().x1  # outside the axes
    # Wilson intervals: the error bar of each planner spans the interval of its success count.
    first = summary["groups"][0]
    for planner, container in zip(planners, bars, strict=True):
        runs = [r for r in records if r.planner == planner and r.group == first]
        lo, hi = wilson_interval(sum(r.success for r in runs), len(runs))
        segment = container.lines[2][0].get_segments()[0]
        assert (segment[0][1], segment[1][1]) == pytest.approx((100 * lo, 100 * hi))
    length = figures[1].axes[0]
    assert all(len(c.lines[2][0].get_segments()) == len(summary["groups"]) for c in length.containers)


def test_mbm_sets_are_grouped_bars(mbm: BenchResult, monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    records, summary, planners = mbm.records, mbm.summary, mbm.planners
    figures = capture_figures(monkeypatch)
    write_plots(records, summary, planners, tmp_path)
    ax = figures[0].axes[0]
    assert ax.get_lines() == [] or all(line.get_label().startswith("_") for line in ax.get_lines())  # no line
    bars = [p for p in ax.patches if p.get_height() >= 0]
    assert len(bars) == len(planners) * len(summary["groups"])
    assert [t.get_text() for t in ax.get_xticklabels()] == summary["groups"]
    for name in PLOT_FILES:
        assert iio.imread(tmp_path / name).shape[0] > 300


def test_mbm_table_is_titled_after_its_suite(mbm: BenchResult) -> None:
    title = table_title(mbm.summary)
    assert title.startswith("MotionBenchMaker suite") and "Table I" not in title
    assert f">{title}<" in html.unescape((mbm.out / "report.html").read_text(encoding="utf-8"))


def test_bench_report_html_holds_the_tables_and_plots(small_sweep: tuple[Path, str]) -> None:
    out, _ = small_sweep
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    planners = summary["planners"]
    page = (out / "report.html").read_text(encoding="utf-8")
    results = page[page.index('id="results"') : page.index('id="effort"')]
    for group in summary["groups"]:
        assert f"<td>{group}</td>" in results
    for planner in planners:
        assert f"<th>{planner}<br>" in results
        cell = summary["results"][summary["groups"][0]][planner]
        assert f"{cell['solved']}/{cell['runs']}" in results
    images = [iio.imread(io.BytesIO(base64.b64decode(b))) for b in re.findall(r"data:image/png;base64,([^\"]+)", page)]
    plots = [*PLOT_FILES, "anytime.png"] if (out / "anytime.png").is_file() else list(PLOT_FILES)
    assert [im.shape[:2] for im in images] == [iio.imread(out / name).shape[:2] for name in plots]
    assert table_title(summary) in html.unescape(page) and '<a href="results.csv">' in page


def capture_figures(monkeypatch: pytest.MonkeyPatch) -> list:
    """Keep every figure write_plots makes (it closes them after saving), to inspect what it drew."""
    plt = pyplot()
    made: list = []
    real = plt.subplots

    def subplots(*args, **kwargs):  # type: ignore[no-untyped-def]
        fig, ax = real(*args, **kwargs)
        made.append(fig)
        return fig, ax

    monkeypatch.setattr(plt, "subplots", subplots)
    monkeypatch.setattr(plt, "close", lambda fig: None)
    return made


def test_anytime_plot_names_the_runs_and_keeps_the_planner_colours(
    sweep: BenchResult, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from tamp_cli.bench.anytime import CostSeries, write_anytime_plot

    planners = sweep.planners
    series = [CostSeries(planners[1], "d=3.13", k, ((0.05 * (k + 1), 5.0), (0.5, 4.0))) for k in range(3)]
    series.append(CostSeries(planners[1], "d=3.13", 3, ()))  # a run that never solved counts too
    figures = capture_figures(monkeypatch)
    note = figure_note(sweep.summary, sweep.records)
    write_anytime_plot(series, planners, 2.0, tmp_path / "anytime.png", note)
    fig = figures[0]
    assert fig._suptitle.get_text() == note
    solved, cost = fig.axes[:2]
    (line,) = solved.get_lines()
    assert line.get_label() == planners[1] and line.get_color() == planner_colors(len(planners))[1]
    assert max(line.get_ydata()) == pytest.approx(75.0)  # 3 of the 4 runs
    fig.canvas.draw()
    assert cost.get_legend().get_window_extent().x0 >= cost.get_window_extent().x1  # outside the axes
