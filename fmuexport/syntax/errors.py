"""The syntax error of Modelica text: where it is (file, line, column) and what was expected there."""

from __future__ import annotations

from fmuexport.errors import ExportError

__all__ = ["ModelicaSyntaxError"]


class ModelicaSyntaxError(ExportError):
    """Text that is not Modelica: ``str()`` is ``"file:line:column: message"``, the message naming
    what was expected and what was found (``expected ';' after the component declaration, found
    'end'``)."""

    def __init__(self, message: str, file: str, line: int, column: int):
        super().__init__(f"{file}:{line}:{column}: {message}")
        self.message = message
        self.file = file
        self.line = line
        self.column = column

    def __reduce__(self):
        # picklable (a process pool may send one back): the constructor's arguments, not args
        return type(self), (self.message, self.file, self.line, self.column)
