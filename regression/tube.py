"""A result against its reference as csv-compare judges it (modelica-tools/csv-compare, v2.1.1).

csv-compare, the Modelica Association's tool for the MSL regression, puts a rectangle of
half-width ``X`` and half-height ``Y`` on every point of the *reference* curve (the "base" file)
and takes the tube between the lowest and the highest of them along the reference's polyline
(its ``Rectangle`` algorithm: the upper tube curve runs through the top corners, the lower one
through the bottom corners, loops cut at their intersections, both clipped to the reference's
time span).  That is the Minkowski sum of the piecewise-linear reference with the rectangle:
at a time ``t`` the tube is::

    [min y_ref(s) - Y, max y_ref(s) + Y]   over s in [t - X, t + X] within the reference's span

A result (the "compare" file) passes when each of its points within the reference's span lies in
the tube (on its boundary included).  The size (``TubeSize`` with ``useLegacyBaseAndRatio =
true`` and ``defaultNominalValue = 0.001``, as ``CsvFile.CompareFiles`` calls it; the relative
``--tolerance``, default 0.002, is given on the x axis and the height follows from the ratio)::

    X = tolerance * max(t_end - t_start, |t_start|)
    Y = tolerance * max(max(y_ref) - min(y_ref), |min(y_ref)|, 0.001)

``pyharness.compare.tube`` is this construction (the exact min/max of the piecewise-linear
reference over the window), so it is used here with csv-compare's ``X`` and ``Y``; its own
default size is not csv-compare's (``docs/msl.md`` says how they differ).  The window is
closed, as the rectangles are: it is widened by a relative 1e-9 so that the two rows of a
reference at an event that falls exactly on the window's edge both count, and the reference is
extended beyond its ends so that two rows at its first or last time both count
(:func:`tube_bounds`).

Beyond csv-compare, which only warns about a signal missing from the result and judges only the
points the result has: a signal missing from the result fails, a result that does not cover the
reference's span (a run that ended early) fails on every signal, and a value that is not finite
is outside the tube (csv-compare's comparisons would let a NaN through).  Booleans and Integers
are compared as the numbers the CSV holds (false = 0, true = 1), like csv-compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from pyharness.compare import tube

__all__ = ["DEFAULT_NOMINAL", "DEFAULT_TOLERANCE", "Comparison", "SignalComparison", "TubeSize", "compare",
           "compare_signal", "tube_bounds", "tube_size"]

#: csv-compare's ``--tolerance`` default: the tube's half-width as a fraction of the time span
DEFAULT_TOLERANCE = 0.002
#: csv-compare's ``defaultNominalValue``: the smallest base of the tube's height
DEFAULT_NOMINAL = 1e-3
#: the window's widening, relative: closes it, so that a reference row on its edge counts
_CLOSED = 1e-9


@dataclass(frozen=True)
class TubeSize:
    """Half-width ``width`` [s] and half-height ``height`` of the rectangles."""

    width: float
    height: float


def tube_size(t_ref: np.ndarray, y_ref: np.ndarray, tolerance: float = DEFAULT_TOLERANCE,
              nominal: float = DEFAULT_NOMINAL) -> TubeSize:
    """csv-compare's tube size for a reference curve (its legacy base and ratio).

    Examples
    --------
    >>> import numpy as np
    >>> tube_size(np.array([0.0, 4.0]), np.array([-1.0, 1.0]))   # 0.002 * 4 s, 0.002 * 2
    TubeSize(width=0.008, height=0.004)
    >>> tube_size(np.array([0.0, 1.0]), np.array([0.0, 0.0])).height   # constant zero: the nominal
    2e-06
    """
    if not 0 <= tolerance <= 1:
        raise ValueError(f"tolerance must be in [0, 1], got {tolerance!r}")
    finite = y_ref[np.isfinite(y_ref)]
    base_x = max(float(t_ref.max() - t_ref.min()), abs(float(t_ref.min())), 1e-12)
    base_y = nominal
    if finite.size:
        base_y = max(float(finite.max() - finite.min()), abs(float(finite.min())), nominal)
    return TubeSize(tolerance * base_x, tolerance * base_y)


def tube_bounds(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, size: TubeSize) -> tuple[np.ndarray, np.ndarray]:
    """The tube's lower and upper curves at the times ``t`` (within the reference's span).

    ``pyharness.compare.tube`` clips the window to the reference's span and reads the span's ends
    by interpolation, which sees only one of two rows at the same time (a reference that starts or
    ends with an event); the reference is therefore extended, constant, beyond both ends, so that
    every row of the span is inside the window (the extension adds no value the closed window
    does not already hold: the first and the last row)."""
    pad = 2 * size.width + float(t_ref[-1] - t_ref[0]) + 1.0
    t_ext = np.concatenate(([t_ref[0] - pad], t_ref, [t_ref[-1] + pad]))
    y_ext = np.concatenate(([y_ref[0]], y_ref, [y_ref[-1]]))
    return tube(t_ext, y_ext, t, size.width * (1 + _CLOSED), size.height)


@dataclass
class SignalComparison:
    """One compared signal: passed, or where and by how much it left the tube (``excess``: the
    distance outside the tube at worst, ``relative``: that in tube heights, ``excess / height``)."""

    signal: str
    passed: bool
    points: int = 0
    outside: int = 0
    first_outside: float | None = None
    excess: float = 0.0
    relative: float = 0.0
    worst_time: float | None = None
    max_difference: float = 0.0
    width: float = 0.0
    height: float = 0.0
    reason: str = ""

    def summary(self) -> str:
        """One line: the verdict, and where and by how much it failed."""
        if self.reason:
            return f"{self.signal}: {self.reason}"
        if self.passed:
            return (f"{self.signal}: in the tube at {self.points} points (max |diff| {self.max_difference:.3g}, "
                    f"tube +/-{self.height:.3g}, +/-{self.width:.3g} s)")
        return (f"{self.signal}: {self.excess:.3g} outside the tube ({self.relative:.3g} x its half-height "
                f"{self.height:.3g}) at t = {self.worst_time:.6g} s; {self.outside} of {self.points} points "
                f"outside, the first at t = {self.first_outside:.6g} s")

    def severity(self) -> float:
        """For choosing the worst signal: how far out, in tube heights (inf: missing or not finite)."""
        return math.inf if self.reason else self.relative


@dataclass
class Comparison:
    """A result against its reference: passed when every compared signal passed."""

    signals: list[SignalComparison] = field(default_factory=list)
    reason: str = ""  # a failure of the whole result (it ended early)

    @property
    def passed(self) -> bool:
        return not self.reason and all(s.passed for s in self.signals)

    @property
    def failed(self) -> list[SignalComparison]:
        return [s for s in self.signals if not s.passed]

    @property
    def worst(self) -> SignalComparison | None:
        """The failed signal furthest out of its tube (None if every signal passed)."""
        failed = self.failed
        return max(failed, key=SignalComparison.severity) if failed else None

    @property
    def missing(self) -> list[str]:
        return [s.signal for s in self.signals if s.reason.startswith("not in the result")]

    def summary(self) -> str:
        """One line: pass, or the reason or the worst signal (and how many failed)."""
        if self.passed:
            return f"pass ({len(self.signals)} signals)"
        if self.reason:
            return self.reason
        worst = self.worst
        others = len(self.failed) - 1
        return worst.summary() + (f" (and {others} other signal{'s' * (others > 1)})" if others else "")


def compare_signal(signal: str, t: np.ndarray, y: np.ndarray, t_ref: np.ndarray, y_ref: np.ndarray,
                   tolerance: float = DEFAULT_TOLERANCE, arrays: dict | None = None) -> SignalComparison:
    """Compare the result ``(t, y)`` of one signal with its reference ``(t_ref, y_ref)``: each
    point of the result within the reference's span must lie in csv-compare's tube.  With
    ``arrays`` (a dict), the arrays a plot needs are put in it."""
    size = tube_size(t_ref, y_ref, tolerance)
    verdict = SignalComparison(signal, True, width=size.width, height=size.height)
    slack = 1e-12 * max(1.0, abs(float(t_ref[-1])))
    inside = (t >= t_ref[0] - slack) & (t <= t_ref[-1] + slack)
    t, y = t[inside], y[inside].astype(float)
    lower, upper = tube_bounds(t_ref, y_ref, np.clip(t, t_ref[0], t_ref[-1]), size)
    finite = np.isfinite(y)
    excess = np.where(finite, np.maximum(lower - y, y - upper), np.inf)
    difference = np.where(finite, np.abs(y - np.interp(t, t_ref, y_ref)), np.inf)
    verdict.points = int(t.size)
    if arrays is not None:
        arrays.update(t=t, y=y, lower=lower, upper=upper, t_ref=t_ref, y_ref=y_ref, bad=np.flatnonzero(excess > 0))
    if not t.size:
        verdict.passed, verdict.reason = False, "no point of the result within the reference's span"
        return verdict
    verdict.max_difference = float(difference.max())
    bad = np.flatnonzero(excess > 0)
    if bad.size:
        worst = int(np.argmax(excess))
        verdict.passed = False
        verdict.outside = int(bad.size)
        verdict.first_outside = float(t[bad[0]])
        verdict.worst_time = float(t[worst])
        verdict.excess = float(excess[worst])
        verdict.relative = verdict.excess / size.height if size.height > 0 else math.inf
        if not finite.all():
            first = float(t[np.flatnonzero(~finite)[0]])
            verdict.reason = f"not finite from t = {first:.6g} s ({int((~finite).sum())} points)"
    return verdict


def compare(result: pd.DataFrame, reference: pd.DataFrame, signals: list[str] | tuple[str, ...],
            tolerance: float = DEFAULT_TOLERANCE, arrays: dict[str, dict] | None = None) -> Comparison:
    """Compare ``result`` with ``reference`` (frames with a ``time`` column) on ``signals``.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> t = np.linspace(0.0, 1.0, 2001)
    >>> reference = pd.DataFrame({"time": t, "y": np.where(t < 0.5, 0.0, 1.0)})
    >>> late = pd.DataFrame({"time": t, "y": np.where(t < 0.5015, 0.0, 1.0)})  # 1.5 ms late: X is 2 ms
    >>> compare(late, reference, ["y"]).passed
    True
    >>> compare(late.assign(y=late["y"] * 1.01), reference, ["y"]).summary()[:38]  # 1 %: Y is 0.2 %
    'y: 0.008 outside the tube (4 x its hal'
    """
    t = result["time"].to_numpy(dtype=float)
    t_ref = reference["time"].to_numpy(dtype=float)
    comparison = Comparison()
    steps = np.diff(t_ref)
    step = float(np.median(steps[steps > 0])) if (steps > 0).any() else 0.0
    slack = 1e-3 * step + 1e-12 * max(1.0, abs(float(t_ref[-1])))
    if not t.size or t[-1] < t_ref[-1] - slack or t[0] > t_ref[0] + slack:
        span = f"{t[0]:.6g} to {t[-1]:.6g} s" if t.size else "no time at all"
        ended = "ended early" if t.size and t[0] <= t_ref[0] + slack else "does not cover the reference"
        comparison.reason = f"the run {ended}: it covers {span}, the reference {t_ref[0]:.6g} to {t_ref[-1]:.6g} s"
    for signal in signals:
        if signal not in result:
            comparison.signals.append(SignalComparison(signal, False, reason="not in the result"))
            continue
        if comparison.reason:
            comparison.signals.append(SignalComparison(signal, False, reason=comparison.reason))
            continue
        data: dict | None = {} if arrays is not None else None
        comparison.signals.append(compare_signal(signal, t, result[signal].to_numpy(dtype=float), t_ref,
                                                 reference[signal].to_numpy(dtype=float), tolerance, data))
        if arrays is not None:
            arrays[signal] = data
    return comparison
