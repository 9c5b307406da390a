"""Time derivatives of equations, for index reduction.

``modelica.ir.derive.d_dt`` differentiates the operators and the built-in functions; a call of
a model's function is differentiated through its ``derivative`` annotation (Modelica 3.6,
12.7.1): ``der(f(u1, u2))`` is ``f_der(u1, u2, der(u1), der(u2))``, the derivatives of the
inputs listed in ``noDerivative`` or ``zeroDerivative`` left out (a ``zeroDerivative`` one
only where its derivative is zero: else the next annotation is tried); the derivative of
``f_der`` given with ``order = 2`` is ``f_der2(u1, u2, der(u1), der(u2), der2(u1),
der2(u2))``: the derivatives of the inputs ``f_der`` added.  Only the derivatives a derivative
function takes are formed.  An array argument (``$array(a, b)``,
:data:`~fmuexport.middle.function_calls.ARRAY`) is differentiated element by element, as are the
linear array built-ins of :data:`LINEAR`.  A function without a usable annotation is refused,
naming it.  Each ``der(v)`` in the result is the variable holding it
(:meth:`Problem.derivative_of`, declared where it is new); parameters and discrete variables
are constant between events.
"""

from __future__ import annotations

from modelica import ir
from modelica.ir.derive import DerivativeError, d_dt, simplify

from fmuexport.middle.expressions import der_argument, map_expr, reads
from fmuexport.middle.function_calls import ARRAY, NAMED
from fmuexport.middle.problem import Problem

__all__ = ["BUILTIN", "LINEAR", "differentiate"]

#: Calls ``d_dt`` knows (by their last name: ``Modelica.Math.sin`` is ``sin``).
BUILTIN = frozenset({"sqrt", "sin", "cos", "tan", "exp", "log", "log10", "sinh", "cosh", "tanh", "asin", "acos",
                     "atan", "atan2", "abs", "sign", "min", "max", "floor", "ceil", "integer", "div", "mod", "rem",
                     "noEvent", "smooth", "homotopy", "der", "pre"})
#: Array built-ins linear in their array arguments: the derivative is the built-in of the
#: derivatives (the leading Integer arguments of ``cat``, the sizes of ``fill`` kept).
LINEAR = {ARRAY: 0, "transpose": 0, "vector": 0, "matrix": 0, "scalar": 0, "sum": 0, "diagonal": 0,
          "skew": 0, "symmetric": 0, "cat": 1}


def _annotations(function) -> list[dict]:
    target = (getattr(function, "annotations", {}) or {}).get("derivative")
    if not target:
        return []
    if isinstance(target, (str, dict)):
        target = [target]
    out = []
    for t in target:
        if isinstance(t, dict):
            out.append(t)
        else:
            out.append({"name": str(t)})
    return out


def _function_derivative(p: Problem, call: ir.Call, d, constants: frozenset[str], span) -> ir.Expr:
    """``der(call)`` by the derivative annotation of the called function; ``d`` differentiates an
    argument, ``constants``: the variables constant between events."""
    if call.name == NAMED:
        inner = call.args[0]
        name = inner.name if isinstance(inner, ir.Call) else "?"
        raise p.refuse(f"index reduction must differentiate an output of {name}, a function with several outputs "
                       "or an array output: not supported", span)
    function = p.functions.get(call.name)
    found = _annotations(function)
    if function is None or not found:
        raise p.refuse(f"index reduction must differentiate a call of {call.name}, which has no derivative "
                       "annotation (and is not inlined)", span)
    inputs = list(function.inputs)
    if len(call.args) != len(inputs) or call.named:
        raise p.refuse(f"index reduction must differentiate a call of {call.name} with {len(call.args)} "
                       f"argument(s) for its {len(inputs)} input(s): not supported", span)
    reasons = []
    for target in found:
        name = str(target.get("name"))
        if "error" in target:
            reasons.append(f"its derivative function {name} cannot be translated: {target['error']}")
            continue
        if target.get("unknown"):
            reasons.append(f"its derivative annotation has {', '.join(target['unknown'])}, which is not supported")
            continue
        derivative = p.functions.get(name)
        order = target.get("order", 1)
        if derivative is None and order != 1:
            reasons.append(f"its derivative function {name} is not known")
            continue
        skip = set(target.get("noDerivative", ())) | set(target.get("zeroDerivative", ()))
        zero = [(v, a) for v, a in zip(inputs, call.args) if v.name in set(target.get("zeroDerivative", ()))]
        if not all(n in constants for _, a in zero for n in reads(a)):
            reasons.append(f"{name} is for zero derivatives of {', '.join(v.name for v, _ in zero)}")
            continue
        differentiable = [(v, a) for v, a in zip(inputs, call.args) if v.type == "Real" and v.name not in skip]
        if derivative is None:  # not translated (a flat class made by hand): the back end finds it or not
            return ir.Call(name, (*call.args, *(d(a) for _, a in differentiable)))
        added = len(derivative.inputs) - len(inputs)
        if order != 1:
            # the order-n function's derivative takes the derivatives of the inputs it added
            differentiable = differentiable[len(differentiable) - added:] if 0 < added <= len(differentiable) \
                else []
        if added != len(differentiable):
            reasons.append(f"{name} has {len(derivative.inputs)} inputs, {len(inputs) + len(differentiable)} "
                           f"expected (MLS 12.7.1)")
            continue
        return ir.Call(name, (*call.args, *(d(a) for _, a in differentiable)))
    raise p.refuse(f"index reduction must differentiate a call of {call.name}, whose derivative annotation "
                   f"cannot be used here: {'; '.join(reasons)}", span)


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
                kept = LINEAR.get(call.name)
                if kept is not None:  # element by element
                    return ir.Call(call.name, (*call.args[:kept], *(d(a) for a in call.args[kept:])))
                return _function_derivative(p, call, d, constants, span)
            if x is not None:
                if x in constants:
                    return ir.RealLiteral(0.0)
                return ir.Ref((p.derivative_of(x, span),))
            return None

        return simplify(map_expr(derived, back))

    return ir.Equal(d(equation.lhs), d(equation.rhs), span)
