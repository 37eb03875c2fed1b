"""Compiling the bound-first checker's kernels before anything is timed.

numba compiles a kernel at its first call with each new combination of argument types (on a fresh
install: about 7 s for the four entry kernels on the development machine, more on shared cores), and
``cache=True`` only turns later runs' compilations into loads from disk (tens of milliseconds). Left to
the first real call, that happens inside the first planner queries: their time limits and a benchmark's
timed runs would be spent compiling (a cold ``tamp plan table_cleaning`` timed out one psbirrt query that
way). :func:`warm_kernels` calls every entry kernel of :class:`~tamp_cli.world.boundcheck.BoundChecker`
once, when the checker is made, with the argument types of its real calls: the checker's own model,
scratch and inner volumes, and writable C-contiguous float64 states (the checker copies read-only states
before passing them, so each kernel has one specialization; ``dispatcher.signatures`` lists them).

The warm-up changes nothing a later call sees: the work arrays it writes are restored afterwards.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from tamp_cli.world import edgepretest, proofkernels, statekernels
from tamp_cli.world.inscribed import PROOF_SLACK_M

if TYPE_CHECKING:
    from tamp_cli.world.boundcheck import BoundChecker

#: The kernels a :class:`~tamp_cli.world.boundcheck.BoundChecker` calls from Python.
ENTRY_KERNELS: dict[str, Any] = {
    "state_radius": statekernels.state_radius,
    "edge_scan": statekernels.edge_scan,
    "proven_state": proofkernels.proven_state,
    "classify": proofkernels.classify,
    "edge_pretest": edgepretest.edge_pretest,
}

_warmed = False


def signatures() -> dict[str, int]:
    """How many specializations each entry kernel has in this process (compiled or loaded from the cache)."""
    return {name: len(kernel.signatures) for name, kernel in ENTRY_KERNELS.items()}


def state_array(q: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``q`` as the kernels take a state: float64, C-contiguous and writable (a copy only when it is not)."""
    a = np.ascontiguousarray(q, dtype=np.float64)
    return a if a.flags.writeable else a.copy()


def warm_kernels(checker: BoundChecker) -> float:
    """Compile (or load from numba's cache) every entry kernel for ``checker``'s argument types, once per
    process; returns the time it took [s] (0 when already done, or when the model cannot be bounded and no
    kernel will be called for it)."""
    global _warmed
    if _warmed:
        return 0.0
    model = checker.model()
    if not model.ok:
        return 0.0
    from tamp_cli.world.boundcheck import _ZERO_STEP, _order_arrays

    t0 = time.perf_counter()
    inner = checker._inner_arrays(model)
    work = [a for a in (*model.scratch, *model.motion, *model.edge, *inner, checker._covered) if a.flags.writeable]
    saved = [a.copy() for a in work]
    try:
        q = state_array(checker.world.joints())
        margin = checker.clear_margin()
        depth = checker.tolerance_m + PROOF_SLACK_M
        k = ENTRY_KERNELS
        k["state_radius"](q, _ZERO_STEP, 0, 0, False, margin, *model.args, *model.scratch)
        k["proven_state"](q, -1, margin, depth, model.args, model.scratch, inner)
        order, wants = _order_arrays(1)
        k["edge_scan"](
            q, q.copy(), 1, order, wants, 0, True, margin, *model.args, *model.scratch, checker._covered,
            *model.motion, *model.edge,
        )  # fmt: skip
        k["edge_pretest"](
            q, q.copy(), 1, order, 0, edgepretest.PRETEST_POSITIONS, margin, depth, *model.args, *model.scratch,
            *inner,
        )  # fmt: skip
        none = np.empty(0, dtype=np.int64)
        k["classify"](
            np.empty((0, len(q))), checker.lower, checker.upper, margin, depth, model.args, model.scratch, inner,
            none, none.copy(),
        )  # fmt: skip
    finally:
        for a, s in zip(work, saved, strict=True):
            np.copyto(a, s)
    _warmed = True
    return time.perf_counter() - t0
