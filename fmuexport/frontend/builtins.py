"""The built-in operators and functions of Modelica (3.6, chapter 3.7 and 10.3), element by element.

:func:`expand_builtin` writes a call of one of them as flat expressions: the element-wise
mathematical functions on each element, the array constructors and reductions as the arrays and
sums they stand for, ``size`` as the number it is, the event operators (``pre``, ``edge``,
``sample``, ``initial``...) as calls the middle and the back end know.  What is not built in
here is not a built-in function (look-up goes on to the libraries).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from modelica import ir

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.evaluate import EvaluationFailed, NotConstant
from fmuexport.frontend.values import (BOOLEAN, INTEGER, REAL, STRING, Val, binary, from_python, if_expr, is_literal,
                                       literal_value, scalar)
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.expand import Env, Expander
    from fmuexport.frontend.scope import Node

__all__ = ["FUNCTIONS", "OPERATORS", "concatenate", "expand_builtin", "identity_val", "promote_to_matrix",
           "range_values"]

#: Element-wise functions of one argument, and their result type (None: that of the argument).
_ELEMENTWISE_1 = {
    "abs": None, "sign": INTEGER, "sqrt": REAL, "sin": REAL, "cos": REAL, "tan": REAL, "asin": REAL, "acos": REAL,
    "atan": REAL, "sinh": REAL, "cosh": REAL, "tanh": REAL, "exp": REAL, "log": REAL, "log10": REAL,
    "floor": REAL, "ceil": REAL, "integer": INTEGER,
}
_ELEMENTWISE_2 = {"atan2": REAL, "div": None, "mod": None, "rem": None}
_EVENT = {"pre", "edge", "change"}

#: Operators (never looked up in the libraries).
OPERATORS = {"der", "pre", "edge", "change", "initial", "terminal", "sample", "noEvent", "smooth", "homotopy",
             "semiLinear", "delay", "cardinality", "size", "ndims", "getInstanceName", "inStream", "actualStream",
             "spatialDistribution", "pure", "reinit", "assert", "terminate", "String", "Integer",
             "EnumToInteger", "previous", "hold", "Clock", "subSample", "superSample", "shiftSample",
             "backSample", "noClock", "interval", "firstTick"}

#: Built-in functions a library may shadow (looked up first).
FUNCTIONS = set(_ELEMENTWISE_1) | set(_ELEMENTWISE_2) | {
    "min", "max", "sum", "product", "scalar", "vector", "matrix", "zeros", "ones", "fill", "identity",
    "diagonal", "linspace", "cat", "transpose", "outerProduct", "symmetric", "cross", "skew"}

_UNSUPPORTED = {
    "inStream": "stream connectors (inStream) are not supported",
    "actualStream": "stream connectors (actualStream) are not supported",
    "spatialDistribution": "spatialDistribution() is not supported",
    "previous": "synchronous (clocked) features are not supported", "hold": "clocked hold() is not supported",
    "Clock": "clocks (Clock()) are not supported", "subSample": "clocked subSample() is not supported",
    "superSample": "clocked superSample() is not supported", "shiftSample": "clocked shiftSample() is not supported",
    "backSample": "clocked backSample() is not supported", "noClock": "clocked noClock() is not supported",
    "interval": "clocked interval() is not supported", "firstTick": "clocked firstTick() is not supported",
}


def range_values(start, step, stop, span) -> list:
    """The elements of ``start:step:stop`` (Modelica 3.6, 10.4.2.2)."""
    for v in (start, step, stop):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise FrontEndError(f"{at(span)}a range needs numbers, not {v!r}")
    if step == 0:
        raise FrontEndError(f"{at(span)}a range with step 0")
    if all(isinstance(v, int) for v in (start, step, stop)):
        return list(range(start, stop + (1 if step > 0 else -1), step))
    n = int(math.floor((stop - start) / step + 1e-10)) + 1
    return [start + k * step for k in range(max(n, 0))]


def identity_val(n: int) -> Val:
    out = np.empty((n, n), dtype=object)
    for i in range(n):
        for j in range(n):
            out[i, j] = ir.IntLiteral(1 if i == j else 0)
    return Val(out, INTEGER)


def promote_to_matrix(v: Val) -> Val:
    """A scalar or a vector as a matrix, for ``[...]`` (Modelica 3.6, 10.4.3)."""
    if v.is_scalar:
        return Val(v.data.reshape((1, 1)), v.type)
    if len(v.shape) == 1:
        return Val(v.data.reshape((v.shape[0], 1)), v.type)
    return v


def concatenate(items: list[Val], axis: int) -> Val:
    if not items:
        raise ValueError("an empty concatenation")
    types = {v.type for v in items}
    type_ = REAL if REAL in types else items[0].type
    try:
        data = np.concatenate([v.data for v in items], axis=axis)
    except ValueError:
        raise ValueError("concatenation of arrays of incompatible sizes "
                         f"{', '.join(str(list(v.shape)) for v in items)}") from None
    return Val(data.astype(object), type_)


def _sum(terms: list[ir.Expr], zero: ir.Expr) -> ir.Expr:
    if not terms:
        return zero
    total = terms[0]
    for t in terms[1:]:
        total = binary("+", total, t)
    return total


def _product(terms: list[ir.Expr]) -> ir.Expr:
    if not terms:
        return ir.IntLiteral(1)
    total = terms[0]
    for t in terms[1:]:
        total = binary("*", total, t)
    return total


def _fold_minmax(name: str, terms: list[ir.Expr], span) -> ir.Expr:
    if not terms:
        raise FrontEndError(f"{at(span)}{name}() of an empty array")
    result = terms[0]
    for t in terms[1:]:
        if is_literal(result) and is_literal(t):
            a, b = literal_value(result), literal_value(t)
            result = from_python(min(a, b) if name == "min" else max(a, b))
        else:
            result = ir.Call(name, (result, t))
    return result


def _int_arg(ex: Expander, e: ast.Expr, scope: Node, env: Env, what: str) -> int:
    value = ex.tr.evaluate_structural(e, scope, what, env)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise FrontEndError(f"{at(getattr(e, 'span', None))}{what} must be an Integer, not {value!r}")
    return value


def expand_builtin(ex: Expander, name: str, e: ast.Call, scope: Node, env: Env) -> Val:
    """The value of the built-in call ``e`` (see the module docstring)."""
    span = e.span
    if name in _UNSUPPORTED:
        raise FrontEndError(f"{at(span)}{_UNSUPPORTED[name]}")
    if name in ("reinit", "assert", "terminate"):
        raise FrontEndError(f"{at(span)}{name}() is an equation or a statement, not an expression")
    if e.iterators:
        return _reduction(ex, name, e, scope, env)

    def arg(k: int) -> Val:
        if k >= len(e.args):
            raise FrontEndError(f"{at(span)}{name}() needs at least {k + 1} argument(s)")
        v = ex.expand(e.args[k], scope, env)
        if v.type == "instance" or v.type.startswith("record:"):
            raise FrontEndError(f"{at(span)}{name}() of a {'record' if v.type != 'instance' else 'component'}")
        return v

    nargs = len(e.args)
    named = dict(e.named)
    if name == "pure":
        return arg(0)
    if name == "der":
        return arg(0).map(lambda x: ex.tr.derivative_of(x, span), REAL)
    if name in _EVENT:
        v = arg(0)
        out_type = v.type if name == "pre" else BOOLEAN
        return v.map(lambda x: ex.tr.event_operator(name, x, span), out_type)
    if name in ("initial", "terminal"):
        return scalar(ir.Call(name, ()), BOOLEAN)
    if name == "sample":
        if nargs != 2:
            raise FrontEndError(f"{at(span)}sample(start, interval) takes two arguments (a clocked sample() is "
                                "not supported)")
        return scalar(ir.Call("sample", (ex.scalar_expr(e.args[0], scope, env), ex.scalar_expr(e.args[1], scope, env))),
                      BOOLEAN)
    if name == "noEvent":
        return arg(0).map(lambda x: x if is_literal(x) else ir.Call("noEvent", (x,)))
    if name == "smooth":
        order = ex.scalar_expr(e.args[0], scope, env)
        return arg(1).map(lambda x: x if is_literal(x) else ir.Call("smooth", (order, x)))
    if name == "homotopy":
        actual = named.get("actual", e.args[0] if nargs > 0 else None)
        simplified = named.get("simplified", e.args[1] if nargs > 1 else None)
        if actual is None or simplified is None:
            raise FrontEndError(f"{at(span)}homotopy(actual, simplified) needs both arguments")
        a, s = ex.expand(actual, scope, env), ex.expand(simplified, scope, env)
        if a.shape != s.shape:
            raise FrontEndError(f"{at(span)}homotopy(): actual and simplified of different sizes")
        out = np.empty(a.shape, dtype=object)
        for index in np.ndindex(*a.shape) if a.shape else [()]:
            out[index] = ir.Call("homotopy", (a.data[index], s.data[index]))
        return Val(out, REAL)
    if name == "semiLinear":
        x, k1, k2 = arg(0), arg(1), arg(2)
        out = np.empty(x.shape, dtype=object)
        for index in np.ndindex(*x.shape) if x.shape else [()]:
            xi = x.data[index]
            pos = binary("*", xi, k1.data[index] if k1.shape else k1.item())
            neg = binary("*", xi, k2.data[index] if k2.shape else k2.item())
            out[index] = ir.Call("smooth", (ir.IntLiteral(0), if_expr(binary(">=", xi, ir.IntLiteral(0)), pos, neg)))
        return Val(out, REAL)
    if name == "delay":
        v = arg(0)
        rest = [ex.scalar_expr(a, scope, env) for a in e.args[1:]]
        return v.map(lambda x: ir.Call("delay", (x, *rest)), REAL)
    if name == "cardinality":
        return scalar(ir.IntLiteral(ex.tr.cardinality(e.args[0], scope, env, span)), INTEGER)
    if name == "size":
        v = arg(0)
        if nargs == 1:
            return _vector([ir.IntLiteral(n) for n in v.shape], INTEGER)
        k = _int_arg(ex, e.args[1], scope, env, "the dimension of size()")
        if not 1 <= k <= len(v.shape):
            raise FrontEndError(f"{at(span)}size(a, {k}) of an array of {len(v.shape)} dimension(s)")
        return scalar(ir.IntLiteral(v.shape[k - 1]), INTEGER)
    if name == "ndims":
        return scalar(ir.IntLiteral(len(arg(0).shape)), INTEGER)
    if name == "getInstanceName":
        return scalar(ir.StringLiteral(scope.qualified if scope.path is None else ".".join(
            (ex.tr.root_name,) + scope.path)), STRING)
    if name == "Integer" or name == "EnumToInteger":
        v = arg(0)
        return Val(v.data, INTEGER)
    if name == "String":
        return _string(ex, e, scope, env)
    if name in _ELEMENTWISE_1:
        if nargs != 1:
            raise FrontEndError(f"{at(span)}{name}() takes one argument")
        v = arg(0)
        type_ = _ELEMENTWISE_1[name] or v.type
        return v.map(lambda x: _fold_call(name, (x,)), type_)
    if name in _ELEMENTWISE_2:
        a, b = arg(0), arg(1)
        type_ = _ELEMENTWISE_2[name] or (REAL if REAL in (a.type, b.type) else INTEGER)
        return _elementwise2(name, a, b, type_, span)
    if name in ("min", "max"):
        if nargs == 2:
            a, b = arg(0), arg(1)
            if a.shape or b.shape:
                raise FrontEndError(f"{at(span)}{name}(a, b) of arrays")
            type_ = REAL if REAL in (a.type, b.type) else a.type
            return scalar(_fold_minmax(name, [a.item(), b.item()], span), type_)
        v = arg(0)
        return scalar(_fold_minmax(name, v.elements(), span), v.type)
    if name in ("sum", "product"):
        v = arg(0)
        terms = v.elements()
        return scalar(_sum(terms, ir.IntLiteral(0)) if name == "sum" else _product(terms), v.type)
    if name == "scalar":
        v = arg(0)
        if v.data.size != 1:
            raise FrontEndError(f"{at(span)}scalar() of an array of size {list(v.shape)}")
        return scalar(v.elements()[0], v.type)
    if name == "vector":
        v = arg(0)
        if sum(1 for n in v.shape if n > 1) > 1:
            raise FrontEndError(f"{at(span)}vector() of an array of size {list(v.shape)}")
        return _vector(v.elements(), v.type)
    if name == "matrix":
        v = arg(0)
        if len(v.shape) <= 2:
            return promote_to_matrix(v)
        if any(n != 1 for n in v.shape[2:]):
            raise FrontEndError(f"{at(span)}matrix() of an array of size {list(v.shape)}")
        return Val(v.data.reshape(v.shape[:2]), v.type)
    if name in ("zeros", "ones"):
        dims = [_int_arg(ex, a, scope, env, f"a size of {name}()") for a in e.args]
        out = np.empty(tuple(dims), dtype=object)
        out.fill(ir.IntLiteral(0 if name == "zeros" else 1))
        return Val(out, INTEGER)
    if name == "fill":
        v = arg(0)
        dims = [_int_arg(ex, a, scope, env, "a size of fill()") for a in e.args[1:]]
        out = np.empty(tuple(dims) + v.shape, dtype=object)
        for index in np.ndindex(*dims):
            out[index] = v.data if v.shape else v.data[()]
        return Val(out, v.type)
    if name == "identity":
        return identity_val(_int_arg(ex, e.args[0], scope, env, "the size of identity()"))
    if name == "diagonal":
        v = arg(0)
        n = v.shape[0]
        out = np.empty((n, n), dtype=object)
        out.fill(ir.IntLiteral(0))
        for i in range(n):
            out[i, i] = v.data[i]
        return Val(out, v.type)
    if name == "linspace":
        x1, x2 = ex.scalar_expr(e.args[0], scope, env), ex.scalar_expr(e.args[1], scope, env)
        n = _int_arg(ex, e.args[2], scope, env, "the size of linspace()")
        if n < 2:
            raise FrontEndError(f"{at(span)}linspace() needs n >= 2")
        items = [binary("+", x1, binary("*", binary("-", x2, x1), ir.RealLiteral(k / (n - 1)))) for k in range(n)]
        return _vector(items, REAL)
    if name == "cat":
        k = _int_arg(ex, e.args[0], scope, env, "the dimension of cat()")
        parts = [ex.expand(a, scope, env) for a in e.args[1:]]
        try:
            return concatenate(parts, k - 1)
        except ValueError as error:
            raise FrontEndError(f"{at(span)}{error}") from None
    if name == "transpose":
        v = arg(0)
        if len(v.shape) < 2:
            raise FrontEndError(f"{at(span)}transpose() of an array of {len(v.shape)} dimension(s)")
        return Val(np.swapaxes(v.data, 0, 1), v.type)
    if name == "outerProduct":
        a, b = arg(0), arg(1)
        out = np.empty((a.shape[0], b.shape[0]), dtype=object)
        for i in range(a.shape[0]):
            for j in range(b.shape[0]):
                out[i, j] = binary("*", a.data[i], b.data[j])
        return Val(out, REAL if REAL in (a.type, b.type) else a.type)
    if name == "symmetric":
        v = arg(0)
        n = v.shape[0]
        out = np.empty((n, n), dtype=object)
        for i in range(n):
            for j in range(n):
                out[i, j] = v.data[min(i, j), max(i, j)]
        return Val(out, v.type)
    if name == "cross":
        a, b = arg(0), arg(1)
        if a.shape != (3,) or b.shape != (3,):
            raise FrontEndError(f"{at(span)}cross() of vectors of sizes {list(a.shape)} and {list(b.shape)}")
        x, y = a.data, b.data
        items = [binary("-", binary("*", x[1], y[2]), binary("*", x[2], y[1])),
                 binary("-", binary("*", x[2], y[0]), binary("*", x[0], y[2])),
                 binary("-", binary("*", x[0], y[1]), binary("*", x[1], y[0]))]
        return _vector(items, REAL if REAL in (a.type, b.type) else a.type)
    if name == "skew":
        a = arg(0)
        if a.shape != (3,):
            raise FrontEndError(f"{at(span)}skew() of a vector of size {list(a.shape)}")
        x = a.data
        zero = ir.IntLiteral(0)
        neg = lambda t: binary("-", ir.IntLiteral(0), t)  # noqa: E731
        out = np.empty((3, 3), dtype=object)
        rows = [[zero, neg(x[2]), x[1]], [x[2], zero, neg(x[0])], [neg(x[1]), x[0], zero]]
        for i in range(3):
            for j in range(3):
                out[i, j] = rows[i][j]
        return Val(out, a.type)
    raise FrontEndError(f"{at(span)}the built-in function {name}() is not supported")


def _vector(items: list[ir.Expr], type_: str) -> Val:
    out = np.empty((len(items),), dtype=object)
    for k, x in enumerate(items):
        out[k] = x
    return Val(out, type_)


def _fold_call(name: str, args: tuple[ir.Expr, ...]) -> ir.Expr:
    from fmuexport.frontend.evaluate import BUILTIN_MATH

    if all(is_literal(a) for a in args):
        try:
            return from_python(BUILTIN_MATH[name](*(literal_value(a) for a in args)))
        except (ValueError, OverflowError, ZeroDivisionError, TypeError):
            pass
    return ir.Call(name, args)


def _elementwise2(name: str, a: Val, b: Val, type_: str, span) -> Val:
    if a.shape == b.shape:
        out = np.empty(a.shape, dtype=object)
        for index in np.ndindex(*a.shape) if a.shape else [()]:
            out[index] = _fold_call(name, (a.data[index], b.data[index]))
        return Val(out, type_)
    if a.is_scalar:
        return b.map(lambda y: _fold_call(name, (a.item(), y)), type_)
    if b.is_scalar:
        return a.map(lambda x: _fold_call(name, (x, b.item())), type_)
    raise FrontEndError(f"{at(span)}{name}() of arrays of sizes {list(a.shape)} and {list(b.shape)}")


def _reduction(ex: Expander, name: str, e: ast.Call, scope: Node, env: Env) -> Val:
    """``sum(f(i) for i in 1:n)`` and the like: the reduction of the comprehension."""
    if name not in ("sum", "product", "min", "max") or len(e.args) != 1:
        raise FrontEndError(f"{at(e.span)}a reduction with {name}() is not supported")
    values = ex.comprehension(e.args[0], e.iterators, scope, env, e.span)
    terms = values.elements()
    if name == "sum":
        return scalar(_sum(terms, ir.IntLiteral(0)), values.type)
    if name == "product":
        return scalar(_product(terms), values.type)
    return scalar(_fold_minmax(name, terms, e.span), values.type)


def _string(ex: Expander, e: ast.Call, scope: Node, env: Env) -> Val:
    """``String(x)``: its text where ``x`` is known at translation, else the expression's text (only
    messages take Strings that vary)."""
    v = ex.expand(e.args[0], scope, env)
    x = v.item() if v.is_scalar else None
    if x is not None:
        try:
            value = literal_value(x)
            return scalar(ir.StringLiteral(_format(value)), STRING)
        except ValueError:
            try:
                return scalar(ir.StringLiteral(_format(ex.tr.evaluate_ir(x))), STRING)
            except (NotConstant, EvaluationFailed):
                pass
    from fmuexport.syntax import unparse

    return scalar(ir.StringLiteral(unparse(e.args[0])), STRING)


def _format(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
