"""Every file of an FMI 3.0 FMU but its binaries (:func:`generate`), and where they go.

The FMU holds ``modelDescription.xml`` (FMI 3.0), ``sources/`` (the framework with
``fmi3Functions.c`` in place of ``fmi2Functions.c``, the generated ``config.h``, ``model.c`` --
the same bytes as in the FMI 2.0 FMU -- and ``fmi3Variables.c``; ``buildDescription.xml``, as
FMI 3.0 describes sources, and a ``CMakeLists.txt``), ``binaries/<FMI 3.0 platform>/`` and
``documentation/``.  The binaries are compiled from the same sources with ``-DFMI_VERSION=3``
(:mod:`fmuexport.backend.fmu` compiles and zips).  The instantiation token is a hash of
everything generated, as the FMI 2.0 GUID is.
"""

from __future__ import annotations

import hashlib
import uuid
import xml.etree.ElementTree as ET
from html import escape

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, generate_config, generate_model
from fmuexport.backend.compiler import CFLAGS
from fmuexport.backend.fmi3.code import SOURCE_FILE, generate_variables
from fmuexport.backend.fmi3.description import has_events, model_description
from fmuexport.backend.fmi3.variables import layout
from fmuexport.backend.functions.native import NativeBuild, cmake_native
from fmuexport.middle.model import Model

__all__ = ["DEFINES", "FRAMEWORK_FILES", "SOURCE_FILES", "generate", "platform_directory"]

#: what the compiler is given besides the platform's flags
DEFINES = ("-DFMI_VERSION=3",)
#: the framework's files in an FMI 3.0 FMU's sources/
FRAMEWORK_FILES = ("fmiTypes.h", "model.h", "cosimulation.h", "fmi3Variables.h", "fmi3Functions.c",
                   "cosimulation.c")
#: the C files compiled into the binary (listed in buildDescription.xml)
SOURCE_FILES = ("fmi3Functions.c", "cosimulation.c", "model.c", SOURCE_FILE)

#: FMI 2.0 platform name (binaries/ of :mod:`fmuexport.backend.compiler`) -> FMI 3.0's
_PLATFORMS = {"linux64": "x86_64-linux", "win64": "x86_64-windows", "aarch64-linux": "aarch64-linux",
              "darwin64": "x86_64-darwin", "win32": "x86-windows", "linux32": "x86-linux"}


def platform_directory(name: str) -> str:
    """The ``binaries/`` directory of an FMI 3.0 FMU for a platform of the compiler
    (``linux64`` -> ``x86_64-linux``, FMI 3.0's ``<architecture>-<system>``)."""
    return _PLATFORMS[name]


def build_description(identifier: str, native: NativeBuild | None = None) -> bytes:
    """``sources/buildDescription.xml``: how an importer compiles the sources (FMI 3.0, 2.5)."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ET.SubElement(root, "BuildConfiguration", modelIdentifier=identifier)
    files = ET.SubElement(configuration, "SourceFileSet", language="C99")
    for name in (*SOURCE_FILES, *(native.source_files if native else ())):
        ET.SubElement(files, "SourceFile", name=name)
    ET.SubElement(files, "PreprocessorDefinition", name="FMI_VERSION", value="3",
                  description="the FMI 3.0 API (the shared framework compiles for FMI 2.0 without it)")
    ET.SubElement(configuration, "Library", name="m", external="true",
                  description="the C math library (libm), where it is separate from the C library")
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _cmakelists(identifier: str, native: NativeBuild | None = None) -> bytes:
    """``sources/CMakeLists.txt``: the binary rebuilt from the sources, without this exporter."""
    options = " ".join(f for f in CFLAGS if f not in ("-fPIC", "-shared", "-Werror") and not f.startswith("-std"))
    sources = " ".join((*SOURCE_FILES, *(native.source_files if native else ())))
    return f"""# Builds binaries/<platform>/{identifier} (FMI 3.0) from these sources, without HexLow's exporter:
#   cmake -S sources -B build -DFMI_HEADERS=<directory with fmi3Functions.h>
#   cmake --build build --target install
# FMI_HEADERS: the FMI 3.0 headers fmi3Functions.h, fmi3FunctionTypes.h, fmi3PlatformTypes.h
# (github.com/modelica/fmi-standard, tag v3.0.2, headers/; or fmpy's c-code directory).
cmake_minimum_required(VERSION 3.13)
project({identifier} C)
set(FMI_HEADERS "" CACHE PATH "directory with the FMI 3.0 headers")
find_path(FMI3_HEADER_DIR fmi3Functions.h HINTS "${{FMI_HEADERS}}" NO_DEFAULT_PATH)
if(NOT FMI3_HEADER_DIR)
  message(FATAL_ERROR "fmi3Functions.h not found: pass -DFMI_HEADERS=<directory with the FMI 3.0 headers>")
endif()
add_library({identifier} SHARED {sources})
target_include_directories({identifier} PRIVATE "${{CMAKE_CURRENT_SOURCE_DIR}}" "${{FMI3_HEADER_DIR}}")
target_compile_definitions({identifier} PRIVATE FMI_VERSION=3)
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
  set(FMI_PLATFORM x86_64-windows)
elseif(APPLE)
  set(FMI_PLATFORM x86_64-darwin)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm64")
  set(FMI_PLATFORM aarch64-linux)
else()
  set(FMI_PLATFORM x86_64-linux)
endif()
install(TARGETS {identifier} LIBRARY DESTINATION "${{CMAKE_CURRENT_SOURCE_DIR}}/../binaries/${{FMI_PLATFORM}}"
        RUNTIME DESTINATION "${{CMAKE_CURRENT_SOURCE_DIR}}/../binaries/${{FMI_PLATFORM}}")
{cmake_native(identifier, native, platform_directory) if native else ""}""".encode()


def _documentation(model: Model, identifier: str, generation_tool: str, events: bool,
                   clocks: int, arrays: int) -> bytes:
    rows = "\n".join(
        f"<tr><td>{escape(v.fmi_name)}</td><td>{v.causality}</td><td>{escape(v.unit)}</td>"
        f"<td>{escape(v.description)}</td></tr>"
        for v in model.variables if v.causality in ("parameter", "input", "output"))
    notes = [f"FMI 3.0, Model Exchange and Co-Simulation; exported from Modelica class "
             f"<code>{escape(model.class_name)}</code> by {escape(generation_tool)}.",
             "Co-Simulation integrates with the adaptive TR-BDF2 at the tolerance of "
             "<code>fmi3EnterInitializationMode</code> (or the fixed-step RK4, parameter "
             "<code>fixedStepSolver</code>)."]
    if events:
        notes.append("Co-Simulation has Event Mode (<code>hasEventMode</code>): instantiated with "
                     "<code>eventModeUsed</code> and <code>earlyReturnAllowed</code>, "
                     "<code>fmi3DoStep</code> returns at each event with "
                     "<code>eventHandlingNeeded</code>; otherwise it handles events itself.")
    if clocks:
        notes.append(f"{clocks} input clock(s), one per <code>sample()</code>: the importer reads "
                     "their interval and first tick with <code>fmi3GetIntervalDecimal</code> and "
                     "<code>fmi3GetShiftDecimal</code> and activates them with "
                     "<code>fmi3SetClock</code> in Event Mode (Co-Simulation needs "
                     "<code>eventModeUsed</code>).")
    if arrays:
        notes.append(f"{arrays} array variable(s) with <code>&lt;Dimension&gt;</code>; the "
                     "table below lists their elements.")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{identifier}</title></head><body>"
            f"<h1>{identifier}</h1><p>{escape(model.description)}</p>"
            + "".join(f"<p>{n}</p>" for n in notes)
            + f"<table><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>{rows}"
              f"</table></body></html>\n").encode()


def generate(model: Model, identifier: str, framework: dict[str, bytes], generation_tool: str,
             options: CodegenOptions = DEFAULT_OPTIONS,
             native: NativeBuild | None = None) -> tuple[str, dict[str, bytes]]:
    """The instantiation token and every file of the FMI 3.0 FMU but its binaries.
    ``framework``: the framework's files by name (those of :data:`FRAMEWORK_FILES`); ``native``:
    the compiled functions' run-time, external code and libraries (:mod:`..functions.native`)."""
    variables = layout(model, options)
    model_c = generate_model(model, options).encode()
    variables_c = generate_variables(model, variables).encode()
    draft = model_description(model, variables, identifier, "", generation_tool, options)
    digest = hashlib.sha256(b"FMI 3.0\0" + draft + model_c + variables_c
                            + generate_config(model, identifier, "", options).encode())
    extra = native.files if native else {}
    for name in sorted(framework):
        digest.update(framework[name])
    for name in sorted(extra):
        digest.update(name.encode() + b"\0" + extra[name])
    token = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=4)) + "}"
    files = {f"sources/{name}": content for name, content in framework.items()}
    files.update(extra)
    files["sources/model.c"] = model_c
    files["sources/config.h"] = generate_config(model, identifier, token, options).encode()
    files[f"sources/{SOURCE_FILE}"] = variables_c
    files["sources/buildDescription.xml"] = build_description(identifier, native)
    files["sources/CMakeLists.txt"] = _cmakelists(identifier, native)
    files["modelDescription.xml"] = model_description(model, variables, identifier, token,
                                                      generation_tool, options)
    files["documentation/index.html"] = _documentation(
        model, identifier, generation_tool, has_events(model, options),
        len(variables.of_kind("clock")), sum(1 for v in variables.variables if v.dims))
    return token, files
