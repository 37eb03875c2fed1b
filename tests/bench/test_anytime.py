"""The cost-over-time summaries: every run counts, solved or not."""

from __future__ import annotations

from tamp_cli.bench.anytime import CostSeries, solved_share


def test_the_solved_share_counts_the_runs_that_never_solved() -> None:
    series = [
        CostSeries("rrtstar", "a", 0, ((0.5, 3.0), (1.0, 2.0))),
        CostSeries("rrtstar", "b", 0, ()),  # never solved: it still counts in the denominator
        CostSeries("ompl.RRTstar", "a", 0, ((2.0, 4.0),)),
    ]
    assert solved_share(series, "rrtstar", [0.1, 0.5, 5.0]) == [0.0, 50.0, 50.0]
    assert solved_share(series, "ompl.RRTstar", [1.0, 2.0]) == [0.0, 100.0]
