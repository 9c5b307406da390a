"""Load a Modelica library stored as a directory tree into one program.

Libraries are laid out like the Modelica Standard Library: a package is a
directory with ``package.mo`` (and ``package.order``), and every other class is a
file of its own that starts with ``within Enclosing.Package;``.  The front end
(the ``modelica`` package) parses one file at a time; this module reads the
``within`` clause with the front end's own tokenizer and nests each parsed class
into its package, so that name lookup sees the whole library.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from modelica import ir
from modelica.lang import ModelicaSyntaxError, parse, tokenize

from fmuexport.errors import ExportError

__all__ = ["LibraryError", "SourceFile", "load_files", "load_library"]


class LibraryError(ExportError):
    """A library file that cannot be placed: the message names the file and line."""


@dataclass(frozen=True)
class SourceFile:
    """One parsed file: where it is, which package it belongs to, and its class."""

    path: Path
    within: str
    cls: ir.Class

    @property
    def qualified_name(self) -> str:
        return f"{self.within}.{self.cls.name}" if self.within else self.cls.name


def _within(source: str, path: Path) -> str:
    """The dotted name of the ``within`` clause, or "" when there is none."""
    tokens = tokenize(source, str(path))
    if not tokens or tokens[0].text != "within":
        return ""
    parts: list[str] = []
    for token in tokens[1:]:
        if token.text == ";":
            return "".join(parts)
        parts.append(token.text)
    raise LibraryError(f"{path}:{tokens[0].line}: unterminated 'within' clause")


def _parse_file(path: Path) -> SourceFile:
    source = path.read_text(encoding="utf-8")
    try:
        program = parse(source, str(path))
    except ModelicaSyntaxError as error:
        file, line, column, _ = error.args[1]
        raise LibraryError(f"{file}:{line}:{column}: {error.args[0]}") from None
    if len(program.classes) != 1:
        raise LibraryError(f"{path}:1: expected one class per file, found {len(program.classes)}")
    return SourceFile(path, _within(source, path), program.classes[0])


def _order(directory: Path) -> list[str]:
    order = directory / "package.order"
    if not order.exists():
        return []
    return [line.strip() for line in order.read_text(encoding="utf-8").splitlines() if line.strip()]


def _collect(directory: Path) -> list[SourceFile]:
    files = [_parse_file(directory / "package.mo")]
    names = _order(directory)
    entries = sorted(p for p in directory.iterdir() if p.name != "package.mo")
    known = {p.stem if p.suffix == ".mo" else p.name for p in entries}
    # package.order first, then anything it does not list, so nothing is silently dropped
    ordered = [n for n in names if n in known] + sorted(known - set(names))
    for name in ordered:
        sub = directory / name
        if sub.is_dir() and (sub / "package.mo").exists():
            files.extend(_collect(sub))
        elif (directory / f"{name}.mo").exists():
            files.append(_parse_file(directory / f"{name}.mo"))
    return files


def _assemble(files: list[SourceFile]) -> list[ir.Class]:
    """Nest every class into the package its ``within`` clause names."""
    children: dict[str, list[SourceFile]] = {}
    for f in files:
        children.setdefault(f.within, []).append(f)
    known = {f.qualified_name for f in files} | {""}
    for f in files:
        if f.within not in known:
            raise LibraryError(f"{f.path}:1: 'within {f.within};' names no package of the library")

    def build(f: SourceFile) -> ir.Class:
        nested = tuple(build(c) for c in children.get(f.qualified_name, []))
        return replace(f.cls, classes=f.cls.classes + nested) if nested else f.cls

    return [build(f) for f in children.get("", [])]


def load_files(paths: list[Path]) -> tuple[ir.Program, list[SourceFile]]:
    """Parse ``paths`` (files, or library directories holding ``package.mo``)."""
    files: list[SourceFile] = []
    for path in paths:
        path = Path(path)
        if path.is_dir():
            if not (path / "package.mo").exists():
                raise LibraryError(f"{path}: a library directory needs a package.mo")
            files.extend(_collect(path))
        else:
            files.append(_parse_file(path))
    return ir.Program(tuple(_assemble(files))), files


def load_library(*paths: Path | str) -> ir.Program:
    """The program made of every class under ``paths``."""
    program, _ = load_files([Path(p) for p in paths])
    return program
