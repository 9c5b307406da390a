"""The middle's passes in order: a flat class to a causalized ``System``.

1. :func:`~fmuexport.middle.problem.problem_of`: ``der(x)`` named, the knowns collected;
2. :func:`~fmuexport.middle.aliases.eliminate_aliases`: ``a = ±b``, ``a = constant``;
3. :func:`~fmuexport.middle.causal.extract_relations`: relations on algebraic unknowns as
   Booleans of their own, frozen in loops;
4. :func:`~fmuexport.middle.index_reduction.reduce_index` (Pantelides), the calls of functions
   annotated ``InlineAfterIndexReduction`` written out
   (:func:`~fmuexport.middle.function_calls.inline_after_index_reduction`), and
   :func:`~fmuexport.middle.index_reduction.dummy_sets` (dummy derivatives, stateSelect);
5. :func:`~fmuexport.middle.causal.causalize_mode` for each admissible state set: matching,
   BLT, solving, tearing, mixed blocks.

The result is a ``modelica.ir.system.System`` -- the form :mod:`fmuexport.middle.causalization`
reads into the back end's :class:`~fmuexport.middle.model.Model`, with
:mod:`fmuexport.middle.state_selection` choosing among several modes -- its when-clauses,
assertions and initial equations rewritten over the variables kept.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from modelica import ir
from modelica.ir.system import System

from fmuexport.errors import ExportError
from fmuexport.flat import FlatClass
from fmuexport.middle.aliases import eliminate_aliases
from fmuexport.middle.causal import causalize_mode, extract_relations, fixed_starts
from fmuexport.middle.expressions import map_expr, reads, substitute
from fmuexport.middle.function_calls import inline_after_index_reduction
from fmuexport.middle.index_reduction import dummy_sets, reduce_index
from fmuexport.middle.problem import Problem, problem_of
from fmuexport.middle.samples import sampled_conditions

__all__ = ["causalize_class"]


def _rewrite(p: Problem, node: ir.Expr, span=None) -> ir.Expr:
    return substitute(p.name_derivatives(node, span), p.aliases)


def _statement(p: Problem, s, span):
    match s:
        case ir.Assign(target=target, value=value):
            return ir.Assign(target, _rewrite(p, value, span))
        case ir.Reinit(target=target, value=value):
            replaced = p.aliases.get(target.name)
            if replaced is not None:
                if not isinstance(replaced, ir.Ref):
                    raise p.refuse(f"reinit({target.name}, ...): {target.name} is an alias of an expression, "
                                   "not a state", span)
                target = replaced
            return ir.Reinit(target, _rewrite(p, value, span))
        case ir.CallStatement(call=call):
            return ir.CallStatement(s.targets, ir.Call(call.name, tuple(_rewrite(p, a, span) for a in call.args),
                                                       call.named), s.span)
        case ir.Assert(condition=c, message=m, level=level):
            return ir.Assert(_rewrite(p, c, s.span), m, level, s.span)
    raise p.refuse(f"'{type(s).__name__}' in a when-clause is not supported", span)


def _when(p: Problem, when: ir.When) -> ir.When:
    return ir.When(tuple(ir.WhenBranch(_rewrite(p, b.condition),
                                       tuple(_statement(p, s, getattr(s, "span", None)) for s in b.body))
                         for b in when.branches))


def _when_order(whens: tuple[ir.When, ...]) -> tuple[ir.When, ...]:
    """The when-clauses, each after those that assign what it reads (not through ``pre``): at an
    event they are solved together with the equations, so ``r = distribution(r_raw)`` in one
    clause reads the ``r_raw`` that another clause, on the same ``sample``, assigns at that
    event (a noise block's); otherwise (and among clauses in a cycle) as declared."""
    assigned, read = [], []
    for when in whens:
        targets, used = set(), set()
        for branch in when.branches:
            used.update(reads(branch.condition))
            for statement in branch.body:
                if isinstance(statement, ir.Assign):
                    if isinstance(statement.target, ir.Ref):
                        targets.add(statement.target.name)
                    used.update(reads(statement.value))
                elif isinstance(statement, ir.Reinit):
                    used.update(reads(statement.value))
        assigned.append(targets)
        read.append(used)
    needs = [{j for j in range(len(whens)) if j != i and read[i] & assigned[j]} for i in range(len(whens))]
    order: list[int] = []
    placed: set[int] = set()
    while len(order) < len(whens):
        ready = next((i for i in range(len(whens)) if i not in placed and needs[i] <= placed),
                     next(i for i in range(len(whens)) if i not in placed))
        order.append(ready)
        placed.add(ready)
    return tuple(whens[i] for i in order)


def _initial_assignments(p: Problem) -> None:
    """``v = e`` (or ``pre(v) = e``) in the initial equations for a variable when-clauses assign,
    ``e`` over parameters, ``time`` and discrete variables (a Trapezoid's ``initial algorithm
    count := integer((time - startTime)/period)``): executed at initialization, as the branch of
    a ``when initial()`` clause is, each after the ones whose variables it reads.  There,
    ``pre(v)`` of a variable assigned so is the value assigned (the initial equations determine
    ``pre(v)``: a noise block's ``pre(state) = initialState(...)``, then ``r_raw =
    random(pre(state))``)."""
    assigned = p.known & p.discrete
    found: list[tuple[ir.Ref, ir.Expr]] = []
    kept = []
    of_pre = set()  # the variables assigned by pre(v) = e
    for e in p.initial_equations:
        one = e.lhs
        pre = isinstance(one, ir.Call) and one.name == "pre" and isinstance(one.args[0], ir.Ref)
        if pre:
            one = one.args[0]
        if (isinstance(one, ir.Ref) and one.name in assigned
                and all(n in p.known for n in reads(e.rhs))):
            found.append((one, e.rhs))
            if pre:
                of_pre.add(one.name)
        else:
            kept.append(e)
    targets = {ref.name for ref, _ in found}

    def current(own: str):
        def replace(n: ir.Expr) -> ir.Expr | None:
            if (isinstance(n, ir.Call) and n.name == "pre" and len(n.args) == 1 and isinstance(n.args[0], ir.Ref)
                    and n.args[0].name in of_pre and n.args[0].name != own):
                return n.args[0]
            return None
        return replace

    pending = [(ref, map_expr(value, current(ref.name))) for ref, value in found]
    body: list[ir.Statement] = []
    done: set[str] = set()
    while pending:
        # in order, each once what it reads of the others is assigned (a cycle: as written)
        ready = [k for k, (ref, value) in enumerate(pending)
                 if not {n for n in reads(value) if n in targets} - done - {ref.name}] or [0]
        for k in ready:
            body.append(ir.Assign(*pending[k]))
            done.add(pending[k][0].name)
        pending = [a for k, a in enumerate(pending) if k not in ready]
    if body:
        p.whens = (*p.whens, ir.When((ir.WhenBranch(ir.Call("initial", ()), tuple(body)),)))
    p.initial_equations = kept


def _discrete_starts(p: Problem) -> None:
    """``pre(v) = e`` or ``v = e`` for a discrete ``v`` and a parameter expression ``e`` (a
    ``Logical.Pre``'s ``pre(y) = pre_u_start``) is the start value of ``v``, with ``fixed =
    true``: the value before the first event, which is what a discrete variable starts from."""
    kept = []
    for e in p.initial_equations:
        target = None
        for one, other in ((e.lhs, e.rhs), (e.rhs, e.lhs)):
            if isinstance(one, ir.Call) and one.name == "pre" and isinstance(one.args[0], ir.Ref):
                one = one.args[0]
            if (isinstance(one, ir.Ref) and one.name in p.discrete and one.name in p.variables
                    and all(n in p.parameters for n in reads(other))):
                target = (one.name, other)
                break
        if target is None:
            kept.append(e)
            continue
        name, value = target
        p.variables[name] = dataclasses.replace(p.variables[name], start=value, fixed=True)
    p.initial_equations = kept


def _preferred_derivatives(p: Problem) -> list[str]:
    """The derivatives to declare for ``stateSelect = prefer`` or ``always`` on a variable that
    is itself a derivative and has none (a Translational spring-damper's ``v_rel = der(s_rel)``):
    with one the variable can be a state, the constraint that ties it to the masses' velocities
    being differentiated once more, as Dymola does; without, a mass's velocity would be a
    state in its place, and a ``reinit`` of that mass's velocity would keep the wrong one
    continuous."""
    integral = p.integral
    added = []
    for name, select in p.state_select.items():
        if (select in ("prefer", "always") and name in p.variables and name in integral
                and name not in p.derivative and name not in p.known and name not in p.discrete
                and name not in p.aliases):
            added.append(p.derivative_of(name))
    return added


def _reduce_index_preferring(p: Problem):
    """Index reduction with the derivatives of :func:`_preferred_derivatives`; without them
    where they make it fail (a preferred variable that cannot be differentiated is simply not
    a state, as the specification allows)."""
    equations, derivative, variables = list(p.equations), dict(p.derivative), dict(p.variables)
    added = _preferred_derivatives(p)
    if not added:
        return reduce_index(p)
    try:
        return reduce_index(p)
    except ExportError:
        p.equations, p.derivative, p.variables = equations, derivative, variables
        return reduce_index(p)


def causalize_class(flat_class: FlatClass, values: Mapping[str, object]) -> System:
    """``flat_class`` causalized (see the module docstring); ``values``: its parameters' values
    (Booleans as bools).  Refusals are :class:`~fmuexport.errors.ExportError` s naming the
    equations and variables, with file and line."""
    p = problem_of(flat_class, values)
    sampled_conditions(p)
    _initial_assignments(p)
    _discrete_starts(p)
    eliminate_aliases(p)
    extract_relations(p)
    reduction = _reduce_index_preferring(p)
    late = inline_after_index_reduction(p.functions)
    p.equations = [late(e) for e in p.equations]
    sets = dummy_sets(p, reduction)
    states = {x for x in p.derivative if x not in p.known}
    every_mode = set.intersection(*(states - dummies for dummies, _ in sets))
    not_in_any = set(p.variables) - (states - set.intersection(*(set(d) for d, _ in sets)))
    p.initial_equations += fixed_starts(p, every_mode, not_in_any if len(sets) > 1 else set(p.variables))
    modes = tuple(causalize_mode(p, dummies, pivot) for dummies, pivot in sets)
    index = 1 + max((reduction.level(e) for e in reduction.parent), default=0)
    return System(
        name=flat_class.name,
        variables=tuple(v for n, v in p.variables.items() if n not in p.aliases),
        modes=modes, index=index, aliases=dict(p.aliases),
        whens=_when_order(tuple(_when(p, w) for w in p.whens)),
        initial_equations=tuple(p.initial_equations),
        asserts=tuple(ir.Assert(_rewrite(p, a.condition, a.span), a.message, a.level, a.span) for a in p.asserts),
    )
