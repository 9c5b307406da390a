"""Build the FMUs declared in ``exports.toml``, rebuilding only what changed.

``exports.toml`` is the one place that says which classes become FMUs::

    [library]
    paths = ["modelica/HexLow"]

    [[fmu]]
    class = "HexLow.Plant.Hexacopter"
    name = "Hexacopter"          # optional: the modelIdentifier and file name

    [[system]]                   # the co-simulation system of a monolithic example:
    name = "case1_takeoff"       # fmus/case1_takeoff.ssd wires the FMUs above as the
    example = "HexLow.Examples.Case1Takeoff"   # example wires its blocks

Incremental in two steps.  When neither the library files, the exporter nor the
declaration of an FMU changed since its last build, nothing is read.  Otherwise
the class is flattened and its code generated; only if the generated files
differ from the last build's is it compiled again.  The fingerprints are kept
in ``<out>/.build/``; both include the platforms built (:mod:`fmuexport.backend.compiler`), so that
installing or removing a cross-compiler rebuilds every FMU.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
import json
import sys
import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

from fmuexport.backend.compiler import WIN64, Platform, resolve_platforms
from fmuexport.backend.fmu import Generated, generate, write_fmu
from fmuexport.errors import ExportError
from fmuexport.export import read_model

__all__ = ["BuildResult", "Declaration", "ExportsError", "SystemDeclaration", "build_all", "build_system",
           "read_exports", "read_exports_all", "system_blocks"]

_EXPORTER_DIR = Path(__file__).parent


class ExportsError(ExportError):
    """A bad ``exports.toml``; the message names the file and the key."""


@dataclass(frozen=True)
class Declaration:
    class_name: str
    name: str


@dataclass(frozen=True)
class SystemDeclaration:
    name: str
    example: str


@dataclass(frozen=True)
class BuildResult:
    name: str
    path: Path
    action: str  # "built", "unchanged" or "failed"
    message: str = ""


def read_exports(path: Path) -> tuple[list[Path], list[Declaration]]:
    paths, declarations, _ = read_exports_all(path)
    return paths, declarations


def read_exports_all(path: Path) -> tuple[list[Path], list[Declaration], list[SystemDeclaration]]:
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as error:
        raise ExportsError(f"{path}: {error}") from None
    unknown = set(data) - {"library", "fmu", "system"}
    if unknown:
        raise ExportsError(f"{path}: unknown key {sorted(unknown)[0]!r}")
    library = data.get("library", {})
    if set(library) - {"paths"}:
        raise ExportsError(f"{path}: unknown key library.{sorted(set(library) - {'paths'})[0]}")
    paths = [path.parent / p for p in library.get("paths", [])]
    if not paths:
        raise ExportsError(f"{path}: library.paths must name at least one library")
    declarations: list[Declaration] = []
    for k, entry in enumerate(data.get("fmu", [])):
        extra = set(entry) - {"class", "name"}
        if extra:
            raise ExportsError(f"{path}: unknown key fmu[{k}].{sorted(extra)[0]}")
        if "class" not in entry:
            raise ExportsError(f"{path}: fmu[{k}] has no 'class'")
        cls = entry["class"]
        declarations.append(Declaration(cls, entry.get("name", cls.rsplit(".", 1)[-1])))
    names = [d.name for d in declarations]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate:
        raise ExportsError(f"{path}: two FMUs are named {duplicate!r}")
    systems: list[SystemDeclaration] = []
    for k, entry in enumerate(data.get("system", [])):
        extra = set(entry) - {"name", "example"}
        if extra:
            raise ExportsError(f"{path}: unknown key system[{k}].{sorted(extra)[0]}")
        if "name" not in entry or "example" not in entry:
            raise ExportsError(f"{path}: system[{k}] needs 'name' and 'example'")
        systems.append(SystemDeclaration(entry["name"], entry["example"]))
    return paths, declarations, systems


def system_blocks(declarations: list[Declaration], systems: list[SystemDeclaration]) -> list[Declaration]:
    """The FMUs the systems are made of: every declaration outside the packages of the systems'
    examples (those hold the monolithic closed loops, which no system uses).  A block this misses
    makes :func:`build_system` fail, naming the sub-component that has no FMU."""
    packages = {s.example.rpartition(".")[0] for s in systems}
    return [d for d in declarations if d.class_name.rpartition(".")[0] not in packages]


def _hash_files(files: list[Path], root: Path) -> str:
    """Names relative to ``root`` and contents: the same tree hashes the same from any cwd."""
    digest = hashlib.sha256()
    for f in sorted(files):
        digest.update(f.resolve().relative_to(root.resolve()).as_posix().encode() + b"\0"
                      + f.read_bytes() + b"\0")
    return digest.hexdigest()


def _input_key(library_paths: list[Path], declaration: Declaration, platforms: tuple[Platform, ...],
               fmi_version: int = 2) -> str:
    digest = hashlib.sha256(f"{declaration.class_name}\0{declaration.name}\0".encode())
    if fmi_version != 2:
        digest.update(f"FMI {fmi_version}\0".encode())
    digest.update("\n".join(p.key for p in platforms).encode() + b"\0")
    for root in library_paths:
        files = [p for p in (root.rglob("*") if root.is_dir() else [root])
                 if p.is_file() and p.suffix in (".mo", ".order")]
        digest.update(_hash_files(files, root if root.is_dir() else root.parent).encode())
    exporter = [p for p in _EXPORTER_DIR.rglob("*") if p.is_file() and p.suffix in (".py", ".c", ".h")]
    digest.update(_hash_files(exporter, _EXPORTER_DIR).encode())
    return digest.hexdigest()


def build_one(library_paths: list[Path], declaration: Declaration, out: Path,
              force: bool = False, platforms: tuple[Platform, ...] | None = None,
              fmi_version: int = 2) -> BuildResult:
    platforms = resolve_platforms() if platforms is None else platforms
    fmu = out / f"{declaration.name}.fmu"
    state_file = out / ".build" / f"{declaration.name}.json"
    state = json.loads(state_file.read_text()) if state_file.exists() else {}
    key = _input_key(library_paths, declaration, platforms, fmi_version)
    if not force and fmu.exists() and state.get("input") == key:
        return BuildResult(declaration.name, fmu, "unchanged")
    began = time.perf_counter()
    model = read_model(library_paths, declaration.class_name)
    generated: Generated = generate(model, declaration.name, fmi_version=fmi_version)
    output = generated.fingerprint(platforms)
    if not force and fmu.exists() and state.get("output") == output:
        action = "unchanged"
    else:
        write_fmu(generated, fmu, platforms)
        action = "built"
    state_file.parent.mkdir(parents=True, exist_ok=True)
    state_file.write_text(json.dumps({"input": key, "output": output,
                                      "platforms": [p.name for p in platforms],
                                      "class": declaration.class_name, "guid": generated.guid,
                                      "seconds": time.perf_counter() - began}))
    return BuildResult(declaration.name, fmu, action)


def build_system(library_paths: list[Path], system: SystemDeclaration, fmus: dict[str, Path],
                 out: Path) -> BuildResult:
    """Write ``out/<name>.ssd`` for the example; rewritten only when its content changes."""
    from sspsystem.ssp import write_ssd

    from fmuexport.systems import example_system

    path = out / f"{system.name}.ssd"
    described = example_system(library_paths, system.example, fmus, system.name)
    temporary = path.with_suffix(".ssd.part")
    write_ssd(described, temporary)
    if path.exists() and path.read_bytes() == temporary.read_bytes():
        temporary.unlink()
        return BuildResult(system.name, path, "unchanged")
    temporary.replace(path)
    return BuildResult(system.name, path, "built")


def _build_reporting(library_paths: list[Path], declaration: Declaration, out: Path,
                     force: bool, platforms: tuple[Platform, ...], fmi_version: int = 2) -> BuildResult:
    """build_one, with every failure turned into a result (it runs in a worker process)."""
    try:
        return build_one(library_paths, declaration, out, force, platforms, fmi_version)
    except ExportError as error:
        return BuildResult(declaration.name, out / f"{declaration.name}.fmu", "failed", str(error))
    except Exception as error:  # noqa: BLE001 - a compiler failure is reported per FMU
        return BuildResult(declaration.name, out / f"{declaration.name}.fmu", "failed",
                           f"{type(error).__name__}: {error}")


def _system_reporting(library_paths: list[Path], system: SystemDeclaration, fmus: dict[str, Path],
                      out: Path) -> BuildResult:
    try:
        return build_system(library_paths, system, fmus, out)
    except ExportError as error:
        return BuildResult(system.name, out / f"{system.name}.ssd", "failed", str(error))


def _last_seconds(out: Path, declaration: Declaration) -> float:
    """How long the last build of ``declaration`` took (0 when unknown)."""
    try:
        return float(json.loads((out / ".build" / f"{declaration.name}.json").read_text()).get("seconds", 0))
    except (OSError, ValueError):
        return 0.0


def build_all(exports: Path, out: Path, only: list[str] | None = None, force: bool = False,
              log=print, jobs: int | None = None, systems_only: bool = False,
              platforms: list[str] | None = None, fmi_version: int = 2) -> list[BuildResult]:
    """Build the declared FMUs (``jobs`` at a time, default: one per core), then the systems.

    ``only``: these FMUs, and no systems; ``systems_only``: the FMUs the systems are made of
    (:func:`system_blocks`, not the monolithic examples), and the systems; ``platforms``: the
    binaries' platform names (default: :func:`~fmuexport.backend.compiler.resolve_platforms`, every one
    whose compiler is installed; a named one that is missing raises CompileError); ``fmi_version``
    3: FMI 3.0 FMUs, and no systems (the systems and SSP packages are of the FMI 2.0 FMUs)."""
    library_paths, declarations, systems = read_exports_all(exports)
    chosen = resolve_platforms(platforms)
    if WIN64 not in chosen and not WIN64.available():
        log(f"     note  {WIN64.command()} not found: no win64 binaries "
            f"(apt-get install {WIN64.package}, or make cross-tools as root)")
    if only:
        missing = set(only) - {d.name for d in declarations}
        if missing:
            raise ExportsError(f"{exports}: no FMU named {sorted(missing)[0]!r}")
        declarations = [d for d in declarations if d.name in only]
    elif systems_only:
        declarations = system_blocks(declarations, systems)
    results = []
    workers = max(1, min(jobs or os.cpu_count() or 1, len(declarations)))
    # the slowest last time first, so that it does not start last (declaration order when unknown)
    queue = sorted(declarations, key=lambda d: -_last_seconds(out, d))
    # spawn, not fork: the caller may have threads (pytest, libcosim)
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(_build_reporting, library_paths, d, out, force, chosen, fmi_version): d
                   for d in queue}
        for future in as_completed(futures):
            declaration = futures[future]
            result = future.result()
            log(f"{result.action:>9}  {declaration.name:<24} {declaration.class_name}"
                + (f"\n{result.message}" if result.message else ""))
            results.append(result)
        order = {d.name: k for k, d in enumerate(declarations)}
        results.sort(key=lambda r: order[r.name])
        if only or fmi_version != 2:
            return results
        fmus = {r.name: r.path for r in results if r.action != "failed"}
        # each system flattens its example: independent of the others, so in the pool too
        built = [pool.submit(_system_reporting, library_paths, system, fmus, out) for system in systems]
        for system, future in zip(systems, built):
            result = future.result()
            log(f"{result.action:>9}  {system.name + '.ssd':<24} {system.example}"
                + (f"\n{result.message}" if result.message else ""))
            results.append(result)
    return results


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use: python -m fmuexport build")
