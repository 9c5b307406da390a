"""One state selection made a computation: matching, BLT sorting, solving, tearing, and the
mixed continuous/discrete blocks.

With the states known, every other variable is an unknown; each equation is matched to one it
can be solved for (:mod:`fmuexport.middle.matching`; explicitly solvable ones preferred), the
matched equations sorted into strongly connected blocks (:mod:`fmuexport.middle.sorting`), each
block solved (:mod:`fmuexport.middle.solving`) or torn (:mod:`fmuexport.middle.tearing`).

**Discrete variables in a loop.**  A Boolean or Integer (``locked``, ``startForward``,
``mode`` of a friction element) and a relation extracted from a Real equation
(:func:`extract_relations`) are constant between events.  Where one is part of an algebraic
loop with continuous unknowns (the friction element's ``sa`` decides ``startForward``, which
decides how ``sa`` is computed), the continuous equations of the loop read its value from the
previous pass of the event iteration (``pre(b)``, the value the pass started with) and the
discrete equations follow the continuous part.  In continuous time that is its value (it cannot
change there); at an event, the framework repeats its passes while a discrete value changes
(``hexlowEventIteration``), so it stops at the consistent solution: the fixed point of "solve
the continuous part for the discrete values, recompute the discrete values".
"""

from __future__ import annotations

import dataclasses

from modelica import ir
from modelica.ir.evaluate import EvaluationError, evaluate
from modelica.ir.flat import FlatVariable
from modelica.ir.system import Block, Mode
from modelica.lang.unparse import unparse_expr

from fmuexport.middle.expressions import map_expr, reads, relations
from fmuexport.middle.index_reduction import describe, eligible
from fmuexport.middle.matching import match
from fmuexport.middle.model import held_pre
from fmuexport.middle.problem import Problem
from fmuexport.middle.solving import pivot, solve
from fmuexport.middle.sorting import components
from fmuexport.middle.tearing import tear

__all__ = ["RELATION", "causalize_mode", "extract_relations"]

#: The prefix of the Boolean variables that hold a relation of a Real equation.
RELATION = "$relation"


def extract_relations(p: Problem) -> None:
    """Every event-generating relation of a Real equation that reads an unknown which is not
    a state becomes a Boolean variable of its own (``$relationN = v > 0``), read where the
    relation was: so the relation can be frozen inside a loop (see the module docstring).
    Equal relations share one variable."""
    made: dict[ir.Expr, str] = {}
    states = set(p.derivative)
    extra: list[ir.Equal] = []

    def algebraic(node: ir.Expr) -> bool:
        return any(n not in p.known and n not in states and n in p.variables for n in reads(node))

    for k, e in enumerate(p.equations):
        if _is_discrete_equation(p, e):
            continue
        found = [r for r in relations(e.lhs)] + [r for r in relations(e.rhs)]
        found = [r for r in found if algebraic(r)]
        if not found:
            continue

        def replace(n: ir.Expr) -> ir.Expr | None:
            if n in made:
                return ir.Ref((made[n],))
            return None

        for r in found:
            if r not in made:
                name = f"{RELATION}{len(made) + 1}"
                made[r] = name
                try:
                    text = unparse_expr(r)
                except Exception:  # noqa: BLE001 -- only a description
                    text = "a relation"
                p.variables[name] = FlatVariable(name=name, base_type="Boolean", variability="discrete",
                                                 comment=f"= {text[:120]} (frozen between events)")
                p.discrete.add(name)
                extra.append(ir.Equal(ir.Ref((name,)), r, e.span))
        p.equations[k] = ir.Equal(map_expr(e.lhs, replace), map_expr(e.rhs, replace), e.span)
    p.equations.extend(extra)


def _is_discrete_equation(p: Problem, e: ir.Equal) -> bool:
    for side in (e.lhs, e.rhs):
        if isinstance(side, ir.Ref) and side.name in p.variables and (
                side.name in p.discrete or p.variables[side.name].base_type != "Real"):
            return True
    return False


class _Causalizer:
    def __init__(self, p: Problem, states: list[str]) -> None:
        self.p = p
        self.states = states
        self.state_set = set(states)
        self.order = {n: k for k, n in enumerate(p.variables)}
        self.unknowns = [n for n in p.variables if n not in p.known and n not in p.aliases
                         and n not in self.state_set]
        self.unknown_set = set(self.unknowns)
        self.equations = p.equations
        self.reads = [set(reads(e.lhs)) | set(reads(e.rhs)) for e in self.equations]
        self._solutions: dict[tuple[int, str], object] = {}
        self.fixed = set(p.parameters)  # parameters, and variables computed from parameters only
        self.fixed_values = dict(p.values)

    def discrete(self, v: str) -> bool:
        return v in self.p.discrete or self.p.variables[v].base_type != "Real"

    def solution(self, e: ir.Equal, key, v: str):
        k = (key, v)
        if k not in self._solutions:
            self._solutions[k] = solve(e, v, self.p.parameters, self.p.values, real=not self.discrete(v))
        return self._solutions[k]

    def matching(self) -> list[str]:
        candidates = []
        for i, e in enumerate(self.equations):
            options = eligible(self.p, e, self.state_set)
            options.sort(key=lambda v, i=i, e=e: self.solution(e, i, v) is None)
            candidates.append(options)
        m = match(candidates)
        if m.singular is not None:
            eqs, names = m.singular
            raise self.p.refuse(
                f"the model is structurally singular: {len(eqs)} equation(s) for {len(names)} unknown(s) "
                f"({', '.join(names) or 'none'}): " + "; ".join(describe(self.p, self.equations[j]) for j in eqs[:8]),
                self.equations[eqs[0]].span)
        free = [v for v in self.unknowns if v not in m.equation]
        if free:
            raise self.p.refuse(
                f"the model is underdetermined: no equation determines {', '.join(free[:12])}"
                + (f" and {len(free) - 12} more" if len(free) > 12 else "")
                + f" ({len(self.equations)} equations for {len(self.unknowns)} unknowns, "
                  f"states {', '.join(self.states) or 'none'})")
        return m.variable  # type: ignore[return-value]

    def blocks(self) -> tuple[Block, ...]:
        matched = self.matching()
        self.matched = matched
        self.of = {v: i for i, v in enumerate(matched)}
        nodes = list(range(len(self.equations)))
        needs = {i: sorted({self.of[v] for v in self.reads[i] if v in self.of and self.of[v] != i}) for i in nodes}
        out: list[Block] = []
        for comp in components(nodes, needs):
            blocks = self.component(comp, {i: self.equations[i] for i in comp})
            for b in blocks:
                self._note_fixed(b)
            out += blocks
        return tuple(out)

    def _note_fixed(self, b: Block) -> None:
        """A variable assigned from parameters only (``R_actual = R * (1 + alpha * (T - T_ref))``
        with a parameter ``T``) is fixed after initialization: a coefficient over it is as safe as
        one over parameters (its value at the defaults decides, as for parameters)."""
        if b.assignment is None or self.discrete(b.unknowns[0]):
            return
        if not set(reads(b.assignment)) <= self.fixed:
            return
        try:
            value = evaluate(b.assignment, self.fixed_values)
        except (EvaluationError, ArithmeticError, ValueError, TypeError):
            return
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            self.fixed.add(b.unknowns[0])
            self.fixed_values[b.unknowns[0]] = value

    def component(self, comp: list[int], eqs: dict[int, ir.Equal]) -> list[Block]:
        if len(comp) == 1:
            return [self.single(comp[0], eqs[comp[0]])]
        discrete = [i for i in comp if self.discrete(self.matched[i])]
        if not discrete:
            return [self.loop(comp, eqs)]
        continuous = [i for i in comp if i not in discrete]
        if not continuous:
            raise self.p.refuse("an algebraic loop of discrete variables ("
                                + ", ".join(self.matched[i] for i in comp) + "): "
                                + "; ".join(describe(self.p, eqs[i]) for i in comp[:6]), eqs[comp[0]].span)
        # the continuous equations read the loop's discrete values of the previous pass
        held = {self.matched[i] for i in discrete}

        def previous(n: ir.Expr) -> ir.Expr | None:
            if isinstance(n, ir.Call) and n.name == "pre":
                return n
            if isinstance(n, ir.Ref) and n.name in held:
                return held_pre(n)
            return None

        new = dict(eqs)
        for i in continuous:
            e = eqs[i]
            new[i] = ir.Equal(map_expr(e.lhs, previous), map_expr(e.rhs, previous), e.span)
        sub_reads = {i: (set(reads(new[i].lhs)) | set(reads(new[i].rhs))) for i in comp}
        needs = {i: sorted({self.of[v] for v in sub_reads[i] if v in self.of and self.of[v] in new
                            and self.of[v] != i}) for i in comp}
        out: list[Block] = []
        for sub in components(comp, needs):
            out += self.component(sub, {i: new[i] for i in sub})
        return out

    def single(self, i: int, e: ir.Equal) -> Block:
        v = self.matched[i]
        if e is self.equations[i]:
            s = self.solution(e, i, v)
        else:
            s = solve(e, v, self.p.parameters, self.p.values, real=not self.discrete(v))
        if s is None and not self.discrete(v) and len(self.fixed) > len(self.p.parameters):
            s = solve(e, v, self.fixed, self.fixed_values)
        if s is not None:
            return Block((v,), (e,), s.value, s.coefficient if s.coefficient is not None else ir.RealLiteral(1.0))
        if self.discrete(v):
            raise self.p.refuse(f"the {self.p.variables[v].base_type} variable {v} must be given as "
                                f"'{v} = expression' (it cannot be solved for here): {describe(self.p, e)}",
                                e.span)
        return Block((v,), (e,), None, pivot(e, v))

    def loop(self, comp: list[int], eqs: dict[int, ir.Equal]) -> Block:
        unknowns = [self.matched[i] for i in comp]
        occurs = {i: set(reads(eqs[i].lhs)) | set(reads(eqs[i].rhs)) for i in comp}

        def solve_safely(i: int, v: str):
            e = eqs[i]
            s = self.solution(e, i, v) if e is self.equations[i] else solve(e, v, self.p.parameters, self.p.values)
            if s is None and len(self.fixed) > len(self.p.parameters):
                s = solve(e, v, self.fixed, self.fixed_values)
            return None if s is None else s.value

        torn = tear(comp, sorted(unknowns, key=self.order.__getitem__), occurs, solve_safely, self.order)
        return Block(torn.unknowns, tuple(eqs[i] for i in torn.residuals), None, None,
                     tuple((v, value) for v, _, value in torn.assignments))


def causalize_mode(p: Problem, dummies: frozenset[str], pivot_: ir.Expr | None = None) -> Mode:
    """The :class:`Mode` integrating every state candidate of ``p`` but ``dummies``."""
    states = [x for x in p.variables if x in p.derivative and x not in dummies and x not in p.known]
    c = _Causalizer(p, states)
    blocks = c.blocks()
    return Mode(states=tuple(states), derivative={x: p.derivative[x] for x in states}, blocks=blocks, pivot=pivot_)


def fixed_starts(p: Problem, states: set[str], candidates: set[str]) -> list[ir.Equal]:
    """``v = start`` for each continuous unknown that is not a state and is declared ``fixed =
    true`` (a dummy state, an acceleration ``a(fixed = true)``): Modelica makes its start value an
    initial equation, and a state that is not fixed becomes free for it.  ``candidates``: the
    variables no mode integrates (only those are changed)."""
    out = []
    for x, v in list(p.variables.items()):
        if (x in states or x not in candidates or x in p.known or x in p.aliases or x in p.discrete
                or v.base_type != "Real" or v.fixed is not True or v.start is None):
            continue
        out.append(ir.Equal(ir.Ref((x,)), v.start, None))
        p.variables[x] = dataclasses.replace(v, fixed=None)
    return out
