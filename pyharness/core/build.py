"""Compiling the core's C units with the system C compiler, once per machine, into a user cache.

Each unit is its own shared library, named by a digest of its sources and flags, so a changed
source is compiled again and two versions never share a file.  Built with the compiler the
exporter uses (``$CC``, else ``cc``).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

from pyharness.errors import HarnessError

__all__ = ["FLAGS", "CoreUnavailable", "compile_library"]

#: -ffp-contract=off: v * factor + offset is not fused into one rounding (the Python engine's bits)
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-D_POSIX_C_SOURCE=199309L",
         "-Wall", "-Wextra", "-Werror")


class CoreUnavailable(HarnessError):
    """No C compiler, or the core failed to build; the Python path is used instead."""


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hexlow"


def compile_library(stem: str, sources: tuple[Path, ...]) -> ctypes.CDLL:
    """``sources`` compiled into one shared library ``<stem>-<digest>.so`` in the cache (made on
    first use) and loaded; raises :class:`CoreUnavailable` without a compiler or when it fails."""
    text = b"".join(s.read_bytes() for s in sources)
    digest = hashlib.sha256(text + " ".join(FLAGS).encode()).hexdigest()[:16]
    library = _cache_dir() / f"{stem}-{digest}.so"
    if not library.exists():
        library.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(dir=library.parent, suffix=".so.part")
        os.close(fd)
        cc = os.environ.get("CC", "cc")
        try:
            run = subprocess.run([cc, *FLAGS, *map(str, sources), "-o", temporary, "-lm"],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                raise CoreUnavailable(f"{cc} failed on {', '.join(map(str, sources))}:\n{run.stderr}")
            os.replace(temporary, library)
        except FileNotFoundError:
            raise CoreUnavailable(f"no C compiler {cc!r}") from None
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
    return ctypes.CDLL(str(library))
