"""Values of expressions during flattening: arrays of scalar expressions, and folding.

Flattening writes every expression element by element: a :class:`Val` is a numpy array (of
``dtype=object``, shape ``()`` for a scalar) whose elements are scalar expressions of the
``modelica`` IR, with the element type (``Real``, ``Integer``, ``Boolean``, ``String``,
``enum:<type>``, ``record:<class>``, ``instance``).  A record's element is a
:class:`RecordValue` (its fields by name); a connector or a component in a ``connect`` is an
:class:`InstanceRef`.  The constructors of scalar expressions fold literals (``2 * 3`` is
``6``), which is what makes constants constant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from modelica import ir

__all__ = ["BOOLEAN", "INTEGER", "REAL", "STRING", "InstanceRef", "RecordValue", "Val", "binary", "call",
           "from_python", "is_literal", "literal_value", "make_array", "ref", "scalar", "unary"]

REAL, INTEGER, BOOLEAN, STRING = "Real", "Integer", "Boolean", "String"


@dataclass
class RecordValue:
    """A record's value: each field's :class:`Val` by name, in declaration order."""

    type: str  # the record class's qualified name
    fields: dict[str, Val] = field(default_factory=dict)


@dataclass(frozen=True)
class InstanceRef:
    """An element of a component that is not a scalar of a predefined type (a connector, a
    block): what ``connect`` and ``cardinality`` take.  ``node`` is its instance
    (:class:`~fmuexport.frontend.scope.Node`) or, for a connector of a predefined type
    (``RealInput``), ``component`` and ``index`` name its scalar."""

    node: object = None
    component: object = None
    index: tuple[int, ...] = ()

    @property
    def name(self) -> str:
        if self.node is not None:
            return ".".join(self.node.path)  # type: ignore[attr-defined]
        return self.component.element_name(self.index)  # type: ignore[attr-defined]


@dataclass
class Val:
    """An expression's value, element by element (see the module docstring)."""

    data: np.ndarray
    type: str

    @property
    def shape(self) -> tuple[int, ...]:
        return self.data.shape

    @property
    def is_scalar(self) -> bool:
        return self.data.shape == ()

    def item(self) -> object:
        return self.data[()] if self.data.shape == () else None

    def elements(self) -> list:
        return list(self.data.flat)

    def map(self, fn, type_: str | None = None) -> Val:
        out = np.empty(self.data.shape, dtype=object)
        for index, x in np.ndenumerate(self.data):
            out[index] = fn(x)
        return Val(out, type_ or self.type)


def scalar(expr: object, type_: str) -> Val:
    data = np.empty((), dtype=object)
    data[()] = expr
    return Val(data, type_)


def make_array(items: list[Val], type_: str | None = None) -> Val:
    """``{a, b, c}``: the values stacked along a new first dimension (same shapes)."""
    if not items:
        return Val(np.empty((0,), dtype=object), type_ or REAL)
    shape = items[0].shape
    out = np.empty((len(items),) + shape, dtype=object)
    for k, v in enumerate(items):
        if v.shape != shape:
            raise ValueError(f"array elements of different sizes {shape} and {v.shape}")
        if shape:
            out[k] = v.data
        else:  # numpy would store a 0-d array itself in an object array's slot
            out[k] = v.data[()]
    return Val(out, type_ or _common_type([v.type for v in items]))


def _common_type(types: list[str]) -> str:
    if REAL in types:
        return REAL
    return types[0] if types else REAL


def ref(name_parts: tuple[str, ...]) -> ir.Ref:
    return ir.Ref(name_parts)


# --------------------------------------------------------------------------------------------
# literals and folding


def is_literal(e: object) -> bool:
    return isinstance(e, (ir.RealLiteral, ir.IntLiteral, ir.BoolLiteral, ir.StringLiteral))


def literal_value(e: object) -> object:
    """The Python value of a literal (a negated literal too), else raise ValueError."""
    if isinstance(e, (ir.RealLiteral, ir.IntLiteral, ir.BoolLiteral, ir.StringLiteral)):
        return e.value
    if isinstance(e, ir.Unary) and e.op == "-" and isinstance(e.operand, (ir.RealLiteral, ir.IntLiteral)):
        return -e.operand.value
    raise ValueError("not a literal")


def from_python(value: object) -> ir.Expr:
    """The literal of a Python value."""
    if isinstance(value, (bool, np.bool_)):
        return ir.BoolLiteral(bool(value))
    if isinstance(value, (int, np.integer)):
        return ir.IntLiteral(int(value))
    if isinstance(value, (float, np.floating)):
        return ir.RealLiteral(float(value))
    if isinstance(value, str):
        return ir.StringLiteral(value)
    raise TypeError(f"no literal for {value!r}")


def _number(e: object) -> object:
    try:
        v = literal_value(e)
    except ValueError:
        return None
    return None if isinstance(v, str) else v


_FOLD = {
    "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b,
    "==": lambda a, b: a == b, "<>": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


def binary(op: str, a: ir.Expr, b: ir.Expr) -> ir.Expr:
    """``a op b`` on scalars, folded where both are literals."""
    x, y = _number(a), _number(b)
    if x is not None and y is not None:
        try:
            if op in _FOLD and not (op in ("+", "-", "*") and (isinstance(x, bool) or isinstance(y, bool))):
                return from_python(_FOLD[op](x, y))
            if op == "/" and y != 0:
                return from_python(float(x) / float(y))
            if op == "^":
                if isinstance(x, int) and isinstance(y, int) and y >= 0:
                    return from_python(float(x ** y))
                if x > 0 or (float(y).is_integer()):
                    result = float(x) ** float(y)
                    if isinstance(result, float) and math.isfinite(result):
                        return from_python(result)
            if op == "and":
                return from_python(bool(x) and bool(y))
            if op == "or":
                return from_python(bool(x) or bool(y))
        except (ArithmeticError, TypeError, ValueError):
            pass
    # identities that change no value (x + 0 is x, x * 1 is x) and keep flat models readable
    if op in ("+", "-") and y == 0 and not isinstance(y, bool):
        return a
    if op == "+" and x == 0 and not isinstance(x, bool):
        return b
    if op in ("*", "/") and y == 1 and not isinstance(y, bool):
        return a
    if op == "*" and x == 1 and not isinstance(x, bool):
        return b
    if op == "and":
        if x is False or y is False:
            return ir.BoolLiteral(False)
        if x is True:
            return b
        if y is True:
            return a
    if op == "or":
        if x is True or y is True:
            return ir.BoolLiteral(True)
        if x is False:
            return b
        if y is False:
            return a
    return ir.Binary(op, a, b)


def unary(op: str, a: ir.Expr) -> ir.Expr:
    x = _number(a)
    if op == "-":
        if x is not None and not isinstance(x, bool):
            return from_python(-x)
        if isinstance(a, ir.Unary) and a.op == "-":
            return a.operand
        return ir.Unary("-", a)
    if op == "not":
        if isinstance(x, bool):
            return ir.BoolLiteral(not x)
        return ir.Unary("not", a)
    return a


def call(name: str, *args: ir.Expr) -> ir.Expr:
    return ir.Call(name, tuple(args))


def if_expr(condition: ir.Expr, then: ir.Expr, otherwise: ir.Expr) -> ir.Expr:
    c = _number(condition)
    if isinstance(c, bool):
        return then if c else otherwise
    return ir.IfExpr(condition, then, otherwise)


def substitute(node: ir.Expr, mapping: dict[str, ir.Expr], keep_pre: bool = True) -> ir.Expr:
    """``node`` with each variable named in ``mapping`` replaced (one pass); inside ``pre()``
    the variable is kept where ``keep_pre`` (the value before the event is not the one assigned)."""
    if not mapping:
        return node

    def go(n: ir.Expr) -> ir.Expr:
        match n:
            case ir.Ref():
                return mapping.get(n.name, n)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                return binary(op, go(lhs), go(rhs)) if op not in (".*", "./", ".^") else ir.Binary(op, go(lhs), go(rhs))
            case ir.Unary(op=op, operand=o):
                return unary(op, go(o))
            case ir.Call(name="pre") if keep_pre:
                return n
            case ir.Call(name=name, args=args, named=named):
                return ir.Call(name, tuple(go(a) for a in args), tuple((k, go(v)) for k, v in named))
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return if_expr(go(c), go(t), go(o))
            case ir.Array(elements=elements):
                return ir.Array(tuple(go(e) for e in elements))
            case ir.Subscript(base=base, indices=indices):
                new_base = go(base)
                return ir.Subscript(new_base if isinstance(new_base, ir.Ref) else base, tuple(go(i) for i in indices))
            case ir.Range(start=start, stop=stop, step=step):
                return ir.Range(go(start), go(stop), None if step is None else go(step))
            case ir.Matrix(rows=rows):
                return ir.Matrix(tuple(tuple(go(e) for e in row) for row in rows))
        return n

    return go(node)
