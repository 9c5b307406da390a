"""The annotations compilation reads: ``experiment``, ``__HexLow``, ``Evaluate``, ``Inline``,
``derivative``, ``Include``/``Library``..., as plain Python values.

Annotations are parsed only when asked for (:func:`fmuexport.syntax.parse_annotation`); their
values are literals, arrays of literals, or names (``Modelica.Blocks.Types.Init.NoInit``), which
:func:`value` gives as Python values (a name as its dotted text).
"""

from __future__ import annotations

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.syntax import ModelicaSyntaxError, ast, parse_annotation

__all__ = ["class_annotation", "entries", "experiment", "value", "vendor"]


def entries(annotation: ast.Annotation | None) -> dict[str, ast.Modification | None]:
    """The top-level entries of an annotation: name -> its modification."""
    if annotation is None:
        return {}
    try:
        cm = parse_annotation(annotation)
    except ModelicaSyntaxError as error:
        raise FrontEndError(str(error)) from None
    out: dict[str, ast.Modification | None] = {}
    for arg in cm.arguments:
        if isinstance(arg, ast.ElementModification):
            out[".".join(arg.name.parts)] = arg.modification
    return out


def value(e: ast.Expr | None) -> object:
    """A literal annotation value as Python: numbers, strings, Booleans, arrays as lists, names
    as their dotted text; None for what is not a literal."""
    match e:
        case ast.Real(value=v) | ast.Integer(value=v) | ast.Boolean(value=v) | ast.String(value=v):
            return v
        case ast.Unary(op="-", operand=inner):
            v = value(inner)
            return -v if isinstance(v, (int, float)) and not isinstance(v, bool) else None
        case ast.Unary(op="+", operand=inner):
            return value(inner)
        case ast.ArrayConstructor(elements=elements):
            return [value(x) for x in elements]
        case ast.ComponentRef():
            return str(e)
        case ast.Binary(op=op, lhs=lhs, rhs=rhs) if op in ("*", "/", "+", "-"):
            a, b = value(lhs), value(rhs)
            if isinstance(a, (int, float)) and isinstance(b, (int, float)):
                return {"*": a * b, "/": a / b if b else None, "+": a + b, "-": a - b}[op]
    return None


def class_annotation(node) -> ast.Annotation | None:
    return node.annotation()


def _numbers(modification: ast.Modification | None) -> dict[str, object]:
    out: dict[str, object] = {}
    if modification is None or modification.arguments is None:
        return out
    for arg in modification.arguments.arguments:
        if isinstance(arg, ast.ElementModification) and arg.modification is not None:
            out[".".join(arg.name.parts)] = value(arg.modification.binding)
    return out


def experiment(annotation: ast.Annotation | None) -> dict[str, float]:
    """``experiment(StartTime = ..., StopTime = ..., Interval = ..., Tolerance = ...)``."""
    found = entries(annotation).get("experiment")
    out = {}
    for key, v in _numbers(found).items():
        if key in ("StartTime", "StopTime", "Interval", "Tolerance"):
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise FrontEndError(f"{at(annotation.span if annotation else None)}experiment({key} = ...) must be "
                                    "a number")
            out[key] = float(v)
    return out


def vendor(annotation: ast.Annotation | None) -> dict[str, object]:
    """The values of the class's ``__HexLow(...)`` annotation."""
    return _numbers(entries(annotation).get("__HexLow"))


def flag(annotation: ast.Annotation | None, name: str) -> bool:
    """Whether ``annotation`` says ``name = true`` (``Evaluate``, ``Inline``...)."""
    found = entries(annotation).get(name)
    return bool(found is not None and value(found.binding) is True)
