"""The event-generating integer functions, as discrete variables changed at events.

``floor(x)``, ``ceil(x)``, ``integer(x)``, ``div(x, y)``, ``mod(x, y)`` and ``rem(x, y)`` of a
continuous-time argument are discontinuous where it crosses an integer, and Modelica makes each
such crossing an event (3.6, 3.7.1): between events their value is frozen.  Each is written here
as what it stands for over a discrete Integer variable ``k`` that a when-clause keeps equal to
``floor`` of its argument:

    when {initial(), x >= pre(k) + 1, x < pre(k)} then k = floor(x); end when;

whose relations are ordinary event indicators, so that the middle and the back end need nothing
more; ``ceil(x)`` is ``-floor(-x)``, ``integer`` is ``floor``, ``mod(x, y)`` is
``x - floor(x/y)*y``, ``div`` and ``rem`` truncate toward zero.  Inside ``noEvent``/``smooth``, in a
when-clause's body, or where the argument varies only at events (parameters, discrete
variables), the function stays as it is.
"""

from __future__ import annotations

from collections.abc import Callable

from modelica import ir
from modelica.ir.flat import FlatModel, FlatVariable

from fmuexport.frontend.values import binary, if_expr, unary

__all__ = ["event_functions"]

_FUNCTIONS = {"floor", "ceil", "integer", "div", "mod", "rem"}


def event_functions(model: FlatModel, continuous: Callable[[str], bool]) -> FlatModel:
    """``model`` with every event-generating integer function of a continuous-time argument in
    its equations written over a discrete variable (see the module docstring); ``continuous``
    tells the variables that vary between events."""
    made: dict[ir.Expr, ir.Ref] = {}
    variables: list[FlatVariable] = []
    whens: list[ir.When] = []

    def varies(node: ir.Expr) -> bool:
        match node:
            case ir.Ref(name="time"):
                return True
            case ir.Ref(name=name):
                return continuous(name)
            case ir.Call(name=("pre" | "noEvent" | "smooth" | "initial" | "sample" | "edge" | "change")):
                return False
            case ir.Call(args=args):
                return any(varies(a) for a in args)
            case ir.Binary(lhs=lhs, rhs=rhs):
                return varies(lhs) or varies(rhs)
            case ir.Unary(operand=o):
                return varies(o)
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return varies(c) or varies(t) or varies(o)
            case ir.Array(elements=elements):
                return any(varies(e) for e in elements)
        return False

    def floor_of(x: ir.Expr) -> ir.Ref:
        known = made.get(x)
        if known is not None:
            return known
        name = f"$floor{len(made) + 1}"
        k = ir.Ref((name,))
        made[x] = k
        variables.append(FlatVariable(name, base_type="Integer", variability="discrete", start=ir.IntLiteral(0),
                                      comment="floor of an expression, changed at the events its crossings are"))
        pre = ir.Call("pre", (k,))
        condition = ir.Array((ir.Call("initial", ()), binary(">=", x, binary("+", pre, ir.IntLiteral(1))),
                              binary("<", x, pre)))
        whens.append(ir.When((ir.WhenBranch(condition, (ir.Assign(k, ir.Call("floor", (x,))),)),)))
        return k

    def trunc_of(x: ir.Expr) -> ir.Expr:
        return if_expr(binary(">=", x, ir.IntLiteral(0)), floor_of(x), unary("-", floor_of(unary("-", x))))

    def go(node: ir.Expr) -> ir.Expr:
        match node:
            case ir.Call(name=("noEvent" | "smooth" | "pre" | "delay")):
                return node
            case ir.Call(name=name, args=args, named=named) if name in _FUNCTIONS and not named and varies(node):
                args = tuple(go(a) for a in args)
                if name in ("floor", "integer"):
                    return floor_of(args[0])
                if name == "ceil":
                    return unary("-", floor_of(unary("-", args[0])))
                x, y = args
                q = binary("/", x, y)
                if name == "mod":
                    return binary("-", x, binary("*", floor_of(q), y))
                if name == "div":
                    return trunc_of(q)
                return binary("-", x, binary("*", trunc_of(q), y))  # rem
            case ir.Call(name=name, args=args, named=named):
                return ir.Call(name, tuple(go(a) for a in args), tuple((k, go(v)) for k, v in named))
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                return ir.Binary(op, go(lhs), go(rhs))
            case ir.Unary(op=op, operand=o):
                return ir.Unary(op, go(o))
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return ir.IfExpr(go(c), go(t), go(o))
            case ir.Array(elements=elements):
                return ir.Array(tuple(go(e) for e in elements))
        return node

    equations = tuple(ir.Equal(go(e.lhs), go(e.rhs), e.span) for e in model.equations)
    if not made:
        return model
    return FlatModel(model.name, model.variables + tuple(variables), equations, model.whens + tuple(whens),
                     model.asserts, model.initial_equations)
