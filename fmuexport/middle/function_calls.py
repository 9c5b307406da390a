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
* A function annotated ``InlineAfterIndexReduction = true`` (the adaptors' ``state1({f, df},
  time)``, ``s := u[1]``) is written out in the equations once index reduction has used its
  derivative annotation (:func:`inline_after_index_reduction`): matching must not pair the
  equation with an element the function does not read (``df``).
* External objects are parameters that are not variables: their names are known to the
  parameter order (:func:`opaque_names`), and a calculated parameter computed by a function (or
  from an object) has no value at export time: its default is NaN, its value computed by the
  generated code at initialization.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

from modelica import ir
from modelica.ir.flat import FlatModel

from fmuexport import flat as flat_
from fmuexport.middle.model import Loop, Model, WhenBranch, WhenClause

__all__ = ["ARRAY", "NAMED", "hide_arrays", "inline_after_index_reduction", "inline_call", "map_expression",
           "opaque_names", "restore_arrays"]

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


def inline_call(function: flat_.Function, args: tuple[ir.Expr, ...]) -> ir.Expr | None:
    """The value of ``function(args)`` as an expression of ``args``, for a function whose body is
    a straight line of assignments of scalars (its single output's value), reading its array
    inputs (``$array(...)`` arguments) only at literal subscripts; None for anything else."""
    if function.external is not None or function.impure or len(function.outputs) != 1:
        return None
    inputs = function.inputs
    if len(args) != len(inputs) or any(v.dims and not (isinstance(a, ir.Call) and a.name == ARRAY)
                                       for v, a in zip(inputs, args)):
        return None
    own = {v.name for v in function.variables if v.role != "input"}
    if any(v.dims or v.binding is not None for v in function.variables if v.role != "input"):
        return None
    env: dict[str, ir.Expr] = {v.name: a for v, a in zip(inputs, args)}
    arrays = {v.name for v in inputs if v.dims}
    failed = False

    def value(n: ir.Expr) -> ir.Expr | None:
        nonlocal failed
        if isinstance(n, ir.Subscript) and n.base.name in arrays:
            elements = env[n.base.name].args  # type: ignore[union-attr]
            if len(n.indices) == 1 and isinstance(n.indices[0], ir.IntLiteral) \
                    and 1 <= n.indices[0].value <= len(elements):
                return elements[n.indices[0].value - 1]
            failed = True
            return n
        if isinstance(n, ir.Ref):
            if n.name in arrays or n.name in own and n.name not in env:
                failed = True  # a whole array, or a variable not assigned yet
                return n
            return env.get(n.name)
        if isinstance(n, ir.Call) and n.name in ("size", "ndims"):
            failed = True
            return n
        return None

    for statement in function.body:
        if not (isinstance(statement, flat_.Assign) and len(statement.targets) == 1
                and isinstance(statement.targets[0], ir.Ref) and statement.targets[0].name in own):
            return None
        result = _replace_top_down(statement.value, value)
        if failed:
            return None
        env[statement.targets[0].name] = result
    return env.get(function.outputs[0].name)


def _replace_top_down(node: ir.Expr, fn: Callable[[ir.Expr], ir.Expr | None]) -> ir.Expr:
    replaced = fn(node)
    if replaced is not None:
        return replaced
    match node:
        case ir.Call(name=name, args=args, named=named):
            return ir.Call(name, tuple(_replace_top_down(a, fn) for a in args),
                           tuple((k, _replace_top_down(v, fn)) for k, v in named))
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            return ir.Binary(op, _replace_top_down(lhs, fn), _replace_top_down(rhs, fn))
        case ir.Unary(op=op, operand=o):
            return ir.Unary(op, _replace_top_down(o, fn))
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            return ir.IfExpr(_replace_top_down(c, fn), _replace_top_down(t, fn), _replace_top_down(o, fn))
        case ir.Array(elements=elements):
            return ir.Array(tuple(_replace_top_down(e, fn) for e in elements))
    return node


def inline_after_index_reduction(functions: Mapping[str, object]) -> Callable[[ir.Equal], ir.Equal]:
    """An equation with each call of a function annotated ``InlineAfterIndexReduction = true``
    that :func:`inline_call` can write out replaced by its value: what index reduction reads
    the structure from (the unknowns an equation can determine) and the equations after it."""
    late = {name: f for name, f in functions.items()
            if (getattr(f, "annotations", None) or {}).get("InlineAfterIndexReduction") is True}

    def inline(n: ir.Expr) -> ir.Expr | None:
        if isinstance(n, ir.Call) and n.name in late and not n.named:
            return inline_call(late[n.name], n.args)  # type: ignore[arg-type]
        return None

    def equation(e: ir.Equal) -> ir.Equal:
        if not late:
            return e
        lhs, rhs = map_expression(e.lhs, inline), map_expression(e.rhs, inline)
        return e if lhs == e.lhs and rhs == e.rhs else dataclasses.replace(e, lhs=lhs, rhs=rhs)

    return equation
