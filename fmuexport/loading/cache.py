"""Parsed files kept on disk by content, so that the second load of a library does not parse it again.

An entry is the pickled :class:`~fmuexport.syntax.ast.StoredDefinition` of one file, named by a
digest of the file's bytes and of the parser's version (:func:`fmuexport.syntax.version`): an
edited file, or a changed parser, simply misses.  The directory is ``$HEXLOW_CACHE_DIR`` when set,
else ``$XDG_CACHE_HOME/hexlow/parsed`` (``~/.cache/hexlow/parsed``).

Spans do not hold the path the file had when it was cached: they are pickled without it and
given, when loaded, the path the file has now (the same content may sit in two libraries, or a
library may have moved).

The cache is an optimization and nothing else: an entry that cannot be read, is corrupt or
holds anything but syntax trees is ignored (and rewritten); a directory that cannot be created or
written is not used.  Entries are written to a temporary file and renamed into place, so two
processes writing the same entry at once leave one whole entry.
"""

from __future__ import annotations

import contextlib
import copyreg
import dataclasses
import gc
import hashlib
import io
import os
import pickle
import tempfile
from functools import partial
from pathlib import Path

from fmuexport.syntax import ast, version

__all__ = ["ParseCache", "default_directory"]

_AST_MODULE = ast.__name__


def default_directory() -> Path:
    """Where parsed files are cached unless the caller says otherwise."""
    explicit = os.environ.get("HEXLOW_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hexlow" / "parsed"


def _span_here(line: int, column: int) -> ast.Span:
    """Stands, in a pickle, for a span of the file being loaded (the unpickler binds the path)."""
    raise pickle.UnpicklingError("a cached span read without its file")


def _definition_here(within, classes) -> ast.StoredDefinition:
    raise pickle.UnpicklingError("a cached file read without its path")


def _reduce_span(span: ast.Span):
    return _span_here, (span.line, span.column)


def _reduce_definition(definition: ast.StoredDefinition):
    return _definition_here, (definition.within, definition.classes)


def _reducer(fields: tuple[str, ...]):
    # a node is pickled as its class called with its fields: rebuilt by its __init__, three times
    # as fast as the __setstate__ of a frozen dataclass
    def reduce(node):
        return type(node), tuple([getattr(node, name) for name in fields])
    return reduce


_DISPATCH = copyreg.dispatch_table.copy()
for _name in ast.__all__:
    _class = getattr(ast, _name)
    if isinstance(_class, type) and dataclasses.is_dataclass(_class):
        _DISPATCH[_class] = _reducer(tuple(f.name for f in dataclasses.fields(_class)))
_DISPATCH[ast.Span] = _reduce_span
_DISPATCH[ast.StoredDefinition] = _reduce_definition


class _Unpickler(pickle.Unpickler):
    """Reads syntax trees only (an entry is data, never code), with spans in ``file``."""

    def __init__(self, data: bytes, file: str):
        super().__init__(io.BytesIO(data))
        self._file = file

    def find_class(self, module: str, name: str):
        if module == __name__ and name == "_span_here":
            return partial(ast.Span, self._file)
        if module == __name__ and name == "_definition_here":
            return partial(ast.StoredDefinition, file=self._file)
        if module == _AST_MODULE and isinstance(getattr(ast, name, None), type):
            return getattr(ast, name)
        raise pickle.UnpicklingError(f"not a syntax tree: {module}.{name}")


class ParseCache:
    """The parsed files under ``directory``."""

    def __init__(self, directory: str | Path | None = None):
        self.directory = Path(directory) if directory is not None else default_directory()
        self._usable = True

    def key(self, data: bytes) -> str:
        return hashlib.sha256(version().encode() + b"\0" + data).hexdigest()

    def _path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.pickle"

    def load(self, data: bytes, file: str) -> ast.StoredDefinition | None:
        """The cached tree of a file with these bytes, its spans in ``file``; None on a miss."""
        try:
            entry = self._path(self.key(data)).read_bytes()
        except OSError:
            return None
        collecting = gc.isenabled()
        gc.disable()  # as when parsing: many young objects, no cycles
        try:
            definition = _Unpickler(entry, file).load()
        except Exception:  # a corrupt or foreign entry is a miss; store() replaces it
            return None
        finally:
            if collecting:
                gc.enable()
        return definition if isinstance(definition, ast.StoredDefinition) else None

    def store(self, data: bytes, definition: ast.StoredDefinition) -> None:
        """Keep ``definition`` as the tree of a file with these bytes (silently not, if the
        directory cannot be written)."""
        if not self._usable:
            return
        path = self._path(self.key(data))
        buffer = io.BytesIO()
        pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
        pickler.dispatch_table = _DISPATCH
        try:
            pickler.dump(definition)
        except (RecursionError, pickle.PicklingError):
            return
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
            try:
                with os.fdopen(handle, "wb") as out:
                    out.write(buffer.getvalue())
                os.replace(temporary, path)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(temporary)
                raise
        except OSError:
            self._usable = False  # read-only or full: parse without it from now on
