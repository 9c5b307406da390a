"""Solving one equation for one variable, symbolically, where that is safe.

**The rule.**  ``equation`` is solved for ``x`` as an explicit assignment when

* ``x`` stands alone on one side and the other side does not read it (``x = f(...)``), or
* the residual ``lhs - rhs`` is linear in ``x`` with a *safe* coefficient: a non-zero literal,
  or an expression of parameters only (no variable, no ``time``, no function call, no
  if-expression) that is not zero at the parameters' default values.

Nothing else: a coefficient that is a variable (``v = R_actual * i`` for ``i``) or that could
vanish (``if locked then 0 else 1``) is never divided by; such an equation is solved
numerically (Newton's method, which stops with an error naming the equation where the
derivative is singular) or torn around.  A parameter coefficient that a user sets to 0 at run
time gives a non-finite value, which the FMU reports naming the variable, never a silent
answer.  An Integer or Boolean is only ever solved in the first form.
"""

from __future__ import annotations

import math
from collections.abc import Container, Mapping
from dataclasses import dataclass

from modelica import ir
from modelica.ir.derive import DerivativeError, d_dx, simplify
from modelica.ir.evaluate import EvaluationError, evaluate

from fmuexport.middle.expressions import children, reads, solvable_in, substitute

__all__ = ["Solution", "only_parameters", "pivot", "residual", "solve"]

_ZERO = ir.RealLiteral(0.0)


def residual(equation: ir.Equal) -> ir.Expr:
    return ir.Binary("-", equation.lhs, equation.rhs)


@dataclass(frozen=True)
class Solution:
    """``x := value``; ``coefficient`` the derivative of the residual in ``x`` (None for the
    explicit form ``x = f``)."""

    value: ir.Expr
    coefficient: ir.Expr | None = None


def only_parameters(node: ir.Expr, parameters: Container[str]) -> bool:
    stack = [node]
    while stack:
        n = stack.pop()
        match n:
            case ir.Ref(name=name):
                if name not in parameters:
                    return False
            case ir.Call() | ir.IfExpr():
                return False
            case ir.Binary(op=op) if op not in ("+", "-", "*", "/", "^"):
                return False
        stack.extend(children(n))
    return True


def safe_coefficient(c: ir.Expr, parameters: Container[str], values: Mapping[str, object]) -> bool:
    """Whether dividing by ``c`` is safe (see the module docstring)."""
    if not only_parameters(c, parameters):
        return False
    try:
        value = evaluate(c, values)
    except (EvaluationError, ArithmeticError, ValueError, TypeError):
        return False
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value != 0 and math.isfinite(value)


def _isolated(equation: ir.Equal, x: str) -> ir.Expr | None:
    for one, other in ((equation.lhs, equation.rhs), (equation.rhs, equation.lhs)):
        if isinstance(one, ir.Ref) and one.name == x and x not in set(reads(other)):
            return other
    return None


def pivot(equation: ir.Equal, x: str) -> ir.Expr | None:
    """``d residual / d x``, or None where it has none (a relation on ``x``, a function
    without a derivative)."""
    try:
        return simplify(d_dx(residual(equation), x))
    except (DerivativeError, ValueError):
        return None


def solve(equation: ir.Equal, x: str, parameters: Container[str], values: Mapping[str, object],
          real: bool = True) -> Solution | None:
    """``equation`` solved for ``x`` by the rule of the module docstring, or None."""
    direct = _isolated(equation, x)
    if direct is not None:
        return Solution(direct)
    if not real:
        return None
    r = residual(equation)
    names = list(reads(r))
    if x not in names or x not in solvable_in(r) or names.count(x) != _solvable_count(r, x):
        return None  # x in a condition or a relation: not linear in the sense needed here
    slope = pivot(equation, x)
    if slope is None or x in set(reads(slope)) or not safe_coefficient(slope, parameters, values):
        return None
    intercept = simplify(substitute(r, {x: _ZERO}))
    value = simplify(ir.Unary("-", intercept)) if _is_one(slope) else simplify(
        ir.Binary("/", ir.Unary("-", intercept), slope)) if not _is_minus_one(slope) else intercept
    return Solution(value, slope)


def _is_one(c: ir.Expr) -> bool:
    return isinstance(c, (ir.RealLiteral, ir.IntLiteral)) and c.value == 1


def _is_minus_one(c: ir.Expr) -> bool:
    return isinstance(c, (ir.RealLiteral, ir.IntLiteral)) and c.value == -1


def _solvable_count(node: ir.Expr, x: str) -> int:
    """How many times ``x`` is read in a solvable position (see :func:`solvable_in`)."""
    count = 0
    stack = [node]
    while stack:
        n = stack.pop()
        match n:
            case ir.Ref(name=name):
                count += name == x
            case ir.Binary(op=op) if op in ("<", "<=", ">", ">=", "==", "<>", "and", "or"):
                pass
            case ir.Unary(op="not"):
                pass
            case ir.IfExpr(then=t, otherwise=o):
                stack += (t, o)
            case ir.Call(name=name) if name == "pre":
                pass
            case _ if isinstance(n, ir.Call) and n.name.rsplit(".", 1)[-1] in (
                    "sign", "floor", "ceil", "integer", "div", "edge", "change", "sample", "initial"):
                pass
            case _:
                stack.extend(children(n))
    return count
