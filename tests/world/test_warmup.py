"""The bound-first checker's kernels are compiled when the checker is made, never inside a planner query."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from tamp_cli.world import warmup
from tamp_cli.world.boundcheck import BoundChecker
from tamp_cli.world.world import World

REPO = Path(__file__).resolve().parents[2]

# A fresh interpreter: in this test process other tests may already have compiled the kernels.
_QUERIES = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from numba.core import event
    from tamp_cli.motion.ompl_query import MotionStatus, plan_motion
    from tamp_cli.scenario import load_scenario
    from tamp_cli.world import warmup
    from tamp_cli.world.boundcheck import BoundChecker
    from tamp_cli.world.world import World

    compiled = []

    class Compiles(event.Listener):
        def on_start(self, e):
            compiled.append(e.data["dispatcher"].py_func.__name__)

        def on_end(self, e):
            pass

    world = World.from_scenario(load_scenario(sys.argv[1]))
    checker = BoundChecker(world)
    before = warmup.signatures()
    event.register("numba:compile", Compiles())
    # Read-only states, as planners' samplers and MotionBenchMaker's queries hand them over.
    start = np.array(world.joints())
    goal = np.array([1.2, 0.3, -0.4, -1.9, 0.2, 2.2, 0.3])
    into_table = np.array([-1.2, 1.4, 0.0, -1.2, 0.0, 1.571, 0.785])
    for q in (start, goal, into_table):
        q.setflags(write=False)
    result = plan_motion(checker, start, goal, planner="psbirrt", time_limit_s=5.0, seed=1)
    assert result.status is MotionStatus.SOLVED, result.message
    checker.is_valid(into_table)
    checker.check_motion(start, into_table)
    states = np.random.default_rng(0).uniform(checker.lower, checker.upper, (200, 7))
    states.setflags(write=False)
    checker.valid_many(states)
    print(json.dumps({"before": before, "after": warmup.signatures(), "compiled": compiled}))
    """
)


def test_no_query_compiles_or_loads_a_kernel(tmp_path: Path) -> None:
    """After the checker is made, a psbirrt query, read-only states, one-by-one and batched checks add no
    specialization to any entry kernel (each has exactly one) and compile nothing."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-c", _QUERIES, str(REPO / "scenarios" / "table_cleaning.yaml")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["before"] == dict.fromkeys(warmup.ENTRY_KERNELS, 1)
    assert seen["after"] == seen["before"]
    assert seen["compiled"] == []


def test_the_warm_up_leaves_the_work_arrays_as_it_found_them(world: World) -> None:
    """The warm-up writes the model's scratch (poses, GJK hints, edge spans, inner balls) and restores it,
    so the kernels' later results do not depend on whether it ran."""
    checker = BoundChecker(world)
    model = checker.model()
    inner = checker._inner_arrays(model)
    arrays = [*model.scratch, *model.motion, *model.edge, *inner, checker._covered]
    for a in arrays:  # a recognisable state, unlike anything a kernel writes
        if a.flags.writeable:
            a[...] = (np.arange(a.size) % 3).reshape(a.shape)
    saved = [a.copy() for a in arrays]
    warmup._warmed = False
    assert warmup.warm_kernels(checker) > 0
    assert warmup.warm_kernels(checker) == 0.0  # once per process
    for a, s in zip(arrays, saved, strict=True):
        np.testing.assert_array_equal(a, s)
