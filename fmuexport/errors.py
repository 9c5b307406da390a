"""The exporter's exceptions: one base, :class:`ExportError`, that the CLI catches.

Each says what failed and where (file, key, class, line, compiler output); the
specific classes are defined beside the code that raises them and derive from
:class:`ExportError`:

* :class:`fmuexport.build.ExportsError`      -- a bad ``exports.toml`` (file and key)
* :class:`fmuexport.legacy.library.LibraryError` -- a library file that cannot be placed (file and line)
* :class:`fmuexport.backend.cexpr.CExpressionError` -- an expression with no C translation
* :class:`fmuexport.backend.compiler.CompileError` -- the C compiler failed or is missing (its output)
* :class:`fmuexport.omc.OmcNotFound`         -- ``omc`` is not on PATH

:class:`ExportError` itself is raised for a model the exporter cannot turn into
an FMU (the front end, :mod:`fmuexport.middle`, :mod:`fmuexport.backend.codegen`).
"""

from __future__ import annotations

__all__ = ["ExportError"]


class ExportError(Exception):
    """What the exporter cannot do (a model it cannot turn into an FMU, and the base of the
    exporter's other errors); the message says where and why."""
