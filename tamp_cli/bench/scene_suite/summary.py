"""``results.csv`` and ``summary.json`` of the scene benchmark.

The time target compares each scene with the paper's scene run in the same benchmark: a scene with ``n``
objects gets a budget of ``(n / 3) x`` the paper scene's median wall time (the paper's scene has three
objects); ``median_budget_ratio`` is the median over scenes of wall time / budget (<= 1 meets the target).
"""

from __future__ import annotations

import csv
import io
import statistics
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import astuple, fields
from typing import Any

from tamp_cli.bench.scene_suite.spec import SceneRecord

__all__ = ["CSV_COLUMNS", "records_to_csv", "summarize_scenes"]

SCHEMA_VERSION = 1
CSV_COLUMNS = tuple(f.name for f in fields(SceneRecord))


def records_to_csv(records: Sequence[SceneRecord]) -> str:
    """One row per run (the paper's reference runs included, ``is_paper`` true)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in records:
        row = []
        for value in astuple(r):
            if isinstance(value, tuple):
                value = ";".join(str(v) for v in value)
            elif isinstance(value, float):
                value = f"{value:.3f}"
            elif isinstance(value, bool):
                value = "true" if value else "false"
            row.append(value)
        writer.writerow(row)
    return buffer.getvalue()


def _median(values: Sequence[float]) -> float | None:
    return float(statistics.median(values)) if values else None


def summarize_scenes(records: Sequence[SceneRecord], meta: dict[str, Any]) -> dict[str, Any]:
    """The summary.json document (see the module docstring and docs/scenes.md)."""
    scenes = [r for r in records if not r.is_paper]
    paper = [r for r in records if r.is_paper]
    ok = [r for r in scenes if r.success]
    paper_s = _median([r.wall_s for r in paper if r.success])
    failures: dict[str, dict[str, Any]] = {}
    for r in sorted((r for r in scenes if not r.success), key=lambda r: r.key):
        entry = failures.setdefault(r.failure_class, {"count": 0, "scenes": [], "failed_goals": Counter()})
        entry["count"] += 1
        entry["scenes"].append(r.scene)
        entry["failed_goals"].update(r.failed_goals)
        entry.setdefault("example", r.message)
    for entry in failures.values():
        entry["failed_goals"] = dict(entry["failed_goals"].most_common())
    by_objects: dict[int, list[SceneRecord]] = defaultdict(list)
    for r in scenes:
        by_objects[r.objects].append(r)
    ratios = [r.wall_s / (max(r.objects, 1) / 3 * paper_s) for r in scenes] if paper_s else []
    return {
        "suite": "scenes",
        "schema": SCHEMA_VERSION,
        **meta,
        "scenes": len(scenes),
        "succeeded": len(ok),
        "success_rate": len(ok) / len(scenes) if scenes else None,
        "replans": {
            "total": sum(r.replans for r in scenes),
            "mean": statistics.fmean([r.replans for r in scenes]) if scenes else None,
            "scenes_with_replans": sum(1 for r in scenes if r.replans),
            "succeeded_after_replans": sum(1 for r in ok if r.replans),
        },
        "failures": dict(sorted(failures.items(), key=lambda kv: (-kv[1]["count"], kv[0]))),
        "by_objects": {
            str(n): {
                "scenes": len(rs),
                "succeeded": sum(1 for r in rs if r.success),
                "median_wall_s": _median([r.wall_s for r in rs]),
            }
            for n, rs in sorted(by_objects.items())
        },
        "time": {
            "paper_wall_s": [round(r.wall_s, 3) for r in paper],
            "paper_median_wall_s": paper_s,
            "median_wall_s": _median([r.wall_s for r in scenes]),
            "median_objects": _median([float(r.objects) for r in scenes]),
            "median_budget_ratio": _median(ratios),
            "scenes_within_budget": (sum(1 for x in ratios if x <= 1.0) / len(ratios)) if ratios else None,
            "target_met": (_median(ratios) or float("inf")) <= 1.0 if ratios else None,
        },
        "paper": {
            "runs": len(paper),
            "succeeded": sum(1 for r in paper if r.success),
            "plan_lengths": sorted({r.plan_length for r in paper}),
            "goals_verified": [f"{r.goals_verified}/{r.goals_total}" for r in paper],
        },
    }
