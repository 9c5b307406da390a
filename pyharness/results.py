"""Recording a run, and writing it: ``results.csv``, ``metrics.json``, ``run.json``.

Values are recorded into one preallocated NumPy array (rows: recorded times,
columns: ``instance.variable``), so recording costs a row copy per recorded
step.  :class:`RunWriter` writes a run as it goes, so a run that crashes or is
killed leaves what it computed: ``run.json`` first, with status ``running``;
the rows of ``results.csv`` streamed from the recorder's buffer as they are
recorded, flushed at least every ``flush_interval_s`` of wall time; at the end
``metrics.json`` and ``run.json`` with the final status (``completed``,
``failed``, ``interrupted``), both written atomically (to a temporary name,
then renamed).  A run directory whose ``run.json`` does not say ``completed``
holds a partial run.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from pyharness.core import CoreUnavailable, csv_rows
from pyharness.errors import InputError
from sspsystem.files import write_atomic

__all__ = ["RUN_FILES", "Recorder", "RunResult", "RunWriter", "SharedRecording", "StringRecorder", "check_out",
           "write_csv", "write_run", "write_strings"]

#: the files of a run directory (and ``plots/``, made from them)
RUN_FILES = ("results.csv", "strings.csv", "metrics.json", "run.json")


class Recorder:
    """Rows of ``columns`` at ``capacity`` times at most: an observer of the master's bus.

    :meth:`attach` finds its columns on a bus; :meth:`observe` records the bus's row; the compiled
    engine writes rows into :attr:`time` and :attr:`values` itself and :meth:`commit` s them.  The
    master writes none of its fields."""

    def __init__(self, columns: list[str], capacity: int, buffer: np.ndarray | None = None,
                 live: np.ndarray | None = None) -> None:
        """``buffer`` (``capacity * (len(columns) + 1)`` doubles) and ``live`` (3 int64: step,
        component, rows, which the compiled core keeps up to date) may be shared memory, which
        another process reads after this one died (:mod:`pyharness.isolate`)."""
        self.columns = list(columns)
        if buffer is None:
            self.time = np.empty(capacity)
            self.values = np.empty((capacity, len(columns)))
        else:
            self.time = buffer[:capacity]
            self.values = buffer[capacity:capacity * (len(columns) + 1)].reshape(capacity, len(columns))
        self.live = live
        self.rows = 0
        #: the bus slot of each column (:meth:`attach`)
        self.slots = np.zeros(0, dtype=np.intp)
        #: per column: "f" a double, "i"/"u" the bits of an FMI 3.0 Int64/UInt64 (written as integers)
        self.kinds = ["f"] * len(self.columns)

    def attach(self, signals: list[str], kinds: list[str] | None = None) -> None:
        """Record from a bus of ``signals`` (each column is one of them), whose slots hold ``kinds``
        (:attr:`pyharness.bus.Bus.kinds`; default: doubles)."""
        index = {s: k for k, s in enumerate(signals)}
        missing = [c for c in self.columns if c not in index]
        if missing:
            raise ValueError(f"recorded signals not on the bus: {', '.join(missing)}")
        self.slots = np.array([index[c] for c in self.columns], dtype=np.intp)
        if kinds is not None:
            self.kinds = [kinds[index[c]] for c in self.columns]

    def observe(self, time: float, bus) -> None:
        """The row of ``bus`` (a :class:`~pyharness.bus.Bus`) at ``time``, straight into the buffer."""
        row = self.rows
        self.time[row] = time
        bus.values.take(self.slots, None, self.values[row], "clip")
        self.rows = row + 1

    def commit(self, rows: int) -> None:
        """``rows`` rows are recorded: the compiled engine wrote those past :attr:`rows` itself."""
        self.rows = rows

    @property
    def last_time(self) -> float | None:
        """The time of the last row (None: no row yet)."""
        return float(self.time[self.rows - 1]) if self.rows else None

    def frame(self) -> pd.DataFrame:
        values = self.values[: self.rows]
        if all(k == "f" for k in self.kinds):
            df = pd.DataFrame(values, columns=self.columns)
        else:  # FMI 3.0 Int64/UInt64 columns as the integers their bits are
            df = pd.DataFrame({c: _column(values[:, k], self.kinds[k]) for k, c in enumerate(self.columns)},
                              columns=self.columns)
        df.insert(0, "time", self.time[: self.rows])
        return df


class SharedRecording:
    """A run's recording in the file ``path``, mapped by the child that records and the parent that
    reads it after the child died: 64 bytes of header (``live``: step, component, rows), then the
    recorder's buffer of ``rows`` times and ``rows x columns`` values."""

    HEADER = 64

    def __init__(self, path: Path, rows: int, columns: int, create: bool = False) -> None:
        self.path, self.rows, self.columns = Path(path), rows, columns
        size = self.HEADER + rows * (columns + 1) * 8
        if create:
            with open(path, "r+b") as f:
                f.truncate(size)
        elif os.path.getsize(path) != size:
            raise ValueError(f"{path}: {os.path.getsize(path)} bytes, expected {size}")
        self._map = np.memmap(path, dtype=np.uint8, mode="r+", shape=(size,))
        self.live = self._map[:24].view(np.int64)
        if create:
            self.live[:] = (-1, -1, 0)
        self.buffer = self._map[self.HEADER:].view(np.float64)

    def recorder(self, columns: list[str]) -> Recorder:
        return Recorder(columns, self.rows, self.buffer, self.live)


class StringRecorder:
    """The recorded String signals' rows ``(time, values)``: an observer of the bus's Strings."""

    def __init__(self, signals: list[str]) -> None:
        self.signals = list(signals)
        self.rows: list[tuple[float, list[str]]] = []

    def observe(self, time: float, bus) -> None:
        strings = bus.strings
        self.rows.append((time, [strings.get(s, "") for s in self.signals]))


@dataclass
class RunResult:
    """The outcome of a run: its data, and what went wrong if anything did."""

    frame: pd.DataFrame
    status: str  # "completed", "failed" or "interrupted"
    error: str | None = None
    error_time: float | None = None
    error_instance: str | None = None
    error_variable: str | None = None
    signal: int | None = None  # the signal that interrupted the run
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    #: recorded String signals: (time, values) rows, as written to strings.csv
    strings: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == "completed"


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
    with open(path, "wb") as f:
        f.write(_header(list(frame.columns)))
        for start in range(0, len(frame) if columns else 0, chunk):
            f.write(_rows(np.column_stack([c[start:start + chunk] for c in columns])))


def _column(values: np.ndarray, kind: str) -> np.ndarray:
    """A recorded column as its values: doubles, or the Int64/UInt64 integers whose bits a slot holds."""
    if kind == "f":
        return values
    return np.ascontiguousarray(values).view(np.int64 if kind == "i" else np.uint64)


def _rows(block: np.ndarray, kinds: list[str] | None = None) -> bytes:
    if kinds is not None and any(k != "f" for k in kinds):  # integers exactly, doubles as always
        columns = [_column(block[:, k], kind).tolist() for k, kind in enumerate(kinds)]
        return "".join(",".join(str(v) if kinds[k] != "f" else ("" if v != v else "%.17g" % v)
                                for k, v in enumerate(row)) + os.linesep
                       for row in zip(*columns)).encode()
    if np.isnan(block).any():  # pandas writes NaN as an empty field
        return "".join(",".join("" if v != v else "%.17g" % v for v in values) + os.linesep
                       for values in block.tolist()).encode()
    try:
        return csv_rows(block, os.linesep)
    except CoreUnavailable:
        row = ",".join(["%.17g"] * block.shape[1]) + os.linesep
        return "".join(row % values for values in map(tuple, block.tolist())).encode()


def _header(columns: list[str]) -> bytes:
    header = io.StringIO()
    csv.writer(header, lineterminator=os.linesep).writerow(columns)  # pandas' header quoting
    return header.getvalue().encode("utf-8")


def write_strings(path: Path, signals: list[str], rows: list[tuple[float, list[str]]]) -> None:
    """The recorded String signals as CSV (``time`` as ``%.17g``, then one quoted text per signal),
    at the times of ``results.csv``'s rows; written at once."""
    def write(temporary: Path) -> None:
        with open(temporary, "w", newline="", encoding="utf-8") as f:
            out = csv.writer(f, lineterminator=os.linesep)
            out.writerow(["time", *signals])
            for time, values in rows:
                out.writerow(["%.17g" % time, *values])

    write_atomic(Path(path), write)


def _run_json(result: RunResult) -> dict:
    return {
        "status": result.status,
        "error": None if result.ok else {
            "message": result.error, "time": result.error_time,
            "instance": result.error_instance, "variable": result.error_variable,
        },
        **result.info,
    }


def _write_json(path: Path, content: dict) -> None:
    text = json.dumps(_json_safe(content), indent=2, sort_keys=False) + "\n"
    write_atomic(path, lambda p: p.write_text(text))


def write_run(result: RunResult, out: Path) -> None:
    """``results.csv``, ``metrics.json`` and ``run.json`` into ``out``, each at once."""
    out = Path(out)
    write_atomic(out / "results.csv", lambda p: write_csv(result.frame, p))
    _write_json(out / "metrics.json", result.metrics)
    _write_json(out / "run.json", _run_json(result))


def check_out(out: Path) -> Path:
    """``out`` as a run directory that can be written: made if missing; raises :class:`InputError`
    when it is a file or cannot be written (before the run, not after it)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: is a file, not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=out, prefix=".write-test.")
        os.close(fd)
        os.unlink(probe)
    except OSError as error:
        raise InputError(f"--out {out}: cannot write there: {error.strerror or error}") from None
    return out


class RunWriter:
    """The files of one run in ``out``, written as the run goes (see the module's docstring).

    ``start(info)`` clears an earlier run's files from ``out`` and writes
    ``run.json`` with status ``running``; ``rows(recorder)`` streams the rows
    recorded since the last call, at most once per ``flush_interval_s`` unless
    ``force``; ``finish(result)`` writes the last rows, ``metrics.json`` and the
    final ``run.json``."""

    def __init__(self, out: Path, columns: list[str], flush_interval_s: float = 1.0) -> None:
        self.out = check_out(out)
        self.columns = ["time", *columns]
        self.flush_interval_s = flush_interval_s
        self.written = 0
        self._file = None
        self._last = 0.0

    def start(self, info: dict) -> None:
        self.info = info
        _write_json(self.out / "run.json", {"status": "running", "error": None, **info})
        for name in RUN_FILES[:-1]:
            (self.out / name).unlink(missing_ok=True)
        for png in (self.out / "plots").glob("*.png"):
            png.unlink()
        self._file = open(self.out / "results.csv", "wb")
        self._file.write(_header(self.columns))
        self._file.flush()
        self._last = time.monotonic()

    def rows(self, recorder: Recorder, force: bool = False) -> None:
        if self._file is None or recorder.rows == self.written:
            return
        now = time.monotonic()
        if not force and now - self._last < self.flush_interval_s:
            return
        for start in range(self.written, recorder.rows, 4096):
            stop = min(start + 4096, recorder.rows)
            block = np.column_stack([recorder.time[start:stop], recorder.values[start:stop]])
            self._file.write(_rows(block, ["f", *recorder.kinds]))
        self._file.flush()
        self.written = recorder.rows
        self._last = now

    def finish(self, result: RunResult, recorder: Recorder) -> None:
        try:
            self.rows(recorder, force=True)
            if self._file is not None:
                os.fsync(self._file.fileno())
        finally:
            self.close()
        _write_json(self.out / "metrics.json", result.metrics)
        _write_json(self.out / "run.json", _run_json(result))

    def abandon(self, message: str, time: float, instance: str | None = None) -> None:
        """The run cannot finish (its process ends now): ``run.json`` says ``failed`` with ``message``;
        ``results.csv`` keeps the rows written so far, and there is no ``metrics.json``."""
        self.close()
        _write_json(self.out / "run.json", {
            "status": "failed",
            "error": {"message": message, "time": time, "instance": instance, "variable": None},
            **getattr(self, "info", {})})

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
