"""The C libraries external functions name (``Library`` annotations), found as sources or as
prebuilt archives, and the code their ``Include`` annotations read, copied into the FMU.

A library is found, for each platform, in this order:

1. **From sources**: a library whose recipe this module knows (:data:`RECIPES`: the Modelica
   Standard Library's ModelicaExternalC, ModelicaStandardTables, ModelicaIO, ModelicaMatIO and
   zlib, as ``Modelica/Resources/BuildProjects`` makes them), in a source directory that holds
   every file of the recipe: one of the function's ``IncludeDirectory`` directories, or the
   ``C-Sources`` beside a ``LibraryDirectory`` (the MSL's layout).  Its sources are copied into
   the FMU's ``sources/`` (the FMU stays a source FMU), with the libraries it needs itself, and
   compiled with the relaxed flags of third-party code (:mod:`fmuexport.backend.functions.native`).
2. **Prebuilt**: ``lib<name>.a`` in ``<LibraryDirectory>/<platform>/`` (MLS 12.9.4; for
   linux64 also in the directory itself), linked statically into the binary and copied into
   ``sources/libraries/<platform>/`` for rebuilding.
3. Otherwise the export is refused, naming the library, the function and every place looked in.

``m`` (libm) is always linked.
"""

from __future__ import annotations

import posixpath
import re
from dataclasses import dataclass, field
from pathlib import Path

from fmuexport.errors import ExportError

__all__ = ["RECIPES", "CopiedTree", "Recipe", "find_archive", "find_sources", "included_files",
           "resolve_includes"]


@dataclass(frozen=True)
class Recipe:
    """How a library is made from its sources: the files (relative to its source directory),
    defines for all of them and for single files, include subdirectories, and the libraries it
    needs."""

    files: tuple[str, ...]
    defines: tuple[str, ...] = ()
    file_defines: tuple[tuple[str, tuple[str, ...]], ...] = ()
    include: tuple[str, ...] = ()
    needs: tuple[str, ...] = ()
    unoptimized: tuple[str, ...] = ()   # files not optimized (cold code that -O2 takes long over)


#: the defines Modelica/Resources/BuildProjects/gcc/Makefile compiles every file with
#: (HAVE_UNISTD_H is left to the platform: see native.py)
MSL_DEFINES = ("NDEBUG", "HAVE_STDARG_H", "HAVE_HIDDEN", "HAVE_MEMCPY")

_ZLIB = ("adler32", "compress", "crc32", "deflate", "gzclose", "gzlib", "gzread", "gzwrite", "infback",
         "inffast", "inflate", "inftrees", "trees", "uncompr", "zutil")

#: the MSL's C libraries (Modelica/Resources/C-Sources/readme.txt and BuildProjects)
RECIPES: dict[str, Recipe] = {
    # win32_dirent.c is empty but for Visual C++ (MinGW has dirent.h)
    "ModelicaExternalC": Recipe(("ModelicaFFT.c", "ModelicaInternal.c", "ModelicaRandom.c", "ModelicaStrings.c",
                                 "win32_dirent.c"), MSL_DEFINES),
    "ModelicaStandardTables": Recipe(("ModelicaStandardTables.c", "ModelicaStandardTablesUsertab.c"), MSL_DEFINES,
                                     (("ModelicaStandardTables.c", ("TABLE_SHARE=1",)),
                                      ("ModelicaStandardTablesUsertab.c", ("DUMMY_FUNCTION_USERTAB",))),
                                     ("zlib",), ("ModelicaIO",)),
    "ModelicaIO": Recipe(("ModelicaIO.c",), MSL_DEFINES, (), ("zlib",), ("ModelicaMatIO",)),
    # ModelicaMatIO.c reads and writes MAT files, once per table file: -O2 takes it 30 s on two
    # busy cores, -O0 3 s (its wrapper says so with a pragma, for every build of the FMU)
    "ModelicaMatIO": Recipe(("ModelicaMatIO.c", "snprintf.c"), MSL_DEFINES,
                            (("ModelicaMatIO.c", ("HAVE_ZLIB=1",)),), ("zlib",), ("zlib",), ("ModelicaMatIO.c",)),
    "zlib": Recipe(tuple(f"zlib/{f}.c" for f in _ZLIB), MSL_DEFINES, (), ("zlib",)),
}

#: libraries every binary links anyway
SYSTEM_LIBRARIES = {"m"}


def source_candidates(library_directories: tuple[str, ...], include_directories: tuple[str, ...]) -> list[Path]:
    """Where a library's sources may be: the include directories, then each library directory's
    sibling ``C-Sources`` and the library directory itself."""
    found: list[Path] = []
    for d in include_directories:
        found.append(Path(d))
    for d in library_directories:
        found += [Path(d).parent / "C-Sources", Path(d)]
    return list(dict.fromkeys(found))


def find_sources(name: str, candidates: list[Path]) -> Path | None:
    recipe = RECIPES.get(name)
    if recipe is None:
        return None
    for d in candidates:
        if all((d / f).is_file() for f in recipe.files):
            return d
    return None


def find_archive(name: str, library_directories: tuple[str, ...], platform: str) -> tuple[Path | None, list[Path]]:
    """``lib<name>.a`` for ``platform``, and every path looked at."""
    looked: list[Path] = []
    for d in library_directories:
        looked.append(Path(d) / platform / f"lib{name}.a")
        if platform == "linux64":
            looked.append(Path(d) / f"lib{name}.a")
    for path in looked:
        if path.is_file():
            return path, looked
    return None, looked


_QUOTED = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.MULTILINE)
_ANGLED = re.compile(r"^\s*#\s*include\s*<([^>]+)>", re.MULTILINE)


def included_files(text: str) -> list[str]:
    """The ``#include "..."`` names of C text, in order."""
    return _QUOTED.findall(text)


@dataclass
class CopiedTree:
    """External code copied into ``sources/extern/<directory name>/``, each source directory to its
    own destination, so that every ``#include "..."`` of a copied file finds its file beside it
    (a header found on the include path is copied beside the file that includes it), and every
    ``#include <...>`` of a library's own include directory (``<zlib.h>``) finds it in
    ``sources/``: the FMU compiles with nothing but ``sources/`` on its include path, as FMI 2.0
    importers build it."""

    destinations: dict[Path, str] = field(default_factory=dict)   # source directory -> extern/... prefix
    files: dict[str, bytes] = field(default_factory=dict)         # path in the FMU -> content

    def destination(self, directory: Path) -> str:
        directory = directory.resolve()
        if directory not in self.destinations:
            base = re.sub(r"[^A-Za-z0-9_.-]", "_", directory.name) or "include"
            taken = set(self.destinations.values())
            name, n = f"extern/{base}", 1
            while name in taken:
                n += 1
                name = f"extern/{base}-{n}"
            self.destinations[directory] = name
        return self.destinations[directory]

    def place(self, source: Path, target: str, search: list[Path]) -> str:
        """``source`` at ``target`` (relative to sources/), and what it includes beside it."""
        target = posixpath.normpath(target)
        key = f"sources/{target}"
        if key in self.files:
            return target
        content = source.read_bytes()
        self.files[key] = content
        text = content.decode("utf-8", "replace")
        for name in included_files(text):
            for d in [source.parent, *search]:
                if (d / name).is_file():
                    self.place(d / name, posixpath.join(posixpath.dirname(target), name), search)
                    break
        for name in _ANGLED.findall(text):   # <zlib.h> of a library's own include directory: on the
            for d in search:                  # include path every importer uses, sources/ itself
                if (d / name).is_file():
                    self.place(d / name, name, search)
                    break
        return target

    def copy(self, directory: Path, relative: str, search: list[Path]) -> str:
        """``directory/relative`` into the destination of ``directory``; its path in the FMU."""
        return self.place(directory / relative, f"{self.destination(directory)}/{relative}", search)

    def include_text(self, text: str, search: list[Path]) -> str:
        """The Include code ``text`` with each quoted include that the include directories hold
        copied and written as its path in the FMU (the ones found nowhere are left to the
        compiler, which reports them)."""
        def rewritten(match: re.Match) -> str:
            name = match.group(1)
            for d in search:
                if (d / name).is_file():
                    return match.group(0).replace(f'"{name}"', f'"{self.copy(d, name, search)}"')
            return match.group(0)
        return _QUOTED.sub(rewritten, text)


def resolve_includes(texts: list[str], directories: list[str]) -> tuple[list[str], CopiedTree]:
    """The Include code of external functions as model.c holds it (its quoted includes leading to
    the copies in ``sources/extern/``), and the copies."""
    tree = CopiedTree()
    search = [Path(d) for d in directories]
    return [tree.include_text(t, search) for t in texts], tree


def refusal(name: str, function: str, candidates: list[Path], looked: list[Path], platform: str) -> ExportError:
    where = [str(c) for c in candidates] if name in RECIPES else []
    text = (f"function {function}: library {name!r} is found neither as sources"
            + (f" (the files of its recipe in {', '.join(where) or 'no directory'})" if where else
               " (no recipe to build it from sources is known)")
            + f" nor prebuilt for {platform} (looked for {', '.join(map(str, looked)) or 'lib' + name + '.a'}"
            + (")" if looked else " in no LibraryDirectory)"))
    return ExportError(text)
