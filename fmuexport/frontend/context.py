"""One translation's shared state: the loaded libraries, the top-level classes, warnings, and
what the translation records as it goes (structural parameters, functions, files)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.scope import Element, Found, Node, builtin_type
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.loading import Loader

__all__ = ["Context"]


class Context:
    """The loader, the nodes of the top-level classes, and the translation's records."""

    def __init__(self, loader: Loader) -> None:
        self.loader = loader
        self._top: dict[str, Node | None] = {}
        self.warnings: list[str] = []
        self._warned: set[str] = set()
        self.structural: set[str] = set()  # flat names of parameters that fixed structure

    def warn(self, message: str) -> None:
        if message not in self._warned:
            self._warned.add(message)
            self.warnings.append(message)

    def top(self, name: str) -> Node | None:
        """The node of the top-level class ``name`` (a library or a user's class), or None."""
        if name not in self._top:
            entry = self.loader.top(name)
            if entry is None:
                self._top[name] = None
            elif entry.definition.kind in ("long", "extends"):
                self._top[name] = Node(self, entry.definition, None, entry=entry)
            else:  # type E = enumeration(...), type T = Real(...) at the top level
                self._top[name] = self._global_scope().class_node(
                    Element(name, entry.definition, self._global_scope(), entry=entry))
        return self._top[name]

    def _global_scope(self) -> Node:
        """A scope with nothing in it but the top level: where a top-level class is declared."""
        if not hasattr(self, "_global"):
            self._global = Node(self, ast.ClassDef(name="", restriction="package", composition=ast.Composition()),
                                None)
        return self._global

    def global_name(self, name: str) -> Found | None:
        """A name at the top level: a predefined type, or a top-level class."""
        predefined = builtin_type(name)
        if predefined is not None:
            return Found("builtin", node=predefined)
        node = self.top(name)
        return None if node is None else Found("class", node=node)

    def resolve_global(self, parts: tuple[str, ...], span: ast.Span | None) -> Found:
        """``A.B.C`` looked up from the top level (an import, or a fully qualified name)."""
        found = self.global_name(parts[0])
        if found is None:
            raise FrontEndError(f"{at(span)}{'.'.join(parts)}: no top-level class {parts[0]!r} among the files given "
                                "and on the MODELICAPATH")
        for i, part in enumerate(parts[1:], 1):
            current = self.as_class(found, span, ".".join(parts[:i]))
            if isinstance(current, Enumeration):
                value = current.index(part)
                if value is None:
                    raise FrontEndError(f"{at(span)}{current.qualified} has no literal {part!r}")
                return Found("literal", node=current, value=value)
            if not isinstance(current, Node):
                raise FrontEndError(f"{at(span)}{'.'.join(parts)}: {current.type_name} has no element {part!r}")
            element = current.find(part)
            if element is None:
                raise FrontEndError(f"{at(span)}{'.'.join(parts)} not found: {current.qualified} has no element "
                                    f"{part!r}")
            found = Found("element", element, current)
        return found

    def as_class(self, found: Found, span: ast.Span | None, text: str) -> Node | Builtin | Enumeration:
        """The class ``found`` denotes; an error if it is a component."""
        if found.kind in ("class", "builtin"):
            return found.node  # type: ignore[return-value]
        if found.kind == "element" and found.element is not None and found.element.is_class:
            return found.owner.class_node(found.element)  # type: ignore[union-attr]
        raise FrontEndError(f"{at(span)}{text} is not a class")
