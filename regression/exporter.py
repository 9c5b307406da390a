"""One example exported by the compiler's command line, in a child process with a time limit.

    python -m fmuexport export --modelica-path MSL --class Modelica.X.Examples.Y --out DIR --platforms linux64

What happened is an :class:`Export`: ``exported`` (the FMU), ``refused`` (the exporter said
why: the first line of its message, and the ``file.mo:line`` it names), ``crashed`` (a Python
traceback, or a signal), ``timeout``, or ``error`` (the command line itself was rejected, or
the exporter succeeded without writing an FMU).  Paths in messages are made relative to the
library's directory.

The exporter that predates ``--modelica-path`` takes the library as paths
(``export MSL/Modelica MSL/ModelicaServices MSL/Complex.mo --class ...``);
:func:`exporter_interface` asks ``export --help`` which of the two the exporter has, once per run.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from regression.process import Completed, run_command

__all__ = ["EXPORT_STATUSES", "Export", "Exporter", "export_command", "export_example", "exporter_interface",
           "interpret"]

#: what an export can come to
EXPORT_STATUSES = ("exported", "refused", "crashed", "timeout", "error")

_WHERE = re.compile(r"(?P<file>[^\s:'\"()]+\.mo):(?P<line>\d+)(?::(?P<column>\d+))?")
_FRAME = re.compile(r'^\s*File "(?P<file>[^"]+)", line (?P<line>\d+)')
_LOG_CHARS = 4000


@dataclass(frozen=True)
class Exporter:
    """How to call the compiler: ``command`` (``python -m fmuexport``) run in ``cwd``, the
    library's form (``modelica-path`` or ``paths``), the platforms to build."""

    command: tuple[str, ...] = (sys.executable, "-m", "fmuexport")
    cwd: Path | None = None
    interface: str = "modelica-path"
    platforms: tuple[str, ...] = ("linux64",)


@dataclass
class Export:
    """The outcome of one export."""

    status: str
    message: str = ""
    where: str | None = None
    seconds: float = 0.0
    fmu: Path | None = None
    command: list[str] = field(default_factory=list)
    log: str = ""  # the tail of the exporter's standard error
    warnings: list[str] = field(default_factory=list)  # what it warned of on an export (a possibly wrong result)

    @property
    def exported(self) -> bool:
        return self.status == "exported"


def exporter_interface(exporter: Exporter, timeout: float = 60.0) -> str:
    """``modelica-path`` if the exporter's ``export --help`` offers ``--modelica-path``, else
    ``paths``; ``modelica-path`` when the help itself fails (each export then says why)."""
    done = run_command([*exporter.command, "export", "--help"], timeout, cwd=exporter.cwd)
    if done.returncode == 0 and "--modelica-path" not in done.stdout:
        return "paths"
    return "modelica-path"


def export_command(exporter: Exporter, library: Path, class_name: str, out: Path) -> list[str]:
    """The command line that exports ``class_name`` of the library in ``library`` into ``out``."""
    if exporter.interface == "paths":
        where = [str(p) for p in (library / "Modelica", library / "ModelicaServices", library / "Complex.mo")
                 if p.exists()]
    else:
        where = ["--modelica-path", str(library)]
    return [*exporter.command, "export", *where, "--class", class_name, "--out", str(out),
            "--platforms", *exporter.platforms]


def _relative(text: str, library: Path) -> str:
    for prefix in {str(library.resolve()), str(library.absolute()), str(library)}:
        text = text.replace(prefix.rstrip("/") + "/", "")
    return text


def _where(text: str) -> str | None:
    match = _WHERE.search(text)
    return match.group(0) if match else None


def interpret(done: Completed, library: Path, out: Path, timeout: float) -> Export:
    """What a finished exporter command came to."""
    stderr = _relative(done.stderr, library)
    result = Export("error", seconds=done.seconds, command=done.command, log=stderr[-_LOG_CHARS:])
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    if done.timed_out:
        result.status, result.message = "timeout", f"no answer within {timeout:g} s (killed)"
    elif "Traceback (most recent call last)" in stderr:
        frames = [m for m in (_FRAME.match(line) for line in stderr.splitlines()) if m]
        result.status, result.message = "crashed", f"traceback: {lines[-1]}"
        result.where = _where(lines[-1]) or (f"{frames[-1]['file']}:{frames[-1]['line']}" if frames else None)
    elif done.signal_name:
        result.status, result.message = "crashed", f"killed by {done.signal_name}" + (f": {lines[-1]}" if lines else "")
    elif done.returncode != 0:
        if lines and lines[0].startswith("usage:"):
            result.message = f"the exporter rejected its command line: {lines[-1]}"
        elif not lines:
            result.message = f"exit {done.returncode} and no message"
        else:
            first = next((line for line in lines if line.startswith("error:")), lines[0])
            first = first.removeprefix("error:").strip()
            result.status, result.message, result.where = "refused", first, _where(first)
    else:
        printed = [Path(line.strip()) for line in done.stdout.splitlines() if line.strip().endswith(".fmu")]
        fmus = [p for p in printed if p.is_file()] or sorted(out.glob("*.fmu"))
        if len(fmus) >= 1:
            result.status, result.fmu = "exported", fmus[-1]
            result.warnings = [line.removeprefix("warning:").strip() for line in lines if line.startswith("warning:")]
        else:
            result.message = f"exit 0 but no FMU in {out}"
    return result


def export_example(exporter: Exporter, library: Path, class_name: str, out: Path, timeout: float) -> Export:
    """Export ``class_name`` into ``out`` (created) within ``timeout`` seconds."""
    out.mkdir(parents=True, exist_ok=True)
    command = export_command(exporter, library, class_name, out)
    return interpret(run_command(command, timeout, cwd=exporter.cwd), library, out, timeout)
