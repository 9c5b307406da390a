"""Array expressions the front end leaves whole, written element by element (issue 14).

``modelica`` 0.0.205 scalarizes declarations (``Real c[3]`` is ``c[1]``, ``c[2]``, ``c[3]``)
and most arithmetic, but an array built-in or product on the right of an array equation
reaches the flat model whole, on every element: ``c[1] = cross(a, b)``, ``c[2] = cross(a,
b)``..., and in a scalar equation ``e = a * b`` or ``s = sum(D * x)`` the arrays stay
references to names that are no variables.  :func:`scalarize` rewrites each equation
(and binding, and start) of the flat model: an element ``X[i, j] = <array expression>``
takes element ``(i, j)`` of it; in a scalar context ``sum``, ``product``, ``ndims``,
``size``, ``min``/``max`` of one array and the scalar product of two vectors are expanded.

Supported array expressions: variables (``lag.y`` of a component array ``lag`` is the array of
``lag[k].y``) and literals ``{...}``, ``[...; ...]``;
``transpose diagonal identity zeros ones fill cross skew outerProduct cat(1, ...)``;
``+ - .* ./ .^`` element-wise (a scalar broadcast), ``*`` (scalar times array, matrix times
vector or matrix, vector times matrix, the scalar product of two vectors), ``/`` by a scalar,
unary minus and if-expressions.  Anything else that holds an array is refused, named.
"""

from __future__ import annotations

import dataclasses
import itertools
import re

from modelica import ir
from modelica.ir.flat import FlatModel

from fmuexport.errors import ExportError

__all__ = ["ArrayError", "scalarize"]

_ELEMENT = re.compile(r"^(.*)\[(\d+(?:, \d+)*)\]$")
#: ``lag[2].y``: the member ``y`` of element 2 of the component array ``lag``
_MEMBER_OF_ELEMENT = re.compile(r"^(.*?)\[(\d+(?:, \d+)*)\]\.(.+)$")
_ARRAY_CALLS = {"transpose", "diagonal", "identity", "zeros", "ones", "fill", "cross", "skew",
                "outerProduct", "cat"}
_SCALAR_CALLS = {"sum", "product", "ndims", "size", "min", "max"}


class ArrayError(ExportError):
    """An array expression with no element-wise reading here; the message names it."""


def _name(name: str, idx: tuple[int, ...]) -> str:
    return f"{name}[{', '.join(map(str, idx))}]"


def _int(node: ir.Expr, values: dict[str, float]) -> int:
    match node:
        case ir.IntLiteral(value=v):
            return v
        case ir.Ref(name=name) if name in values and float(values[name]).is_integer():
            return int(values[name])
    raise ArrayError(f"an array size that is not a literal or an Integer parameter ({node!r})")


class _Arrays:
    def __init__(self, flat: FlatModel, values: dict[str, float]) -> None:
        self.values = values
        self.shapes: dict[str, tuple[int, ...]] = {}
        for v in flat.variables:
            m = _ELEMENT.match(v.name)
            if m:
                idx = tuple(int(i) for i in m.group(2).split(", "))
                old = self.shapes.get(m.group(1), (0,) * len(idx))
                if len(old) == len(idx):
                    self.shapes[m.group(1)] = tuple(max(a, b) for a, b in zip(old, idx))
        self.names = {v.name for v in flat.variables}
        #: ``lag.y`` -> (prefix, member): the array of ``lag[k].y`` over a component array
        self.members: dict[str, tuple[str, str]] = {}
        for v in flat.variables:
            m = _MEMBER_OF_ELEMENT.match(v.name)
            if m:
                whole = f"{m.group(1)}.{m.group(3)}"
                if whole in self.names or (whole in self.shapes and whole not in self.members):
                    continue  # a name of its own, or an array declared under that name
                idx = tuple(int(i) for i in m.group(2).split(", "))
                old = self.shapes.get(whole, (0,) * len(idx))
                if len(old) == len(idx):
                    self.shapes[whole] = tuple(max(a, b) for a, b in zip(old, idx))
                    self.members[whole] = (m.group(1), m.group(3))

    # -- shapes ----------------------------------------------------------------------------

    def shape(self, n: ir.Expr) -> tuple[int, ...]:  # noqa: C901, PLR0911 - one case per node
        match n:
            case ir.Ref(name=name):
                return self.shapes.get(name, ()) if name not in self.names else ()
            case ir.Array(elements=elements):
                return (len(elements), *self.shape(elements[0])) if elements else (0,)
            case ir.Matrix(rows=rows):
                return (len(rows), len(rows[0])) if rows else (0, 0)
            case ir.Unary(operand=o):
                return self.shape(o)
            case ir.IfExpr(then=t):
                return self.shape(t)
            case ir.Binary(op="*", lhs=lhs, rhs=rhs):
                a, b = self.shape(lhs), self.shape(rhs)
                if not a or not b:
                    return a or b
                if len(a) == 1 and len(b) == 1:
                    return ()
                if len(a) == 2 and len(b) == 1:
                    return (a[0],)
                if len(a) == 1 and len(b) == 2:
                    return (b[1],)
                if len(a) == 2 and len(b) == 2:
                    return (a[0], b[1])
                raise ArrayError(f"a product of arrays of shapes {a} and {b}")
            case ir.Binary(op="/", lhs=lhs):
                return self.shape(lhs)
            case ir.Binary(op="+" | "-" | ".*" | "./" | ".^" | ".+" | ".-", lhs=lhs, rhs=rhs):
                return self.shape(lhs) or self.shape(rhs)
            case ir.Call(name="transpose", args=(a,)):
                s = self.shape(a)
                return (s[1], s[0]) if len(s) == 2 else s
            case ir.Call(name="diagonal", args=(v,)):
                return (self.shape(v)[0],) * 2
            case ir.Call(name="identity", args=(k,)):
                return (_int(k, self.values),) * 2
            case ir.Call(name="zeros" | "ones", args=dims):
                return tuple(_int(d, self.values) for d in dims)
            case ir.Call(name="fill", args=(_, *dims)):
                return tuple(_int(d, self.values) for d in dims)
            case ir.Call(name="cross"):
                return (3,)
            case ir.Call(name="skew"):
                return (3, 3)
            case ir.Call(name="outerProduct", args=(a, b)):
                return (self.shape(a)[0], self.shape(b)[0])
            case ir.Call(name="cat", args=(ir.IntLiteral(value=1), *parts)):
                return (sum(self.shape(p)[0] if self.shape(p) else 1 for p in parts),)
        return ()

    # -- one element of an array expression ----------------------------------------------------

    def element(self, n: ir.Expr, idx: tuple[int, ...]) -> ir.Expr:  # noqa: C901, PLR0911, PLR0912
        if not self.shape(n):
            return self.scalar(n)  # a scalar broadcasts
        match n:
            case ir.Ref(name=name) if name in self.members:
                prefix, member = self.members[name]
                return ir.Ref((f"{_name(prefix, idx)}.{member}",))
            case ir.Ref(name=name):
                return ir.Ref((_name(name, idx),))
            case ir.Array(elements=elements):
                return self.element(elements[idx[0] - 1], idx[1:]) if len(idx) > 1 else \
                    self.scalar(elements[idx[0] - 1])
            case ir.Matrix(rows=rows):
                return self.scalar(rows[idx[0] - 1][idx[1] - 1])
            case ir.Unary(op=op, operand=o):
                return ir.Unary(op, self.element(o, idx))
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return ir.IfExpr(self.scalar(c), self.element(t, idx), self.element(o, idx))
            case ir.Binary(op="*", lhs=lhs, rhs=rhs):
                a, b = self.shape(lhs), self.shape(rhs)
                if not a or not b:
                    return ir.Binary("*", self.element(lhs, idx), self.element(rhs, idx))
                if len(a) == 2 and len(b) == 1:
                    return _sum(ir.Binary("*", self.element(lhs, (idx[0], k)), self.element(rhs, (k,)))
                                for k in range(1, a[1] + 1))
                if len(a) == 1 and len(b) == 2:
                    return _sum(ir.Binary("*", self.element(lhs, (k,)), self.element(rhs, (k, idx[0])))
                                for k in range(1, a[0] + 1))
                return _sum(ir.Binary("*", self.element(lhs, (idx[0], k)), self.element(rhs, (k, idx[1])))
                            for k in range(1, a[1] + 1))
            case ir.Binary(op=op, lhs=lhs, rhs=rhs) if op in ("+", "-", "/", ".*", "./", ".^", ".+", ".-"):
                c_op = {".*": "*", "./": "/", ".^": "^", ".+": "+", ".-": "-"}.get(op, op)
                return ir.Binary(c_op, self.element(lhs, idx), self.element(rhs, idx))
            case ir.Call(name="transpose", args=(a,)):
                return self.element(a, (idx[1], idx[0]))
            case ir.Call(name="diagonal", args=(v,)):
                return self.element(v, (idx[0],)) if idx[0] == idx[1] else ir.IntLiteral(0)
            case ir.Call(name="identity"):
                return ir.IntLiteral(1 if idx[0] == idx[1] else 0)
            case ir.Call(name="zeros"):
                return ir.IntLiteral(0)
            case ir.Call(name="ones"):
                return ir.IntLiteral(1)
            case ir.Call(name="fill", args=(x, *_)):
                return self.scalar(x)
            case ir.Call(name="cross", args=(a, b)):
                i1, i2 = idx[0] % 3 + 1, (idx[0] + 1) % 3 + 1
                return ir.Binary("-", ir.Binary("*", self.element(a, (i1,)), self.element(b, (i2,))),
                                 ir.Binary("*", self.element(a, (i2,)), self.element(b, (i1,))))
            case ir.Call(name="skew", args=(a,)):
                table = {(1, 2): (-1, 3), (1, 3): (1, 2), (2, 1): (1, 3), (2, 3): (-1, 1),
                         (3, 1): (-1, 2), (3, 2): (1, 1)}
                if idx not in table:
                    return ir.IntLiteral(0)
                sign, k = table[idx]
                e = self.element(a, (k,))
                return e if sign > 0 else ir.Unary("-", e)
            case ir.Call(name="outerProduct", args=(a, b)):
                return ir.Binary("*", self.element(a, (idx[0],)), self.element(b, (idx[1],)))
            case ir.Call(name="cat", args=(ir.IntLiteral(value=1), *parts)):
                k = idx[0]
                for p in parts:
                    size = self.shape(p)[0] if self.shape(p) else 1
                    if k <= size:
                        return self.element(p, (k,)) if self.shape(p) else self.scalar(p)
                    k -= size
        raise ArrayError(f"the array expression {_text(n)}")

    def all_elements(self, n: ir.Expr):
        return [self.element(n, idx) for idx in itertools.product(*(range(1, s + 1) for s in self.shape(n)))]

    # -- a scalar expression that may hold array reductions ------------------------------------

    def scalar(self, n: ir.Expr) -> ir.Expr:  # noqa: C901, PLR0911
        element = _element_of(n, self)
        if element is not None:
            # read by the sorting and the dependencies as the variable it is (as a subscript it
            # named the array, no variable: the assignment that read it came first, a step late)
            return ir.Ref((element,))
        match n:
            case ir.Call(name="sum", args=(a,)) if self.shape(a):
                return _sum(self.all_elements(a))
            case ir.Call(name="product", args=(a,)) if self.shape(a):
                elements = self.all_elements(a)
                result = elements[0]
                for e in elements[1:]:
                    result = ir.Binary("*", result, e)
                return result
            case ir.Call(name="ndims", args=(a,)):
                return ir.IntLiteral(len(self.shape(a)))
            case ir.Call(name="size", args=(a, k)) if self.shape(a):
                return ir.IntLiteral(self.shape(a)[_int(k, self.values) - 1])
            case ir.Call(name="min" | "max" as name, args=(a,)) if self.shape(a):
                elements = self.all_elements(a)
                result = elements[0]
                for e in elements[1:]:
                    result = ir.Call(name, (result, e))
                return result
            case ir.Binary(op="*", lhs=lhs, rhs=rhs) if len(self.shape(lhs)) == 1 and len(self.shape(rhs)) == 1:
                size = self.shape(lhs)[0]
                return _sum(ir.Binary("*", self.element(lhs, (k,)), self.element(rhs, (k,)))
                            for k in range(1, size + 1))
            case ir.Call(name=name, args=args, named=named):
                if name in _ARRAY_CALLS:
                    raise ArrayError(f"{name}() where a scalar is expected")
                return ir.Call(name, tuple(self.scalar(a) if not self.shape(a) else a for a in args), named)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                return ir.Binary(op, self.scalar(lhs), self.scalar(rhs))
            case ir.Unary(op=op, operand=o):
                return ir.Unary(op, self.scalar(o))
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return ir.IfExpr(self.scalar(c), self.scalar(t), self.scalar(o))
        return n

    def assigned(self, target: str, n: ir.Expr) -> ir.Expr:
        """The value of the scalar ``target`` given the expression bound to it."""
        m = _ELEMENT.match(target)
        shape = self.shape(n)
        if m and shape:
            idx = tuple(int(i) for i in m.group(2).split(", "))
            if len(idx) != len(shape) or any(i > s for i, s in zip(idx, shape)):
                raise ArrayError(f"{target} bound to an array of shape {shape}")
            return self.element(n, idx)
        if shape:
            raise ArrayError(f"the scalar {target} bound to an array of shape {shape}")
        return self.scalar(n)


def _sum(terms) -> ir.Expr:
    terms = list(terms)
    result = terms[0]
    for t in terms[1:]:
        result = ir.Binary("+", result, t)
    return result


def _text(n: ir.Expr) -> str:
    try:
        from modelica.lang.unparse import unparse_expr

        return f"'{unparse_expr(n)}'"
    except Exception:  # noqa: BLE001 - a message, at worst less readable
        return type(n).__name__


def _element_of(n: ir.Expr, arrays: _Arrays) -> str | None:
    """``mix.v[1]`` left by the flattener as a subscript of the array (``output Real y1 =
    mix.v[1]``, a binding that names a component's element): the element's variable."""
    if isinstance(n, ir.Subscript) and isinstance(n.base, ir.Ref) and n.base.name in arrays.shapes and all(
            isinstance(i, ir.IntLiteral) for i in n.indices):
        name = _name(n.base.name, tuple(i.value for i in n.indices))
        return name if name in arrays.names else None
    return None


def _touches_arrays(n: ir.Expr, arrays: _Arrays) -> bool:
    match n:
        case ir.Subscript():
            return _element_of(n, arrays) is not None
        case ir.Ref(name=name):
            return name in arrays.shapes and name not in arrays.names
        case ir.Array() | ir.Matrix():
            return True
        case ir.Call(name=name, args=args):
            return name in _ARRAY_CALLS or name in _SCALAR_CALLS and any(
                _touches_arrays(a, arrays) for a in args) or any(_touches_arrays(a, arrays) for a in args)
        case ir.Binary(lhs=lhs, rhs=rhs):
            return _touches_arrays(lhs, arrays) or _touches_arrays(rhs, arrays)
        case ir.Unary(operand=o):
            return _touches_arrays(o, arrays)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            return any(_touches_arrays(x, arrays) for x in (c, t, o))
    return False


def scalarize(flat: FlatModel, values: dict[str, float]) -> FlatModel:
    """``flat`` with the array expressions above written element by element; equations that
    hold none are left as they are (the same objects: nothing else changes)."""
    arrays = _Arrays(flat, values)
    if not arrays.shapes:
        return flat

    def equation(e: ir.Equal) -> ir.Equal:
        if not (_touches_arrays(e.lhs, arrays) or _touches_arrays(e.rhs, arrays)):
            return e
        if isinstance(e.lhs, ir.Ref) and e.lhs.name in arrays.names:
            return dataclasses.replace(e, rhs=arrays.assigned(e.lhs.name, e.rhs))
        return dataclasses.replace(e, lhs=arrays.scalar(e.lhs), rhs=arrays.scalar(e.rhs))

    def variable(v):
        changes = {}
        for attribute in ("binding", "start"):
            value = getattr(v, attribute)
            if value is not None and _touches_arrays(value, arrays):
                changes[attribute] = arrays.assigned(v.name, value)
        return dataclasses.replace(v, **changes) if changes else v

    return dataclasses.replace(
        flat, equations=tuple(equation(e) for e in flat.equations),
        initial_equations=tuple(equation(e) for e in flat.initial_equations),
        variables=tuple(variable(v) for v in flat.variables))
