"""Modifications: what ``R1(R = 10, v(start = 0))``, ``extends B(k = 2)`` and redeclarations say.

A :class:`Mod` is the tree of one element's modifications, merged from everywhere they are
written, outermost first (Modelica 3.6, 7.2.4): a modifier written further out overrides one
written further in, so ``Ladder l(r(R = 2))`` beats ``Resistor r(R = 1)`` inside ``Ladder``.
Each binding remembers the scope it is written in (:attr:`Binding.scope`), because its names
are looked up there, not where it is applied; ``each`` and the element subscripts of an
array's modification (``R(R = {1, 2, 3})`` gives ``R[2]`` the value 2) are kept as
:attr:`Binding.pick`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.scope import Node

__all__ = ["EMPTY", "Binding", "Mod", "Redeclaration", "from_class_modification", "from_modification"]


@dataclass(frozen=True)
class Binding:
    """An expression of a modification, with the scope to resolve it in.  ``pick``: the
    element subscripts to take of its value (the modification of an array element); ``each``:
    the same value for every element of an array."""

    expr: ast.Expr
    scope: Node
    each: bool = False
    pick: tuple[int, ...] = ()
    fields: tuple[str, ...] = ()  # the binding of a record, taken field by field

    @property
    def span(self) -> ast.Span | None:
        return getattr(self.expr, "span", None)


@dataclass(frozen=True)
class Redeclaration:
    """``redeclare [replaceable] Real x`` / ``redeclare model M = N(k = 1)`` in a modification:
    the new declaration, the scope it is written in, and its constraining clause."""

    element: ast.Component | ast.ClassDef
    scope: Node
    each: bool = False
    final: bool = False
    replaceable: bool = False
    constraining: ast.ConstrainingClause | None = None


@dataclass(frozen=True)
class Mod:
    """The modifications of one element: its ``binding`` (None: none written; the string
    ``"break"`` for ``= break``), those of its parts and attributes by name (``sub``), a
    redeclaration of it, and whether it is ``final`` or ``each``.  ``span``: where the
    modification is written, for messages."""

    binding: Binding | str | None = None
    sub: dict[str, Mod] = field(default_factory=dict)
    redeclare: Redeclaration | None = None
    final: bool = False
    each: bool = False
    span: ast.Span | None = None

    def __bool__(self) -> bool:
        return self.binding is not None or bool(self.sub) or self.redeclare is not None

    def get(self, name: str) -> Mod:
        return self.sub.get(name, EMPTY)

    def merged(self, inner: Mod) -> Mod:
        """``self`` applied over ``inner`` (``self`` is written further out and wins)."""
        if not inner:
            return self
        if not self:
            return inner
        if inner.final and (self.binding is not None or self.redeclare is not None):
            what = "redeclared" if self.redeclare is not None else "modified"
            raise FrontEndError(f"{at(self.span)}the final element (declared final at {at(inner.span, '')}) "
                                f"cannot be {what}")
        sub = dict(inner.sub)
        for name, mod in self.sub.items():
            sub[name] = mod.merged(inner.sub[name]) if name in inner.sub else mod
        return Mod(binding=self.binding if self.binding is not None else inner.binding, sub=sub,
                   redeclare=self.redeclare or inner.redeclare, final=self.final or inner.final,
                   each=self.each or inner.each, span=self.span or inner.span)

    def without_binding(self) -> Mod:
        return replace(self, binding=None) if self.binding is not None else self

    def picked(self, index: tuple[int, ...]) -> Mod:
        """The modification of the element ``index`` of an array so modified: every binding not
        given with ``each`` takes its element ``index`` (Modelica 3.6, 7.2.5)."""
        if not self:
            return self
        binding = self.binding
        if isinstance(binding, Binding) and not (binding.each or self.each):
            binding = replace(binding, pick=binding.pick + index)
        if self.each:
            return self
        return Mod(binding=binding, sub={n: m.picked(index) for n, m in self.sub.items()},
                   redeclare=self.redeclare, final=self.final, each=self.each, span=self.span)


EMPTY = Mod()


def _nest(path: tuple[str, ...], mod: Mod) -> Mod:
    """``a.b.c = 1`` as ``a(b(c = 1))``."""
    for name in reversed(path[1:]):
        mod = Mod(sub={name: mod}, span=mod.span)
    return mod


def from_class_modification(cm: ast.ClassModification | None, scope: Node) -> Mod:
    """The :class:`Mod` of ``(arg, arg, ...)`` written in ``scope``."""
    if cm is None or not cm.arguments:
        return EMPTY
    sub: dict[str, Mod] = {}
    for arg in cm.arguments:
        if isinstance(arg, ast.ElementModification):
            inner = from_modification(arg.modification, scope, each=arg.each, final=arg.final, span=arg.span)
            if not inner:  # `x` alone, or `final x`: nothing changes but finality
                inner = Mod(final=arg.final, each=arg.each, span=arg.span)
            name, mod = arg.name.parts[0], _nest(arg.name.parts, inner)
        elif isinstance(arg, (ast.ElementRedeclaration, ast.ElementReplaceable)):
            element = arg.element
            redeclaration = Redeclaration(element, scope, arg.each, arg.final,
                                          isinstance(arg, ast.ElementReplaceable) or getattr(arg, "replaceable", False),
                                          arg.constraining)
            name, mod = element.name, Mod(redeclare=redeclaration, final=arg.final, each=arg.each, span=arg.span)
        elif isinstance(arg, ast.InheritanceBreak):
            raise FrontEndError(f"{at(arg.span)}'break' in a modification (Modelica 3.6, 7.4) is not supported")
        else:  # pragma: no cover - the parser builds no other argument
            raise FrontEndError(f"{at(getattr(arg, 'span', None))}unexpected modification argument")
        if name in sub:
            existing = sub[name]
            if existing.binding is not None and mod.binding is not None:
                raise FrontEndError(f"{at(arg.span)}'{name}' is modified twice in the same modification")
            sub[name] = Mod(binding=existing.binding if existing.binding is not None else mod.binding,
                            sub={**existing.sub, **mod.sub}, redeclare=existing.redeclare or mod.redeclare,
                            final=existing.final or mod.final, each=existing.each or mod.each,
                            span=existing.span)
        else:
            sub[name] = mod
    return Mod(sub=sub, span=cm.span)


def from_modification(m: ast.Modification | None, scope: Node, each: bool = False, final: bool = False,
                      span: ast.Span | None = None) -> Mod:
    """The :class:`Mod` of a declaration's or an argument's ``(args) = expr`` written in ``scope``."""
    if m is None:
        return Mod(each=each, final=final, span=span) if (each or final) else EMPTY
    inner = from_class_modification(m.arguments, scope)
    if isinstance(m.binding, ast.BreakBinding):
        binding: Binding | str | None = "break"
    elif m.binding is not None:
        binding = Binding(m.binding, scope, each=each)
    else:
        binding = None
    return Mod(binding=binding, sub=inner.sub, each=each, final=final, span=span or m.span)
