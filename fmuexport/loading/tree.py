"""The classes of the loaded libraries as a tree whose files are read only when a class is asked for.

A :class:`ClassEntry` is a class where it is stored: a package directory (``package.mo``, its
``package.order``, and a file or a directory per member), a file of its own (``Y.mo`` starting
with ``within X;``), or a class defined inside another one's definition.  Its ``definition`` is
parsed the first time it is asked for; its members are found from the directory listing first and
from its own definition then, so that finding ``Modelica.Blocks.Examples.PID_Controller`` reads
the files on the way to it and nothing else.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from fmuexport.syntax import ast

from fmuexport.loading.errors import LoadError

if TYPE_CHECKING:
    from fmuexport.loading.loader import Loader

__all__ = ["ClassEntry", "read_package_order"]


def read_package_order(directory: Path) -> list[str]:
    """The names listed in ``directory/package.order`` (none without one)."""
    try:
        text = (directory / "package.order").read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return []
    return [line.strip() for line in text.splitlines() if line.strip()]


class ClassEntry:
    """A class of a library, found by name; its file is parsed when its ``definition`` is needed.

    ``stored_as`` says how: ``"package"`` (``directory`` holds it, ``file`` is its
    ``package.mo``), ``"file"`` (``file`` holds it alone), ``"element"`` (it is defined inside
    its parent's definition, in the parent's file) or ``"given"`` (one of the classes of a file
    given by the user)."""

    __slots__ = ("name", "parent", "file", "directory", "stored_as", "_loader", "_definition", "_members",
                 "_listing", "_nested", "_qualified")

    def __init__(self, loader: Loader, name: str, parent: ClassEntry | None, file: str, stored_as: str,
                 directory: Path | None = None, definition: ast.ClassDef | None = None):
        self.name = name
        self.parent = parent
        self.file = file
        self.directory = directory
        self.stored_as = stored_as
        self._loader = loader
        self._definition = definition
        self._members: dict[str, ClassEntry | None] = {}
        self._listing: dict[str, tuple[str, Path, Path | None]] | None = None
        self._nested: dict[str, ast.ClassDef] | None = None
        self._qualified = name if parent is None else f"{parent.qualified_name}.{name}"

    @property
    def qualified_name(self) -> str:
        return self._qualified

    @property
    def definition(self) -> ast.ClassDef:
        """The class's definition, its file parsed (and checked against where it is stored) on
        first use."""
        if self._definition is None:
            self._definition = self._loader.stored_definition(self)
        return self._definition

    @property
    def loaded(self) -> bool:
        """Whether the definition has been read already (nothing is read to answer)."""
        return self._definition is not None

    def __repr__(self) -> str:
        return f"ClassEntry({self.qualified_name!r}, {self.file!r})"

    # -------------------------------------------------------------------------------------------

    def _directory_listing(self) -> dict[str, tuple[str, Path, Path | None]]:
        """name -> (how, file, directory) for each member stored in the package's directory."""
        if self._listing is not None:
            return self._listing
        listing: dict[str, tuple[str, Path, Path | None]] = {}
        if self.directory is not None:
            try:
                names = sorted(os.listdir(self.directory))
            except OSError as error:
                raise LoadError(f"cannot list the package directory {self.directory}: "
                                f"{error.strerror or error}") from None
            for stored in names:
                path = self.directory / stored
                if stored.endswith(".mo") and stored != "package.mo" and path.is_file():
                    name, member = stored[:-3], ("file", path, None)
                elif (path / "package.mo").is_file():
                    name, member = stored, ("package", path / "package.mo", path)
                else:
                    continue
                if name in listing:
                    raise LoadError(f"the package {self.qualified_name} stores the class {name!r} twice: as "
                                    f"{listing[name][1]} and as {member[1]} (a directory shall not hold both "
                                    f"{name}.mo and {name}/)")
                listing[name] = member
        self._listing = listing
        return listing

    def _nested_classes(self) -> dict[str, ast.ClassDef]:
        """The classes defined in the definition's composition, by name."""
        if self._nested is None:
            composition = self.definition.composition
            nested: dict[str, ast.ClassDef] = {}
            if composition is not None:
                for element in composition.elements:
                    if isinstance(element, ast.ClassDef):
                        nested.setdefault(element.name, element)
            self._nested = nested
        return self._nested

    def member(self, name: str) -> ClassEntry | None:
        """The class ``name`` defined directly in this one, or None: a file or directory of the
        package's directory (its file not parsed yet), else a class of the definition."""
        try:
            return self._members[name]
        except KeyError:
            pass
        found = None
        stored = self._directory_listing().get(name)
        if stored is not None:
            how, file, directory = stored
            found = ClassEntry(self._loader, name, self, str(file), how, directory=directory)
        else:
            definition = self._nested_classes().get(name)
            if definition is not None:
                found = ClassEntry(self._loader, name, self, self.file, "element", definition=definition)
        self._members[name] = found
        return found

    def members(self) -> list[ClassEntry]:
        """Every class defined directly in this one: in ``package.order`` order, then the rest as
        stored (those of the definition in order, then the files and directories by name)."""
        nested = self._nested_classes()
        listing = self._directory_listing()
        twice = sorted(nested.keys() & listing.keys())
        if twice:
            raise LoadError(f"the class {self.qualified_name}.{twice[0]} is defined twice: in {self.file} and "
                            f"as {listing[twice[0]][1]}")
        order = read_package_order(self.directory) if self.directory is not None else []
        names = dict.fromkeys([*order, *nested, *listing])
        return [entry for entry in map(self.member, names) if entry is not None]
