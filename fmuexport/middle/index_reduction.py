"""Index reduction: Pantelides' algorithm, then the dummy-derivative choice of states.

**Pantelides.**  With every variable whose derivative the model uses taken as a state (known,
integrated), each equation is matched to an unknown it can be solved for, only the highest
derivatives being unknowns.  Where an equation finds no augmenting path, every equation its
search visited is differentiated (:mod:`fmuexport.middle.differentiation`), every variable it
visited gets a derivative, and the derivatives take over the matching; again until the path is
found.  The pendulum's ``x^2 + y^2 = L^2`` is differentiated twice, an ideal gear's
``phi_a = ratio * phi_b`` twice.  An equation differentiated more than :data:`MAX_INDEX` times
is structurally singular and refused, naming it.

**Dummy derivatives** (Mattsson and Söderlind).  The differentiated equations make as many of
the state candidates algebraic ("dummy") as there are equations that were differentiated.  From
the highest derivatives of the differentiated constraints ``G1`` down: ``|G1|`` of the highest
derivatives they read, matched to them, are dummy derivatives; one level down, the equations
``G2`` they were differentiated from choose as many among the integrals of those, and so on:
every chosen variable below the top is a dummy state.  The choice honours ``stateSelect``:
each candidate costs the weights (:data:`WEIGHT`) of the variables it would make dummy, and
the matching of least total cost is taken (``always`` and ``prefer`` stay states where a cheaper choice
exists).  Where one constraint leaves several equally cheap choices whose pivots
(``d constraint / d candidate``) depend on the state, each is a *mode*: the FMU switches
between them at run time (:mod:`fmuexport.middle.state_selection`), as the pendulum must.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field

from modelica import ir
from modelica.lang.unparse import unparse_expr

from fmuexport.middle.differentiation import differentiate
from fmuexport.middle.expressions import reads, solvable_in
from fmuexport.middle.function_calls import inline_after_index_reduction
from fmuexport.middle.matching import augment, cheapest
from fmuexport.middle.problem import Problem, where
from fmuexport.middle.solving import pivot
from fmuexport.middle.solving import only_parameters

__all__ = ["MAX_INDEX", "WEIGHT", "Reduction", "describe", "dummy_sets", "reduce_index"]

#: How often one equation may be differentiated before the model counts as singular.
MAX_INDEX = 4
#: The cost of making a variable a dummy (algebraic), by its stateSelect.
WEIGHT = {"never": 0, "avoid": 1, "default": 3, "prefer": 30, "always": 1000}
#: The dummy-derivative choice tries at most this many matchings to keep dummy states apart.
SEARCH = 256
#: Modes are made for at most this many equally cheap choices.
MAX_MODES = 4


@dataclass
class Reduction:
    """What index reduction did: ``parent[e]`` the equation ``e`` is the derivative of."""

    parent: dict[int, int] = field(default_factory=dict)

    @property
    def child(self) -> dict[int, int]:
        return {p: c for c, p in self.parent.items()}

    def level(self, e: int) -> int:
        n = 0
        while e in self.parent:
            e = self.parent[e]
            n += 1
        return n

    def origin(self, e: int) -> int:
        while e in self.parent:
            e = self.parent[e]
        return e


def eligible(p: Problem, e: ir.Equal, states=None) -> list[str]:
    """The unknowns of ``e`` that matching may pair it with, a discrete one only as ``b = ...``;
    ``states``: the variables integrated (default: every one with a derivative)."""
    states = p.derivative if states is None else states
    out = []
    solvable = solvable_in(e.lhs) | solvable_in(e.rhs)
    order = list(dict.fromkeys([*reads(e.lhs), *reads(e.rhs)]))
    for name in order:
        if name in p.known or name in p.aliases or name not in p.variables or name in states:
            continue
        if name in p.discrete or p.variables[name].base_type != "Real":
            if (isinstance(e.lhs, ir.Ref) and e.lhs.name == name) or (isinstance(e.rhs, ir.Ref)
                                                                        and e.rhs.name == name):
                out.append(name)
            continue
        if name in solvable:
            out.append(name)
    return out


class _Live(Sequence):
    """The candidates of each equation, without the variables that have become states."""

    def __init__(self, p: Problem, base: list[list[str]]) -> None:
        self.p, self.base = p, base

    def __getitem__(self, i):  # type: ignore[override]
        return [v for v in self.base[i] if v not in self.p.derivative]

    def __len__(self) -> int:
        return len(self.base)


def describe(p: Problem, e: ir.Equal) -> str:
    """``file:line: lhs = rhs`` of an equation, for a refusal."""
    try:
        text = f"{unparse_expr(e.lhs)} = {unparse_expr(e.rhs)}"
    except Exception:  # noqa: BLE001 -- a node the unparser does not know: the location says enough
        text = "(equation)"
    return f"{where(e.span, p.where)}: {text[:200]}"


def reduce_index(p: Problem) -> Reduction:
    """Pantelides' algorithm on ``p`` (see the module docstring): the differentiated equations
    are appended to ``p.equations``."""
    red = Reduction()
    late = inline_after_index_reduction(p.functions)  # the structure without what they do not read
    base = [eligible(p, late(e)) for e in p.equations]
    live = _Live(p, base)
    equation: dict[str, int] = {}
    variable: list[str | None] = [None] * len(base)
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20 * len(base) + 1000))
    try:
        for k in range(len(base)):
            i = k
            while True:
                seen_eq: set[int] = set()
                seen_var: set[str] = set()
                if augment(i, live, equation, variable, seen_eq, seen_var):
                    break
                here = late(p.equations[i])
                if red.level(i) >= MAX_INDEX or not any(
                        n in p.variables and n not in p.parameters for n in reads(here.lhs))\
                        and not any(n in p.variables and n not in p.parameters for n in reads(here.rhs)):
                    involved = sorted({red.origin(j) for j in seen_eq})
                    raise p.refuse(
                        "the model is structurally singular: these equations have no unknown left to "
                        "determine (" + ", ".join(sorted(seen_var)) + " are all taken): "
                        + "; ".join(describe(p, p.equations[j]) for j in involved[:8]),
                        p.equations[red.origin(i)].span)
                for v in sorted(seen_var):
                    if v in p.discrete:
                        raise p.refuse(f"index reduction would differentiate the discrete variable {v}",
                                       p.equations[i].span)
                    p.derivative_of(v, p.equations[i].span)
                new_index: dict[int, int] = {}
                for j in sorted(seen_eq):
                    d = differentiate(p, p.equations[j])
                    new_index[j] = len(p.equations)
                    red.parent[new_index[j]] = j
                    p.equations.append(d)
                    base.append(eligible(p, late(d)))
                    variable.append(None)
                for v in sorted(seen_var):
                    j = equation.pop(v)
                    variable[j] = None
                    dv = p.derivative[v]
                    equation[dv] = new_index[j]
                    variable[new_index[j]] = dv
                i = new_index[i]
    finally:
        sys.setrecursionlimit(limit)
    return red


def _chain_cost(p: Problem, v: str, depth: int) -> tuple[int, int]:
    """The cost of making ``v``'s integrals, ``depth`` of them, dummies: their stateSelect
    weights, then how many are ``fixed = true`` (a dummy's start value becomes an initial
    equation, a state's is simply kept)."""
    integral = p.integral
    cost = fixed = 0
    for _ in range(depth):
        v = integral.get(v)  # type: ignore[assignment]
        if v is None:
            break
        cost += WEIGHT.get(p.state_select.get(v, "default"), 3)
        fixed += p.variables[v].fixed is True
    return cost, fixed


def _scalar(cost: tuple[int, int, bool]) -> int:
    """A candidate's (stateSelect weight, fixed starts, pivot not a literal) as one number
    ordered the same way."""
    weight, fixed, literal = cost
    return (weight * 4096 + fixed) * 2 + literal


def _matching(levels: list[int], candidates: dict[int, list[str]], reads_of, cost) -> dict[int, str] | None:
    """The cheapest matching of every equation of ``levels`` to one of its candidates: the sum
    of the stateSelect weights it makes dummy is least over the whole set, not taken one
    equation at a time (a chain of flanges from a ``prefer`` spring to a ``default`` mass: the
    mass's position is the dummy).  ``cost(e, v)`` is a tuple, compared in order."""
    choice = cheapest([{v: _scalar(cost(e, v)) for v in candidates[e] if v in reads_of(e)} for e in levels])
    return None if choice is None else dict(zip(levels, choice))


def dummy_sets(p: Problem, red: Reduction) -> list[tuple[frozenset[str], ir.Expr | None]]:
    """The dummy states of each mode, with the mode's pivot (None for a single mode)."""
    child = red.child
    tops = sorted(e for e in red.parent if e not in child)
    if not tops:
        return [(frozenset(), None)]
    integral = p.integral
    depth = {e: red.level(e) for e in tops}
    read_sets = {}

    def reads_of(e: int) -> set[str]:
        if e not in read_sets:
            eq = p.equations[e]
            read_sets[e] = set(reads(eq.lhs)) | set(reads(eq.rhs))
        return read_sets[e]

    def order(v: str) -> int:
        n = 0
        while v in integral:
            v = integral[v]
            n += 1
        return n

    def highest(e: int, derivatives_with_own: bool) -> list[str]:
        """The derivatives ``e`` reads that can be its dummy derivative: those that are not
        integrated themselves, and (``derivatives_with_own``) those that are but are
        derivatives of the constraint's order: a mass's ``v = der(s)`` chosen for a ``prefer``
        spring's ``v_rel = v_b - v_a`` makes the position ``s`` the dummy and keeps ``v`` a
        state (``der(v)`` is the mass's own)."""
        return [v for v in dict.fromkeys([*reads(p.equations[e].lhs), *reads(p.equations[e].rhs)])
                if v in integral and v not in p.known
                and (v not in p.derivative or derivatives_with_own and order(v) >= depth[e])]

    def cost(e: int, v: str) -> tuple:
        return (*_chain_cost(p, v, depth[e]), not _literal_pivot(p, e, v))

    def meeting(first: dict[int, str]) -> list[tuple[int, str]]:
        """Two (constraint, choice) pairs that would make one variable algebraic twice (the
        choice itself or its integrals, as many as the constraint's depth), or none."""
        seen: dict[str, tuple[int, str]] = {}
        for e, top in first.items():
            v: str | None = top
            for _ in range(depth[e] + 1):  # a chain shorter than the depth ends early
                if v is None:
                    break
                if v in seen:
                    return [seen[v], (e, top)]
                seen[v] = (e, top)
                v = integral.get(v)
        return []

    def total(first: dict[int, str]) -> int:
        return sum(_scalar(cost(e, v)) for e, v in first.items())

    def cheapest_apart() -> tuple[dict[int, str], dict[int, list[str]]] | None:
        """The cheapest matching whose choices' dummy states are all different: depth first
        over which of two meeting choices to forbid, a matching's cost being a bound on every
        one below it; None where :data:`SEARCH` matchings find none."""
        every = {e: sorted(highest(e, True), key=lambda v, e=e: cost(e, v)) for e in tops}
        best: tuple[dict[int, str], dict[int, list[str]]] | None = None
        best_total = 0
        stack: list[frozenset[tuple[int, str]]] = [frozenset()]
        tried: set[frozenset[tuple[int, str]]] = set()
        while stack and len(tried) < SEARCH:
            dropped = stack.pop()
            if dropped in tried:
                continue
            tried.add(dropped)
            candidates = {e: [v for v in every[e] if (e, v) not in dropped] for e in tops}
            found = _matching(tops, candidates, reads_of, cost)
            if found is None or best is not None and total(found) >= best_total:
                continue
            met = meeting(found)
            if not met:
                best, best_total = (found, candidates), total(found)
            stack.extend(dropped | {pair} for pair in reversed(met))
        return best

    def descend(first: dict[int, str]) -> tuple[frozenset[str], list[tuple[int, str]]]:
        dummies: set[str] = set()
        pairs = list(first.items())
        chosen = first
        while True:
            level = {red.parent[e]: integral.get(v) for e, v in chosen.items() if e in red.parent}
            if not level:
                return frozenset(dummies), pairs
            nxt = {}
            for e, v in level.items():
                if v is None or v not in reads_of(e):
                    # the integral does not occur one level down: any other integral candidate there
                    options = [w for w in reads_of(e) if w in p.derivative and w not in dummies
                               and w not in p.known]
                    if not options:
                        raise p.refuse("dummy derivative selection found no state to make algebraic for "
                                       "this constraint", p.equations[red.origin(e)].span)
                    v = sorted(options, key=lambda w: WEIGHT.get(p.state_select.get(w, "default"), 3))[0]
                nxt[e] = v
                dummies.add(v)
                pairs.append((e, v))
            chosen = nxt

    apart = cheapest_apart()
    if apart is not None:
        first, candidates = apart
    else:  # the highest derivatives alone, as Mattsson and Söderlind choose
        candidates = {e: sorted(highest(e, False), key=lambda v, e=e: cost(e, v)) for e in tops}
        first = _matching(tops, candidates, reads_of, cost)
    if first is None:
        e = tops[0]
        raise p.refuse("dummy derivative selection: the differentiated constraints have no independent "
                       "highest derivatives to make algebraic", p.equations[red.origin(e)].span)
    if len(tops) == 1:
        (e,) = tops
        best = cost(e, first[e])[0]  # equal stateSelect weights: the FMU chooses at run time
        ties = [v for v in candidates[e] if cost(e, v)[0] == best]
        pivots = [pivot(p.equations[e], v) for v in ties]
        if len(ties) > 1 and all(q is not None for q in pivots) and not all(
                only_parameters(q, p.parameters) for q in pivots):  # type: ignore[arg-type]
            modes = []
            for v in ties[:MAX_MODES]:
                dummies, pairs = descend({e: v})
                product: ir.Expr | None = None
                for j, w in pairs:
                    q = pivot(p.equations[j], w)
                    assert q is not None
                    product = q if product is None else ir.Binary("*", product, q)
                modes.append((dummies, product))
            return modes
    return [(descend(first)[0], None)]


def _literal_pivot(p: Problem, e: int, v: str) -> bool:
    q = pivot(p.equations[e], v)
    return isinstance(q, (ir.RealLiteral, ir.IntLiteral)) and q.value != 0
