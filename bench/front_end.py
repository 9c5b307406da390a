"""The front end's speed: parsing the library, the parse cache, and a connect() diagram.

*Parsing and the cache*: every file of the Modelica Standard Library (``../shared/msl``)
read by a fresh :class:`fmuexport.loading.loader.Loader` with an empty cache directory
(each file parsed and stored), then by another loader on the same directory (each file
unpickled); CPU time of this process, ``repeats`` times, medians.  The tests check that
the second load parses nothing and that the parser reads every file; how fast is here.

*A diagram*: the chain of 50 first-order blocks wired with connect() that
``tests/test_exporter_connect.py`` checks for linear growth, read (front end and middle)
and its C generated, CPU time.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

from bench.common import ROOT, median
from fmuexport.loading.loader import Loader

__all__ = ["measure_front_end"]

CHAIN = 50


def _library() -> Path:
    return ROOT.parent / "shared" / "msl"


def _read_all(files: list[str], cache: Path) -> float:
    loader = Loader(cache_dir=cache)
    began = time.process_time()
    for file in files:
        loader.read(file)
    return time.process_time() - began


def _parse_cache(work: Path, repeats: int, log) -> dict | None:
    library = _library()
    if not (library / "Modelica" / "package.mo").is_file():
        log(f"  parse cache: skipped, the Modelica Standard Library is not at {library}")
        return None
    files = sorted(str(p) for p in library.rglob("*.mo"))
    size = sum(Path(f).stat().st_size for f in files)
    parsed, cached = [], []
    for repeat in range(repeats):
        cache = work / f"parse_cache_{repeat}"
        parsed.append(_read_all(files, cache))
        cached.append(_read_all(files, cache))
        shutil.rmtree(cache, ignore_errors=True)
        log(f"  parse: {len(files)} files parsed in {parsed[-1]:.1f} s, from the cache in {cached[-1]:.1f} s")
    return {"files": len(files), "bytes": size, "parsed_cpu_s": median(parsed), "cached_cpu_s": median(cached),
            "parse_mb_per_s": size / median(parsed) / 1e6,
            "ratio": median([c / p for c, p in zip(cached, parsed)]), "repeats": repeats}


def _chain(work: Path, repeats: int, log) -> dict:
    from fmuexport.backend.codegen import generate_model
    from fmuexport.export import read_model
    from tests.user_models import chain_package

    package = chain_package(work / "chains", CHAIN)
    seconds = []
    for _ in range(repeats):
        began = time.process_time()
        generate_model(read_model([package], f"UserModels.C{CHAIN}"))
        seconds.append(time.process_time() - began)
    log(f"  a chain of {CHAIN} blocks: front end, middle and C in {median(seconds):.2f} s")
    return {"blocks": CHAIN, "cpu_s": median(seconds), "repeats": repeats}


def measure_front_end(work: Path, repeats: int = 3, log=print) -> dict:
    return {"parse": _parse_cache(work, repeats, log), "chain": _chain(work, repeats, log)}
