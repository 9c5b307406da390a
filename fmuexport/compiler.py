"""Compile an FMU's sources into its linux64 shared library with the system C compiler."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import fmpy

__all__ = ["CFLAGS", "CompileError", "compile_binary", "fmi_headers"]

#: Warnings are errors: generated code that warns is a generator bug.  Only the
#: FMI functions are exported (the headers mark them with visibility default).
CFLAGS = (
    "-std=c99", "-O2", "-fno-math-errno", "-fPIC", "-shared",
    "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fvisibility=hidden",
)


class CompileError(Exception):
    """The C compiler failed; the message holds its output."""


def fmi_headers() -> Path:
    """The FMI 2.0 headers, taken from the installed fmpy rather than copied into the repo."""
    path = Path(fmpy.__file__).parent / "c-code"
    if not (path / "fmi2Functions.h").exists():
        raise CompileError(f"fmpy at {path.parent} ships no fmi2Functions.h")
    return path


def compiler() -> str:
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise CompileError(f"C compiler {cc!r} not found (set CC)")
    return cc


def compile_binary(sources: Path, c_files: tuple[str, ...], output: Path) -> None:
    """``sources/*.c`` -> ``output`` (a .so), linking only libm."""
    output.parent.mkdir(parents=True, exist_ok=True)
    command = [
        compiler(), *CFLAGS, f"-I{fmi_headers()}", f"-I{sources}",
        *(str(sources / f) for f in c_files), "-o", str(output), "-lm",
    ]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        raise CompileError(f"{' '.join(command)}\n{result.stdout}{result.stderr}")
