"""The predefined types: Real, Integer, Boolean, String, the enumerations ``StateSelect`` and
``AssertionLevel``, ``ExternalObject``; and what a component's type resolves to.

A type the front end resolves a component to is one of:

* :class:`Builtin` -- ``Real``, ``Integer``, ``Boolean``, ``String``, with the modification of
  its attributes (``unit``, ``start``...) merged through every short class on the way
  (``type Voltage = Real(unit = "V")``), the prefixes and dimensions those add;
* :class:`Enumeration` -- an enumeration type, its literals in order;
* a class :class:`~fmuexport.frontend.scope.Node` (model, block, connector, record, package,
  function, external object class).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from fmuexport.frontend.mods import EMPTY, Binding, Mod

__all__ = ["ATTRIBUTES", "BUILTIN_TYPES", "PREDEFINED_ENUMERATIONS", "Builtin", "Enumeration", "TypeDims"]

#: The attributes of each predefined type (Modelica 3.6, 4.9).
ATTRIBUTES = {
    "Real": {"quantity", "unit", "displayUnit", "min", "max", "start", "fixed", "nominal", "unbounded",
             "stateSelect"},
    "Integer": {"quantity", "min", "max", "start", "fixed"},
    "Boolean": {"quantity", "start", "fixed"},
    "String": {"quantity", "start", "fixed"},
    "enumeration": {"quantity", "min", "max", "start", "fixed"},
}

BUILTIN_TYPES = ("Real", "Integer", "Boolean", "String")


@dataclass(frozen=True)
class TypeDims:
    """Dimensions a short class adds (``type Axis = Real[3]``): the subscript expressions with
    the scope they are written in."""

    subscripts: tuple
    scope: object


@dataclass(frozen=True)
class Builtin:
    """A predefined type with the modification of its attributes; ``prefixes`` and ``dims``
    gathered from the short classes that lead to it (``connector RealInput = input Real``)."""

    name: str
    mod: Mod = EMPTY
    prefixes: tuple[str, ...] = ()
    dims: tuple[TypeDims, ...] = ()
    alias: str = ""  # the short class's qualified name, for messages

    def with_mod(self, outer: Mod) -> Builtin:
        return replace(self, mod=outer.merged(self.mod))

    @property
    def type_name(self) -> str:
        return self.name


@dataclass(frozen=True)
class Enumeration:
    """An enumeration type: ``qualified`` its name, ``literals`` in order (value 1, 2, ...)."""

    qualified: str
    literals: tuple[str, ...]
    descriptions: tuple[str, ...] = ()
    mod: Mod = EMPTY
    prefixes: tuple[str, ...] = ()
    dims: tuple[TypeDims, ...] = ()

    def with_mod(self, outer: Mod) -> Enumeration:
        return replace(self, mod=outer.merged(self.mod))

    def index(self, literal: str) -> int | None:
        try:
            return self.literals.index(literal) + 1
        except ValueError:
            return None

    @property
    def type_name(self) -> str:
        return "enum:" + self.qualified


#: The enumerations every scope sees (Modelica 3.6, 4.9.5 and 8.3.7).
PREDEFINED_ENUMERATIONS = {
    "StateSelect": Enumeration("StateSelect", ("never", "avoid", "default", "prefer", "always")),
    "AssertionLevel": Enumeration("AssertionLevel", ("error", "warning")),
}


def binding_of(mod: Mod) -> Binding | None:
    b = mod.binding
    return b if isinstance(b, Binding) else None
