"""Measurements of one run that the claims and the campaign's rows share (a public seam:
:mod:`reproduction.claims` judges with them, :mod:`reproduction.run_metrics` tabulates them).

Every window starts at an event of the run itself (:mod:`reproduction.events`), never at a time
of a particular run.
"""

from __future__ import annotations

import math

import numpy as np

from reproduction.events import alcgp_firings, events, liftoff, segment_starts
from reproduction.runs import Run
from reproduction.signals import between, peak, series

__all__ = ["ALCGP_WINDOW", "AXES", "CHATTER_FLOOR", "DEG", "SETTLE", "airborne", "alcgp_window", "angle_error",
           "attitude_rms", "hf_fraction", "hover_before_landing", "outside_events", "peaks"]

DEG = 180 / math.pi
AXES = ("phi", "theta", "psi")
#: the paper's window "11 < t < 13 s" about ALCGP's firing at 11.5 s, as offsets from the run's own firing
ALCGP_WINDOW = (-0.5, 1.5)
SETTLE = 2.0  # [s] after an event: the errors of a sudden change of the desired values (Err_SCD)


def angle_error(run: Run, axis: str) -> np.ndarray:
    e = series(run.frame, f"planner.{axis}_d") - series(run.frame, f"plant.{axis}")
    return (e + math.pi) % (2 * math.pi) - math.pi


def attitude_rms(run: Run, mask: np.ndarray) -> float:
    e = np.column_stack([angle_error(run, a) for a in AXES])[mask]
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if e.size else float("nan")


def alcgp_window(run: Run) -> np.ndarray:
    """The paper's "11 < t < 13 s" about ALCGP's firing at 11.5 s, about the run's own first firing
    (empty if ALCGP never fired)."""
    fired = alcgp_firings(run)
    if not fired:
        return np.zeros(len(run.frame), dtype=bool)
    return between(run.frame, fired[0] + ALCGP_WINDOW[0], fired[0] + ALCGP_WINDOW[1])


def peaks(run: Run, t0=None, t1=None, error=False) -> dict[str, float]:
    """Peaks of the attitude (or its error) in [t0, t1), by default in :func:`alcgp_window`."""
    w = alcgp_window(run) if t0 is None else between(run.frame, t0, t1)
    return {a: peak((angle_error(run, a) if error else series(run.frame, f"plant.{a}"))[w]) * DEG
            for a in AXES}


CHATTER_FLOOR = 1e-9  # below this the >20 Hz share is the window's leakage of the disturbance sinusoids


def hf_fraction(run: Run, mask: np.ndarray, above: float = 20.0) -> float:
    """Share of the torque commands' energy above ``above`` Hz in ``mask`` (Hann window: without
    it the leakage of the 0.05-1.25 Hz disturbance sinusoids, the same for every controller that
    cancels them, would swamp the measure); shares below CHATTER_FLOOR count as 0."""
    f = run.frame
    t = f["time"].to_numpy()
    dt = float(np.median(np.diff(t)))
    energy_hf = energy = 0.0
    for u in ("ctrl.U2", "ctrl.U3", "ctrl.U4"):
        x = series(f, u)[mask]
        spectrum = np.abs(np.fft.rfft((x - np.mean(x)) * np.hanning(len(x)))) ** 2
        freq = np.fft.rfftfreq(len(x), dt)
        energy += spectrum.sum()
        energy_hf += spectrum[freq > above].sum()
    share = energy_hf / energy if energy else 0.0
    return share if share >= CHATTER_FLOOR else 0.0


def hover_before_landing(run: Run) -> np.ndarray:
    """The steady hover before the landing: the 3 s before the reference's last manoeuvre begins."""
    starts = segment_starts(run)
    t = starts[-1] if starts else math.inf
    return between(run.frame, t - 3.0, t)


def airborne(run: Run) -> np.ndarray:
    """From the lift-off to the touchdown of the landing, the first time on the ground after the
    reference's last manoeuvre began (after it the thrust is cut and the landing gear holds the
    vehicle: the errors there are not the controller's)."""
    t, z = run.frame["time"].to_numpy(), series(run.frame, "plant.z")
    starts = segment_starts(run)
    landed = np.flatnonzero((t > (starts[-1] if starts else math.inf)) & (z <= 0.02))
    return between(run.frame, liftoff(run), t[landed[0]] if landed.size else math.inf)


def outside_events(run: Run) -> np.ndarray:
    """Airborne, not in the 2 s after a change of the desired values (the run's own events:
    the reference's starts and stops, ALCGP's firings, ATCGP's releases) and not while ALCGP's
    Delta_h moves: the errors the disturbances cause (the paper's Err_ED, V.3), not those of
    sudden changes of the desired values (Err_SCD)."""
    mask = airborne(run)
    for t in events(run):
        mask &= ~between(run.frame, t, t + SETTLE)
    t = run.frame["time"].to_numpy()
    return mask & ~(np.abs(np.gradient(series(run.frame, "planner.dh"), t)) > 1e-3)
