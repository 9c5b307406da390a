"""Regression against reference results: tolerance tubes in the manner of csv-compare.

    python -m pyharness compare RESULTS.csv REFERENCE.csv [--signals S ...] [--out DIR]
                                [--rtol R] [--atol A] [--time-tol T]

A result passes when, at every one of its times ``t`` within the reference's span,
its value lies in the *tube* around the reference::

    lower(t) = min { y_ref(s) : |s - t| <= dt } - dy
    upper(t) = max { y_ref(s) : |s - t| <= dt } + dy

where ``y_ref`` is the reference linearly interpolated between its rows (so the
min/max over the window is exact: it is taken at the window's ends and at the
reference's rows inside it), ``dy = atol + rtol * range(y_ref)`` (the range over
the whole reference; its largest magnitude if it is constant) and ``dt`` the time
tolerance.  This is the envelope of rectangles of half-width ``dt`` and half-height
``dy`` around every point of the reference, the csv-compare construction: where
the reference is flat the tube is ``2 dy`` high, where it is steep (an event, a
discontinuity) the tube widens to everything the reference passes through within
``dt``, so the same jump one recording step earlier or later is inside the tube,
while a drift, which moves the result away where the reference is flat, is not.

Defaults: ``rtol = 2e-3`` (csv-compare's default tolerance), ``atol = 1e-9``,
``dt`` = 2 recording intervals of the results (a shift of one step passes with a
margin for rounding of the times).  The results must cover the reference's span.  An empty cell in the reference means
"no row of this signal here" (a decimated reference keeps each signal's own rows).

:func:`compare_files` writes ``compare.json`` (the verdict, per signal: points
outside the tube, first failure time, largest excess and difference) and a PNG of
each failing signal with its tube.  :func:`decimate` thins a reference to the rows
a piecewise-linear curve needs to stay within a fraction of the tube of the full one
(how ``make references`` keeps the repository's references small).
"""

from __future__ import annotations

import fnmatch
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from pyharness.errors import InputError
from sspsystem.files import write_atomic

__all__ = ["SignalVerdict", "Tolerance", "Verdict", "compare_files", "compare_frames", "decimate",
           "read_table", "tube", "tube_height"]


@dataclass(frozen=True)
class Tolerance:
    """The tube's size: ``dy = atol + rtol * range(reference)``; ``time_tol`` [s] the half-width
    in time (None: 2 recording intervals of the results)."""

    rtol: float = 2e-3
    atol: float = 1e-9
    time_tol: float | None = None

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "time_tol"):
            value = getattr(self, name)
            if value is not None and (not math.isfinite(value) or value < 0):
                raise InputError(f"compare: {name} must be a finite number >= 0, got {value!r}")


@dataclass
class SignalVerdict:
    """One signal's comparison."""

    signal: str
    passed: bool
    points: int = 0
    failed_points: int = 0
    first_failure_time: float | None = None
    max_excess: float = 0.0  # how far the result leaves the tube, at worst
    max_excess_time: float | None = None
    max_difference: float = 0.0  # |result - reference| at the same time, at worst
    max_difference_time: float | None = None
    tube_height: float = 0.0  # dy
    time_tolerance: float = 0.0  # dt
    reason: str = ""
    plot: str | None = None
    seconds: float = 0.0  # the comparison's time

    def summary(self) -> str:
        if self.reason:
            return self.reason
        if self.passed:
            return (f"inside the tube at {self.points} points (max |diff| {self.max_difference:.4g} "
                    f"at t = {self.max_difference_time:.6g} s, tube +/-{self.tube_height:.4g})")
        return (f"{self.failed_points} of {self.points} points outside the tube (+/-{self.tube_height:.4g}, "
                f"dt {self.time_tolerance:.4g} s), first at t = {self.first_failure_time:.6g} s; "
                f"worst {self.max_excess:.4g} outside at t = {self.max_excess_time:.6g} s; "
                f"max |diff| {self.max_difference:.4g}")


@dataclass
class Verdict:
    """The comparison of a results table with a reference: passed if every signal passed."""

    results: str
    reference: str
    tolerance: Tolerance
    signals: list[SignalVerdict] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(s.passed for s in self.signals)

    @property
    def failed(self) -> list[SignalVerdict]:
        return [s for s in self.signals if not s.passed]

    def as_dict(self) -> dict:
        return {"verdict": "pass" if self.passed else "fail", "results": self.results,
                "reference": self.reference, "tolerance": asdict(self.tolerance),
                "failed": [s.signal for s in self.failed],
                "signals": {s.signal: asdict(s) for s in self.signals}}


def read_table(path: Path | str) -> pd.DataFrame:
    """A CSV with a ``time`` column, increasing; :class:`InputError` names the file."""
    path = Path(path)
    try:
        frame = pd.read_csv(path)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, ValueError, pd.errors.ParserError) as error:
        raise InputError(f"{path}: not a readable CSV ({error})") from None
    if "time" not in frame:
        raise InputError(f"{path}: no 'time' column")
    t = frame["time"].to_numpy(dtype=float)
    if t.size < 2 or not np.all(np.diff(t) >= 0) or not np.all(np.isfinite(t)):
        raise InputError(f"{path}: 'time' must hold at least two finite, non-decreasing values")
    return frame


def tube_height(y_ref: np.ndarray, tolerance: Tolerance) -> float:
    """``atol + rtol * scale``: scale is the reference's range, or its largest magnitude if constant."""
    finite = y_ref[np.isfinite(y_ref)]
    if not finite.size:
        return tolerance.atol
    scale = float(np.ptp(finite)) or float(np.max(np.abs(finite)))
    return tolerance.atol + tolerance.rtol * scale


def _sparse_table(y: np.ndarray, op) -> list[np.ndarray]:
    """``levels[k][i] = op(y[i : i + 2**k])``: range minima/maxima in O(1) per query."""
    levels, width = [y], 1
    while 2 * width <= len(y):
        previous = levels[-1]
        levels.append(op(previous[:-width], previous[width:]))
        width *= 2
    return levels


def _range_query(levels: list[np.ndarray], i0: np.ndarray, i1: np.ndarray, op, empty: float) -> np.ndarray:
    """``op(y[i0:i1])`` for each pair (``empty`` where i1 <= i0)."""
    out = np.full(i0.shape, empty)
    length = i1 - i0
    some = length > 0
    k = np.zeros(i0.shape, dtype=int)
    k[some] = np.floor(np.log2(length[some])).astype(int)
    for level in np.unique(k[some]):
        sel = some & (k == level)
        table = levels[level]
        out[sel] = op(table[i0[sel]], table[i1[sel] - (1 << level)])
    return out


def tube(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, dt: float, dy: float) -> tuple[np.ndarray, np.ndarray]:
    """The tube's lower and upper bounds at times ``t``: the min and max of the piecewise-linear
    reference over ``[t - dt, t + dt]`` (clipped to its span), minus and plus ``dy``."""
    a = np.clip(t - dt, t_ref[0], t_ref[-1])
    b = np.clip(t + dt, t_ref[0], t_ref[-1])
    ya, yb = np.interp(a, t_ref, y_ref), np.interp(b, t_ref, y_ref)
    i0 = np.searchsorted(t_ref, a, side="right")  # the reference's rows strictly inside (a, b)
    i1 = np.searchsorted(t_ref, b, side="left")
    inner_lo = _range_query(_sparse_table(y_ref, np.minimum), i0, i1, np.minimum, np.inf)
    inner_hi = _range_query(_sparse_table(y_ref, np.maximum), i0, i1, np.maximum, -np.inf)
    lo = np.minimum(np.minimum(ya, yb), inner_lo)
    hi = np.maximum(np.maximum(ya, yb), inner_hi)
    return lo - dy, hi + dy


def _compare_signal(signal: str, t: np.ndarray, y: np.ndarray, t_ref: np.ndarray, y_ref: np.ndarray,
                    tolerance: Tolerance, dt: float) -> tuple[SignalVerdict, dict]:
    dy = tube_height(y_ref, tolerance)
    verdict = SignalVerdict(signal, True, tube_height=dy, time_tolerance=dt)
    inside = (t >= t_ref[0] - 1e-9 * max(1.0, abs(t_ref[0]))) & (t <= t_ref[-1] * (1 + 1e-12) + 1e-12)
    t, y = t[inside], y[inside]
    lower, upper = tube(t_ref, y_ref, t, dt, dy)
    excess = np.maximum(lower - y, y - upper)
    excess[~np.isfinite(y)] = np.inf
    difference = np.abs(y - np.interp(t, t_ref, y_ref))
    difference[~np.isfinite(y)] = np.inf
    bad = np.flatnonzero(excess > 0)
    verdict.points = int(t.size)
    verdict.failed_points = int(bad.size)
    k = int(np.argmax(difference))
    verdict.max_difference, verdict.max_difference_time = float(difference[k]), float(t[k])
    if bad.size:
        verdict.passed = False
        worst = int(np.argmax(excess))
        verdict.first_failure_time = float(t[bad[0]])
        verdict.max_excess, verdict.max_excess_time = float(excess[worst]), float(t[worst])
    return verdict, {"t": t, "y": y, "lower": lower, "upper": upper, "bad": bad}


def _signals(results: pd.DataFrame, reference: pd.DataFrame, patterns: list[str] | None,
             results_name: str, reference_name: str) -> list[str]:
    available = [c for c in reference.columns if c != "time"]
    if not patterns:
        if not available:
            raise InputError(f"{reference_name}: no signal besides 'time'")
        return available
    chosen: list[str] = []
    for pattern in patterns:
        matched = [c for c in available if fnmatch.fnmatchcase(c, pattern)]
        if not matched:
            where = f"{reference_name}" + ("" if pattern not in results else f" (it is in {results_name})")
            raise InputError(f"--signals: {pattern!r} is not a signal of {where}")
        chosen += [c for c in matched if c not in chosen]
    return chosen


def compare_frames(results: pd.DataFrame, reference: pd.DataFrame, signals: list[str] | None = None,
                   tolerance: Tolerance = Tolerance(), results_name: str = "results",
                   reference_name: str = "reference") -> tuple[Verdict, dict[str, dict]]:
    """Compare ``results`` with ``reference`` (DataFrames with ``time``) on ``signals`` (names or
    glob patterns of the reference's columns; None: all of them).  Returns the verdict and, per
    compared signal, the arrays a plot needs.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> ref = pd.DataFrame({"time": t, "x": np.where(t < 0.5, 0.0, 1.0)})
    >>> late = pd.DataFrame({"time": t, "x": np.where(t < 0.51, 0.0, 1.0)})  # the jump one step later
    >>> compare_frames(late, ref)[0].passed
    True
    >>> compare_frames(late.assign(x=late["x"] * 1.02), ref)[0].passed   # a 2 % gain
    False
    """
    names = _signals(results, reference, signals, results_name, reference_name)
    t = results["time"].to_numpy(dtype=float)
    t_ref = reference["time"].to_numpy(dtype=float)
    step = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    dt = tolerance.time_tol if tolerance.time_tol is not None else 2.0 * step
    verdict = Verdict(results_name, reference_name, tolerance)
    arrays: dict[str, dict] = {}
    span_ok = t[0] <= t_ref[0] + 0.5 * step + 1e-12 and t[-1] >= t_ref[-1] - 0.5 * step - 1e-12
    for name in names:
        if name not in results:
            verdict.signals.append(SignalVerdict(name, False, reason=f"not in {results_name}"))
            continue
        if not span_ok:
            verdict.signals.append(SignalVerdict(
                name, False, reason=f"{results_name} covers {t[0]:.6g} to {t[-1]:.6g} s, "
                                    f"the reference {t_ref[0]:.6g} to {t_ref[-1]:.6g} s"))
            continue
        y_ref = reference[name].to_numpy(dtype=float)
        rows = np.isfinite(y_ref)  # an empty cell: the (decimated) signal has no row there
        if rows.sum() < 2:
            verdict.signals.append(SignalVerdict(name, False, reason=f"fewer than two values in {reference_name}"))
            continue
        began = time.perf_counter()
        one, data = _compare_signal(name, t, results[name].to_numpy(dtype=float), t_ref[rows], y_ref[rows],
                                    tolerance, dt)
        one.seconds = time.perf_counter() - began
        verdict.signals.append(one)
        arrays[name] = data | {"t_ref": t_ref[rows], "y_ref": y_ref[rows]}
    return verdict, arrays


def _plot(path: Path, verdict: SignalVerdict, data: dict) -> None:
    """The result in its tube over the whole span, a zoom around the worst point, and the
    difference from the reference with the tube's bounds relative to it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t, y, lower, upper, bad = data["t"], data["y"], data["lower"], data["upper"], data["bad"]
    t_ref, y_ref = data["t_ref"], data["y_ref"]
    reference_at_t = np.interp(t, t_ref, y_ref)
    fig, (top, zoom, bottom) = plt.subplots(3, 1, figsize=(9, 8), height_ratios=(2, 2, 1.4))
    centre = verdict.max_excess_time if verdict.max_excess_time is not None else verdict.max_difference_time
    half = max(25 * verdict.time_tolerance, 0.01 * float(t[-1] - t[0]))
    near = (t >= centre - half) & (t <= centre + half)
    for ax, mask in ((top, slice(None)), (zoom, near)):
        ax.fill_between(t[mask], lower[mask], upper[mask], color="tab:green", alpha=0.25, lw=0,
                        label="tolerance tube")
        ref_mask = slice(None) if mask is not near else (t_ref >= centre - half) & (t_ref <= centre + half)
        ax.plot(t_ref[ref_mask], y_ref[ref_mask], ".-" if mask is near else "-", color="tab:green", lw=1,
                ms=3, label="reference")
        ax.plot(t[mask], y[mask], color="tab:blue", lw=1, label="result")
        sel = bad if mask is not near else bad[near[bad]]
        if sel.size:
            ax.plot(t[sel], y[sel], "x", color="tab:red", ms=4, label=f"outside the tube ({bad.size})")
        ax.set_ylabel(verdict.signal)
        ax.grid(alpha=0.3)
    top.legend(loc="best", fontsize=8)
    top.set_title(f"{verdict.signal}: {'pass' if verdict.passed else 'FAIL'} "
                  f"(tube +/-{verdict.tube_height:.3g}, dt {verdict.time_tolerance:.3g} s)", fontsize=10)
    zoom.set_title(f"around t = {centre:.6g} s", fontsize=9)
    difference = y - reference_at_t
    bottom.fill_between(t, lower - reference_at_t, upper - reference_at_t, color="tab:green", alpha=0.25, lw=0)
    bottom.plot(t, difference, color="tab:blue", lw=1)
    if bad.size:
        bottom.plot(t[bad], difference[bad], "x", color="tab:red", ms=3)
    outside = np.abs(difference[bad])
    outside = outside[np.isfinite(outside)]
    limit = max(4 * verdict.tube_height, 1.2 * float(outside.max()) if outside.size else 0.0)
    bottom.set_ylim(-(limit or 1.0), limit or 1.0)
    bottom.set_ylabel("result - reference")
    bottom.set_xlabel("time [s]")
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _file_name(signal: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in signal) + ".png"


def compare_files(results: Path | str, reference: Path | str, out: Path | str | None = None,
                  signals: list[str] | None = None, tolerance: Tolerance = Tolerance(),
                  plot_all: bool = False) -> Verdict:
    """Compare two CSV files; write ``out/compare.json`` and ``out/<signal>.png`` for each failing
    signal (every signal with ``plot_all``).  ``out`` defaults to ``compare/`` beside ``results``."""
    results, reference = Path(results), Path(reference)
    out = Path(out) if out is not None else results.parent / "compare"
    verdict, arrays = compare_frames(read_table(results), read_table(reference), signals, tolerance,
                                     str(results), str(reference))
    out.mkdir(parents=True, exist_ok=True)
    for one in verdict.signals:
        if (plot_all or not one.passed) and one.signal in arrays:
            path = out / _file_name(one.signal)
            _plot(path, one, arrays[one.signal])
            one.plot = str(path)
    text = json.dumps(_finite(verdict.as_dict()), indent=2) + "\n"
    write_atomic(out / "compare.json", lambda p: p.write_text(text))
    return verdict


def _finite(value):
    """JSON has no inf or NaN: they become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite(v) for v in value]
    return value


def decimate(t: np.ndarray, y: np.ndarray, eps: float) -> np.ndarray:
    """Indices of the rows of ``(t, y)`` to keep so that the piecewise-linear curve through them
    stays within ``eps`` of every dropped row (Ramer-Douglas-Peucker, vertical distance); the
    first and last rows are always kept."""
    n = len(t)
    keep = np.zeros(n, dtype=bool)
    keep[[0, n - 1]] = True
    keep[~np.isfinite(y)] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j - i < 2:
            continue
        span = t[j] - t[i]
        segment = y[i:j + 1]
        line = y[i] + (y[j] - y[i]) * ((t[i:j + 1] - t[i]) / span if span > 0 else 0.0)
        error = np.abs(segment - line)
        error[~np.isfinite(error)] = 0.0
        k = int(np.argmax(error))
        if error[k] > eps:
            keep[i + k] = True
            stack += [(i, i + k), (i + k, j)]
    return np.flatnonzero(keep)
