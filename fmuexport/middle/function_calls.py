"""Calls of compiled functions through the middle: what ``modelica``'s causalization must not
get wrong about them.

* An array argument (``f({a, b})``, a nested ``ir.Array`` as :mod:`fmuexport.flat` passes it)
  is invisible to ``modelica.ir.rewrite.names``, which does not look into arrays: an equation
  ``y = f({z, w})`` would be sorted before the equations of ``z`` and ``w``.  So every array
  is written as a call ``$array(...)`` (whose arguments every pass reads) before causalization,
  and back after (:func:`hide_arrays`, :func:`restore_arrays`).
* Named arguments (``$output``/``$element``, which select a scalar of a call's outputs) are
  dropped by passes of ``modelica`` 0.0.205 that rebuild calls (``derive.simplify``): ``y[1] =
  f(x)`` and ``y[2] = f(x)`` would both take the first element.  So a call with named arguments
  is written ``$named(f(...), "name1", value1, ...)`` meanwhile.
* External objects are parameters that are not variables: their names are known to the
  parameter order (:func:`opaque_names`), and a calculated parameter computed by a function (or
  from an object) has no value at export time: its default is NaN, its value computed by the
  generated code at initialization.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from modelica import ir
from modelica.ir.flat import FlatModel

from fmuexport.middle.model import Loop, Model, WhenBranch, WhenClause

__all__ = ["ARRAY", "NAMED", "hide_arrays", "map_expression", "opaque_names", "restore_arrays"]

#: the call that stands for an array literal during causalization
ARRAY = "$array"
#: the call that carries another call's named arguments during causalization
NAMED = "$named"


def map_expression(node: ir.Expr, fn: Callable[[ir.Expr], ir.Expr | None]) -> ir.Expr:
    """``node`` rebuilt bottom-up, each node replaced by ``fn(node)`` where that is not None."""
    match node:
        case ir.Call(name=name, args=args, named=named):
            node = ir.Call(name, tuple(map_expression(a, fn) for a in args),
                           tuple((k, map_expression(v, fn)) for k, v in named))
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            node = ir.Binary(op, map_expression(lhs, fn), map_expression(rhs, fn))
        case ir.Unary(op=op, operand=o):
            node = ir.Unary(op, map_expression(o, fn))
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            node = ir.IfExpr(map_expression(c, fn), map_expression(t, fn), map_expression(o, fn))
        case ir.Array(elements=elements):
            node = ir.Array(tuple(map_expression(e, fn) for e in elements))
        case ir.Matrix(rows=rows):
            node = ir.Array(tuple(ir.Array(tuple(map_expression(e, fn) for e in row)) for row in rows))
        case ir.Subscript(base=base, indices=indices):
            node = ir.Subscript(base, tuple(map_expression(i, fn) for i in indices))
    replaced = fn(node)
    return node if replaced is None else replaced


def _has_hidden(node: ir.Expr | None) -> bool:
    from fmuexport.middle.model import expression_nodes
    return node is not None and any(isinstance(n, (ir.Array, ir.Matrix)) or (isinstance(n, ir.Call) and n.named)
                                    for n in expression_nodes(node))


def _hidden(n: ir.Expr) -> ir.Expr | None:
    if isinstance(n, ir.Array):
        return ir.Call(ARRAY, n.elements)
    if isinstance(n, ir.Call) and n.named:
        named = tuple(x for k, value in n.named for x in (ir.StringLiteral(k), value))
        return ir.Call(NAMED, (ir.Call(n.name, n.args), *named))
    return None


def _shown(n: ir.Expr) -> ir.Expr | None:
    if isinstance(n, ir.Call) and n.name == ARRAY:
        return ir.Array(n.args)
    if isinstance(n, ir.Call) and n.name == NAMED:
        inner, rest = n.args[0], n.args[1:]
        named = tuple((rest[k].value, rest[k + 1]) for k in range(0, len(rest), 2))  # type: ignore[union-attr]
        return ir.Call(inner.name, inner.args, named)  # type: ignore[union-attr]
    return None


def _hide(node: ir.Expr | None) -> ir.Expr | None:
    if not _has_hidden(node):
        return node
    return map_expression(node, _hidden)


def _restore(node: ir.Expr | None) -> ir.Expr | None:
    if node is None:
        return None
    return map_expression(node, _shown)


def hide_arrays(flat: FlatModel) -> FlatModel:
    """``flat`` with every array written as ``$array(...)``."""
    def equal(e):
        return dataclasses.replace(e, lhs=_hide(e.lhs), rhs=_hide(e.rhs))

    def statement(st):
        if isinstance(st, (ir.Assign, ir.Reinit)):
            return dataclasses.replace(st, value=_hide(st.value))
        return st

    whens = tuple(dataclasses.replace(w, branches=tuple(
        dataclasses.replace(b, condition=_hide(b.condition), body=tuple(statement(s) for s in b.body))
        for b in w.branches)) for w in flat.whens)
    variables = tuple(dataclasses.replace(v, binding=_hide(v.binding), start=_hide(v.start)) for v in flat.variables)
    return dataclasses.replace(
        flat, variables=variables, equations=tuple(equal(e) for e in flat.equations), whens=whens,
        asserts=tuple(dataclasses.replace(a, condition=_hide(a.condition)) for a in flat.asserts),
        initial_equations=tuple(equal(e) for e in flat.initial_equations))


def restore_arrays(model: Model) -> None:
    """Every ``$array(...)`` of ``model`` back to the array it stands for (in place)."""
    def assignment(a):
        if isinstance(a, Loop):
            return dataclasses.replace(a, expression=_restore(a.expression),
                                       residuals=tuple(_restore(r) for r in a.residuals),
                                       torn=tuple((n, _restore(x)) for n, x in a.torn))
        return dataclasses.replace(a, expression=_restore(a.expression))

    model.equations = [assignment(a) for a in model.equations]
    model.parameter_code = [assignment(a) for a in model.parameter_code]
    model.whens = [WhenClause(tuple(WhenBranch(_restore(b.condition), tuple(
        (kind, target, _restore(value)) for kind, target, value in b.statements)) for b in w.branches), w.span)
        for w in model.whens]
    model.assertions = [dataclasses.replace(a, condition=_restore(a.condition)) for a in model.assertions]
    model.initial = dataclasses.replace(
        model.initial, residuals=tuple(_restore(r) for r in model.initial.residuals),
        blocks=tuple(dataclasses.replace(b, residuals=tuple(_restore(r) for r in b.residuals),
                                         assignment=_restore(b.assignment)) for b in model.initial.blocks))


def opaque_names(functions: dict[str, object], objects: tuple[object, ...]) -> tuple[frozenset[str], frozenset[str]]:
    """The names of the compiled functions and of the external objects."""
    return frozenset(functions), frozenset(o.name for o in objects)  # type: ignore[attr-defined]
