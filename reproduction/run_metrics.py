"""The claim metrics of one run, for robustness campaigns (``[sweep] metrics`` names them).

A campaign keeps one row per sample and controller, not the recorded signals, so
everything a claim measures on one run is computed here, on the worker, with the
measurements of :mod:`reproduction.measures` (the same windows, each from the run's own
events).  The orderings between controllers are judged from these rows by the rules of
:mod:`reproduction.orderings`, for the report's runs (:mod:`reproduction.claims`) and for each
campaign sample (:mod:`reproduction.campaign`) alike.  A window the run did not reach (a shortened or
failed run) gives NaN, not an error.
"""

from __future__ import annotations

import math

import numpy as np

from pyharness.results import RunResult
from pyharness.scenario import Scenario
from reproduction.measures import (AXES, DEG, SETTLE, airborne, alcgp_window, angle_error, attitude_rms,
                                   hf_fraction, hover_before_landing, outside_events, peaks)
from reproduction.events import events, liftoff, segment_starts, target
from reproduction.runs import Run
from reproduction.signals import between, crossing, peak, rms, series

__all__ = ["case2_landing", "metrics_of", "peak_attitude_error", "unmeasured"]

NAN = math.nan

#: why a column is NaN on a run that completed: the window it is measured in, absent from the run
_WINDOWS = (("c9_rms_inside", "ALCGP never fired (no window about its firing)"),
            ("c12_peak", "ALCGP never fired (no window about its firing)"),
            ("c9_rms_outside", "no airborne time outside the window about ALCGP's firing"),
            ("c13_overshoot", "the 2 s after one of its events lie past the end of the run"),
            ("c13_residual", "no hover before the landing (the reference's last manoeuvre)"),
            ("c13_hf_fraction", "no hover before the landing (the reference's last manoeuvre)"),
            ("c14_rms", "no airborne time outside the 2 s after its events"),
            ("c23_rms", "no airborne time outside the 2 s after its events"))


def unmeasured(column: str) -> str:
    """Why ``column`` of :func:`metrics_of` has no value (NaN) on a run: the window it needs."""
    return next((why for prefix, why in _WINDOWS if column.startswith(prefix)), f"{column} was not measured")


def peak_attitude_error(run: Run, after: float | None = None) -> float:
    """Largest |desired - actual| of roll, pitch and yaw after ``after`` seconds (default: the
    lift-off) [deg]."""
    w = between(run.frame, liftoff(run) if after is None else after, math.inf)
    if not w.any():
        return NAN
    return max(peak(angle_error(run, a)[w]) for a in AXES) * DEG


def _reached(run: Run, t: float) -> bool:
    return len(run.frame) > 1 and float(run.frame["time"].iloc[-1]) >= t


def _landing(run: Run) -> dict:
    f = run.frame
    x, y, z = (float(series(f, f"plant.{a}")[-1]) for a in "xyz")
    tx, ty = target(run)
    miss = math.hypot(x - tx, y - ty)
    overturned = bool(np.max(series(f, "plant.overturned")) > 0)
    return {"c8_miss_m": miss, "c8_final_z_m": z, "c8_overturned": overturned,
            "c8_lands": bool(run.ok and miss < 0.3 and z < 0.05 and not overturned)}


def _mask_rms(run: Run, mask) -> float:
    return attitude_rms(run, mask) * DEG if mask.any() else NAN


def _c9(run: Run) -> dict:
    inside = alcgp_window(run)
    outside = ~inside & airborne(run)
    return {"c9_rms_inside_deg": attitude_rms(run, inside) * DEG if inside.any() else NAN,
            "c9_rms_outside_deg": attitude_rms(run, outside) * DEG if outside.any() else NAN}


def _c11_c12(run: Run) -> dict:
    """The attitude's peaks about ALCGP's firing: C12's magnitudes, and C11's ordering between controllers."""
    if not alcgp_window(run).any():
        return {f"c12_peak_{a}_deg": NAN for a in AXES}
    angles = peaks(run)
    return {f"c12_peak_{a}_deg": angles[a] for a in AXES}


def _c13(run: Run) -> dict:
    marks = events(run)
    windows = [t for t in marks if between(run.frame, t, t + SETTLE).any()]
    over = max(max(peaks(run, t, t + SETTLE, error=True).values()) for t in windows) if windows else NAN
    hover = hover_before_landing(run)
    return {"c13_overshoot_deg": over if windows and len(windows) == len(marks) else NAN,
            "c13_residual_deg": _mask_rms(run, hover),
            "c13_hf_fraction": hf_fraction(run, hover) if hover.sum() > 2 else NAN}


def _c14(run: Run) -> dict:
    mask = outside_events(run)
    return {"c14_rms_deg": attitude_rms(run, mask) * DEG if mask.any() else NAN}


def _c23(run: Run) -> dict:
    w = outside_events(run)   # C23's mask is C14's
    if not w.any():
        return {f"c23_rms_{a}": NAN for a in ("z", *AXES)}
    out = {"c23_rms_z": rms((series(run.frame, "planner.z_d") - series(run.frame, "plant.z"))[w])}
    out.update({f"c23_rms_{a}": rms(angle_error(run, a)[w]) for a in AXES})
    return out


def _c6_c7(run: Run) -> dict:
    t = crossing(run.frame, "plant.z", 2.0, rising=False, after=(segment_starts(run) or [0.0])[0])
    return {"c6_time_2m_s": NAN if t is None else t,
            "c7_dh_m": float(np.max(series(run.frame, "planner.dh")))}


def metrics_of(run: Run) -> dict:
    """Every per-run quantity of claims C6-C14 and C23 on a Case 2 run, and the peak attitude error
    (computed once per run: the claims share it).  C15's band needs the disturbed hover's run,
    which a campaign sample does not have."""
    if "case2" not in run.cache:
        out = {"peak_attitude_error_deg": peak_attitude_error(run)}
        for part in (_c6_c7, _landing, _c9, _c11_c12, _c13, _c14, _c23):
            out.update(part(run))
        run.cache["case2"] = out
    return run.cache["case2"]


def case2_landing(result: RunResult, scenario: Scenario) -> dict:
    """:func:`metrics_of` a campaign's run (``[sweep] metrics`` names this function)."""
    return dict(metrics_of(Run(scenario.name, scenario, result.frame, result.metrics, result.ok, result.error)))
