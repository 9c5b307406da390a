"""Modelica expressions in function bodies, compiled to C.

:class:`Expressions` turns an expression into a :class:`~.values.Value`, writing the C
statements it needs first (array temporaries, calls with several outputs) into an
:class:`~.emitter.Emitter`.  Every array result is a fresh descriptor in the arena, so nothing
a statement writes can alias what it reads.  What is only evaluated on a condition (a branch of
``if``, the right operand of ``and``/``or``, the message of ``assert``) has its statements
written inside that condition.  Every size that must agree is checked, at compile time where
both are literals, else at run time; every subscript is checked against its dimension.  What
the compiler does not know is refused with :class:`FunctionError`, naming the construct, the
function and its file and line.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from modelica import ir

from fmuexport.backend.cexpr import c_double
from fmuexport.backend.functions.emitter import Emitter
from fmuexport.backend.functions.values import (ARRAY_TYPES, C_TYPES, ELEMENT_TYPES, Value, c_string, common_type,
                                                is_literal_int, numeric)
from fmuexport.errors import ExportError

__all__ = ["Context", "Expressions", "FunctionError", "Signature", "iterator_name"]


class FunctionError(ExportError):
    """A function (or a call of one) the back end cannot compile: the message names the
    construct, the function and where it is."""


@dataclass(frozen=True)
class Signature:
    """How a compiled function is called: its C name; per input and per output its type and
    number of dimensions; ``returns`` whether the first output is the C return value."""

    name: str
    c_name: str
    inputs: tuple[tuple[str, str, int], ...]   # (name, type, ndims)
    outputs: tuple[tuple[str, str, int], ...]
    impure: bool = False

    @property
    def returns(self) -> bool:
        return bool(self.outputs) and self.outputs[0][2] == 0

    @property
    def c_return(self) -> str:
        return C_TYPES[self.outputs[0][1]] if self.returns else "void"


@dataclass
class Context:
    """Where expressions are compiled: the variables in scope (name -> Value), how to find the
    signature of a called function, the C expression of the run-time, the place for messages
    (``function F.f (F.mo:12)``), and external objects by name (their C expressions)."""

    variables: dict[str, Value]
    signature: Callable[[str], Signature | None]
    rt: str = "rt"
    where: str = ""
    objects: dict[str, str] = field(default_factory=dict)  # external object name -> C expression

    def refuse(self, what: str) -> FunctionError:
        return FunctionError(f"{self.where}: {what} is not supported by the exporter")

    def error(self, what: str) -> FunctionError:
        return FunctionError(f"{self.where}: {what}")


#: built-ins of one Real argument: their C function (applied element by element to an array)
MATH = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos", "atan": "atan",
        "sinh": "sinh", "cosh": "cosh", "tanh": "tanh", "exp": "exp", "log": "log", "log10": "log10",
        "sqrt": "sqrt", "floor": "floor", "ceil": "ceil"}
#: calls that carry information for events or initialization only: their value is this argument
TRANSPARENT = {"noEvent": 0, "smooth": 1, "homotopy": 0}
_RELATIONS = {"<": "<", "<=": "<=", ">": ">", ">=": ">=", "==": "==", "<>": "!="}


class Expressions:
    """The expression compiler for one context, writing into ``out``."""

    def __init__(self, context: Context, out: Emitter) -> None:
        self.cx = context
        self.out = out
        self.ends: list[str] = []  # the size of the dimension a subscript is in (for `end`)

    # -- small helpers ---------------------------------------------------------------------

    @property
    def rt(self) -> str:
        return self.cx.rt

    def with_out(self, out: Emitter) -> Expressions:
        other = Expressions(self.cx, out)
        other.ends = list(self.ends)
        return other

    def what(self, detail: str) -> str:
        """A C string naming the place and ``detail``, for run-time messages."""
        return c_string(f"{self.cx.where}: {detail}")

    def temp(self, type_: str, c: str, prefix: str = "s") -> str:
        """``c`` evaluated once, into a new scalar temporary."""
        name = self.out.fresh(prefix)
        self.out.line(f"{C_TYPES[type_]} {name} = {c};")
        return name

    def once(self, v: Value) -> Value:
        """A scalar that may be read several times: a temporary unless it is a plain name or literal."""
        if v.is_array or _simple(v.c):
            return v
        return Value(v.type, self.temp(v.type, v.c))

    def new_array(self, type_: str, dims: list[str] | tuple[str, ...], zero: bool = False) -> Value:
        """A fresh array in the arena with these sizes (checked not negative)."""
        if type_ not in ARRAY_TYPES:
            raise self.cx.refuse(f"an array of {type_}")
        name = self.out.fresh("a")
        self.out.line(f"{ARRAY_TYPES[type_]} {name};")
        for i, d in enumerate(dims):
            self.out.line(f"{name}.dims[{i}] = {d};")
        element = ELEMENT_TYPES[type_]
        allocate = "hxAllocateZero" if zero else "hxAllocate"
        self.out.line(f"{name}.data = ({element} *){allocate}({self.rt}, sizeof({element}) * "
                      f"(size_t)hxCount({self.rt}, {name}.dims, {len(dims)}, {self.what('array size')}));")
        self.out.allocates = True
        return Value(type_, name, tuple(d if is_literal_int(d) else f"{name}.dims[{i}]"
                                        for i, d in enumerate(dims)))

    def check_dims(self, a: tuple[str, ...], b: tuple[str, ...], what: str) -> None:
        """Sizes that must agree: refused now if both are literals and differ, else checked at run time."""
        if len(a) != len(b):
            raise self.cx.error(f"{what}: {len(a)} dimension(s) against {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            if x == y:
                continue
            if is_literal_int(x) and is_literal_int(y):
                raise self.cx.error(f"{what}: size {x} of dimension {i + 1} differs from {y}")
            self.out.line(f"if (({x}) != ({y})) hxSizeError({self.rt}, {self.what(what)}, {i + 1}, {x}, {y});")

    def loop(self, count: str, body: Callable[[str], None]) -> None:
        """``for (k = 0; k < count; k++) body(k)``."""
        k = self.out.fresh("k")
        with self.out.block(f"for (int {k} = 0; {k} < {count}; {k}++) {{"):
            body(k)

    def convert(self, v: Value, type_: str) -> Value:
        """``v`` as ``type_`` (an Integer array becomes a Real one; scalars convert in C)."""
        if v.type == type_:
            return v
        if not (v.type == "Integer" and type_ == "Real"):
            raise self.cx.error(f"a {v.type} value where a {type_} is expected")
        if not v.is_array:
            return Value("Real", f"(double)({v.c})")
        result = self.new_array("Real", v.dims)
        self.loop(result.count(), lambda k: self.out.line(f"{result.data(k)} = (double){v.data(k)};"))
        return result

    # -- entry points ----------------------------------------------------------------------

    def value(self, node: ir.Expr, hint: str | None = None) -> Value:
        """The value of ``node``; ``hint`` the type wanted, where a built-in may give it directly."""
        match node:
            case ir.IntLiteral(value=v):
                return Value("Integer", str(v) if v >= 0 else f"({v})")
            case ir.RealLiteral(value=v):
                text = c_double(v)
                return Value("Real", text if v >= 0 or text.startswith("(") else f"({text})")
            case ir.BoolLiteral(value=v):
                return Value("Boolean", "1" if v else "0")
            case ir.StringLiteral(value=v):
                return Value("String", c_string(v))
            case ir.Ref():
                return self.reference(node)
            case ir.Subscript():
                return self.subscript(node)
            case ir.Unary(op=op, operand=operand):
                return self.unary(op, operand)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                return self.binary(op, lhs, rhs)
            case ir.IfExpr():
                return self.if_expression(node)
            case ir.Array(elements=elements):
                return self.array_constructor(elements, hint)
            case ir.Matrix(rows=rows):
                return self.matrix_constructor(rows, hint)
            case ir.Range():
                return self.range_array(node)
            case ir.Comprehension():
                return self.comprehension(node)
            case ir.Call():
                from fmuexport.backend.functions.builtins import call
                return call(self, node, hint)
            case ir.Colon():
                raise self.cx.error("':' outside a subscript")
        raise self.cx.refuse(f"the expression {type(node).__name__}")

    def scalar(self, node: ir.Expr, what: str = "a scalar") -> Value:
        v = self.value(node)
        if v.is_array:
            raise self.cx.error(f"an array where {what} is expected")
        return v

    def array(self, node: ir.Expr, hint: str | None = None) -> Value:
        v = self.value(node, hint)
        if not v.is_array:
            raise self.cx.error("a scalar where an array is expected")
        return v

    def integer(self, node: ir.Expr, what: str = "an Integer") -> str:
        v = self.scalar(node, what)
        if v.type != "Integer":
            raise self.cx.error(f"a {v.type} where {what} is expected")
        return v.c

    def boolean(self, node: ir.Expr, what: str = "a Boolean condition") -> str:
        v = self.scalar(node, what)
        if v.type != "Boolean":
            raise self.cx.error(f"a {v.type} where {what} is expected")
        return v.c

    def real(self, node: ir.Expr) -> str:
        v = self.scalar(node, "a Real")
        if not numeric(v.type):
            raise self.cx.error(f"a {v.type} where a Real is expected")
        return v.c

    def conditional(self, node: ir.Expr, hint: str | None = None) -> tuple[Emitter, Value]:
        """``node`` compiled into statements of its own (for a branch evaluated on a condition)."""
        out = self.out.child()
        return out, self.with_out(out).value(node, hint)

    # -- names and subscripts --------------------------------------------------------------

    def reference(self, node: ir.Ref) -> Value:
        name = node.name
        if name == "end":
            if not self.ends:
                raise self.cx.error("'end' outside a subscript")
            return Value("Integer", self.ends[-1])
        if name in self.cx.variables:
            return self.cx.variables[name]
        if name in self.cx.objects:
            return Value("Object", self.cx.objects[name])
        raise self.cx.error(f"unknown name {name!r}")

    def subscript(self, node: ir.Subscript) -> Value:
        base = self.reference(node.base)
        if not base.is_array:
            raise self.cx.error(f"{node.base.name!r} is not an array but is subscripted")
        plan = self.index_plan(base, node.indices, node.base.name)
        if all(kind == "scalar" for kind, *_ in plan):
            return Value(base.type, base.data(_flat(base, [p[1] for p in plan])))
        return self.read_slice(base, plan)

    def index_plan(self, base: Value, indices: tuple[ir.Expr, ...], name: str) -> list[tuple]:
        """Per dimension of ``base``: ``("scalar", i0)`` (a checked 0-based index),
        ``("range", first0, step, count)``, ``("colon", count)`` or ``("vector", Value)``."""
        if len(indices) > base.ndims:
            raise self.cx.error(f"{len(indices)} subscripts of {name!r}, which has {base.ndims} dimension(s)")
        plan: list[tuple] = []
        for d, index in enumerate((*indices, *([ir.Colon()] * (base.ndims - len(indices))))):
            size = base.dims[d]
            what = self.what(f"{name}[...]")
            dim = d + 1 if base.ndims > 1 else 0
            self.ends.append(size)
            try:
                if isinstance(index, ir.Colon):
                    plan.append(("colon", size))
                elif isinstance(index, ir.Range):
                    first = self.once(self.scalar(index.start, "a subscript"))
                    step = self.once(self.scalar(index.step, "a subscript")) if index.step else Value("Integer", "1")
                    last = self.once(self.scalar(index.stop, "a subscript"))
                    if {first.type, step.type, last.type} != {"Integer"}:
                        raise self.cx.error(f"a non-Integer range subscript of {name!r}")
                    count = self.temp("Integer", f"hxRangeCount({first.c}, {step.c}, {last.c})", "n")
                    # the first and the last element of the range must be subscripts of the dimension
                    last_index = f"{first.c} + ({count} - 1) * {step.c}"
                    self.out.line(f"if ({count} > 0) {{ (void)HX_INDEX({self.rt}, {first.c}, {size}, {dim}, {what}); "
                                  f"(void)HX_INDEX({self.rt}, {last_index}, {size}, {dim}, {what}); }}")
                    plan.append(("range", f"({first.c} - 1)", step.c, count))
                else:
                    v = self.value(index)
                    if v.is_array:
                        if v.ndims != 1 or v.type != "Integer":
                            raise self.cx.error(f"a subscript of {name!r} that is not an Integer vector")
                        plan.append(("vector", v, size, dim, what))
                    else:
                        if v.type not in ("Integer",):
                            raise self.cx.error(f"a {v.type} subscript of {name!r}")
                        i = self.once(v)
                        plan.append(("scalar", f"HX_INDEX({self.rt}, {i.c}, {size}, {dim}, {what})"))
            finally:
                self.ends.pop()
        return plan

    def slice_dims(self, plan: list[tuple]) -> list[str]:
        dims = []
        for p in plan:
            if p[0] == "colon":
                dims.append(p[1])
            elif p[0] == "range":
                dims.append(p[3])
            elif p[0] == "vector":
                dims.append(p[1].dims[0])
        return dims

    def slice_loops(self, base: Value, plan: list[tuple], body: Callable[[str, str], None]) -> None:
        """Nested loops over the kept dimensions; ``body(source_index, flat_counter)``."""
        counter = self.out.fresh("c")
        self.out.line(f"int {counter} = 0;")
        indices: list[str] = []
        opened = 0
        for p in plan:
            if p[0] == "scalar":
                indices.append(p[1])
                continue
            j = self.out.fresh("j")
            count = p[1] if p[0] == "colon" else p[3] if p[0] == "range" else p[1].dims[0]
            self.out.line(f"for (int {j} = 0; {j} < {count}; {j}++) {{")
            self.out.indent += 1
            opened += 1
            if p[0] == "colon":
                indices.append(j)
            elif p[0] == "range":
                indices.append(f"({p[1]} + {j} * {p[2]})")
            else:
                vector, size, dim, what = p[1], p[2], p[3], p[4]
                indices.append(f"HX_INDEX({self.rt}, {vector.data(j)}, {size}, {dim}, {what})")
        body(_flat(base, indices), counter)
        self.out.line(f"{counter}++;")
        for _ in range(opened):
            self.out.indent -= 1
            self.out.line("}")

    def read_slice(self, base: Value, plan: list[tuple]) -> Value:
        result = self.new_array(base.type, self.slice_dims(plan))
        self.slice_loops(base, plan, lambda src, c: self.out.line(f"{result.data(c)} = {base.data(src)};"))
        return result

    # -- operators -------------------------------------------------------------------------

    def unary(self, op: str, operand: ir.Expr) -> Value:
        v = self.value(operand)
        if op == "+":
            if not numeric(v.type):
                raise self.cx.error(f"unary + of a {v.type}")
            return v
        if op == "-":
            if not numeric(v.type):
                raise self.cx.error(f"unary - of a {v.type}")
            return self.map1(v, v.type, lambda x: f"(-{x})")
        if op == "not":
            if v.type != "Boolean":
                raise self.cx.error(f"'not' of a {v.type}")
            return self.map1(v, "Boolean", lambda x: f"(!{x})")
        raise self.cx.refuse(f"the operator {op}")

    def map1(self, v: Value, type_: str, f: Callable[[str], str]) -> Value:
        """``f`` of a scalar, or element by element of an array."""
        if not v.is_array:
            return Value(type_, f(v.c))
        result = self.new_array(type_, v.dims)
        self.loop(result.count(), lambda k: self.out.line(f"{result.data(k)} = {f(v.data(k))};"))
        return result

    def map2(self, a: Value, b: Value, type_: str, f: Callable[[str, str], str], what: str) -> Value:
        """``f`` element by element; a scalar operand stands for every element."""
        if not a.is_array and not b.is_array:
            return Value(type_, f(a.c, b.c))
        if a.is_array and b.is_array:
            self.check_dims(a.dims, b.dims, what)
        a = self.once(a)
        b = self.once(b)
        shape = a if a.is_array else b
        result = self.new_array(type_, shape.dims)
        self.loop(result.count(), lambda k: self.out.line(
            f"{result.data(k)} = {f(a.data(k) if a.is_array else a.c, b.data(k) if b.is_array else b.c)};"))
        return result

    def binary(self, op: str, lhs: ir.Expr, rhs: ir.Expr) -> Value:
        if op in ("and", "or"):
            return self.logical(op, lhs, rhs)
        a, b = self.value(lhs), self.value(rhs)
        if op in _RELATIONS:
            if a.is_array or b.is_array:
                raise self.cx.refuse(f"the relation {op} on arrays")
            if a.type == "String" and b.type == "String":
                return Value("Boolean", f"(strcmp({a.c}, {b.c}) {_RELATIONS[op]} 0)")
            if common_type(a.type, b.type) is None and {a.type, b.type} != {"Boolean"}:
                raise self.cx.error(f"the relation {op} between a {a.type} and a {b.type}")
            return Value("Boolean", f"({a.c} {_RELATIONS[op]} {b.c})")
        if op == "+" and a.type == "String" and b.type == "String":
            if a.is_array or b.is_array:
                raise self.cx.refuse("+ of String arrays")
            self.out.allocates = True
            return Value("String", f"hxConcat({self.rt}, {a.c}, {b.c})")
        type_ = common_type(a.type, b.type)
        if type_ is None or not numeric(type_):
            raise self.cx.error(f"the operator {op} between a {a.type} and a {b.type}")
        elementwise = {".+": "+", ".-": "-", ".*": "*", "./": "/", ".^": "^"}
        if op in elementwise:
            return self.arithmetic(elementwise[op], a, b, type_)
        if op in ("+", "-"):
            return self.arithmetic(op, a, b, type_)
        if op == "*":
            if a.is_array and b.is_array:
                return self.product(a, b, type_)
            return self.arithmetic("*", a, b, type_)
        if op == "/":
            if b.is_array:
                raise self.cx.error("division by an array")
            return self.arithmetic("/", a, b, type_)
        if op == "^":
            if a.is_array:
                return self.matrix_power(a, b)
            if b.is_array:
                raise self.cx.error("an array exponent")
            return self.arithmetic("^", a, b, type_)
        raise self.cx.refuse(f"the operator {op}")

    def arithmetic(self, op: str, a: Value, b: Value, type_: str) -> Value:
        if op == "/":
            return self.map2(a, b, "Real", lambda x, y: f"((double)({x}) / ({y}))", "the operands of /")
        if op == "^":
            if b.c == "2" and _simple(a.c):
                return self.map2(a, b, "Real", lambda x, y: f"((double)({x}) * ({x}))", "the operands of ^")
            return self.map2(a, b, "Real", lambda x, y: f"pow({x}, {y})", "the operands of ^")
        return self.map2(a, b, type_, lambda x, y: f"({x} {op} {y})", f"the operands of {op}")

    def product(self, a: Value, b: Value, type_: str) -> Value:
        """``*`` of two arrays: vector*vector (a scalar), matrix*vector, vector*matrix, matrix*matrix."""
        if a.ndims > 2 or b.ndims > 2:
            raise self.cx.error("* of arrays of more than two dimensions")
        element = ELEMENT_TYPES[type_]
        self.check_dims(a.dims[-1:], b.dims[:1], "the inner sizes of a product")
        inner = a.dims[-1]
        if a.ndims == 1 and b.ndims == 1:
            s = self.out.fresh("s")
            self.out.line(f"{element} {s} = 0;")
            self.loop(inner, lambda k: self.out.line(f"{s} += {a.data(k)} * {b.data(k)};"))
            return Value(type_, s)
        rows = a.dims[0] if a.ndims == 2 else "1"
        cols = b.dims[1] if b.ndims == 2 else "1"
        dims = ([a.dims[0]] if a.ndims == 2 else []) + ([b.dims[1]] if b.ndims == 2 else [])
        result = self.new_array(type_, dims)
        i, j, k = self.out.fresh("i"), self.out.fresh("j"), self.out.fresh("k")
        with self.out.block(f"for (int {i} = 0; {i} < {rows}; {i}++) {{"):
            with self.out.block(f"for (int {j} = 0; {j} < {cols}; {j}++) {{"):
                self.out.line(f"{element} s = 0;")
                self.out.line(f"for (int {k} = 0; {k} < {inner}; {k}++) "
                              f"s += {a.data(f'{i} * ({inner}) + {k}')} * {b.data(f'{k} * ({cols}) + {j}')};")
                self.out.line(f"{result.data(f'{i} * ({cols}) + {j}')} = s;")
        return result

    def matrix_power(self, a: Value, b: Value) -> Value:
        """``A^k``: a square matrix to a non-negative Integer power, by repeated products."""
        if a.ndims != 2 or b.is_array or b.type != "Integer":
            raise self.cx.error("^ of an array that is not a square matrix to an Integer power")
        self.check_dims(a.dims[:1], a.dims[1:], "the sizes of a matrix raised to a power")
        n = a.dims[0]
        result = self.new_array(a.type, [n, n])
        work = self.new_array(a.type, [n, n])
        element = ELEMENT_TYPES[a.type]
        power = self.temp("Integer", b.c, "p")
        self.out.line(f"if ({power} < 0) hxError({self.rt}, \"%s: A^%d: the power must not be negative\", "
                      f"{self.what('^')}, {power});")
        self.loop(f"({n}) * ({n})", lambda k: self.out.line(f"{result.data(k)} = ({k} % (({n}) + 1)) == 0;"))
        with self.out.block(f"for (int hx_p = 0; hx_p < {power}; hx_p++) {{"):
            self.out.line(f"for (int i = 0; i < {n}; i++) for (int j = 0; j < {n}; j++) {{ {element} s = 0; "
                          f"for (int k = 0; k < {n}; k++) s += {result.data(f'i * ({n}) + k')} * "
                          f"{a.data(f'k * ({n}) + j')}; {work.data(f'i * ({n}) + j')} = s; }}")
            self.out.line(f"memcpy({result.c}.data, {work.c}.data, sizeof({element}) * (size_t)(({n}) * ({n})));")
        return result

    def logical(self, op: str, lhs: ir.Expr, rhs: ir.Expr) -> Value:
        a = self.value(lhs)
        if a.type != "Boolean":
            raise self.cx.error(f"'{op}' of a {a.type}")
        out, b = self.conditional(rhs)
        if b.type != "Boolean":
            raise self.cx.error(f"'{op}' of a {b.type}")
        c_op = "&&" if op == "and" else "||"
        if a.is_array or b.is_array:   # element by element: both evaluated
            self.out.extend(out)
            return self.map2(a, b, "Boolean", lambda x, y: f"({x} {c_op} {y})", f"the operands of {op}")
        if not out.lines:
            return Value("Boolean", f"({a.c} {c_op} {b.c})")
        result = self.temp("Boolean", a.c, "b")
        with self.out.block(f"if ({'' if op == 'and' else '!'}{result}) {{"):
            self.out.extend(out)
            self.out.line(f"{result} = {b.c};")
        return Value("Boolean", result)

    def if_expression(self, node: ir.IfExpr) -> Value:
        condition = self.boolean(node.condition, "the condition of an if-expression")
        then_out, then = self.conditional(node.then)
        else_out, otherwise = self.conditional(node.otherwise)
        type_ = common_type(then.type, otherwise.type)
        if type_ is None:
            raise self.cx.error(f"an if-expression with a {then.type} and a {otherwise.type} branch")
        if not then.is_array and not otherwise.is_array and not then_out.lines and not else_out.lines:
            return Value(type_, f"({condition} ? {then.c} : {otherwise.c})")
        if then.is_array != otherwise.is_array or then.ndims != otherwise.ndims:
            raise self.cx.error("an if-expression whose branches differ in their number of dimensions")
        self.out.allocates = self.out.allocates or then_out.allocates or else_out.allocates
        if not then.is_array:
            result = self.out.fresh("v")
            self.out.line(f"{C_TYPES[type_]} {result};")
            with self.out.block(f"if ({condition}) {{"):
                self.out.lines.extend(then_out.lines)
                self.out.line(f"{result} = {then.c};")
            with self.out.block("else {"):
                self.out.lines.extend(else_out.lines)
                self.out.line(f"{result} = {otherwise.c};")
            return Value(type_, result)
        # arrays: the branch taken gives the result's sizes (a descriptor copy, no element copy)
        result = self.out.fresh("a")
        self.out.line(f"{ARRAY_TYPES[type_]} {result};")
        for branch_out, branch, head in ((then_out, then, f"if ({condition}) {{"), (else_out, otherwise, "else {")):
            with self.out.block(head):
                self.out.lines.extend(branch_out.lines)
                converted = self.with_out(self.out).convert(branch, type_)
                self.out.line(f"{result} = {converted.c};")
        self.out.allocates = True
        return Value(type_, result, tuple(then.dims[i] if then.dims[i] == otherwise.dims[i] and
                                          is_literal_int(then.dims[i]) else f"{result}.dims[{i}]"
                                          for i in range(then.ndims)))

    # -- array constructors ----------------------------------------------------------------

    def array_constructor(self, elements: tuple[ir.Expr, ...], hint: str | None = None) -> Value:
        values = [self.value(e, hint) for e in elements]
        if not values:
            return self.new_array(hint if hint in ARRAY_TYPES else "Real", ["0"])
        type_ = values[0].type
        for v in values[1:]:
            t = common_type(type_, v.type)
            if t is None:
                raise self.cx.error(f"an array of a {type_} and a {v.type}")
            type_ = t
        if type_ not in ARRAY_TYPES:
            raise self.cx.refuse(f"an array of {type_}")
        first = values[0]
        for v in values[1:]:
            if v.ndims != first.ndims:
                raise self.cx.error("the elements of {...} differ in their number of dimensions")
            self.check_dims(v.dims, first.dims, "the elements of {...}")
        result = self.new_array(type_, [str(len(values)), *first.dims])
        if not first.is_array:
            for k, v in enumerate(values):
                self.out.line(f"{result.data(str(k))} = {v.c};")
            return result
        n = first.count()
        for k, v in enumerate(values):
            v = self.convert(v, type_)
            self.loop(n, lambda j, k=k, v=v: self.out.line(f"{result.data(f'{k} * ({n}) + {j}')} = {v.data(j)};"))
        return result

    def matrix_constructor(self, rows: tuple[tuple[ir.Expr, ...], ...], hint: str | None = None) -> Value:
        """``[a, b; c, d]``: each row concatenated along dimension 2, the rows along dimension 1,
        every element promoted to (at least) a matrix first (MLS 10.4.2)."""
        row_values = []
        for row in rows:
            parts = [self.promote(self.value(e, hint), 2) for e in row]
            row_values.append(self.concatenate(2, parts) if len(parts) > 1 else parts[0])
        return self.concatenate(1, row_values) if len(row_values) > 1 else row_values[0]

    def promote(self, v: Value, n: int) -> Value:
        """``v`` with trailing dimensions of size 1 up to ``n`` dimensions (the same data)."""
        if v.ndims >= n:
            return v
        if not v.is_array:
            result = self.new_array(v.type, ["1"] * n)
            self.out.line(f"{result.data('0')} = {v.c};")
            return result
        name = self.out.fresh("a")
        self.out.line(f"{ARRAY_TYPES[v.type]} {name} = {v.c};")
        for i in range(v.ndims, n):
            self.out.line(f"{name}.dims[{i}] = 1;")
        return Value(v.type, name, (*v.dims, *["1"] * (n - v.ndims)))

    def concatenate(self, k: int, parts: list[Value]) -> Value:
        """``cat(k, parts...)``: all sizes but the k-th equal."""
        type_ = parts[0].type
        for p in parts[1:]:
            t = common_type(type_, p.type)
            if t is None or t not in ARRAY_TYPES:
                raise self.cx.error(f"concatenation of a {type_} and a {p.type}")
            type_ = t
        parts = [self.convert(p, type_) for p in parts]
        nd = parts[0].ndims
        if not 1 <= k <= nd:
            raise self.cx.error(f"concatenation along dimension {k} of arrays with {nd} dimension(s)")
        for p in parts[1:]:
            if p.ndims != nd:
                raise self.cx.error("concatenation of arrays with different numbers of dimensions")
            self.check_dims(p.dims[:k - 1] + p.dims[k:], parts[0].dims[:k - 1] + parts[0].dims[k:],
                            f"the arrays concatenated along dimension {k}")
        total = " + ".join(f"({p.dims[k - 1]})" for p in parts)
        if all(is_literal_int(p.dims[k - 1]) for p in parts):
            total = str(sum(int(p.dims[k - 1]) for p in parts))
        dims = [*parts[0].dims[:k - 1], total, *parts[0].dims[k:]]
        result = self.new_array(type_, dims)
        outer = " * ".join(f"({d})" for d in parts[0].dims[:k - 1]) or "1"
        inner = " * ".join(f"({d})" for d in parts[0].dims[k:]) or "1"
        offset = self.out.fresh("o")
        self.out.line(f"int {offset} = 0;")
        for p in parts:
            block = f"({p.dims[k - 1]}) * ({inner})"
            i = self.out.fresh("i")
            with self.out.block(f"for (int {i} = 0; {i} < {outer}; {i}++) {{"):
                self.out.line(f"memcpy({result.c}.data + {i} * ({total}) * ({inner}) + {offset}, "
                              f"{p.c}.data + {i} * {block}, sizeof({ELEMENT_TYPES[type_]}) * (size_t)({block}));")
            self.out.line(f"{offset} += {block};")
        return result

    def range_array(self, node: ir.Range) -> Value:
        first = self.once(self.scalar(node.start, "the start of a range"))
        step = self.once(self.scalar(node.step, "the step of a range")) if node.step else Value("Integer", "1")
        last = self.once(self.scalar(node.stop, "the end of a range"))
        types = {first.type, step.type, last.type}
        if not types <= {"Integer", "Real"}:
            raise self.cx.refuse("a range that is not of Integers or Reals")
        if types == {"Integer"}:
            count = self.temp("Integer", f"hxRangeCount({first.c}, {step.c}, {last.c})", "n")
            result = self.new_array("Integer", [count])
        else:
            count = self.temp("Integer", f"hxRealRangeCount({self.rt}, {first.c}, {step.c}, {last.c}, "
                                         f"{self.what('a range')})", "n")
            result = self.new_array("Real", [count])
        self.loop(count, lambda k: self.out.line(f"{result.data(k)} = {first.c} + {k} * {step.c};"))
        return result

    def iterations(self, iterators: tuple[tuple[str, ir.Expr | None], ...]) -> list[tuple[str, Value]]:
        """The arrays each iterator runs over (their ranges materialized)."""
        ranges = []
        for name, over in iterators:
            if over is None:
                raise self.cx.refuse(f"an iterator {name!r} without a range")
            v = self.array(over)
            if v.ndims != 1:
                raise self.cx.refuse(f"an iterator {name!r} over an array of {v.ndims} dimensions")
            ranges.append((name, v))
        return ranges

    def comprehension(self, node: ir.Comprehension) -> Value:
        """``{e for i in r}``; with several iterators the last one is the first dimension
        (``{e for i in a, j in b}`` is ``{{e for i in a} for j in b}``, MLS 10.4.2.1)."""
        ranges = self.iterations(node.iterators)
        dims = [v.dims[0] for _, v in reversed(ranges)]
        body_out = self.out.child().child()
        for _ in ranges[1:]:
            body_out = body_out.child()
        # the body's type, from a trial compilation in a scope with the iterators
        scope = dict(self.cx.variables)
        for name, v in ranges:
            scope[name] = Value(v.type, iterator_name(name))
        trial = Expressions(Context(scope, self.cx.signature, self.cx.rt, self.cx.where, self.cx.objects),
                            body_out)
        body = trial.value(node.body)
        if body.is_array:
            raise self.cx.refuse("an array comprehension whose elements are arrays")
        if body.type not in ARRAY_TYPES:
            raise self.cx.refuse(f"an array comprehension of {body.type}")
        result = self.new_array(body.type, dims)
        counter = self.out.fresh("c")
        self.out.line(f"int {counter} = 0;")
        for name, v in reversed(ranges):
            j = self.out.fresh("j")
            self.out.line(f"for (int {j} = 0; {j} < {v.dims[0]}; {j}++) {{")
            self.out.indent += 1
            self.out.line(f"const {ELEMENT_TYPES[v.type]} {iterator_name(name)} = {v.data(j)};")
            self.out.line(f"(void){iterator_name(name)};")
        self.out.lines.extend(body_out.lines)
        self.out.allocates = self.out.allocates or body_out.allocates
        self.out.line(f"{result.data(counter)} = {body.c};")
        self.out.line(f"{counter}++;")
        for _ in ranges:
            self.out.indent -= 1
            self.out.line("}")
        return result


_SIMPLE = re.compile(r"[A-Za-z_][A-Za-z_0-9]*(\.[A-Za-z_][A-Za-z_0-9]*)*(\.dims\[\d+\])?"
                     r"|\(?-?\d+(\.\d*)?([eE][+-]?\d+)?\)?")


def _simple(c: str) -> bool:
    """A C expression cheap and safe to write twice: a name, a member, a literal."""
    return _SIMPLE.fullmatch(c) is not None


def iterator_name(name: str) -> str:
    """The C name of an iterator of a comprehension or reduction."""
    return "hx_it_" + re.sub(r"[^A-Za-z0-9_]", "_", name)


def _flat(base: Value, indices: list[str]) -> str:
    """The row-major offset of 0-based ``indices`` in ``base``."""
    text = indices[0]
    for d in range(1, len(indices)):
        text = f"({text}) * ({base.dims[d]}) + {indices[d]}"
    return text
