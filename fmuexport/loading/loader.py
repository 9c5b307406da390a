"""Finding classes by name the way Modelica tools do: the user's files first, then the MODELICAPATH.

A :class:`Loader` holds one global scope.  Its top-level classes are those of the files and
package directories the user gives, then the libraries on the MODELICAPATH
(:mod:`.modelicapath`), each chosen when first asked for.  When a top-level class is loaded its
``uses`` annotation is recorded: a library it uses is then taken in the version it names (or in
one that needs no conversion from it, ``conversion(noneFromVersion=...)``), and a library loaded
in another version is a :class:`LoadError` naming both.

Nothing is parsed before it is needed (:mod:`.tree`); what is parsed goes through the on-disk cache
(:mod:`.cache`), and every file whose classes were loaded is listed in ``files_read``.
"""

from __future__ import annotations

import re
from pathlib import Path

from fmuexport.syntax import ModelicaSyntaxError, ast, parse_bytes

from fmuexport.loading import modelicapath
from fmuexport.loading.cache import ParseCache
from fmuexport.loading.errors import LoadError
from fmuexport.loading.modelicapath import Candidate, candidates, split_stored_name
from fmuexport.loading.tree import ClassEntry
from fmuexport.loading.versions import LibraryVersions, library_versions

__all__ = ["Loader", "split_name"]

_NAME_PART = re.compile(r"[A-Za-z_][A-Za-z0-9_]*|'(?:[^'\\\n]|\\.)*'")


def split_name(name: str) -> list[str]:
    """``"A.B.'c.d'"`` -> ``["A", "B", "'c.d'"]`` (a leading dot, meaning the top level, is
    dropped); LoadError if it is not a name."""
    text = name[1:] if name.startswith(".") else name
    parts, position = [], 0
    while True:
        m = _NAME_PART.match(text, position)
        if m is None:
            raise LoadError(f"{name!r} is not a class name (identifiers separated by dots, 'A.B.C')")
        parts.append(m.group())
        position = m.end()
        if position == len(text):
            return parts
        if text[position] != ".":
            raise LoadError(f"{name!r} is not a class name (identifiers separated by dots, 'A.B.C')")
        position += 1


class Loader:
    """The classes of the files given (``.mo`` files or package directories) and of the libraries
    on the MODELICAPATH (``modelica_path``, else ``$MODELICAPATH``).  ``cache_dir`` is where
    parsed files are cached (None: :func:`.cache.default_directory`; False: no cache)."""

    def __init__(self, files=(), modelica_path=None, *, cache_dir: str | Path | None | bool = None):
        self.modelica_path: list[Path] = modelicapath.modelica_path(modelica_path)
        #: the files whose classes were loaded, in the order read (given files first)
        self.files_read: list[str] = []
        self._cache = None if cache_dir is False else ParseCache(None if cache_dir in (None, True) else cache_dir)
        self._parsed: dict[str, ast.StoredDefinition] = {}
        self._noted: set[str] = set()
        self._given: list[str] = []
        self._user: dict[str, ClassEntry] = {}
        self._tops: dict[str, ClassEntry] = {}
        self._versions: dict[str, LibraryVersions] = {}
        # library name -> [(version, the top-level class that uses it, its file)]
        self._required: dict[str, list[tuple[str, str, str]]] = {}
        self._probed: dict[Path, LibraryVersions] = {}
        for file in files:
            self._add_given(Path(file))

    # -------------------------------------------------------------------------------------------
    # Reading files

    def read(self, file: str) -> ast.StoredDefinition:
        """The parsed file (from the cache when it holds it); LoadError if it cannot be read or
        is not Modelica."""
        definition = self._parsed.get(file)
        if definition is not None:
            return definition
        try:
            data = Path(file).read_bytes()
        except OSError as error:
            raise LoadError(f"cannot read the file: {error.strerror or error}", file) from None
        definition = self._cache.load(data, file) if self._cache is not None else None
        if definition is None:
            try:
                definition = parse_bytes(data, file)
            except ModelicaSyntaxError as error:
                raise LoadError(error.message, error.file, error.line, error.column) from error
            if self._cache is not None:
                self._cache.store(data, definition)
        self._parsed[file] = definition
        return definition

    def _note(self, file: str) -> None:
        if file not in self._noted:
            self._noted.add(file)
            self.files_read.append(file)

    def stored_definition(self, entry: ClassEntry) -> ast.ClassDef:
        """The definition of a class stored in a file of its own (``X.mo``, ``X/package.mo``),
        checked against where it is stored: one class, its name, its ``within`` clause."""
        stored = self.read(entry.file)
        self._note(entry.file)
        within = entry.parent.qualified_name if entry.parent is not None else ""
        where = f"in the package {within}" if within else "as a top-level class"
        if not stored.classes:
            raise LoadError(f"defines no class, but is where the class {entry.qualified_name} is stored", entry.file,
                            1, 1)
        definition = stored.classes[0]
        if len(stored.classes) > 1:
            second = stored.classes[1]
            raise LoadError(f"defines a second class, {second.name!r}: a file of a library defines one class, "
                            f"{entry.name!r}", entry.file, *_line_column(second.span))
        if definition.name != entry.name:
            raise LoadError(f"defines the class {definition.name!r}, but is stored {where} as "
                            f"{entry.name!r}: the file or directory name and the class name must be the same",
                            entry.file, *_line_column(definition.span))
        said = str(stored.within) if stored.within is not None else None
        if (said or "") != within:
            if said is None:
                raise LoadError(f"has no 'within {within};' clause, but is stored in the package {within}",
                                entry.file, 1, 1)
            place = f"must say 'within {within};'" if within else "must have no 'within' name"
            raise LoadError(f"says 'within {said};', but is stored {where}: it {place}",
                            entry.file, *_line_column(stored.within.span))
        return definition

    # -------------------------------------------------------------------------------------------
    # The files given

    def _add_given(self, path: Path) -> None:
        if not path.exists():
            raise LoadError(f"{path}: no such file or directory")
        if path.is_dir():
            if not (path / "package.mo").is_file():
                raise LoadError(f"{path}: not a Modelica package: a package directory holds a package.mo (a "
                                "directory that holds libraries belongs on the MODELICAPATH)")
            split = split_stored_name(path.name)
            if split is not None:
                name = split[0]
            else:  # a directory not named after its package ("msl-4.1.0"): the package.mo says
                classes = self.read(str(path / "package.mo")).classes
                name = classes[0].name if classes else path.name
            self._register(ClassEntry(self, name, None, str(path / "package.mo"), "package", directory=path))
            return
        if path.name == "package.mo":
            return self._add_given(path.parent)
        if path.suffix != ".mo":
            raise LoadError(f"{path}: not a Modelica file: Modelica files are named *.mo")
        file = str(path)
        stored = self.read(file)
        if stored.within is not None and stored.within.parts:
            return self._add_given(self._package_root(path, stored.within))
        self._note(file)
        if not stored.classes:
            raise LoadError("defines no class", file, 1, 1)
        for definition in stored.classes:
            self._register(ClassEntry(self, definition.name, None, file, "given", definition=definition))

    def _package_root(self, path: Path, within: ast.Name) -> Path:
        """The directory of the top-level package that a file saying ``within A.B;`` belongs to,
        from the directories it is stored in (``A/B/file.mo``)."""
        directory = path.parent
        for n, part in enumerate(reversed(within.parts)):
            split = split_stored_name(directory.name)
            top = n == len(within.parts) - 1
            if split is None or split[0] != part or (split[1] and not top) or not (directory / "package.mo").is_file():
                raise LoadError(f"says 'within {within};', but is not stored in the directory of the package "
                                f"{within} (a directory {'/'.join(within.parts)}/ with a package.mo at each level)",
                                str(path), *_line_column(within.span))
            if not top:
                directory = directory.parent
        return directory

    def _register(self, entry: ClassEntry) -> None:
        other = self._user.get(entry.name)
        if other is not None:
            if other.file == entry.file:
                return
            raise LoadError(f"the top-level class {entry.name!r} is given twice: in {other.file} and in "
                            f"{entry.file}")
        self._user[entry.name] = entry
        self._given.append(entry.file)

    # -------------------------------------------------------------------------------------------
    # Top-level classes and versions

    def top(self, name: str) -> ClassEntry | None:
        """The top-level class ``name``: from the files given, else from the MODELICAPATH (in the
        version the libraries loaded so far use); None if it is nowhere."""
        entry = self._tops.get(name)
        if entry is not None:
            return entry
        entry = self._user.get(name)
        candidate = None
        if entry is None:
            candidate = self._choose(name)
            if candidate is None:
                return None
            how = "package" if candidate.directory is not None else "file"
            entry = ClassEntry(self, name, None, str(candidate.file), how, directory=candidate.directory)
        versions = library_versions(entry.definition)
        if versions.version is None and candidate is not None and candidate.version is not None:
            versions = LibraryVersions(candidate.version, versions.none_from, versions.uses)
        self._tops[name] = entry
        self._versions[name] = versions
        self._check(name)
        for used, version in versions.uses.items():
            self._required.setdefault(used, []).append((version, name, entry.file))
            if used in self._tops:
                self._check(used)
        return entry

    def _probe(self, candidate: Candidate) -> LibraryVersions:
        """The version annotations of a candidate on the path (its top file parsed, not loaded)."""
        versions = self._probed.get(candidate.file)
        if versions is None:
            stored = self.read(str(candidate.file))
            definition = next((c for c in stored.classes if c.name == candidate.name), None)
            versions = library_versions(definition) if definition is not None else LibraryVersions()
            if versions.version is None and candidate.version is not None:
                versions = LibraryVersions(candidate.version, versions.none_from, versions.uses)
            self._probed[candidate.file] = versions
        return versions

    def _choose(self, name: str) -> Candidate | None:
        """Where on the path to take ``name`` from: the first place, or with a version required,
        the first in that very version, else the first that needs no conversion from it."""
        found = candidates(name, self.modelica_path)
        if not found:
            return None
        wanted = [version for version, _, _ in self._required.get(name, [])]
        if not wanted:
            return found[0]
        exact = [c for c in found if all(self._probe(c).version == v for v in wanted)]
        if exact:
            return exact[0]
        compatible = [c for c in found if all(self._probe(c).satisfies(v) for v in wanted)]
        return compatible[0] if compatible else found[0]

    def _check(self, name: str) -> None:
        """LoadError if the loaded ``name`` is not in a version that its users use."""
        entry, versions = self._tops[name], self._versions[name]
        for wanted, user, user_file in self._required.get(name, []):
            if versions.satisfies(wanted):
                continue
            have = f"version {versions.version}" if versions.version else "without a version annotation"
            others = [f"{c.file} ({self._probe(c).version or 'no version'})"
                      for c in candidates(name, self.modelica_path) if str(c.file) != entry.file]
            also = f"; also on the MODELICAPATH: {', '.join(others)}" if others else ""
            raise LoadError(f"{user} uses {name} version {wanted} (annotation uses in {user_file}), but the {name} "
                            f"loaded is {have} ({entry.file}){also}: put {name} {wanted} on the MODELICAPATH (as "
                            f"{name}/ or '{name} {wanted}/')")

    # -------------------------------------------------------------------------------------------
    # Classes by name

    def find(self, name: str) -> ClassEntry:
        """The class with the fully qualified ``name`` (``Modelica.Blocks.Examples.PID_Controller``);
        LoadError naming the part that is missing and where it was looked for."""
        parts = split_name(name)
        entry = self.top(parts[0])
        if entry is None:
            given = ", ".join(self._given) if self._given else "none"
            path = ", ".join(str(d) for d in self.modelica_path) if self.modelica_path else "empty"
            raise LoadError(f"class {name!r} not found: there is no top-level class {parts[0]!r} in the files given "
                            f"({given}) nor on the MODELICAPATH ({path}; looked for {parts[0]}/package.mo, "
                            f"{parts[0]}.mo and versioned '{parts[0]} <version>' ones)")
        for part in parts[1:]:
            member = entry.member(part)
            if member is None:
                raise LoadError(f"class {name!r} not found: {entry.qualified_name} has no class {part!r} "
                                f"({_looked_in(entry)})")
            entry = member
        return entry


def _line_column(span: ast.Span | None) -> tuple[int, int]:
    return (span.line, span.column) if span is not None else (1, 1)


def _looked_in(entry: ClassEntry) -> str:
    definition = entry.definition
    if definition.kind == "short":
        return (f"it is a short class definition, '{entry.name} = {definition.base}', defined at {definition.span}: "
                "its classes are those of the class it names")
    if entry.directory is not None:
        return f"looked in the directory {entry.directory} and in {entry.file}"
    if entry.stored_as == "element" and definition.span is not None:
        return f"looked in its definition at {definition.span}"
    return f"looked in {entry.file}"
