"""Parameters fixed at export (``Evaluate = true``, and those the front end read to decide
structure) substituted into the equations before the structural analysis.

A parameter bound to an expression of fixed parameters only is fixed too (``C1(C = CapVal)``
with ``parameter SI.Capacitance CapVal = 0 annotation(Evaluate = true)``): it could not be
tuned apart from them without contradicting its binding.  A product with a factor fixed at 0
vanishes, so that ``i = C*der(v)`` with ``C`` fixed at 0 is ``i = 0``, and ``v`` is no state
(otherwise ``der(v)`` would be an unknown of a singular linear loop: the HeatingNPN_NORGate's
capacitances of 0).  The FMU exports every fixed parameter as a constant.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

from modelica import ir
from modelica.ir.flat import FlatModel

from fmuexport.middle.expressions import map_expr, reads

__all__ = ["fix_parameters"]


def _literal(base_type: str, value: object) -> ir.Expr | None:
    if isinstance(value, bool) or base_type == "Boolean":
        return ir.BoolLiteral(bool(value)) if isinstance(value, (bool, int, float)) else None
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    if base_type == "Integer" and float(value).is_integer():
        return ir.IntLiteral(int(value))
    return ir.RealLiteral(float(value))


def _zero(n: ir.Expr) -> bool:
    return isinstance(n, (ir.RealLiteral, ir.IntLiteral)) and n.value == 0


def _number(n: ir.Expr) -> bool:
    return isinstance(n, (ir.RealLiteral, ir.IntLiteral)) and not isinstance(n.value, bool)


def _fold(n: ir.Expr) -> ir.Expr:
    """``n`` with every product (and quotient) that has a literal zero factor (numerator) 0, the
    sums, differences and products of two numbers folded, and ``smooth``/``noEvent`` of a
    number that number."""
    match n:
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            a, b = _fold(lhs), _fold(rhs)
            if op in ("*", ".*") and (_zero(a) or _zero(b)):
                return ir.RealLiteral(0.0)
            if op in ("/", "./") and _zero(a):
                return ir.RealLiteral(0.0)
            if op in ("+", "-", "*", ".*") and _number(a) and _number(b):
                x, y = float(a.value), float(b.value)
                return ir.RealLiteral(x + y if op == "+" else x - y if op == "-" else x * y)
            return n if a is lhs and b is rhs else ir.Binary(op, a, b)
        case ir.Unary(op=op, operand=o):
            a = _fold(o)
            if op == "-" and _zero(a):
                return ir.RealLiteral(0.0)
            return n if a is o else ir.Unary(op, a)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            a, b, e = _fold(c), _fold(t), _fold(o)
            return n if a is c and b is t and e is o else ir.IfExpr(a, b, e)
        case ir.Call(name=name, args=args, named=named) if name not in ("der", "pre"):
            new = tuple(_fold(x) for x in args)
            if name in ("smooth", "noEvent") and new and _number(new[-1]) and not named:
                return new[-1]
            return n if all(x is y for x, y in zip(new, args)) else ir.Call(name, new, named)
    return n


def fix_parameters(model: FlatModel, fixed: frozenset[str] | set[str],
                   values: Mapping[str, object]) -> tuple[FlatModel, frozenset[str]]:
    """``model`` with the values of the ``fixed`` parameters, and of those bound to expressions
    of them only, substituted into its equations (see the module docstring); and all of those
    parameters.  A parameter whose value is not known here (``values``) is left as it is."""
    by_name = {v.name: v for v in model.variables}
    constants = {v.name for v in model.variables if v.variability == "constant"}
    closure = {n for n in fixed if n in by_name}
    changed = True
    while changed:
        changed = False
        for v in model.variables:
            if (v.name in closure or v.variability != "parameter" or v.binding is None or v.fixed is False
                    or v.name not in values):
                continue
            read = set(reads(v.binding))
            if read and read <= closure | constants:
                closure.add(v.name)
                changed = True
    literals = {}
    for n in closure:
        literal = _literal(by_name[n].base_type, values.get(n))
        if literal is not None:
            literals[n] = literal
    if not literals:
        return model, frozenset(closure)

    defining: dict[str, int] = {}  # a variable that became a constant: the equation computing it

    def rewrite(k: int, e: ir.Equal) -> ir.Equal:
        if not any(r in literals and defining.get(r) != k for side in (e.lhs, e.rhs) for r in reads(side)):
            return e

        def replace(n: ir.Expr) -> ir.Expr | None:
            if isinstance(n, ir.Ref) and n.name in literals and defining.get(n.name) != k:
                return literals[n.name]
            if isinstance(n, ir.Call) and n.name in ("der", "pre"):
                return n  # a variable's derivative or previous value: as it is
            return None

        return dataclasses.replace(e, lhs=_fold(map_expr(e.lhs, replace)), rhs=_fold(map_expr(e.rhs, replace)))

    # then the variables that became constants so (``Capcjc = smooth(1, 0*powlin(...))``, where
    # the junction capacitance Cjc is fixed at 0), into the equations that read them, in turn;
    # their own equations stay, computing them; no state (a variable under der) is one
    states = set(model.states)
    equations = list(model.equations)
    while True:
        equations = [rewrite(k, e) for k, e in enumerate(equations)]
        found = {}
        for k, e in enumerate(equations):
            for one, other in ((e.lhs, e.rhs), (e.rhs, e.lhs)):
                if (isinstance(one, ir.Ref) and _number(other) and one.name not in literals
                        and one.name not in states and by_name.get(one.name) is not None
                        and by_name[one.name].variability == "continuous"
                        and by_name[one.name].base_type == "Real"):
                    found[one.name] = (k, other)
        if not found:
            break
        for name, (k, value) in found.items():
            literals[name] = value
            defining[name] = k
    model = dataclasses.replace(model, equations=tuple(equations))
    return model, frozenset(closure)
