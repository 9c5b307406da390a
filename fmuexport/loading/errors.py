"""The loader's error: a library or a class that cannot be found or placed, and where."""

from __future__ import annotations

from fmuexport.errors import ExportError

__all__ = ["LoadError"]


class LoadError(ExportError):
    """A path, library or class that cannot be loaded.  With ``file`` (and ``line``, ``column``)
    ``str()`` starts with ``"file:line:column: "``, as a syntax error's does."""

    def __init__(self, message: str, file: str | None = None, line: int | None = None,
                 column: int | None = None):
        where = ":".join(str(p) for p in (file, line, column) if p is not None)
        super().__init__(f"{where}: {message}" if where else message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column

    def __reduce__(self):
        return type(self), (self.message, self.file, self.line, self.column)
