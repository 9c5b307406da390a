"""Export with OpenModelica's ``omc``, the reference exporter, where it is installed.

OpenModelica is not installable on our machines (no Debian package, nothing on
PyPI bundles ``omc``), so this path is optional: it exports the same classes of
``exports.toml`` with ``buildModelFMU(..., version="2.0", fmuType="me_cs")``.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

from fmuexport.build import BuildResult, read_exports
from fmuexport.errors import ExportError

__all__ = ["OmcNotFound", "build_all_omc", "omc_path"]


class OmcNotFound(ExportError):
    """``omc`` is not on PATH."""


def omc_path() -> str:
    found = shutil.which("omc")
    if found is None:
        raise OmcNotFound(
            "OpenModelica's omc is not installed (not on PATH); EXPORTER=omc needs it. "
            "The default exporter (EXPORTER=hexlow) works without it."
        )
    return found


def _script(library_paths: list[Path], class_name: str, name: str) -> str:
    loads = "\n".join(
        f'loadFile("{(p / "package.mo" if p.is_dir() else p).resolve()}"); getErrorString();'
        for p in library_paths
    )
    return (
        f"{loads}\n"
        f'buildModelFMU({class_name}, version="2.0", fmuType="me_cs", fileNamePrefix="{name}");\n'
        "getErrorString();\n"
    )


def build_all_omc(exports: Path, out: Path, log=print) -> list[BuildResult]:
    omc = omc_path()
    library_paths, declarations = read_exports(exports)
    out.mkdir(parents=True, exist_ok=True)
    results = []
    for d in declarations:
        with tempfile.TemporaryDirectory(prefix="omc-") as work:
            script = Path(work) / "export.mos"
            script.write_text(_script(library_paths, d.class_name, d.name))
            run = subprocess.run([omc, str(script)], cwd=work, capture_output=True, text=True)
            produced = Path(work) / f"{d.name}.fmu"
            if run.returncode == 0 and produced.exists():
                shutil.move(produced, out / f"{d.name}.fmu")
                result = BuildResult(d.name, out / f"{d.name}.fmu", "built")
            else:
                result = BuildResult(d.name, out / f"{d.name}.fmu", "failed", run.stdout + run.stderr)
        log(f"{result.action:>9}  {d.name:<24} {d.class_name} (omc)")
        results.append(result)
    return results
