"""Operators on operator records (Modelica 3.6, chapter 14): ``c1 + c2`` of two ``Complex`` is a
call of ``Complex.'+'``.

An operator record declares, for an operator ``op``, either an ``operator function 'op'`` or an
``operator 'op'`` holding several functions; a use of the operator calls the first function whose
inputs the arguments fit (a record where the function takes one of that record, a number where
it takes a number, the inputs not given having defaults).  Where none fits and a number stands
where a record is taken, the record's ``'constructor'`` is applied to it first (14.3); the
constructor itself is chosen the same way when the record is called as ``Complex(1, 2)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.scope import Node
from fmuexport.frontend.values import Val

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["OPERATOR_NAMES", "apply", "candidates", "is_operator_record", "record_class"]

OPERATOR_NAMES = {"+": "'+'", "-": "'-'", "*": "'*'", "/": "'/'", "^": "'^'", "==": "'=='", "<>": "'<>'",
          "<": "'<'", "<=": "'<='", ">": "'>'", ">=": "'>='", "and": "'and'", "or": "'or'", "not": "'not'"}


def is_operator_record(node: object) -> bool:
    return isinstance(node, Node) and node.restriction == "operator record"


def record_class(tr: Translator, type_: str, span) -> Node | None:
    """The class of a record value's type (``record:Complex``), or None for other values."""
    if not type_.startswith("record:"):
        return None
    found = tr.ctx.resolve_global(tuple(type_[len("record:"):].split(".")), span)
    node = tr.ctx.as_class(found, span, type_)
    return node if isinstance(node, Node) else None


def candidates(record: Node, name: str) -> list[Node]:
    """The functions of ``record``'s operator ``name`` (``'+'``, ``'constructor'``), in order."""
    element = record.find(name)
    if element is None or not element.is_class:
        return []
    node = record.class_node(element)
    if not isinstance(node, Node):
        return []
    if node.restriction in ("operator function", "function"):
        return [node]
    out = []
    for e in node.table().values():
        if e.is_class:
            member = node.class_node(e)
            if isinstance(member, Node) and member.restriction in ("function", "operator function"):
                out.append(member)
    return out


def _fits(tr: Translator, function: Node, args: list[Val]) -> bool:
    """Whether ``args`` fit the function's declared inputs, in order, the rest with defaults."""
    from fmuexport.frontend.functions import declared_input_types  # noqa: PLC0415

    try:
        inputs = declared_input_types(tr, function)
    except FrontEndError:
        return False  # a function this compiler cannot translate (arrays of records) cannot be the one
    if len(args) > len(inputs):
        return False
    for value, (kind, _) in zip(args, inputs):
        if kind.startswith("record:"):
            if value.type != kind or not value.is_scalar:
                return False
        elif kind == "array":
            return False  # vector operators (Complex scalar products) are not chosen here
        elif value.type.startswith("record:") or value.type == "instance" or not value.is_scalar:
            return False
    return all(has_default for _, has_default in inputs[len(args):])


def apply(tr: Translator, op: str, args: list[Val], span) -> Val | None:
    """``op`` applied to ``args`` by an operator record's function; None where no operand is an
    operator record (the operator is the built-in one)."""
    records = [record_class(tr, a.type, span) for a in args]
    owners = [r for r in records if is_operator_record(r)]
    if not owners:
        return None
    if any(not a.is_scalar for a in args):
        return _elementwise(tr, op, args, span)
    name = OPERATOR_NAMES.get(op)
    if name is None:
        raise FrontEndError(f"{at(span)}the operator {op} on operator records")
    for owner in dict.fromkeys(owners):
        for function in candidates(owner, name):
            if _fits(tr, function, args):
                return _call(tr, function, args, span)
    # a number where a record is taken: through the record's constructor (14.3)
    for owner in dict.fromkeys(owners):
        converted = [a if a.type.startswith("record:") else construct(tr, owner, [a], span) for a in args]
        if any(c is None for c in converted):
            continue
        for function in candidates(owner, name):
            if _fits(tr, function, converted):  # type: ignore[arg-type]
                return _call(tr, function, converted, span)  # type: ignore[arg-type]
    kinds = ", ".join(a.type.replace("record:", "") for a in args)
    raise FrontEndError(f"{at(span)}no function of the operator {name} of {owners[0].qualified} takes ({kinds})")


def construct(tr: Translator, record: Node, args: list[Val], span) -> Val | None:
    """``R(args)`` by the record's ``'constructor'`` operator, or None where none fits."""
    for function in candidates(record, "'constructor'"):
        if _fits(tr, function, args):
            return _call(tr, function, args, span)
    return None


def _call(tr: Translator, function_node: Node, args: list[Val], span) -> Val:
    from fmuexport.frontend.functions import call_value, default_arguments, flat_arguments  # noqa: PLC0415

    function = tr.function(function_node, span)
    full = default_arguments(tr, function_node, args, span)
    return call_value(tr, function, function_node, flat_arguments(tr, function, full, span), span)


def _elementwise(tr: Translator, op: str, args: list[Val], span) -> Val:
    """An operator on arrays of operator records, element by element (same sizes, or a scalar)."""
    import numpy as np

    from fmuexport.frontend.values import scalar  # noqa: PLC0415

    shapes = {a.shape for a in args if not a.is_scalar}
    if len(shapes) != 1 or op not in ("+", "-", "*", "/"):
        raise FrontEndError(f"{at(span)}the operator {op} on arrays of operator records of sizes "
                            f"{', '.join(str(list(s)) for s in shapes)}")
    shape = shapes.pop()
    out = np.empty(shape, dtype=object)
    type_ = ""
    for index in np.ndindex(*shape):
        element = [scalar(a.data[index], a.type) if not a.is_scalar else a for a in args]
        value = apply(tr, op, element, span)
        assert value is not None
        out[index], type_ = value.item(), value.type
    return Val(out, type_)
