"""Tearing of an algebraic loop: few iteration variables, the rest computed from them.

A strongly connected block of equations ``E`` and unknowns ``V`` is handed to Newton's method
on as few unknowns as the heuristic finds, the others assigned in order from them (Cellier's
and OpenModelica's greedy scheme):

1. while an equation has exactly one unknown left that it can be solved for safely (the rule
   of :mod:`fmuexport.middle.solving`: never a division by a variable), it is that unknown's
   assignment;
2. otherwise one more unknown becomes a tearing variable: the one from which step 1 assigns
   the most unknowns (a look-ahead, in loops up to :data:`LOOKAHEAD` unknowns), then the one
   that makes the most equations assignable at once, then the one in the most equations, then
   the first declared; go to 1.

The equations left over are the residuals, as many as there are tearing variables.  The
heated resistor (``v = R_actual * i``, ``LossPower = v * i``, ``T = T0 + LossPower / G``,
``R_actual = R * (1 + alpha * (T - T_ref))``) tears on ``i``: nothing divides by the voltage
or by the resistance, and the residual ``v - R_actual * i`` has the derivative ``-R_actual``
(never singular), where tearing on ``LossPower`` would compute ``i = LossPower / v`` and fail
at every zero crossing of ``v``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from modelica import ir

__all__ = ["LOOKAHEAD", "Torn", "tear"]

#: Loops up to this size choose each tearing variable by how far it propagates (step 2).
LOOKAHEAD = 300


@dataclass(frozen=True)
class Torn:
    """Newton on ``unknowns`` with ``residuals`` (equations), then ``assignments`` in order."""

    unknowns: tuple[str, ...]
    residuals: tuple[int, ...]
    assignments: tuple[tuple[str, int, ir.Expr], ...]  # (variable, equation, value)


def tear(equations: Sequence[int], unknowns: Sequence[str], occurs: Mapping[int, set[str]],
         solve: Callable[[int, str], ir.Expr | None], order: Mapping[str, int]) -> Torn:
    """Tear the block (see the module docstring); ``occurs[e]``: the unknowns equation ``e``
    reads; ``solve(e, v)``: ``e`` solved safely for ``v``, or None."""
    block = set(unknowns)
    occ = {e: occurs[e] & block for e in equations}
    left = {e: set(occ[e]) for e in equations}
    unknown = set(unknowns)
    remaining = list(equations)
    cache: dict[tuple[int, str], ir.Expr | None] = {}

    def solved(e: int, v: str) -> ir.Expr | None:
        key = (e, v)
        if key not in cache:
            cache[key] = solve(e, v)
        return cache[key]

    tears: list[str] = []
    assignments: list[tuple[str, int, ir.Expr]] = []

    def known(v: str) -> None:
        unknown.discard(v)
        for e in remaining:
            left[e].discard(v)

    while unknown:
        progress = True
        while progress:
            progress = False
            for e in list(remaining):
                if len(left[e]) == 1:
                    (v,) = left[e]
                    value = solved(e, v)
                    if value is not None:
                        assignments.append((v, e, value))
                        remaining.remove(e)
                        known(v)
                        progress = True
        if not unknown:
            break

        def propagated(v: str) -> int:
            """How many unknowns become assignable, in a chain, once ``v`` is known."""
            if len(unknown) > LOOKAHEAD:
                return 0
            now = {e: set(left[e]) - {v} for e in remaining}
            todo = list(remaining)
            count = 0
            progress = True
            while progress:
                progress = False
                for e in list(todo):
                    if len(now[e]) == 1:
                        (w,) = now[e]
                        if solved(e, w) is not None:
                            todo.remove(e)
                            count += 1
                            for f in todo:
                                now[f].discard(w)
                            progress = True
            return count

        def score(v: str) -> tuple:
            ready = 0
            for e in remaining:
                if v in left[e] and len(left[e]) == 2:
                    (w,) = left[e] - {v}
                    ready += solved(e, w) is not None
            return (propagated(v), ready, sum(v in left[e] for e in remaining), -order.get(v, 0))

        best = max(sorted(unknown, key=lambda v: order.get(v, 0)), key=score)
        tears.append(best)
        known(best)
    return Torn(tuple(tears), tuple(remaining), tuple(assignments))
