"""Modelica expressions (the front end's IR) written as C99 expressions.

Every number is a double in C: Modelica's ``/`` is real division even between
Integer literals, so integer literals are written as doubles.  Built-ins map to
libm, or to the small ``hx_`` helpers that model.c defines where C's own
functions differ from Modelica's (``min``/``max`` must propagate NaN so that the
framework can catch it; ``sign(0) = 0``).
"""

from __future__ import annotations

from collections.abc import Callable

from modelica import ir

from fmuexport.errors import ExportError

__all__ = ["BINARY_OPERATORS", "C_FUNCTIONS", "TRANSPARENT_CALLS", "CExpressionError", "c_double", "to_c"]

#: Modelica built-in -> C function of the same arity.
C_FUNCTIONS: dict[str, tuple[str, int]] = {
    "sin": ("sin", 1), "cos": ("cos", 1), "tan": ("tan", 1),
    "asin": ("asin", 1), "acos": ("acos", 1), "atan": ("atan", 1), "atan2": ("atan2", 2),
    "sinh": ("sinh", 1), "cosh": ("cosh", 1), "tanh": ("tanh", 1),
    "exp": ("exp", 1), "log": ("log", 1), "log10": ("log10", 1), "sqrt": ("sqrt", 1),
    "abs": ("fabs", 1), "sign": ("hx_sign", 1), "min": ("hx_min", 2), "max": ("hx_max", 2),
    "floor": ("floor", 1), "ceil": ("ceil", 1), "integer": ("floor", 1),
    "mod": ("hx_mod", 2), "rem": ("fmod", 2), "div": ("hx_div", 2),
}

#: Calls that only carry information for event handling or initialisation: the
#: value is their first (or, for smooth, second) argument.
TRANSPARENT_CALLS = {"noEvent": 0, "smooth": 1, "homotopy": 0}

BINARY_OPERATORS = {
    "+": "+", "-": "-", "*": "*", "/": "/",
    "==": "==", "<>": "!=", "<": "<", "<=": "<=", ">": ">", ">=": ">=",
    "and": "&&", "or": "||",
}


class CExpressionError(ExportError):
    """An expression with no C translation; the message names it and where."""


def c_double(value: float) -> str:
    text = repr(float(value))
    if text in ("inf", "-inf", "nan"):
        return {"inf": "INFINITY", "-inf": "(-INFINITY)", "nan": "NAN"}[text]
    return text if any(c in text for c in ".eE") else text + ".0"


def _where(node: object) -> str:
    span = getattr(node, "span", None)
    return f" at {span.file}:{span.line}" if span is not None else ""


#: A hook for what needs the model's event bookkeeping (relations, pre, sample, ...):
#: ``special(n, go, plain)`` returns C text for ``n`` or None; ``go`` translates a child,
#: ``plain`` is True inside noEvent/smooth, where relations generate no events.
Special = Callable[[ir.Expr, Callable[[ir.Expr], str], bool], str | None]


def to_c(node: ir.Expr, variable: Callable[[str, ir.Expr], str],
         substitute: Callable[[ir.Expr], str | None] | None = None,
         special: Special | None = None) -> str:
    """C text for ``node``; ``variable(name, node)`` gives the C lvalue of a variable.

    ``substitute(n)``, when given, is asked first at every node: C text to use
    for the whole subexpression ``n`` instead of translating it, or None.
    ``special`` (see :data:`Special`) is asked next.
    """

    def go(n: ir.Expr, plain: bool = False) -> str:
        if substitute is not None:
            replaced = substitute(n)
            if replaced is not None:
                return replaced
        if special is not None:
            replaced = special(n, lambda m: go(m, plain), plain)
            if replaced is not None:
                return replaced
        match n:
            case ir.RealLiteral(value=v) | ir.IntLiteral(value=v):
                return c_double(v) if v >= 0 else f"({c_double(v)})"
            case ir.BoolLiteral(value=v):
                return "1" if v else "0"
            case ir.Ref():
                return "d->time" if n.name == "time" else variable(n.name, n)
            case ir.Subscript(base=base, indices=indices):
                subs = []
                for i in indices:
                    if not isinstance(i, ir.IntLiteral):
                        raise CExpressionError(f"non-constant subscript of {base.name}{_where(base)}")
                    subs.append(str(i.value))
                return variable(f"{base.name}[{', '.join(subs)}]", n)
            case ir.Unary(op="-", operand=o):
                return f"(-{go(o, plain)})"
            case ir.Unary(op="+", operand=o):
                return go(o, plain)
            case ir.Unary(op="not", operand=o):
                return f"(!{go(o, plain)})"
            case ir.Binary(op="^", lhs=lhs, rhs=rhs):
                return _power(go(lhs, plain), rhs, lambda m: go(m, plain))
            case ir.Binary(op=op, lhs=lhs, rhs=rhs) if op in BINARY_OPERATORS:
                return f"({go(lhs, plain)} {BINARY_OPERATORS[op]} {go(rhs, plain)})"
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return f"({go(c, plain)} ? {go(t, plain)} : {go(o, plain)})"
            case ir.Call(name=name, args=args) if name in TRANSPARENT_CALLS:
                return go(args[TRANSPARENT_CALLS[name]], plain or name != "homotopy")
            case ir.Call(name=name, args=args) if name in C_FUNCTIONS:
                c_name, arity = C_FUNCTIONS[name]
                if len(args) != arity:
                    raise CExpressionError(
                        f"{name}() takes {arity} argument(s), got {len(args)}{_where(n)}"
                    )
                return f"{c_name}({', '.join(go(a, plain) for a in args)})"
            case ir.Call(name=name):
                raise CExpressionError(f"function {name}() is not supported by the exporter{_where(n)}")
        raise CExpressionError(f"expression {type(n).__name__} is not supported{_where(n)}")

    return go(node)


def _power(base: str, exponent: ir.Expr, go: Callable[[ir.Expr], str]) -> str:
    """``x^2`` as a product: exact, and cheaper than pow()."""
    if isinstance(exponent, ir.IntLiteral) and exponent.value == 2:
        return f"hx_sq({base})"
    return f"pow({base}, {go(exponent)})"
