"""Orders that cannot be met: ``after:`` cycles, ``rests_on:`` cycles, and stacking deadlocks.

A *deadlock* mixes the two kinds of precedence the task layer knows: ``o after d`` means d must be in
its bin before o is picked, and ``above`` resting on ``below`` means above must be in a bin before below
is picked. A cycle of such "waits for" edges has no order, so Fast Downward would only report the task
unsolvable; it is refused at load instead, naming the cycle and the reason for each of its edges.

Every walk is iterative (a 1,500-object chain in any file order is fine).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Mapping, Sequence

from tamp_cli.errors import DependencyCycleError

Locator = Callable[[Sequence[int | str]], str]


def find_cycle(graph: Mapping[str, Sequence[str]], order: Iterable[str]) -> list[str] | None:
    """A cycle ``[a, b, ..., a]`` of ``graph`` (node -> successors), searched from nodes in ``order``.

    Iterative depth-first search: no recursion, whatever the graph's depth.
    """
    state: dict[str, int] = {}  # 1 = on the current path, 2 = finished
    for start in order:
        if start in state:
            continue
        path: list[str] = [start]
        state[start] = 1
        iterators = [iter(graph.get(start, ()))]
        while iterators:
            nxt = next(iterators[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                iterators.pop()
                continue
            mark = state.get(nxt)
            if mark == 1:
                return [*path[path.index(nxt) :], nxt]
            if mark is None:
                state[nxt] = 1
                path.append(nxt)
                iterators.append(iter(graph.get(nxt, ())))
    return None


def check_after_cycles(after: Mapping[str, Sequence[str]], index: Mapping[str, int], locate: Locator) -> None:
    """Raise :class:`DependencyCycleError` naming the cycle when the ``after:`` lists form one."""
    cycle = find_cycle(after, after)
    if cycle:
        # Read "X after Y": each object comes after the next one.
        raise DependencyCycleError(
            f"{locate(['objects', index[cycle[0]], 'after'])}: `after:` constraints form a cycle "
            f"({' -> '.join(cycle)}, read 'comes after'); remove one of these dependencies"
        )


def check_rests_on_cycles(rests_on: Mapping[str, str], index: Mapping[str, int], locate: Locator) -> None:
    """Raise when objects rest on each other in a ring (``a rests_on b``, ``b rests_on a``)."""
    cycle = find_cycle({k: [v] for k, v in rests_on.items()}, rests_on)
    if cycle:
        raise DependencyCycleError(
            f"{locate(['objects', index[cycle[0]], 'rests_on'])}: `rests_on:` forms a cycle "
            f"({' -> '.join(cycle)}, read 'rests on'); an object cannot rest on what rests on it"
        )


def check_deadlocks(
    after: Mapping[str, Sequence[str]],
    stacked: Iterable[tuple[str, str]],
    index: Mapping[str, int],
    locate: Locator,
) -> None:
    """Raise when ``after:`` lists and stacking together leave no order in which to pick the objects.

    Args:
        after: object -> the objects it comes after.
        stacked: (below, above) pairs: ``above`` rests on ``below``.
    """
    waits: dict[str, list[str]] = {name: list(deps) for name, deps in after.items()}
    reason: dict[tuple[str, str], str] = {(o, d): f"{o} comes after {d}" for o, deps in after.items() for d in deps}
    for below, above in sorted(stacked):
        waits.setdefault(below, []).append(above)
        reason.setdefault((below, above), f"{above} rests on {below}")
    cycle = find_cycle(waits, list(after) + sorted(set(waits) - set(after)))
    if cycle is None:
        return
    steps = "; ".join(reason[(a, b)] for a, b in itertools.pairwise(cycle))
    raise DependencyCycleError(
        f"{locate(['objects', index[cycle[0]]])}: no order can pick these objects "
        f"({' -> '.join(cycle)}, read 'waits for': {steps}); remove an `after:` entry or restack them"
    )
