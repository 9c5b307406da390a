"""Export one Modelica class as an FMU: front end, middle and back end, in that order.

:func:`read_model` runs the front end and the middle (a class and the libraries it is found in,
to a causalized :class:`~fmuexport.middle.model.Model`); :func:`export_fmu` hands that model to
the back end (:mod:`fmuexport.backend`: C code, model description, binaries, the FMU archive).
"""

from __future__ import annotations

from pathlib import Path

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions
from fmuexport.backend.compiler import Platform
from fmuexport.backend.fmu import generate, write_fmu
from fmuexport.legacy.frontend import read_model
from fmuexport.middle.model import Model

__all__ = ["Model", "export_fmu", "read_model"]


def export_fmu(paths: list[Path | str], class_name: str, output_dir: Path | str,
               identifier: str | None = None, platforms: tuple[Platform, ...] | None = None,
               options: CodegenOptions = DEFAULT_OPTIONS, fmi_version: int = 2) -> Path:
    """Export ``class_name`` found in ``paths`` to ``output_dir/<identifier>.fmu``, as FMI 2.0
    (``fmi_version`` 2, the default) or FMI 3.0 (3) Model Exchange and Co-Simulation."""
    model = read_model([Path(p) for p in paths], class_name)
    identifier = identifier or class_name.rsplit(".", 1)[-1]
    generated = generate(model, identifier, options, fmi_version)
    return write_fmu(generated, Path(output_dir) / f"{identifier}.fmu", platforms)
