"""Export one Modelica class as an FMU: front end, middle and back end, in that order.

:func:`read_model` runs the front end and the middle (a class and the libraries it is found in,
to a causalized :class:`~fmuexport.middle.model.Model`); :func:`export_fmu` hands that model to
the back end (:mod:`fmuexport.backend`: C code, model description, binaries, the FMU archive).

Two front ends: ``"new"``, the compiler's own (:mod:`fmuexport.loading`, which finds libraries
on the MODELICAPATH and loads only what the class needs, and :mod:`fmuexport.frontend`), and
``"legacy"``, the one on the ``modelica`` package (:mod:`fmuexport.legacy`) that the HexLow
library's FMUs are still built with until the new one reproduces them.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, loop_warnings
from fmuexport.backend.compiler import Platform
from fmuexport.backend.fmu import generate, write_fmu
from fmuexport.errors import ExportError
from fmuexport.middle.model import Model

__all__ = ["FRONT_ENDS", "Model", "export_fmu", "modelica_path", "read_model"]

FRONT_ENDS = ("new", "legacy")


def modelica_path(given: list[str | Path] | None = None) -> list[Path]:
    """The directories libraries are looked for in: those ``given`` (each may hold several,
    separated by ``os.pathsep``), then those of the ``MODELICAPATH`` environment variable."""
    out: list[Path] = []
    for entry in list(given or []) + [os.environ.get("MODELICAPATH", "")]:
        out += [Path(p) for p in str(entry).split(os.pathsep) if p]
    return out


def read_model(paths: list[Path | str], class_name: str, *, library_path: list[str | Path] | None = None,
               frontend: str = "legacy") -> Model:
    """Flatten and causalize ``class_name``, found in the files or package directories ``paths``
    or on the library path (``library_path`` and ``MODELICAPATH``)."""
    if frontend == "legacy":
        from fmuexport.legacy.frontend import read_model as legacy_read_model  # noqa: PLC0415

        return legacy_read_model([Path(p) for p in paths], class_name)
    if frontend != "new":
        raise ExportError(f"unknown front end {frontend!r} (known: {', '.join(FRONT_ENDS)})")
    from fmuexport.frontend.translate import translate  # noqa: PLC0415 -- the stages load on use
    from fmuexport.loading import Loader  # noqa: PLC0415
    from fmuexport.middle.causalization import model_of  # noqa: PLC0415

    for directory in library_path or []:
        for entry in str(directory).split(os.pathsep):
            if entry and not Path(entry).is_dir():
                raise ExportError(f"{entry}: no such directory (given as a library directory, --modelica-path)")
    loader = Loader([Path(p) for p in paths], modelica_path(library_path))
    flat_class = translate(loader, class_name)
    return model_of(flat_class)


def export_fmu(paths: list[Path | str], class_name: str, output_dir: Path | str,
               identifier: str | None = None, platforms: tuple[Platform, ...] | None = None,
               options: CodegenOptions = DEFAULT_OPTIONS, *, library_path: list[str | Path] | None = None,
               frontend: str = "legacy", fmi_version: int = 2) -> Path:
    """Export ``class_name`` (see :func:`read_model`) to ``output_dir/<identifier>.fmu``, as FMI 2.0
    (``fmi_version`` 2, the default) or FMI 3.0 (3) Model Exchange and Co-Simulation."""
    model = read_model(paths, class_name, library_path=library_path, frontend=frontend)
    identifier = identifier or class_name.rsplit(".", 1)[-1]
    for warning in (*model.warnings, *loop_warnings(model)):  # exported, but not as written: say so
        print(f"warning: {warning}", file=sys.stderr)
    generated = generate(model, identifier, options, fmi_version)
    return write_fmu(generated, Path(output_dir) / f"{identifier}.fmu", platforms)
