"""The initialization system, causalized: each initial equation matched with the unknown it
determines, sorted into blocks, each solved by assignment where it can be.

The unknowns are the ``fixed = false`` parameters and the free states (see
``causalization._Reader.initial_unknowns``); an initial equation reads them directly or
through the calculated parameters and the model's equations (``der(x) = 0`` reads ``x``
through the equation of ``der(x)``).  So the structure of an initial equation is what it reads
closed over the parameter code and the equations of ``modelEvaluate``.  On that structure:
a matching (an equation ``u = e``, with ``e`` not reading ``u``, matched with ``u`` first),
Tarjan's strongly connected components in dependency order, and for each component:

* one equation ``u = e`` (or ``e = u``) matched with ``u``: the assignment ``u := e``, evaluated
  once -- a ``Filter``'s ``cr = base.CriticalDamping(order, normalized)``, then
  ``(r, a, b, ku) = roots.lowPass(cr, c0, c1, f_cut)`` from those, a ``GlobalSeed``'s
  ``id_impure = initializeImpureRandom(seed)`` after ``seed``;
* anything else (a true loop, an equation implicit in its unknown such as ``der(x) = 0``):
  Newton's method on those equations for those unknowns only, the blocks before it solved.

Impure functions (``impure function``: a random seed from the clock, a generator's global
state) are never iterated: an impure call in a Newton block, or in an equation or a calculated
parameter that such a block evaluates over its unknowns, is refused; an assignment that calls one
is evaluated once, and again only where what it reads has changed (the back end keeps what it
was evaluated with), so repeated solutions of the system (each pass of the event iteration at
initialization) see the same seed.  Its order is the order of the data dependencies, as the
Modelica specification has it (``impureRandom(id)`` reads the ``id`` that
``initializeImpureRandom`` returned).  An Integer or Boolean unknown must be given by an
assignment: Newton's method iterates on Reals.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping, Sequence

from modelica import ir

from fmuexport.errors import ExportError
from fmuexport.middle.matching import match
from fmuexport.middle.model import InitialBlock, expression_nodes, variables_in
from fmuexport.middle.sorting import components

__all__ = ["causal_initialization", "computed_reads", "impure_calls", "impure_functions"]


def _where(span: ir.Span | None, fallback: str) -> str:
    return f"{span.file}:{span.line}" if span is not None else fallback


def _called(node: object, out: set[str]) -> None:
    """The names of the calls anywhere in ``node`` (a function's statements, expressions) into ``out``."""
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ir.Call):
            out.add(n.name)
        if isinstance(n, (tuple, list)):
            stack.extend(n)
        elif dataclasses.is_dataclass(n) and not isinstance(n, type):
            stack.extend(getattr(n, f.name) for f in dataclasses.fields(n))


def impure_functions(functions: Mapping[str, object]) -> frozenset[str]:
    """The functions that are impure: declared ``impure``, or calling one (Modelica's
    ``initializeImpureRandom``, declared pure, stores the generator's state by an impure call)."""
    calls: dict[str, set[str]] = {}
    impure = set()
    for name, f in functions.items():
        if f is None:
            continue
        if getattr(f, "impure", False):
            impure.add(name)
        calls[name] = set()
        _called(getattr(f, "body", ()), calls[name])
    changed = True
    while changed:
        changed = False
        for name, callees in calls.items():
            if name not in impure and callees & impure:
                impure.add(name)
                changed = True
    return frozenset(impure)


def impure_calls(node: ir.Expr, impure: frozenset[str]) -> list[str]:
    """The impure functions ``node`` calls, in order, each once."""
    return list(dict.fromkeys(n.name for n in expression_nodes(node) if isinstance(n, ir.Call) and n.name in impure))


def _scalar(node: ir.Expr) -> str | None:
    """The scalar a reference names: ``v`` or ``v[1, 2]``; None for anything else."""
    match node:
        case ir.Ref(name=name):
            return name
        case ir.Subscript(base=ir.Ref(name=base), indices=indices) if all(
                isinstance(i, ir.IntLiteral) for i in indices):
            return f"{base}[{', '.join(str(i.value) for i in indices)}]"
    return None


class _Structure:
    """What each name depends on among the unknowns, through ``computed`` (a name computed by the
    parameter code or the model's equations -> the names its expression reads)."""

    def __init__(self, unknowns: Sequence[str], computed: Mapping[str, Iterable[str]]) -> None:
        self.unknowns = set(unknowns)
        self.computed = {n: tuple(r) for n, r in computed.items()}
        # a name read with a subscript that is no literal (v[i]): every element of v
        self.elements: dict[str, set[str]] = {}
        for n in (*self.unknowns, *self.computed):
            if "[" in n:
                self.elements.setdefault(n.split("[", 1)[0], set()).add(n)
        self.memo: dict[str, frozenset[str]] = {}

    def names(self, name: str) -> Iterable[str]:
        return self.elements.get(name, ()) if name not in self.unknowns and name not in self.computed else (name,)

    def of(self, name: str) -> frozenset[str]:
        """The unknowns ``name``'s value depends on."""
        if name in self.memo:
            return self.memo[name]
        # iterative depth-first, so that a long chain of equations needs no deep recursion
        stack = [name]
        self.memo.setdefault(name, frozenset())
        while stack:
            n = stack[-1]
            pending = [r for read in self.computed.get(n, ()) for r in self.names(read) if r not in self.memo]
            if pending:
                for r in pending:
                    self.memo[r] = frozenset()  # a cycle (none is expected) reads as no dependency
                    stack.append(r)
                continue
            stack.pop()
            if n in self.unknowns:
                self.memo[n] = frozenset((n,))
            else:
                self.memo[n] = frozenset().union(*(self.memo[r] for read in self.computed.get(n, ())
                                                   for r in self.names(read)))
        return self.memo[name]

    def of_expression(self, node: ir.Expr) -> frozenset[str]:
        return frozenset().union(*(self.of(r) for read in variables_in(node) for r in self.names(read)))


def causal_initialization(unknowns: Sequence[str], equations: Sequence[ir.Equal], guesses: Mapping[str, float],
                          computed: Mapping[str, Iterable[str]], calculated: set[str],
                          impure: frozenset[str], impure_computed: Mapping[str, Sequence[str]],
                          types: Mapping[str, str], where: str) -> tuple[InitialBlock, ...]:
    """The blocks of the initialization system (see the module docstring) in the order they are
    solved.  ``computed``: each variable the parameter code (``calculated`` of them) or the
    model's equations compute, and what it reads; ``impure``: the impure functions' names;
    ``impure_computed``: the computed variables whose expression calls one (and which);
    ``types``: each variable's base type; ``where``: the class's file, for messages."""
    if not unknowns:
        return ()
    structure = _Structure(unknowns, computed)
    order = {u: k for k, u in enumerate(unknowns)}
    depends = [structure.of_expression(e.lhs) | structure.of_expression(e.rhs) for e in equations]

    def explicit(e: ir.Equal) -> tuple[str, ir.Expr] | None:
        for one, other in ((e.lhs, e.rhs), (e.rhs, e.lhs)):
            u = _scalar(one)
            if u in structure.unknowns and u not in structure.of_expression(other):
                return u, other
        return None

    solutions = [explicit(e) for e in equations]
    candidates = []
    for d, s in zip(depends, solutions):
        first = [s[0]] if s is not None else []
        candidates.append(first + sorted(d - set(first), key=order.__getitem__))
    m = match(candidates)
    unmatched = [u for u in unknowns if u not in m.equation]
    if m.singular is not None or unmatched:
        eqs = m.singular[0] if m.singular is not None else []
        text = "; ".join(f"{_where(equations[j].span, where)}" for j in eqs[:8])
        raise ExportError(
            f"{_where(equations[eqs[0]].span if eqs else None, where)}: the initialization system is structurally "
            f"singular: {len(equations)} initial equation(s) for {len(unknowns)} unknown(s)"
            + (f"; the equations at {text} determine none of the unknowns left" if eqs else "")
            + (f"; no initial equation determines {', '.join(unmatched[:12])}" if unmatched else ""))
    matched: list[str] = m.variable  # type: ignore[assignment]
    needs = {i: sorted({m.equation[u] for u in depends[i]} - {i}) for i in range(len(equations))}
    blocks = []
    for component in components(range(len(equations)), needs):
        span = equations[component[0]].span
        block_unknowns = tuple(sorted((matched[i] for i in component), key=order.__getitem__))
        members = sorted(component, key=lambda i: order[matched[i]])
        reads = {r for i in members for side in (equations[i].lhs, equations[i].rhs) for r in variables_in(side)}
        evaluate = any(r in computed and r not in calculated for r in reads)
        calculate = evaluate or any(r in calculated and structure.of(r) for r in reads)
        residuals = tuple(ir.Binary("-", equations[i].lhs, equations[i].rhs) for i in members)
        s = solutions[component[0]]
        if len(component) == 1 and s is not None and s[0] == matched[component[0]]:
            target, value = s
            called = impure_calls(value, impure)
            cache: tuple[str, ...] = ()
            if called:
                cache = tuple(sorted(set(variables_in(value))))
                odd = [n for n in cache if n not in types and n != "time"]
                if odd:
                    raise ExportError(
                        f"{_where(span, where)}: the initial equation for {target} calls the impure function "
                        f"{called[0]} and reads {odd[0]} with a subscript that is not a literal: an impure "
                        "call is evaluated once, again only where what it reads changes, and that must be "
                        "variables (not supported)")
            blocks.append(InitialBlock((target,), residuals, value, (guesses.get(target, 0.0),), calculate, evaluate,
                                       tuple(called), cache, span))
            continue
        names = ", ".join(block_unknowns)
        what = "an algebraic loop" if len(component) > 1 else "an equation implicit in its unknown"
        for i in members:
            called = impure_calls(equations[i].lhs, impure) + impure_calls(equations[i].rhs, impure)
            if called:
                raise ExportError(
                    f"{_where(equations[i].span, where)}: the initial equation calls the impure function "
                    f"{called[0]} in {what} of the initialization system (for {names}): Newton's method "
                    "would call it again at each iteration, and an impure function must be evaluated once "
                    "(not supported)")
        for name, called in impure_computed.items():
            if called and (calculate or evaluate) and structure.of(name) & set(block_unknowns):
                raise ExportError(
                    f"{_where(span, where)}: {name} calls the impure function {called[0]} and is evaluated "
                    f"in {what} of the initialization system (for {names}): Newton's method would call it "
                    "again at each iteration, and an impure function must be evaluated once (not supported)")
        discrete = [u for u in block_unknowns if types.get(u, "Real") != "Real"]
        if discrete:
            raise ExportError(
                f"{_where(span, where)}: the {types[discrete[0]]} {discrete[0]} is determined by {what} of the "
                f"initialization system (for {names}): an Integer or Boolean unknown must be given "
                f"explicitly, {discrete[0]} = expression (not supported)")
        blocks.append(InitialBlock(block_unknowns, residuals, None,
                                   tuple(guesses.get(u, 0.0) for u in block_unknowns), calculate, evaluate,
                                   span=span))
    return tuple(blocks)


def computed_reads(entries: Iterable[tuple[Sequence[str], ir.Expr]],
                   read: Callable[[ir.Expr], Iterable[str]] = variables_in) -> dict[str, tuple[str, ...]]:
    """``{name: what it reads}`` for entries ``(names computed, expression)``."""
    out: dict[str, tuple[str, ...]] = {}
    for names, expression in entries:
        reads = tuple(dict.fromkeys(read(expression)))
        for n in names:
            out[n] = reads
    return out
