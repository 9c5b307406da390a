"""Time derivatives of equations, for index reduction.

``modelica.ir.derive.d_dt`` differentiates the operators and the built-in functions; a call of
a model's function is differentiated through its ``derivative`` annotation (Modelica 3.6,
12.7.1): ``der(f(u1, u2))`` is ``f_der(u1, u2, der(u1), der(u2))``, the derivatives of the
inputs listed in ``noDerivative`` or ``zeroDerivative`` left out.  A function without one is
refused, naming it.  Each ``der(v)`` in the result is the variable holding it
(:meth:`Problem.derivative_of`, declared where it is new); parameters and discrete variables
are constant between events.
"""

from __future__ import annotations

from modelica import ir
from modelica.ir.derive import DerivativeError, d_dt, simplify

from fmuexport.middle.expressions import der_argument, map_expr
from fmuexport.middle.problem import Problem

__all__ = ["BUILTIN", "differentiate"]

#: Calls ``d_dt`` knows (by their last name: ``Modelica.Math.sin`` is ``sin``).
BUILTIN = frozenset({"sqrt", "sin", "cos", "tan", "exp", "log", "log10", "sinh", "cosh", "tanh", "asin", "acos",
                     "atan", "atan2", "abs", "sign", "min", "max", "floor", "ceil", "integer", "div", "mod", "rem",
                     "noEvent", "smooth", "homotopy", "der", "pre"})


def _function_derivative(p: Problem, call: ir.Call, d_args: list[ir.Expr], span) -> ir.Expr:
    function = p.functions.get(call.name)
    annotations = getattr(function, "annotations", {}) or {}
    target = annotations.get("derivative")
    if function is None or not target:
        raise p.refuse(f"index reduction must differentiate a call of {call.name}, which has no derivative "
                       "annotation (and is not inlined)", span)
    if isinstance(target, dict):
        name = target.get("name") or target.get("function")
        skip = set(target.get("noDerivative", ())) | set(target.get("zeroDerivative", ()))
    else:
        name, skip = str(target), set()
    inputs = [v for v in function.inputs]
    derivatives = [d for v, d in zip(inputs, d_args) if v.type == "Real" and v.name not in skip]
    return ir.Call(str(name), (*call.args, *derivatives), call.named)


def differentiate(p: Problem, equation: ir.Equal) -> ir.Equal:
    """``d/dt`` of both sides of ``equation``, its derivatives named (see the module docstring)."""
    span = equation.span
    calls: dict[str, ir.Call] = {}

    def hide(n: ir.Expr) -> ir.Expr | None:
        # a model function's call stands for a variable while d_dt works; put back after
        if isinstance(n, ir.Call) and n.name.rsplit(".", 1)[-1] not in BUILTIN:
            key = f"$call{len(calls)}"
            calls[key] = n
            return ir.Ref((key,))
        return None

    constants = p.parameters | p.discrete

    def d(node: ir.Expr) -> ir.Expr:
        hidden = map_expr(node, hide)
        try:
            derived = d_dt(hidden, constants)
        except DerivativeError as error:
            raise p.refuse(f"index reduction cannot differentiate this equation: {error}", span) from None

        def back(n: ir.Expr) -> ir.Expr | None:
            if isinstance(n, ir.Ref) and n.name in calls:
                return calls[n.name]
            x = der_argument(n)
            if x is not None and x in calls:
                call = calls[x]
                return _function_derivative(p, call, [d(a) for a in call.args], span)
            if x is not None:
                if x in constants:
                    return ir.RealLiteral(0.0)
                return ir.Ref((p.derivative_of(x, span),))
            return None

        return simplify(map_expr(derived, back))

    return ir.Equal(d(equation.lhs), d(equation.rhs), span)
