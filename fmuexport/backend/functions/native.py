"""What an FMU with compiled functions adds to its sources and its build.

* the run-time (``functions.h``, ``functions.c``) and ModelicaUtilities (``ModelicaUtilities.h``,
  ``ModelicaUtilities.c``), compiled like the rest of the framework (``-Werror``);
* the code external functions need, copied into ``sources/extern/`` so that it compiles with
  ``sources/`` alone on the include path (:class:`~.libraries.CopiedTree`): the files their
  Include code includes, and the sources of the libraries built from sources
  (:mod:`~fmuexport.backend.functions.libraries`), each compiled through a wrapper
  ``extern/build/<library>-<file>.c`` that sets its defines (FMI 2.0's SourceFiles have no
  per-file options), as third-party code: ``-w`` (warnings are not ours to fix), never
  ``-Werror``; each object file is kept in a cache by the hash of its compiler, flags and the
  text it reads, so an FMU that uses the MSL's tables compiles them once per machine
  (``HEXLOW_OBJECT_CACHE`` names the directory, ``off`` disables it; default
  ``$XDG_CACHE_HOME/hexlow/objects``);
* prebuilt archives (``lib<name>.a``) per platform, copied to ``sources/libraries/<platform>/``.
"""

from __future__ import annotations

import hashlib
import os
import posixpath
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from fmuexport.backend.functions.libraries import (RECIPES, SYSTEM_LIBRARIES, find_archive, find_sources, refusal,
                                                   resolve_includes, source_candidates)
from fmuexport.errors import ExportError

__all__ = ["RUNTIME_FILES", "NativeBuild", "ThirdPartyFile", "compile_third_party", "link_arguments",
           "model_native_build", "native_build"]

FRAMEWORK = Path(__file__).resolve().parents[1] / "framework"
#: the framework files of the run-time: headers, and the C files compiled with the framework's flags
RUNTIME_FILES = ("functions.h", "functions.c", "ModelicaUtilities.h", "ModelicaUtilities.c")
RUNTIME_C_FILES = ("functions.c", "ModelicaUtilities.c")


@dataclass(frozen=True)
class ThirdPartyFile:
    path: str                     # relative to sources/
    defines: tuple[str, ...]
    optimize: bool = True         # False: not optimized (cold code, see libraries.Recipe.unoptimized)


@dataclass(frozen=True)
class NativeBuild:
    """The additions to an FMU's sources and build (paths relative to ``sources/``)."""

    files: dict[str, bytes] = field(default_factory=dict)       # path in the FMU -> content
    c_files: tuple[str, ...] = ()                                # compiled with the framework's flags
    third_party: tuple[ThirdPartyFile, ...] = ()                 # compiled with relaxed flags
    include_dirs: tuple[str, ...] = ()                           # -isystem, for model.c and third party
    archives: dict[str, tuple[str, ...]] = field(default_factory=dict)   # platform -> archives
    libraries: tuple[str, ...] = ()                              # how each library was found, for docs
    missing: dict[str, str] = field(default_factory=dict)        # platform -> why it cannot be built

    @property
    def source_files(self) -> tuple[str, ...]:
        """Every C file compiled, for modelDescription.xml's SourceFiles."""
        return (*self.c_files, *(f.path for f in self.third_party))


def native_build(needs, platforms: tuple[str, ...]) -> NativeBuild:
    """The build additions for the external needs (:class:`~.program.ExternalNeeds`) of a model
    whose code uses compiled functions, for these platform names."""
    files = {f"sources/{name}": (FRAMEWORK / name).read_bytes() for name in RUNTIME_FILES}
    _, tree = resolve_includes(needs.includes, needs.include_directories)
    third_party: list[ThirdPartyFile] = []
    archives: dict[str, list[str]] = {}
    described: list[str] = []
    missing: dict[str, str] = {}
    done: set[str] = set()
    queue = list(needs.libraries)
    while queue:
        name, library_dirs, include_dirs_of, function = queue.pop(0)
        if name in done or name in SYSTEM_LIBRARIES:
            continue
        done.add(name)
        candidates = source_candidates(library_dirs, include_dirs_of)
        directory = find_sources(name, candidates)
        if directory is not None:
            recipe = RECIPES[name]
            per_file = dict(recipe.file_defines)
            search = [directory / i for i in recipe.include]
            for f in recipe.files:
                path = tree.copy(directory, f, search)
                third_party.append(_wrapped(files, name, path, (*recipe.defines, *per_file.get(f, ())),
                                            f not in recipe.unoptimized))
            described.append(f"{name}: from sources in {directory}")
            queue += [(n, library_dirs, (str(directory),), f"{function} (through {name})") for n in recipe.needs]
            continue
        found_any = False
        for platform in platforms:
            archive, looked = find_archive(name, library_dirs, platform)
            if archive is None:
                missing.setdefault(platform, str(refusal(name, function, candidates, looked, platform)))
                continue
            found_any = True
            target = f"libraries/{platform}/lib{name}.a"
            files[f"sources/{target}"] = archive.read_bytes()
            archives.setdefault(platform, []).append(target)
        if not found_any:   # nowhere, for no platform: refused now
            raise ExportError(missing[platforms[0]] if platforms else f"library {name!r} not found")
        described.append(f"{name}: prebuilt (lib{name}.a) from {', '.join(library_dirs)}")
    files.update(tree.files)
    return NativeBuild(files, RUNTIME_C_FILES, tuple(third_party), (),
                       {p: tuple(a) for p, a in archives.items()}, tuple(described), missing)


def _wrapped(files: dict[str, bytes], library: str, path: str, defines: tuple[str, ...],
             optimize: bool) -> ThirdPartyFile:
    """``extern/build/<library>-<file>.c``: ``path`` with the defines its library is built with
    (Modelica/Resources/BuildProjects), so that compiling the FMU's SourceFiles needs no
    per-file option (FMI 2.0 has none)."""
    stem = posixpath.basename(path)
    wrapper = f"extern/build/{library}-{stem}"
    lines = [f"/* {path} of {library}, as its build project compiles it (fmuexport) */"]
    if not optimize:   # cold code that optimizing takes long over, whoever builds it
        lines += ["#if defined(__GNUC__) && !defined(__clang__)", '#pragma GCC optimize ("O0")',
                  "#elif defined(_MSC_VER)", '#pragma optimize("", off)', "#endif"]
    for d in defines:
        name, _, value = d.partition("=")
        lines += [f"#ifndef {name}", f"#define {name} {value or 1}", "#endif"]
    lines += ["#if !defined(_MSC_VER) && !defined(HAVE_UNISTD_H)", "#define HAVE_UNISTD_H 1", "#endif",
              f'#include "{posixpath.relpath(path, "extern/build")}"', ""]
    files[f"sources/{wrapper}"] = "\n".join(lines).encode()
    return ThirdPartyFile(wrapper, defines, optimize)


def model_native_build(model, options) -> NativeBuild | None:
    """The build additions of ``model`` (None when it calls no compiled function), computed once
    per model and code generation options, after its code is generated."""
    from fmuexport.backend.codegen import generate_model
    from fmuexport.backend.compiler import PLATFORMS
    from fmuexport.backend.functions.modelcalls import model_functions

    cache = model.__dict__.setdefault("_native_build", {})
    if options not in cache:
        if not (model.flat_functions or model.external_objects):
            cache[options] = None
        else:
            generate_model(model, options)
            functions = model_functions(model, options)
            cache[options] = (native_build(functions.program.needs(), tuple(p.name for p in PLATFORMS))
                              if functions.active else None)
    return cache[options]


# -- compiling third-party code --------------------------------------------------------------


def _cache_directory() -> Path | None:
    configured = os.environ.get("HEXLOW_OBJECT_CACHE")
    if configured == "off":
        return None
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hexlow" / "objects"


_VERSIONS: dict[str, str] = {}


def _compiler_version(cc: str) -> str:
    if cc not in _VERSIONS:
        result = subprocess.run([cc, "--version"], capture_output=True, text=True, check=False)
        _VERSIONS[cc] = result.stdout + result.stderr
    return _VERSIONS[cc]


def third_party_flags(platform) -> list[str]:
    """The platform's flags without what makes warnings errors or demands strict C99 (the
    MSL's code is written for the compilers' defaults, POSIX functions included)."""
    dropped = {"-Werror", "-Wpedantic", "-Wall", "-Wextra", "-shared", "-fno-math-errno"}
    flags = [f for f in platform.flags if f not in dropped and not f.startswith("-std=")]
    flags.append("-w")
    return flags


def compile_third_party(sources: Path, native: NativeBuild, platform, work: Path) -> list[Path]:
    """Object files of ``native``'s third-party code for ``platform`` (from the cache where the
    same compiler, flags and text made them before)."""
    cc = platform.command()
    flags = third_party_flags(platform)
    cache = _cache_directory()
    # what the objects may read: every copied file (a change in any of them makes every object again)
    texts = hashlib.sha256()
    for name in sorted(native.files):
        if name.startswith("sources/extern/"):
            texts.update(name.encode() + b"\0" + native.files[name] + b"\0")
    objects = []
    work.mkdir(parents=True, exist_ok=True)
    for k, f in enumerate(native.third_party):
        # in sources/, which is on the include path as for any FMI build (<zlib.h> is there)
        command = [cc, *flags, "-I.", "-c", f.path]
        key = hashlib.sha256("\0".join([platform.name, _compiler_version(cc), *command[1:]]).encode())
        key.update(texts.digest())
        target = work / f"{k:03d}-{posixpath.basename(f.path)[:-2]}.o"
        cached = cache / platform.name / f"{key.hexdigest()}.o" if cache else None
        if cached is not None and cached.is_file():
            shutil.copyfile(cached, target)
        else:
            result = subprocess.run([*command, "-o", str(target)], capture_output=True, text=True, check=False,
                                    cwd=sources)
            if result.returncode != 0:
                raise ExportError(f"{platform.name}: compiling {f.path} failed:\n{' '.join(command)}\n"
                                  f"{result.stdout}{result.stderr}")
            if cached is not None:
                cached.parent.mkdir(parents=True, exist_ok=True)
                fd, partial = tempfile.mkstemp(dir=cached.parent, suffix=".part")
                os.close(fd)
                shutil.copyfile(target, partial)
                os.replace(partial, cached)   # atomic: concurrent builds never read half a file
        objects.append(target)
    return objects


def link_arguments(sources: Path, native: NativeBuild, platform, work: Path) -> list[str]:
    """What the compile command of ``platform``'s binary adds for ``native``: the third-party
    objects, the archives; on Linux ``--no-undefined``, so that a missing symbol fails the build,
    not the importer's dlopen.  A platform a library was not found for is refused here."""
    if platform.name in native.missing:
        raise ExportError(native.missing[platform.name])
    args = [str(o) for o in compile_third_party(sources, native, platform, work)]
    args += [str(sources / a) for a in native.archives.get(platform.name, ())]
    if platform.name != "win64":
        args.append("-Wl,--no-undefined")
    return args


def cmake_native(identifier: str, native: NativeBuild, platform_name=lambda name: name) -> str:
    """The CMake lines of external code: the third-party files' relaxed warnings, the prebuilt
    archives of the platform (``platform_name``: the compiler's platform name -> the FMI_PLATFORM
    the CMakeLists sets, FMI 3.0's names in an FMI 3.0 FMU)."""
    lines = ["# external functions: their code and libraries (fmuexport.backend.functions.native); the",
             "# third-party files (extern/build/*.c set their own defines) without warnings"]
    if native.third_party:   # written for the compilers' defaults (POSIX functions), not strict C99
        files = " ".join(f.path for f in native.third_party)
        lines += ['if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")',
                  f'  set_source_files_properties({files} PROPERTIES COMPILE_OPTIONS "-w;-std=gnu11")',
                  "else()",
                  f'  set_source_files_properties({files} PROPERTIES COMPILE_OPTIONS "-w")',
                  "endif()"]
    for platform, archives in sorted(native.archives.items()):
        paths = " ".join(f'"${{CMAKE_CURRENT_SOURCE_DIR}}/{a}"' for a in archives)
        lines.append(f'if(FMI_PLATFORM STREQUAL "{platform_name(platform)}")')
        lines.append(f"  target_link_libraries({identifier} PRIVATE {paths})")
        lines.append("endif()")
    return "\n".join(lines) + "\n"
