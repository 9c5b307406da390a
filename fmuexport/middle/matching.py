"""Maximum bipartite matching of equations and unknowns, and the structural singularity it
finds.

Equation ``i`` may be matched with the unknowns of ``candidates[i]`` (in order of preference:
the caller lists first the ones it can solve for explicitly).  Augmenting paths by depth-first
search, one equation at a time, an unmatched candidate taken first when there is one (the
cheap assignment that leaves most equations one step).  Where an equation finds no augmenting
path, the equations and variables its search visited are the structurally singular part:
more equations than they have unknowns.

:func:`cheapest` is the weighted form: a matching of every equation whose summed cost is least
(successive shortest augmenting paths), for choices such as the dummy derivatives', where the
first matching found may make a ``stateSelect = prefer`` variable algebraic while a ``default``
one would do.
"""

from __future__ import annotations

import sys
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["Matching", "augment", "cheapest", "match"]


@dataclass
class Matching:
    """``variable[i]``: the unknown equation ``i`` is matched with (None: unmatched);
    ``equation[v]``: the equation unknown ``v`` is matched with."""

    variable: list[str | None]
    equation: dict[str, int]
    #: for the first unmatched equation: what its search visited (equations, unknowns)
    singular: tuple[list[int], list[str]] | None = None


def augment(i: int, candidates: Sequence[Sequence[str]], equation: dict[str, int], variable: list[str | None],
            visited_eq: set[int], visited_var: set[str]) -> bool:
    """One augmenting path from equation ``i``; the matching is changed along it if found."""
    visited_eq.add(i)
    for v in candidates[i]:
        if v not in equation:
            equation[v] = i
            variable[i] = v
            return True
    for v in candidates[i]:
        if v in visited_var:
            continue
        visited_var.add(v)
        if augment(equation[v], candidates, equation, variable, visited_eq, visited_var):
            equation[v] = i
            variable[i] = v
            return True
    return False


def match(candidates: Sequence[Sequence[str]]) -> Matching:
    """A maximum matching (see the module docstring)."""
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 4 * len(candidates) + 1000))
    try:
        equation: dict[str, int] = {}
        variable: list[str | None] = [None] * len(candidates)
        singular = None
        for i in range(len(candidates)):
            visited_eq: set[int] = set()
            visited_var: set[str] = set()
            if not augment(i, candidates, equation, variable, visited_eq, visited_var) and singular is None:
                singular = (sorted(visited_eq), sorted(visited_var))
        return Matching(variable, equation, singular)
    finally:
        sys.setrecursionlimit(limit)


def cheapest(costs: Sequence[dict[str, int]]) -> list[str] | None:
    """A matching of every equation ``i`` to one of the unknowns of ``costs[i]`` (unknown ->
    cost) with the least total cost, or None where there is none.  Equations are added one at a
    time, each along the cheapest augmenting path (Bellman-Ford over the residual graph, where
    undoing a pair gains back its cost): that keeps the matching the cheapest of its size at each
    step.  Ties go to the unknown listed first."""
    equation: dict[str, int] = {}
    variable: list[str | None] = [None] * len(costs)
    for start in range(len(costs)):
        best: dict[int, int] = {start: 0}  # equation -> cost of the cheapest path reaching it
        reached: dict[str, tuple[int, int]] = {}  # unknown -> (cost, equation it is reached from)
        queue = deque([start])
        queued = {start}
        while queue:
            i = queue.popleft()
            queued.discard(i)
            for v, c in costs[i].items():
                if variable[i] == v:
                    continue
                total = best[i] + c
                if v not in reached or total < reached[v][0]:
                    reached[v] = (total, i)
                    j = equation.get(v)
                    if j is not None:
                        through = total - costs[j][v]
                        if through < best.get(j, through + 1):
                            best[j] = through
                            if j not in queued:
                                queue.append(j)
                                queued.add(j)
        free = [(total, k, v) for k, (v, (total, _)) in enumerate(reached.items()) if v not in equation]
        if not free:
            return None
        _, _, v = min(free)
        while True:  # flip the path back to the start
            _, i = reached[v]
            previous = variable[i]
            variable[i] = v
            equation[v] = i
            if i == start:
                break
            v = previous  # type: ignore[assignment]
    return variable  # type: ignore[return-value]
