"""Compile an FMU's sources into its shared library for each platform whose C compiler is here.

``linux64`` with the system C compiler (``cc``, or ``$CC``) always; ``win64`` with the
mingw-w64 cross-compiler (``x86_64-w64-mingw32-gcc``, Debian ``gcc-mingw-w64-x86-64``, or
``$MINGW_CC``) and ``aarch64-linux`` with ``aarch64-linux-gnu-gcc`` (``gcc-aarch64-linux-gnu``,
or ``$AARCH64_CC``) when they are installed.  ``aarch64-linux`` is not one of FMI 2.0's
platform names (win32, win64, linux32, linux64, darwin32, darwin64): it is an extension, named
as FMI 3.0 names that platform.  ``HEXLOW_PLATFORMS`` (e.g. ``linux64,win64``) asks for a set
explicitly: then a missing compiler is an error, not a note.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import fmpy

from fmuexport.errors import ExportError

__all__ = ["AARCH64_LINUX", "CFLAGS", "LINUX64", "PLATFORMS", "WIN64", "CompileError", "Platform",
           "available_platforms", "compile_binary", "fmi_headers", "resolve_platforms"]

#: Warnings are errors: generated code that warns is a generator bug.  Only the
#: FMI functions are exported (the headers mark them with visibility default).
CFLAGS = (
    "-std=c99", "-O2", "-fno-math-errno", "-fPIC", "-shared",
    "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fvisibility=hidden",
)

#: The same for Windows, where every code is position independent (no -fPIC) and the FMI headers
#: export with __declspec(dllexport).  __USE_MINGW_ANSI_STDIO: mingw's own C99 printf family
#: (``%zu``, ``%.16g`` as on Linux) linked into the DLL, not msvcrt's.
WIN_CFLAGS = (
    "-std=c99", "-O2", "-fno-math-errno", "-shared", "-D__USE_MINGW_ANSI_STDIO=1",
    "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fvisibility=hidden",
)


@dataclass(frozen=True)
class Platform:
    """One ``binaries/<name>/`` directory of an FMU and how its library is compiled."""

    name: str                 # the FMU's binaries/ subdirectory
    compiler: str             # the C compiler's command ...
    compiler_variable: str    # ... unless this environment variable names another
    package: str              # the Debian package that provides it
    suffix: str               # .so or .dll
    flags: tuple[str, ...]
    libraries: tuple[str, ...]
    standard: bool            # one of FMI 2.0's platform names

    def command(self) -> str:
        return os.environ.get(self.compiler_variable, self.compiler)

    def available(self) -> bool:
        return shutil.which(self.command()) is not None

    @property
    def key(self) -> str:
        """What a build of this platform depends on besides the sources (for the build state)."""
        return "\0".join((self.name, self.command(), *self.flags, *self.libraries))


LINUX64 = Platform("linux64", "cc", "CC", "gcc", ".so", CFLAGS, ("-lm",), True)
#: static libgcc: the DLL needs only KERNEL32.dll and msvcrt.dll, present on every Windows
WIN64 = Platform("win64", "x86_64-w64-mingw32-gcc", "MINGW_CC", "gcc-mingw-w64-x86-64", ".dll",
                 WIN_CFLAGS, ("-static-libgcc",), True)
AARCH64_LINUX = Platform("aarch64-linux", "aarch64-linux-gnu-gcc", "AARCH64_CC", "gcc-aarch64-linux-gnu",
                         ".so", CFLAGS, ("-lm",), False)
PLATFORMS = (LINUX64, WIN64, AARCH64_LINUX)


class CompileError(ExportError):
    """The C compiler failed or is missing; the message holds its output."""


def fmi_headers() -> Path:
    """The FMI 2.0 headers, taken from the installed fmpy rather than copied into the repo."""
    path = Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2Functions.h").exists():
        raise CompileError(f"fmpy at {path.parent} ships no fmi2Functions.h")
    return path


def available_platforms() -> tuple[Platform, ...]:
    """linux64, and every cross platform whose compiler is installed."""
    return tuple(p for p in PLATFORMS if p is LINUX64 or p.available())


def resolve_platforms(names: list[str] | tuple[str, ...] | None = None) -> tuple[Platform, ...]:
    """The platforms named (or by ``HEXLOW_PLATFORMS``), else :func:`available_platforms`.

    A named platform whose compiler is missing raises :class:`CompileError` naming the package."""
    if names is None and os.environ.get("HEXLOW_PLATFORMS"):
        names = [n.strip() for n in os.environ["HEXLOW_PLATFORMS"].split(",") if n.strip()]
    if names is None:
        return available_platforms()
    by_name = {p.name: p for p in PLATFORMS}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise CompileError(f"unknown platform {unknown[0]!r} (known: {', '.join(by_name)})")
    chosen = tuple(p for p in PLATFORMS if p.name in names)
    for p in chosen:
        if not p.available():
            raise CompileError(f"{p.name}: C compiler {p.command()!r} not found "
                               f"(apt-get install {p.package}, or make cross-tools as root)")
    return chosen


def compile_binary(sources: Path, c_files: tuple[str, ...], output: Path,
                   platform: Platform = LINUX64, extra: tuple[str, ...] = (),
                   defines: tuple[str, ...] = ()) -> None:
    """``sources/*.c`` -> ``output`` (a .so or .dll), linking only the C library and libm (and
    ``extra``: the objects, archives and include directories of external functions);
    ``defines``: further ``-D`` options (``-DFMI_VERSION=3`` for an FMI 3.0 FMU)."""
    output.parent.mkdir(parents=True, exist_ok=True)
    cc = platform.command()
    if shutil.which(cc) is None:
        variable = platform.compiler_variable
        raise CompileError(f"C compiler {cc!r} for {platform.name} not found (set {variable})")
    command = [
        cc, *platform.flags, *defines, f"-I{fmi_headers()}", f"-I{sources}",
        *(str(sources / f) for f in c_files), *extra, "-o", str(output), *platform.libraries,
    ]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise CompileError(f"{' '.join(command)}\n{result.stdout}{result.stderr}")
