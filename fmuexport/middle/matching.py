"""Maximum bipartite matching of equations and unknowns, and the structural singularity it
finds.

Equation ``i`` may be matched with the unknowns of ``candidates[i]`` (in order of preference:
the caller lists first the ones it can solve for explicitly).  Augmenting paths by depth-first
search, one equation at a time, an unmatched candidate taken first when there is one (the
cheap assignment that leaves most equations one step).  Where an equation finds no augmenting
path, the equations and variables its search visited are the structurally singular part:
more equations than they have unknowns.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["Matching", "augment", "match"]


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
