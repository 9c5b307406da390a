"""Components of the instance tree.

A :class:`Component` is one declared (or inherited) component of an instance: its type, its
dimensions, its prefixes (merged from its declaration, the short classes of its type and the
component it is part of), whether it exists (a conditional component whose condition is
false does not), and, for an ``outer`` one, the ``inner`` component it stands for.  A
component of a class type has one instance :class:`~fmuexport.frontend.scope.Node` per
element (``lag[2]``), each with its element's modification (Modelica 3.6, 7.2.5).
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.mods import Binding, Mod
from fmuexport.frontend.scope import Element, Node, declared_mod
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["Component", "index_text"]


def _fields_of(mod: Mod, record: Node) -> Mod:
    """A record bound as a whole (``R r = R(a = 1)``): each field bound to its field of the
    value, over the field's own modification."""
    binding = mod.binding
    assert isinstance(binding, Binding)
    sub = dict(mod.sub)
    for name, element in record.table().items():
        if element.is_class or element.decl.variability == "constant" or element.decl.final or (
                name in sub and sub[name].final):
            continue  # a final field keeps its own binding: the same value, from the other fields
        field = Mod(binding=replace(binding, fields=binding.fields + (name,)), span=mod.span)
        sub[name] = field.merged(sub[name]) if name in sub else field
    return Mod(sub=sub, redeclare=mod.redeclare, final=mod.final, each=mod.each, span=mod.span)


def index_text(index: tuple[int, ...]) -> str:
    """``[1, 2]`` for the element (1, 2); "" for a scalar."""
    return f"[{', '.join(str(i) for i in index)}]" if index else ""


class Component:
    """A component of an instance (see the module docstring)."""

    def __init__(self, tr: Translator, owner: Node, element: Element) -> None:
        self.tr = tr
        self.owner = owner  # the instance root it is an element of
        self.element = element
        self.name = element.name
        decl = element.decl
        assert isinstance(decl, ast.Component)
        self.decl = decl
        self.scope = element.scope
        self.mod: Mod = element.mod.merged(declared_mod(element).merged(element.base_mod))
        self._type: Node | Builtin | Enumeration | None = None
        self._dims: tuple[int, ...] | None = None
        self._enabled: bool | None = None
        self._nodes: dict[tuple[int, ...], Node] = {}
        self._inner: Component | None | bool = False
        self._dims_busy = False

    def __repr__(self) -> str:
        return f"<Component {self.qualified_name}>"

    @property
    def span(self) -> ast.Span | None:
        return self.decl.span

    @property
    def path(self) -> tuple[str, ...]:
        return self.owner.path or ()

    @property
    def qualified_name(self) -> str:
        return ".".join(self.path + (self.name,))

    def element_name(self, index: tuple[int, ...]) -> str:
        return ".".join(self.path + (self.name + index_text(index),))

    def element_parts(self, index: tuple[int, ...]) -> tuple[str, ...]:
        return self.path + (self.name + index_text(index),)

    # ---------------------------------------------------------------------------------------
    # type and prefixes

    @property
    def type(self) -> Node | Builtin | Enumeration:
        if self._type is None:
            self._type = self.scope.lookup_type(self.decl.type_name)
        return self._type

    @property
    def is_builtin(self) -> bool:
        return isinstance(self.type, (Builtin, Enumeration))

    def _prefix(self, options: tuple[str, ...]) -> str | None:
        for p in self.type.prefixes:
            if p in options:
                return p
        return None

    @property
    def variability(self) -> str:
        """``constant``, ``parameter``, ``discrete`` or ``continuous``: the strongest of the
        declaration's, the type's and that of the component this one is part of."""
        order = ("constant", "parameter", "discrete", "continuous")
        own = self.decl.variability or self._prefix(("constant", "parameter", "discrete")) or "continuous"
        outer = self.owner_variability()
        return own if order.index(own) <= order.index(outer) else outer

    def owner_variability(self) -> str:
        component = getattr(self.owner, "component_of", None)
        return component.variability if component is not None else "continuous"

    @property
    def causality(self) -> str | None:
        """``input``/``output`` as declared or by the type (``RealInput``), else None (and None for
        an element a connection added to an expandable connector)."""
        if not getattr(self.element, "causal", True):
            return None
        return self.decl.causality or self._prefix(("input", "output"))

    @property
    def top_causality(self) -> str | None:
        """The causality that makes an FMU input or output: that of a component of the exported
        class itself, or of an element of one of its connectors or records (``re`` of
        ``input Complex u``)."""
        owner_component = getattr(self.owner, "component_of", None)
        if owner_component is None:
            return self.causality
        if owner_component.protected:
            return None
        if owner_component.owner.path == () and isinstance(owner_component.type, Node) \
                and owner_component.type.restriction in ("connector", "expandable connector", "record"):
            return self.causality or owner_component.top_causality
        return None

    @property
    def connector_type(self) -> str | None:
        return self.decl.connector_type or self._prefix(("flow", "stream"))

    @property
    def protected(self) -> bool:
        if self.decl.visibility == "protected":
            return True
        component = getattr(self.owner, "component_of", None)
        return component.protected if component is not None else False

    # ---------------------------------------------------------------------------------------
    # existence, dimensions

    @property
    def enabled(self) -> bool:
        """False for a conditional component whose condition is false (and for every
        component inside a disabled one)."""
        if self._enabled is None:
            self._enabled = True
            if self.decl.condition is not None:
                value = self.tr.evaluate_structural(self.decl.condition, self.scope, "the condition of component "
                                                    f"{self.qualified_name}")
                if not isinstance(value, bool):
                    raise FrontEndError(f"{at(self.span)}the condition of {self.qualified_name} must be a Boolean, "
                                        f"not {value!r}")
                self._enabled = value
        return self._enabled

    @property
    def dims(self) -> tuple[int, ...]:
        """The sizes of its dimensions, evaluated: those after the name, then those after the
        type, then those its type's short classes add."""
        if self._dims is None:
            if self._dims_busy:
                raise FrontEndError(f"{at(self.span)}the size of {self.qualified_name} depends on itself")
            self._dims_busy = True
            try:
                self._dims = self._evaluate_dims()
            finally:
                self._dims_busy = False
        return self._dims

    def _evaluate_dims(self) -> tuple[int, ...]:
        subscripts: list[tuple[ast.Expr, Node]] = [(s, self.scope) for s in self.decl.subscripts]
        subscripts += [(s, self.scope) for s in self.decl.type_subscripts]
        if self.element.kept_dims is not None:  # redeclared without subscripts: the original's
            kept, scope = self.element.kept_dims
            subscripts = [(s, scope) for s in kept]
        for td in self.type.dims:
            subscripts += [(s, td.scope) for s in td.subscripts]
        if not subscripts:
            return ()
        dims: list[int | None] = []
        for expr, scope in subscripts:
            if isinstance(expr, ast.Colon):
                dims.append(None)
                continue
            sized = self._type_size(expr, scope)
            if sized is not None:  # Real x[E]: as many as the enumeration E has literals
                dims.append(sized)
                continue
            value = self.tr.evaluate_structural(expr, scope, f"the size of {self.qualified_name}")
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise FrontEndError(f"{at(getattr(expr, 'span', None) or self.span)}the size of "
                                        f"{self.qualified_name} must be an Integer, not {value!r}")
            if value < 0:
                raise FrontEndError(f"{at(self.span)}the size of {self.qualified_name} is negative ({value})")
            dims.append(value)
        if None in dims:
            shape = self.tr.binding_shape(self)
            if shape is None or len(shape) < len(dims):
                raise FrontEndError(f"{at(self.span)}the size of {self.qualified_name} is ':' and no binding gives it")
            dims = [shape[k] if d is None else d for k, d in enumerate(dims)]
        return tuple(dims)  # type: ignore[arg-type]

    def _type_size(self, expr: ast.Expr, scope: Node) -> int | None:
        if not isinstance(expr, ast.ComponentRef):
            return None
        t = self.tr.expander.class_named(expr, scope)
        if isinstance(t, Enumeration):
            return len(t.literals)
        if isinstance(t, Builtin) and t.name == "Boolean":
            return 2
        return None

    def indices(self) -> list[tuple[int, ...]]:
        """Every element's subscripts (1-based), row-major; ``[()]`` for a scalar."""
        return list(itertools.product(*(range(1, n + 1) for n in self.dims)))

    # ---------------------------------------------------------------------------------------
    # elements of a class type

    def node(self, index: tuple[int, ...]) -> Node:
        """The instance of element ``index`` (``()`` for a scalar) of a class-typed component."""
        node = self._nodes.get(index)
        if node is None:
            t = self.type
            if not isinstance(t, Node):
                raise FrontEndError(f"{at(self.span)}{self.qualified_name} is of the predefined type {t.type_name}")
            mod = self.mod.picked(index) if index else self.mod
            if t.restriction in ("record", "operator record") and isinstance(mod.binding, Binding):
                mod = _fields_of(mod, t)
            node = t.instantiate(self.element_parts(index), mod)
            node.component_of = self  # type: ignore[attr-defined]
            node.up = self.owner  # type: ignore[attr-defined]
            self._nodes[index] = node
        return node

    # ---------------------------------------------------------------------------------------
    # inner / outer

    @property
    def inner(self) -> Component | None:
        """For an ``outer`` component, the ``inner`` one it stands for; None otherwise."""
        if self._inner is False:
            self._inner = self.tr.inner_of(self) if self.decl.outer else None
        return self._inner  # type: ignore[return-value]
