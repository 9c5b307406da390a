"""Recording a run, and writing it: ``results.csv``, ``metrics.json``, ``run.json``.

Values are recorded into one preallocated NumPy array (rows: recorded times,
columns: ``instance.variable``), so recording costs a row copy per recorded
step.  Files are written atomically (to a temporary name, then renamed): a
reader never sees half a file, and a failed run still leaves everything up to
its last good step.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from pyharness.core import CoreUnavailable, csv_rows

__all__ = ["Recorder", "RunResult", "write_atomic", "write_csv", "write_run"]


class Recorder:
    """Rows of ``columns`` at ``capacity`` times at most."""

    def __init__(self, columns: list[str], capacity: int) -> None:
        self.columns = list(columns)
        self.time = np.empty(capacity)
        self.values = np.empty((capacity, len(columns)))
        self.rows = 0

    def record(self, time: float, row: np.ndarray) -> None:
        self.time[self.rows] = time
        self.values[self.rows] = row
        self.rows += 1

    def frame(self) -> pd.DataFrame:
        df = pd.DataFrame(self.values[: self.rows], columns=self.columns)
        df.insert(0, "time", self.time[: self.rows])
        return df


@dataclass
class RunResult:
    """The outcome of a run: its data, and what went wrong if anything did."""

    frame: pd.DataFrame
    status: str  # "completed" or "failed"
    error: str | None = None
    error_time: float | None = None
    error_instance: str | None = None
    error_variable: str | None = None
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "completed"


def _file_mode() -> int:
    """The mode ``open()`` would give a new file: mkstemp's 0600 would hide results from others."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def write_atomic(path: Path, write) -> None:
    """``write(temporary_path)``, then rename onto ``path`` with the mode of a plainly written file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    os.close(fd)
    try:
        write(Path(temporary))
        os.chmod(temporary, _file_mode())
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return _json_safe(value.item())
    if isinstance(value, Path):
        return str(value)
    return value


def write_csv(frame: pd.DataFrame, path: Path, chunk: int = 4096) -> None:
    """``frame.to_csv(path, index=False, float_format="%.17g")``, byte for byte, about 10x faster.

    Every value is written with ``%.17g`` (exact: it reads back as the same
    double): by the compiled core's formatter (:func:`pyharness.core.csv_rows`),
    or without a C compiler a row at a time through one ``%`` of a tuple.  A
    frame with other than float64 columns, or with NaN (pandas writes those as
    empty), goes to pandas itself."""
    columns = [frame[c].to_numpy() for c in frame.columns]
    if any(c.dtype != np.float64 or np.isnan(c).any() for c in columns) or not frame.columns.is_unique:
        frame.to_csv(path, index=False, float_format="%.17g")
        return
    header = io.StringIO()
    csv.writer(header, lineterminator=os.linesep).writerow(frame.columns)  # pandas' header quoting
    with open(path, "wb") as f:
        f.write(header.getvalue().encode("utf-8"))
        for start in range(0, len(frame) if columns else 0, chunk):
            f.write(_rows(np.column_stack([c[start:start + chunk] for c in columns])))


def _rows(block: np.ndarray) -> bytes:
    try:
        return csv_rows(block, os.linesep)
    except CoreUnavailable:
        row = ",".join(["%.17g"] * block.shape[1]) + os.linesep
        return "".join(row % values for values in map(tuple, block.tolist())).encode()


def write_run(result: RunResult, out: Path) -> None:
    """``results.csv``, ``metrics.json`` and ``run.json`` into ``out``."""
    out = Path(out)
    write_atomic(out / "results.csv", lambda p: write_csv(result.frame, p))
    for name, content in (("metrics.json", result.metrics), ("run.json", {
        "status": result.status,
        "error": None if result.ok else {
            "message": result.error, "time": result.error_time,
            "instance": result.error_instance, "variable": result.error_variable,
        },
        **result.info,
    })):
        text = json.dumps(_json_safe(content), indent=2, sort_keys=False) + "\n"
        write_atomic(out / name, lambda p, t=text: p.write_text(t))
