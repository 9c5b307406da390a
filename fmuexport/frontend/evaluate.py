"""Evaluating flat expressions at translation: parameters that fix structure, constants.

:func:`evaluate` computes the Python value (float, int, bool, str, numpy array) of a flat
expression; a reference is asked of ``lookup`` (which evaluates the referenced parameter's
binding, and raises :class:`NotConstant` for a variable that has no value at translation), a
call of a user function is run by the interpreter (:mod:`fmuexport.frontend.interpreter`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from modelica import ir

__all__ = ["BUILTIN_MATH", "EvaluationFailed", "NotConstant", "evaluate"]


class NotConstant(Exception):
    """The expression depends on something without a value at translation (a variable, time)."""


class EvaluationFailed(Exception):
    """The expression has a value at translation but it cannot be computed (1/0, a bad call)."""


def _sign(x):
    return (x > 0) - (x < 0)


def _div(a, b):
    q = a / b
    return int(math.trunc(q)) if isinstance(a, int) and isinstance(b, int) else float(math.trunc(q))


def _mod(a, b):
    return a - math.floor(a / b) * b


def _rem(a, b):
    return a - _div(a, b) * b


BUILTIN_MATH: dict[str, Callable] = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
    "atan": math.atan, "atan2": math.atan2, "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "log10": math.log10, "sqrt": math.sqrt, "abs": abs,
    "sign": _sign, "floor": lambda x: float(math.floor(x)), "ceil": lambda x: float(math.ceil(x)),
    "integer": lambda x: int(math.floor(x)), "div": _div, "mod": _mod, "rem": _rem,
    "min": min, "max": max, "asinh": math.asinh, "acosh": math.acosh, "atanh": math.atanh,
}

_TRANSPARENT = {"noEvent": 0, "smooth": 1, "homotopy": 0, "pre": 0}
_BINARY = {
    "+": lambda a, b: a + b, "-": lambda a, b: a - b, "*": lambda a, b: a * b,
    "/": lambda a, b: a / b, "^": lambda a, b: float(a) ** b,
    "==": lambda a, b: a == b, "<>": lambda a, b: a != b, "<": lambda a, b: a < b, "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


def evaluate(node: ir.Expr, lookup: Callable[[str], object],
             call: Callable[[str, list[object]], object] | None = None) -> object:
    """The value of ``node``; ``lookup(name)`` the value of a variable (or raise
    :class:`NotConstant`), ``call(name, args)`` that of a user function's call."""

    def go(n: ir.Expr) -> object:
        match n:
            case ir.RealLiteral(value=v) | ir.IntLiteral(value=v) | ir.BoolLiteral(value=v) | ir.StringLiteral(value=v):
                return v
            case ir.Ref(name="time"):
                raise NotConstant("time")
            case ir.Ref(name=name):
                return lookup(name)
            case ir.Unary(op="-", operand=o):
                return -go(o)
            case ir.Unary(op="+", operand=o):
                return go(o)
            case ir.Unary(op="not", operand=o):
                return not go(o)
            case ir.Binary(op="and", lhs=lhs, rhs=rhs):
                return bool(go(lhs)) and bool(go(rhs))
            case ir.Binary(op="or", lhs=lhs, rhs=rhs):
                return bool(go(lhs)) or bool(go(rhs))
            case ir.Binary(op=op, lhs=lhs, rhs=rhs) if op in _BINARY:
                a, b = go(lhs), go(rhs)
                try:
                    if op == "/":
                        return float(a) / float(b)
                    return _BINARY[op](a, b)
                except ZeroDivisionError:
                    raise EvaluationFailed("division by zero") from None
                except (OverflowError, TypeError, ValueError) as error:
                    raise EvaluationFailed(str(error)) from None
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return go(t) if go(c) else go(o)
            case ir.Array(elements=elements):
                return np.array([go(e) for e in elements])
            case ir.Call(name=name, args=args) if name in _TRANSPARENT and not n.named:
                if name == "pre":
                    raise NotConstant("pre")
                return go(args[_TRANSPARENT[name]])
            case ir.Call(name=name, args=args) if name in BUILTIN_MATH and not n.named:
                values = [go(a) for a in args]
                try:
                    return BUILTIN_MATH[name](*values)
                except (ValueError, OverflowError, ZeroDivisionError, TypeError) as error:
                    raise EvaluationFailed(f"{name}{tuple(values)}: {error}") from None
            case ir.Call(name=name) if name in ("initial", "terminal", "sample", "der", "edge", "change",
                                                 "delay"):
                raise NotConstant(name)
            case ir.Call(name=name, args=args):
                if call is None:
                    raise NotConstant(name)
                return call(name, [go(a) for a in args], dict((k, v) for k, v in n.named))  # type: ignore[call-arg]
        raise EvaluationFailed(f"cannot evaluate {type(n).__name__}")

    return go(node)
