"""Measurements on recorded runs that several claims share."""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["between", "crossing", "peak", "rms", "settling_time", "series"]


def series(frame: pd.DataFrame, column: str) -> np.ndarray:
    if column not in frame:
        raise KeyError(f"signal {column!r} was not recorded")
    return frame[column].to_numpy(dtype=float)


def between(frame: pd.DataFrame, t0: float, t1: float) -> np.ndarray:
    t = frame["time"].to_numpy()
    return (t >= t0) & (t < t1)


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")


def peak(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if x.size else float("nan")


def crossing(frame: pd.DataFrame, column: str, level: float, rising: bool, after: float = 0.0) -> float | None:
    """First time after ``after`` that ``column`` crosses ``level`` (linear interpolation)."""
    t, x = frame["time"].to_numpy(), series(frame, column)
    d = x - level
    for k in range(1, len(t)):
        if t[k] <= after:
            continue
        if (rising and d[k - 1] < 0 <= d[k]) or (not rising and d[k - 1] > 0 >= d[k]):
            return float(t[k - 1] + (t[k] - t[k - 1]) * (-d[k - 1]) / (d[k] - d[k - 1]))
    return None


def settling_time(frame: pd.DataFrame, error: np.ndarray, t0: float, t1: float, band: float) -> float:
    """Time from ``t0`` until ``|error|`` stays within ``band`` up to ``t1`` (0 if never outside)."""
    t = frame["time"].to_numpy()
    window = (t >= t0) & (t < t1)
    outside = np.flatnonzero(window & (np.abs(error) > band))
    return float(t[outside[-1]] - t0) if outside.size else 0.0
