"""Corrections to the pinned front end (``modelica`` 0.0.205) where it gives a wrong answer.

Each one wraps a function of the front end and changes only the case it gets wrong; the
rest of its behaviour is left as it is.  Imported for its effect by :mod:`fmuexport.frontend`.
"""

from __future__ import annotations

import contextlib

from modelica import ir
from modelica.ir import flatten as _flatten
from modelica.ir.rewrite import names

__all__ = ["KEPT_FUNCTIONS", "install", "qualified_name", "structural_names"]

_front_end_rebind = _flatten._rebind


def _rebind_keeping_modifiers(found, scope, outer, prefix):
    """``redeclare model G = Square(c = 5)``: the front end binds ``G`` to ``Square`` itself
    and drops ``(c = 5)`` (a silent wrong answer: z = 4, expected 20).  The front end still
    checks the redeclaration (replaceable, constraint); then ``G`` is bound to the short class
    written in the redeclaration, which extends ``Square`` with its modifier, resolved where it
    was written."""
    rebound = _front_end_rebind(found, scope, outer, prefix)
    fixed = {}
    for name, entry in outer.entries.items():
        replacement = entry.redeclare
        if isinstance(replacement, ir.Class) and replacement.extends and (
                replacement.extends[0].modification.entries
                or replacement.extends[0].modification.value is not None):
            fixed[name] = _flatten.Found(replacement, (replacement, *scope.chain))
    return rebound.bound(fixed)


_front_end_integer = _flatten._integer
_front_end_boolean = _flatten._boolean
#: While :func:`structural_names` is active: the names the flattener evaluated structurally.
_recording: list[set[str]] = []


def _integer_recorded(node, values, what):
    if _recording:
        _recording[-1].update(names(node))
    return _front_end_integer(node, values, what)


def _boolean_recorded(node, values, what):
    if _recording:
        _recording[-1].update(names(node))
    return _front_end_boolean(node, values, what)


@contextlib.contextmanager
def structural_names():
    """The names the flattener reads as structural (a subscript ``rates[k]``, a dimension, a
    range, the condition of an if-equation or of a conditional component) while the block
    runs: their values are consumed at flattening, so setting them later would change
    nothing."""
    found: set[str] = set()
    _recording.append(found)
    try:
        yield found
    finally:
        _recording.pop()


_front_end_inline = _flatten._inline
#: The front end's refusals to inline a function that the exporter compiles to C instead.
_NOT_INLINABLE = ("cannot be turned into an expression", "needs exactly one algorithm section")
#: qualified name -> the function class (a ``Found``) of each call kept as a call.
KEPT_FUNCTIONS: dict[str, object] = {}


def qualified_name(found) -> str:
    """``UserModels.Math.sin``: the function's name from the top of the program."""
    return ".".join(c.name for c in reversed(found.chain))


def _inline_or_keep(found, scope, call, depth):
    """The front end inlines a function into the expression it computes and refuses what it
    cannot inline (loops, ``return``, ``break``, external functions).  Such a call is kept as
    a call, under the function's qualified name, for the exporter to compile the function
    to C (:mod:`fmuexport.functions`), which refuses in turn what it cannot compile."""
    try:
        return _front_end_inline(found, scope, call, depth)
    except _flatten.FlattenError as error:
        if not any(reason in str(error) for reason in _NOT_INLINABLE):
            raise
    name = qualified_name(found)
    KEPT_FUNCTIONS[name] = found
    return ir.Call(name, call.args, call.named)


def install() -> None:
    """Put the corrections in place (idempotent)."""
    _flatten._rebind = _rebind_keeping_modifiers
    _flatten._integer = _integer_recorded
    _flatten._boolean = _boolean_recorded
    _flatten._inline = _inline_or_keep
