"""The loader's parse cache: the library's files parsed, then read again from the cache.

Every file of the Modelica Standard Library (``../shared/msl``) is read by a fresh
:class:`fmuexport.loading.loader.Loader` with an empty cache directory (each file
parsed and stored), then by another loader on the same directory (each file
unpickled), ``repeats`` times; CPU time of this process, medians.  The tests check
that the second load parses nothing; what that saves is a number, and it is here.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from bench.common import ROOT, median
from fmuexport.loading.loader import Loader

__all__ = ["measure_parse_cache"]


def _library() -> Path:
    return ROOT.parent / "shared" / "msl"


def _read_all(files: list[str], cache: Path) -> float:
    loader = Loader(cache_dir=cache)
    began = time.process_time()
    for file in files:
        loader.read(file)
    return time.process_time() - began


def measure_parse_cache(work: Path, repeats: int = 3, log=print) -> dict | None:
    library = _library()
    if not (library / "Modelica" / "package.mo").is_file():
        log(f"  parse cache: skipped, the Modelica Standard Library is not at {library}")
        return None
    files = sorted(str(p) for p in library.rglob("*.mo"))
    parsed, cached = [], []
    for repeat in range(repeats):
        cache = work / f"parse_cache_{repeat}"
        parsed.append(_read_all(files, cache))
        cached.append(_read_all(files, cache))
        shutil.rmtree(cache, ignore_errors=True)
        log(f"  parse cache: {len(files)} files parsed in {parsed[-1]:.1f} s, from the cache in {cached[-1]:.1f} s")
    return {"files": len(files), "parsed_cpu_s": median(parsed), "cached_cpu_s": median(cached),
            "ratio": median([c / p for c, p in zip(cached, parsed)]), "repeats": repeats}
