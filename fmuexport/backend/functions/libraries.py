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

import re
from dataclasses import dataclass, field
from pathlib import Path

from fmuexport.errors import ExportError

__all__ = ["RECIPES", "CopiedTree", "Recipe", "ResolvedLibrary", "find_archive", "find_sources", "included_files"]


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
    unoptimized: tuple[str, ...] = ()   # files compiled with -O0 (cold code that -O2 takes long over)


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
    # busy cores, -O0 3 s
    "ModelicaMatIO": Recipe(("ModelicaMatIO.c", "snprintf.c"), MSL_DEFINES,
                            (("ModelicaMatIO.c", ("HAVE_ZLIB=1",)),), ("zlib",), ("zlib",), ("ModelicaMatIO.c",)),
    "zlib": Recipe(tuple(f"zlib/{f}.c" for f in _ZLIB), MSL_DEFINES, (), ("zlib",)),
}

#: libraries every binary links anyway
SYSTEM_LIBRARIES = {"m"}


@dataclass(frozen=True)
class ResolvedLibrary:
    """A library found: from sources (``directory``, ``recipe``) or prebuilt (``archives``,
    per platform name)."""

    name: str
    directory: Path | None = None
    recipe: Recipe | None = None
    archives: dict[str, Path] = field(default_factory=dict)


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


def included_files(text: str) -> list[str]:
    """The ``#include "..."`` names of C text, in order."""
    return _QUOTED.findall(text)


@dataclass
class CopiedTree:
    """Files copied from source directories into ``sources/extern/<name>/``, one destination per
    source directory, keeping their relative paths."""

    destinations: dict[Path, str] = field(default_factory=dict)   # source directory -> sources/... prefix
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

    def copy(self, directory: Path, relative: str, search: list[Path]) -> str:
        """``directory/relative`` and, transitively, the files it includes with quotes (looked up
        beside it, then in ``search``); returns its path in the FMU."""
        directory = directory.resolve()
        target = f"{self.destination(directory)}/{relative}"
        key = f"sources/{target}"
        if key in self.files:
            return target
        path = directory / relative
        content = path.read_bytes()
        self.files[key] = content
        here = path.parent
        for name in included_files(content.decode("utf-8", "replace")):
            for d in [here, *search]:
                if (d / name).is_file():
                    if d.resolve() == here.resolve():
                        rel = (Path(relative).parent / name).as_posix()
                        self.copy(directory, rel, search)
                    else:
                        self.copy(d, name, search)
                    break
        return target

    def include_text(self, text: str, search: list[Path]) -> None:
        """The files the Include code ``text`` includes with quotes, copied (the ones found
        nowhere are left to the compiler, which reports them)."""
        for name in included_files(text):
            for d in search:
                if (d / name).is_file():
                    self.copy(d, name, search)
                    break


def refusal(name: str, function: str, candidates: list[Path], looked: list[Path], platform: str) -> ExportError:
    where = [str(c) for c in candidates] if name in RECIPES else []
    text = (f"function {function}: library {name!r} is found neither as sources"
            + (f" (the files of its recipe in {', '.join(where) or 'no directory'})" if where else
               " (no recipe to build it from sources is known)")
            + f" nor prebuilt for {platform} (looked for {', '.join(map(str, looked)) or 'lib' + name + '.a'}"
            + (")" if looked else " in no LibraryDirectory)"))
    return ExportError(text)
