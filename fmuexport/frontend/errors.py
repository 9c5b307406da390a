"""The front end's error: what it cannot translate, and where."""

from __future__ import annotations

from fmuexport.errors import ExportError
from fmuexport.syntax import ast

__all__ = ["DisabledComponent", "FrontEndError", "MissingElement", "at"]


class FrontEndError(ExportError):
    """A model the front end refuses or finds wrong; the message starts with ``file:line: ``
    where the construct at fault is written, and names it."""


def at(span: ast.Span | None, suffix: str = ": ") -> str:
    """``"file:line"`` of ``span`` followed by ``suffix``, or "" where there is no span."""
    return f"{span.file}:{span.line}{suffix}" if span is not None else ""


class DisabledComponent(FrontEndError):
    """A reference to a conditional component whose condition is false: an error, but in a
    ``connect``, which is then removed (Modelica 3.6, 4.4.5)."""


class MissingElement(FrontEndError):
    """A reference to an element an expandable connector does not have (yet): in a ``connect``,
    the connection adds it (Modelica 3.6, 9.1.3)."""

    def __init__(self, message: str, node: object, name: str) -> None:
        super().__init__(message)
        self.node, self.name = node, name
