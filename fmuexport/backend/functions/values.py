"""The values of compiled function code: a C expression and what it stands for.

A scalar :class:`Value` is a C expression of its type (``double``, ``int`` for Integer and
Boolean, ``const char *`` for String, ``void *`` for an external object).  An array is an
lvalue of a descriptor (``HxRealArray``, ``HxIntegerArray``; see ``framework/functions.h``):
row-major ``data`` and ``dims``, its number of dimensions known here, each size a C ``int``
expression (a literal where it is known when compiling).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["ARRAY_TYPES", "C_TYPES", "ELEMENT_TYPES", "Value", "c_string", "common_type", "is_literal_int",
           "numeric"]

#: Modelica type -> the C type of a scalar
C_TYPES = {"Real": "double", "Integer": "int", "Boolean": "int", "String": "const char *", "Object": "void *"}
#: Modelica type -> the C type of an array descriptor
ARRAY_TYPES = {"Real": "HxRealArray", "Integer": "HxIntegerArray", "Boolean": "HxIntegerArray"}
#: Modelica type -> the C type of an array's element
ELEMENT_TYPES = {"Real": "double", "Integer": "int", "Boolean": "int"}

_INT = re.compile(r"-?\d+")


def is_literal_int(text: str) -> bool:
    return _INT.fullmatch(text) is not None


def numeric(type_: str) -> bool:
    return type_ in ("Real", "Integer")


def common_type(a: str, b: str) -> str | None:
    """The type two operands are computed in (Integer with Real is Real), None if they mix
    what does not mix (a String with a number, a Boolean with a number)."""
    if a == b:
        return a
    if {a, b} == {"Real", "Integer"}:
        return "Real"
    return None


def c_string(text: str) -> str:
    """A C string literal of ``text`` (UTF-8; anything but printable ASCII as octal escapes)."""
    out = []
    for byte in text.encode("utf-8"):
        char = chr(byte)
        if char in '"\\':
            out.append("\\" + char)
        elif 32 <= byte < 127 and char != "?":  # '?' could start a trigraph
            out.append(char)
        else:
            out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


@dataclass(frozen=True)
class Value:
    """A compiled expression: ``c`` is a C expression of a scalar, or the descriptor of an
    array with ``dims`` (C int expressions, one per dimension)."""

    type: str
    c: str
    dims: tuple[str, ...] = ()

    @property
    def ndims(self) -> int:
        return len(self.dims)

    @property
    def is_array(self) -> bool:
        return bool(self.dims)

    def data(self, index: str) -> str:
        """The element at flat (row-major) ``index`` of an array."""
        return f"{self.c}.data[{index}]"

    def count(self) -> str:
        """The number of elements, as a C expression."""
        if not self.dims:
            return "1"
        if all(is_literal_int(d) for d in self.dims):
            n = 1
            for d in self.dims:
                n *= int(d)
            return str(n)
        return " * ".join(f"({d})" for d in self.dims)
