"""Package a :class:`~fmuexport.middle.model.Model` as an FMI 2.0 FMU (Model Exchange and Co-Simulation).

The FMU holds ``modelDescription.xml``, ``sources/`` (the framework, the
generated ``config.h`` and ``model.c``, a ``CMakeLists.txt`` that rebuilds the
binary without the exporter), ``binaries/linux64/<id>.so`` (and
``binaries/win64/<id>.dll``, ``binaries/aarch64-linux/<id>.so`` where their cross-compilers are
installed, see :mod:`fmuexport.backend.compiler`) and ``documentation/``.  Its GUID is a hash of
everything generated, so it changes exactly when the model does (not with the platforms: every
binary is compiled from the same sources).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path

from fmuexport.backend.functions.native import NativeBuild, cmake_native, link_arguments, model_native_build

from fmuexport import __version__
from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, generate_config, generate_model
from fmuexport.backend.compiler import CFLAGS, LINUX64, Platform, compile_binary, resolve_platforms
from fmuexport.backend.description import SOURCE_FILES, model_description
from fmuexport.errors import ExportError
from fmuexport.middle.model import Model

__all__ = ["FRAMEWORK", "GENERATION_TOOL", "Generated", "generate", "write_fmu"]

FRAMEWORK = Path(__file__).parent / "framework"
_FRAMEWORK_FILES = ("model.h", "cosimulation.h", "fmi2Functions.c", "cosimulation.c")
GENERATION_TOOL = f"HexLow fmuexport {__version__}"


@dataclass(frozen=True)
class Generated:
    """Everything an FMU is made of, before compiling."""

    identifier: str
    guid: str
    files: dict[str, bytes]  # path inside the FMU -> content (sources and XML)
    native: NativeBuild | None = None  # compiled functions: the run-time, external code, libraries
    fmi_version: int = 2     # 3: an FMI 3.0 FMU (fmuexport.backend.fmi3); guid is its instantiationToken

    def fingerprint(self, platforms: tuple[Platform, ...] = (LINUX64,)) -> str:
        """Of the files and of how they are compiled: the same exactly when the FMU would be."""
        digest = hashlib.sha256("\n".join(p.key for p in platforms).encode())
        for name in sorted(self.files):
            digest.update(name.encode() + b"\0" + self.files[name] + b"\0")
        return digest.hexdigest()


def _documentation(model: Model, identifier: str) -> bytes:
    rows = "\n".join(
        f"<tr><td>{v.fmi_name}</td><td>{v.causality}</td><td>{v.unit}</td><td>{v.description}</td></tr>"
        for v in model.variables
        if v.causality in ("parameter", "input", "output")
    )
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{identifier}</title></head><body>"
        f"<h1>{identifier}</h1><p>{model.description}</p><p>Exported from Modelica class "
        f"<code>{model.class_name}</code> by {GENERATION_TOOL}. Co-Simulation integrates with "
        f"fixed-step RK4 at the parameter <code>internalStepSize</code> "
        f"(default {model.by_name['internalStepSize'].start} s).</p>"
        f"<table><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>{rows}"
        f"</table></body></html>\n"
    ).encode()


def _cmakelists(identifier: str, native: NativeBuild | None = None) -> bytes:
    """``sources/CMakeLists.txt``: the binary rebuilt from the sources, without this exporter."""
    options = " ".join(f for f in CFLAGS if f not in ("-fPIC", "-shared", "-Werror") and not f.startswith("-std"))
    sources = " ".join((*SOURCE_FILES, *(native.source_files if native else ())))
    return f"""# Builds binaries/<platform>/{identifier} from these sources, without HexLow's exporter:
#   cmake -S sources -B build -DFMI_HEADERS=<directory with fmi2Functions.h>
#   cmake --build build --target install
# FMI_HEADERS: the FMI 2.0 headers fmi2Functions.h, fmi2FunctionTypes.h, fmi2TypesPlatform.h
# (github.com/modelica/fmi-standard, tag v2.0.4, headers/; or fmpy's c-code directory).
cmake_minimum_required(VERSION 3.13)
project({identifier} C)
set(FMI_HEADERS "" CACHE PATH "directory with the FMI 2.0 headers")
find_path(FMI2_HEADER_DIR fmi2Functions.h HINTS "${{FMI_HEADERS}}" NO_DEFAULT_PATH)
if(NOT FMI2_HEADER_DIR)
  message(FATAL_ERROR "fmi2Functions.h not found: pass -DFMI_HEADERS=<directory with the FMI 2.0 headers>")
endif()
add_library({identifier} SHARED {sources})
target_include_directories({identifier} PRIVATE "${{CMAKE_CURRENT_SOURCE_DIR}}" "${{FMI2_HEADER_DIR}}")
set_target_properties({identifier} PROPERTIES PREFIX "" C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF C_VISIBILITY_PRESET hidden)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options({identifier} PRIVATE {options})   # as fmuexport compiles
endif()
if(UNIX)
  target_link_libraries({identifier} PRIVATE m)
endif()
if(MINGW)   # mingw's C99 printf (%zu), and no libgcc DLL to ship
  target_compile_definitions({identifier} PRIVATE __USE_MINGW_ANSI_STDIO=1)
  target_link_options({identifier} PRIVATE -static-libgcc)
endif()
if(WIN32)
  set(FMI_PLATFORM win64)
elseif(APPLE)
  set(FMI_PLATFORM darwin64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(FMI_PLATFORM aarch64-linux)   # outside FMI 2.0's platform names (FMI 3.0's name)
else()
  set(FMI_PLATFORM linux64)
endif()
install(TARGETS {identifier} LIBRARY DESTINATION "${{CMAKE_CURRENT_SOURCE_DIR}}/../binaries/${{FMI_PLATFORM}}"
        RUNTIME DESTINATION "${{CMAKE_CURRENT_SOURCE_DIR}}/../binaries/${{FMI_PLATFORM}}")
{cmake_native(identifier, native) if native else ""}""".encode()


def generate(model: Model, identifier: str, options: CodegenOptions = DEFAULT_OPTIONS,
             fmi_version: int = 2) -> Generated:
    """Every file of the FMU but its binaries; the code is generated once (see codegen._generated).
    ``fmi_version`` 3: an FMI 3.0 FMU of the same model code (:mod:`fmuexport.backend.fmi3`)."""
    if fmi_version == 3:
        from fmuexport.backend import fmi3

        framework3 = {name: (FRAMEWORK / name).read_bytes() for name in fmi3.fmu.FRAMEWORK_FILES}
        native = model_native_build(model, options)
        token, files = fmi3.generate(model, identifier, framework3, GENERATION_TOOL, options, native)
        return Generated(identifier, token, files, native, fmi_version=3)
    if fmi_version != 2:
        raise ExportError(f"FMI version {fmi_version!r}: the exporter writes FMI 2.0 and 3.0 (2 or 3)")
    framework = {f"sources/{name}": (FRAMEWORK / name).read_bytes() for name in _FRAMEWORK_FILES}
    model_c = generate_model(model, options).encode()
    native = model_native_build(model, options)
    if native is not None:
        framework.update(native.files)
    # the GUID hashes everything generated, written with a placeholder GUID
    draft = model_description(model, identifier, "", GENERATION_TOOL, options)
    digest = hashlib.sha256(draft + model_c + generate_config(model, identifier, "", options).encode())
    for name in sorted(framework):
        digest.update(framework[name])
    guid = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=4)) + "}"
    files = dict(framework)
    files["sources/model.c"] = model_c
    files["sources/config.h"] = generate_config(model, identifier, guid, options).encode()
    files["modelDescription.xml"] = model_description(model, identifier, guid, GENERATION_TOOL, options)
    files["documentation/index.html"] = _documentation(model, identifier)
    files["sources/CMakeLists.txt"] = _cmakelists(identifier, native)
    return Generated(identifier, guid, files, native)


def write_fmu(generated: Generated, path: Path, platforms: tuple[Platform, ...] | None = None) -> Path:
    """Compile ``generated`` for each platform (default :func:`~fmuexport.backend.compiler.resolve_platforms`)
    and zip it into ``path``, atomically (no half-written FMU)."""
    platforms = resolve_platforms() if platforms is None else platforms
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="fmuexport-") as work, \
            tempfile.TemporaryDirectory(prefix="fmuexport-objects-") as objects_work:
        root = Path(work)
        for name, content in generated.files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_bytes(content)
        native = generated.native
        c_files, defines, directory = SOURCE_FILES, (), lambda p: p.name
        if generated.fmi_version == 3:
            from fmuexport.backend import fmi3

            c_files, defines, directory = fmi3.fmu.SOURCE_FILES, fmi3.fmu.DEFINES, \
                lambda p: fmi3.platform_directory(p.name)
        for platform in platforms:
            binary = root / "binaries" / directory(platform) / f"{generated.identifier}{platform.suffix}"
            extra = ()
            if native is not None:
                objects = Path(objects_work) / platform.name
                extra = tuple(link_arguments(root / "sources", native, platform, objects))
            compile_binary(root / "sources", (*c_files, *(native.c_files if native else ())), binary,
                           platform, extra, defines)
        fd, temporary = tempfile.mkstemp(dir=path.parent, suffix=".fmu.part")
        os.close(fd)
        try:
            with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as archive:
                for file in sorted(p for p in root.rglob("*") if p.is_file()):
                    archive.write(file, file.relative_to(root).as_posix())
            umask = os.umask(0)   # mkstemp's 0600 would make the FMU unreadable to others
            os.umask(umask)
            os.chmod(temporary, 0o666 & ~umask)
            os.replace(temporary, path)
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
    return path
