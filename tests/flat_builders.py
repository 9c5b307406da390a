"""Flat classes by hand, for the back end's tests: ``modelica.ir`` expressions written with
Python operators, :mod:`fmuexport.flat` functions and statements, and the FMU built from them
(``model_of`` -> ``generate`` -> ``write_fmu``), without any front end.

    x, y = v("x"), v("y")
    poly = function("F.poly", inputs=[real("a", None), real("x")], outputs=[real("y")],
                    body=[assign(y, 0.0), for_("i", rng(1, size(v("a"), 1)), assign(y, y * x + v("a")[v("i")]))])
"""

from __future__ import annotations

from pathlib import Path

from modelica import ir
from modelica.ir.flat import FlatModel, FlatVariable

from fmuexport import flat

__all__ = ["E", "arr", "assign", "boolean", "break_", "build_fmu", "call", "call_statement", "equal", "flat_class",
           "for_", "function", "gen", "if_", "if_expr", "integer", "lit", "mat", "parameter", "real", "return_", "rng",
           "size", "string", "terminate", "unknown", "v", "variable", "when", "while_"]

SPAN = None   # statements report their function's line


def lit(x) -> ir.Expr:
    """A literal (or the node of an E) from a Python value."""
    if isinstance(x, E):
        return x.node
    if isinstance(x, bool):
        return ir.BoolLiteral(x)
    if isinstance(x, int):
        return ir.IntLiteral(x) if x >= 0 else ir.Unary("-", ir.IntLiteral(-x))
    if isinstance(x, float):
        return ir.RealLiteral(x) if x >= 0 else ir.Unary("-", ir.RealLiteral(-x))
    if isinstance(x, str):
        return ir.StringLiteral(x)
    return x


class E:
    """An expression that builds ``modelica.ir`` nodes with Python's operators."""

    def __init__(self, node: ir.Expr) -> None:
        self.node = node

    def _b(self, op, other, swap=False):
        a, b = (lit(other), self.node) if swap else (self.node, lit(other))
        return E(ir.Binary(op, a, b))

    def __add__(self, o): return self._b("+", o)
    def __radd__(self, o): return self._b("+", o, True)
    def __sub__(self, o): return self._b("-", o)
    def __rsub__(self, o): return self._b("-", o, True)
    def __mul__(self, o): return self._b("*", o)
    def __rmul__(self, o): return self._b("*", o, True)
    def __truediv__(self, o): return self._b("/", o)
    def __rtruediv__(self, o): return self._b("/", o, True)
    def __pow__(self, o): return self._b("^", o)
    def __neg__(self): return E(ir.Unary("-", self.node))
    def __lt__(self, o): return self._b("<", o)
    def __le__(self, o): return self._b("<=", o)
    def __gt__(self, o): return self._b(">", o)
    def __ge__(self, o): return self._b(">=", o)
    def eq(self, o): return self._b("==", o)
    def ne(self, o): return self._b("<>", o)
    def and_(self, o): return self._b("and", o)
    def or_(self, o): return self._b("or", o)
    def not_(self): return E(ir.Unary("not", self.node))
    def ew(self, op, o): return self._b(op, o)   # .* ./ .^ .+ .-

    def __getitem__(self, index):
        indices = index if isinstance(index, tuple) else (index,)
        nodes = tuple(ir.Colon() if isinstance(i, slice) and i == slice(None) else lit(i) for i in indices)
        return E(ir.Subscript(self.node, nodes))

    def __repr__(self) -> str:
        return f"E({self.node!r})"


def v(name: str) -> E:
    return E(ir.Ref((name,)))


def call(name: str, *args, **named) -> E:
    return E(ir.Call(name, tuple(lit(a) for a in args), tuple((k, lit(x)) for k, x in named.items())))


def size(a, k: int) -> E:
    return call("size", a, k)


def arr(*elements) -> E:
    return E(ir.Array(tuple(lit(e) for e in elements)))


def mat(*rows) -> E:
    return E(ir.Matrix(tuple(tuple(lit(e) for e in row) for row in rows)))


def rng(start, stop, step=None) -> E:
    return E(ir.Range(lit(start), lit(stop), None if step is None else lit(step)))


def if_expr(condition, then, otherwise) -> E:
    return E(ir.IfExpr(lit(condition), lit(then), lit(otherwise)))


def gen(body, *iterators) -> E:
    """``{body for i in r, ...}`` (and, inside sum() etc., the reduction's iterators): pairs (name, range)."""
    return E(ir.Comprehension(lit(body), tuple((name, lit(over)) for name, over in iterators)))


# -- functions --------------------------------------------------------------------------------


def _var(name, type_, dims, binding, role="input"):
    return flat.FunctionVariable(name, type_, role, tuple(None if d is None else lit(d) for d in dims),
                                 None if binding is None else lit(binding))


def real(name, *dims, binding=None):
    return _var(name, "Real", dims, binding)


def integer(name, *dims, binding=None):
    return _var(name, "Integer", dims, binding)


def boolean(name, *dims, binding=None):
    return _var(name, "Boolean", dims, binding)


def string(name, binding=None):
    return _var(name, "String", (), binding)


def variable(name, type_, *dims, binding=None):
    return _var(name, type_, dims, binding)


def function(name: str, inputs=(), outputs=(), locals=(), body=(), external=None, impure=False,
             line: int = 1) -> flat.Function:
    from dataclasses import replace
    variables = ([replace(x, role="input") for x in inputs] + [replace(x, role="output") for x in outputs]
                 + [replace(x, role="local") for x in locals])
    return flat.Function(name, tuple(variables), tuple(body), external, impure, {}, ir.Span("Funcs.mo", line, 3))


def assign(target, value) -> flat.Assign:
    targets = tuple(None if t is None else lit(t) for t in target) if isinstance(target, tuple) else (lit(target),)
    return flat.Assign(targets, lit(value), SPAN)


def for_(index: str, over, *body) -> flat.For:
    return flat.For(index, lit(over), tuple(body), SPAN)


def while_(condition, *body) -> flat.While:
    return flat.While(lit(condition), tuple(body), SPAN)


def if_(*branches, otherwise=()) -> flat.If:
    return flat.If(tuple((lit(c), tuple(b)) for c, *b in branches), tuple(otherwise), SPAN)


def call_statement(name: str, *args, **named) -> flat.CallStatement:
    return flat.CallStatement(call(name, *args, **named).node, SPAN)


def break_() -> flat.Break:
    return flat.Break(SPAN)


def return_() -> flat.Return:
    return flat.Return(SPAN)


def terminate(message) -> flat.Terminate:
    return flat.Terminate(lit(message), SPAN)


# -- the model ----------------------------------------------------------------------------------


def equal(lhs, rhs) -> ir.Equal:
    return ir.Equal(lit(lhs), lit(rhs))


def when(condition, *assignments) -> ir.When:
    return ir.When((ir.WhenBranch(lit(condition), tuple(ir.Assign(lit(t), lit(x)) for t, x in assignments)),))


def flat_class(name: str, variables, equations, functions=(), objects=(), whens=(), asserts=(),
               experiment=None) -> flat.FlatClass:
    model = FlatModel(name, tuple(variables), tuple(equations), tuple(whens), tuple(asserts))
    return flat.FlatClass(name, model, {f.name: f for f in functions}, tuple(objects),
                          experiment=experiment or {"StopTime": 1.0}, where="Model.mo")


def parameter(name: str, value, type_: str = "Real") -> FlatVariable:
    return FlatVariable(name, type_, variability="parameter", binding=lit(value))


def unknown(name: str, type_: str = "Real", **attributes) -> FlatVariable:
    return FlatVariable(name, type_, causality=attributes.pop("causality", "output"), **attributes)


def build_fmu(flat_class_: flat.FlatClass, directory: Path, identifier: str | None = None) -> Path:
    """``flat_class_`` through the middle and the back end into ``directory/<identifier>.fmu``."""
    from fmuexport.backend.compiler import LINUX64
    from fmuexport.backend.fmu import generate, write_fmu
    from fmuexport.middle.causalization import model_of

    identifier = identifier or flat_class_.name.replace(".", "_")
    model = model_of(flat_class_)
    return write_fmu(generate(model, identifier), directory / f"{identifier}.fmu", (LINUX64,))
