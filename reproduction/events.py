"""The events of one run, read from its own recorded signals: the claims' windows start there.

No claim window is a time of a particular run (issue 15): the times at which the reference
starts and stops moving, at which ALCGP fires and at which ATCGP releases the attitude are
found in the run being judged, so a run whose ALCGP fires 0.4 s early is judged on its own
window, and a scenario variant with another timetable needs no new constants.

The reference (``HexLow.Sources.Reference``) is quintic between waypoints and exactly at rest
at every waypoint, so "moving" (any reference velocity or yaw rate not zero) switches exactly at
the waypoint times of the segments that move.
"""

from __future__ import annotations

import math

import numpy as np

from reproduction.runs import Run
from reproduction.signals import series

__all__ = ["alcgp_firings", "atcgp_releases", "events", "horizontal_events", "liftoff",
           "reference_events", "segment_starts", "target"]

DH_FIRED = 1e-3  # [m]: the planner's dhLatch: an ALCGP episode begins where Delta_h leaves it


def _edges(t: np.ndarray, on: np.ndarray, rising: bool = True) -> list[float]:
    k = np.flatnonzero(on[1:] & ~on[:-1]) if rising else np.flatnonzero(~on[1:] & on[:-1])
    return [float(t[i + 1]) for i in k]


def _moving(run: Run, columns) -> np.ndarray:
    f = run.frame
    return np.sum([np.abs(series(f, c)) for c in columns], axis=0) > 0


def _bounds(run: Run, columns) -> list[float]:
    t = run.frame["time"].to_numpy()
    m = _moving(run, columns)
    return sorted(_edges(t, m) + _edges(t, m, rising=False) + ([float(t[0])] if m[0] else []))


def reference_events(run: Run) -> list[float]:
    """Every time the reference starts or stops moving (position or yaw)."""
    return _bounds(run, ("ref.vx_ref", "ref.vy_ref", "ref.vz_ref", "ref.psi_dot_ref"))


def segment_starts(run: Run) -> list[float]:
    """The times the reference starts moving (the beginnings of its manoeuvres)."""
    t = run.frame["time"].to_numpy()
    m = _moving(run, ("ref.vx_ref", "ref.vy_ref", "ref.vz_ref", "ref.psi_dot_ref"))
    return ([float(t[0])] if m[0] else []) + _edges(t, m)


def horizontal_events(run: Run) -> list[float]:
    """The times the horizontal reference starts, changes (a waypoint passed) or stops moving: the
    attitude adjustments the position loop asks for."""
    t = run.frame["time"].to_numpy()
    f = run.frame
    v = np.hypot(series(f, "ref.vx_ref"), series(f, "ref.vy_ref"))
    m = v > 0
    # a waypoint passed without stopping: the speed has a local minimum there
    a = np.hypot(series(f, "ref.ax_ref"), series(f, "ref.ay_ref"))
    k = np.flatnonzero(m[1:-1] & (v[1:-1] <= v[:-2]) & (v[1:-1] < v[2:]) & (a[1:-1] > 0)) + 1
    turns = [float(t[i]) for i in k]
    return sorted({round(e, 6) for e in _edges(t, m) + _edges(t, m, rising=False) + turns})


def alcgp_firings(run: Run) -> list[float]:
    """The beginnings of ALCGP's episodes: Delta_h leaves its latch level."""
    t = run.frame["time"].to_numpy()
    return _edges(t, series(run.frame, "planner.dh") > DH_FIRED)


def atcgp_releases(run: Run) -> list[float]:
    """The times ATCGP releases the desired attitude (the vehicle rises above z_cg)."""
    t = run.frame["time"].to_numpy()
    return _edges(t, series(run.frame, "planner.c_z") > 0.5, rising=False)


def events(run: Run) -> list[float]:
    """Every change of the desired values: the reference's, ALCGP's firings, ATCGP's releases."""
    return sorted(reference_events(run) + alcgp_firings(run) + atcgp_releases(run))


def liftoff(run: Run, height: float = 0.02) -> float:
    """The first time the vehicle is above ``height`` (t0 for a run that starts in the air)."""
    t = run.frame["time"].to_numpy()
    above = np.flatnonzero(series(run.frame, "plant.z") > height)
    return float(t[above[0]]) if above.size else math.inf


def target(run: Run) -> tuple[float, float]:
    """The reference's horizontal position at the end of the run (the landing point)."""
    f = run.frame
    return float(series(f, "ref.x_ref")[-1]), float(series(f, "ref.y_ref")[-1])
