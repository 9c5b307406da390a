"""The paper's claims C1-C23, each computed from fresh runs and judged by its rule.

Kinds, as in the reading of the paper for reproduction: **O** claims are orderings or
directions and must hold; **M** claims are magnitudes that must fall in a band (the
authors' gains are unknown).  A claim the reproduction does not meet is reported as
failing with its measured value; it is never loosened here.  Every window starts at an
event of the run being judged (:mod:`reproduction.events`: the reference's starts and
stops, ALCGP's firings, ATCGP's releases, the lift-off), never at a time constant of a
particular run; where this module chooses a definition the paper leaves open (a settling
band, a steady window), the docstring of the claim says so.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import fmpy
import numpy as np

from sspsystem.ssp import read_system
from reproduction.events import (alcgp_firings, atcgp_releases, horizontal_events, liftoff,
                                 reference_events, segment_starts, target)
from reproduction.measures import (AXES, DEG, angle_error, peaks)
from reproduction.orderings import C23_CHANNELS, ORDERINGS, PAPER, judge
from reproduction.run_metrics import metrics_of
from reproduction.runs import Run, controller_run
from reproduction.signals import between, crossing, peak, rms, series, settling_time

__all__ = ["CLAIMS", "CLAIM_IDS", "Claim", "judge_all"]

TABLE2 = {"FLC": {"x": 0.0619, "y": 0.0552, "z": 0.0436, "phi": 0.0017, "theta": 0.0042},
          "SMC": {"x": 0.0528, "y": 0.0483, "z": 0.0432, "phi": 0.0014, "theta": 0.0038}}


@dataclass
class Claim:
    id: str
    kind: str  # "O" or "M"
    text: str
    paper: str
    measured: str
    rule: str
    passed: bool
    value: float | None = None  # the headline number, for the test that perturbs a scenario
    note: str = ""
    # the verdict of the ordering part of an M rule that joins an ordering (which must hold,
    # like an O claim) and a magnitude band: C6, C17, C20, C21, C22; None for the others
    ordering: bool | None = None

    def __post_init__(self):
        # a mixed rule that fails says which of its parts did
        if not self.passed and not self.note and self.ordering is not None:
            self.note = _order_note(self.ordering)


def _parameter(run: Run, name: str) -> float:
    """The value ``component.variable`` had in ``run``: the scenario's, else the system's, else the
    FMU's start value (the claims use the parameters a run was made with, never assumed ones)."""
    scenario = run.scenario
    if name in scenario.parameters:
        return float(scenario.parameters[name])
    component, variable = name.split(".", 1)
    slot = scenario.controller
    if component == slot.component and variable in slot.parameters.get(slot.choice, {}):
        return float(slot.parameters[slot.choice][variable])
    system = read_system(scenario.system)
    if variable in system.components[component].parameters:
        return float(system.components[component].parameters[variable])
    path = (slot.fmus[slot.choice] if component == slot.component and slot.choice is not None
            else system.components[component].source)
    for v in fmpy.read_model_description(str(path)).modelVariables:
        if v.name == variable:
            return float(v.start)
    raise KeyError(f"parameter {name!r} not found")


def _order_note(order: bool) -> str:
    return "ordering (O part) holds, magnitude (M part) fails" if order else "ordering (O part) fails"


def _within(value: float, target: float, factor: float) -> bool:
    return target / factor <= value <= target * factor


# -- Case 1 -----------------------------------------------------------------------------


def c1(runs):
    r = runs["case1_takeoff"]
    low = series(r.frame, "plant.z") < 2.0
    demand = np.max(np.abs(np.column_stack([series(r.frame, f"planner.{a}_d") for a in AXES])[low]))
    return Claim("C1", "O", "ATCGP zeroes the desired attitude while z < z_cg (III.B, V.2)", "0",
                 f"max |eta'_d| = {demand:.3g} rad over {int(low.sum())} samples below 2 m",
                 "max |eta'_d| = 0 exactly while z < 2 m", bool(low.any() and demand == 0.0), demand)


def c2(runs):
    t = crossing(runs["case1_takeoff"].frame, "plant.z", 2.0, rising=True)
    ok = t is not None and abs(t - 1.5) <= 0.3
    return Claim("C2", "M", "ACM demand reset while t < 1.5 s: the climb crosses 2 m at about 1.5 s (V.2)",
                 "1.5 s", "never" if t is None else f"{t:.3f} s", "first z >= 2 m at 1.5 +/- 0.3 s", ok, t)


def c3(runs):
    r = runs["case1_takeoff"]
    f = r.frame
    release = (atcgp_releases(r) or [math.inf])[0]
    w = between(f, 0.0, release)
    value = max(peak(series(f, "plant.phi")[w]), peak(series(f, "plant.theta")[w])) * DEG
    return Claim("C3", "M", "Roll and pitch stay near zero during take-off (V.2)", "~0 deg",
                 f"{value:.3f} deg up to ATCGP's release at {release:.2f} s",
                 "max |phi|, |theta| < 2 deg until ATCGP releases the attitude", value < 2.0, value)


def c4(runs):
    """Settling of the roll and pitch tracking errors after each attitude transient (ATCGP's
    release at the 2 m crossing, and each manoeuvre of the reference that starts after it).  The paper's sentence is about "the time convergence to the
    steady state of attitude feedback in these controllers", shown in the errors of Fig. 6, so
    the error is measured, not the attitude (whose final value the slow position loop sets).
    Band: 2 % of the error's peak after the event, but not narrower than the steady band, the
    peak error the same controller leaves under the same disturbances in steady hover
    (hover_disturbed, :func:`_steady_hover`), which a 2 % band of a small transient would lie
    inside of.  Transients whose peak error is below 1 deg are not counted."""
    r, hover = runs["case1_takeoff"], runs["hover_disturbed"]
    f = r.frame
    t_cross = (atcgp_releases(r) or [math.inf])[0]
    marks = [t_cross, *(t for t in segment_starts(r) if t > t_cross), float(f["time"].iloc[-1])]
    floor = {a: peak(angle_error(hover, a)[_steady_hover(hover)]) for a in ("phi", "theta")}
    times = []
    for k in range(len(marks) - 1):
        t0, t1 = marks[k], marks[k + 1]
        window = between(f, t0, t1)
        for axis in ("phi", "theta"):
            e = angle_error(r, axis)
            size = peak(e[window])
            if size < math.radians(1):
                continue
            times.append(settling_time(f, e, t0, t1, max(0.02 * size, floor[axis])))
    value = float(np.median(times)) if times else float("nan")
    return Claim("C4", "M", "Attitude converges in about 1.5 s after each reference change (V.2)", "1.5 s",
                 f"median {value:.2f} s of {len(times)} transients ({', '.join(f'{t:.2f}' for t in times)})",
                 "2 % settling 0.75-3 s", bool(times) and 0.75 <= value <= 3.0, value)


def c5(runs):
    r = runs["case1_takeoff"]
    f = r.frame
    w = between(f, (atcgp_releases(r) or [math.inf])[0], math.inf)
    e = (series(f, "planner.z_d") - series(f, "plant.z"))[w]
    return Claim("C5", "M", "Altitude error 'nearly negligible' (V.2)", "negligible",
                 f"RMS {rms(e):.4f} m, max {peak(e):.4f} m",
                 "RMS < 0.05 m and max < 0.2 m from ATCGP's release on",
                 rms(e) < 0.05 and peak(e) < 0.2, rms(e))


# -- Case 2 -----------------------------------------------------------------------------


def c6(runs):
    r = runs["case2_landing"]
    f = r.frame
    t = crossing(f, "plant.z", 2.0, rising=False, after=(segment_starts(r) or [0.0])[0])
    if t is None:
        return Claim("C6", "M", "z = 2 m at t = 11.5 s with non-zero ACM demand (V.3)", "11.5 s",
                     "z never reaches 2 m", "11.5 +/- 0.2 s; demand > 0", False, ordering=False)
    k = int(np.searchsorted(f["time"].to_numpy(), t))
    demand = math.hypot(series(f, "planner.phi_acm")[k], series(f, "planner.theta_acm")[k])
    order = demand > 1e-3
    ok = abs(t - 11.5) <= 0.2 and order
    return Claim("C6", "M", "z = 2 m at t = 11.5 s with non-zero ACM demand (V.3)", "11.5 s, demand > 0",
                 f"{t:.2f} s, ACM demand {demand * DEG:.2f} deg", "11.5 +/- 0.2 s (M); demand > 0 (O)", ok, t,
                 ordering=order)


def c7(runs):
    dh = float(np.max(series(runs["case2_landing"].frame, "planner.dh")))
    return Claim("C7", "M", "ALCGP raises z_d from 2 m to 5 m (V.3)", "3 m", f"{dh:.3f} m",
                 "jump 3 +/- 0.1 m", abs(dh - 3.0) <= 0.1, dh)


# -- Case 2's orderings: the rules of reproduction.orderings on the per-run rows -------------

CASE2 = "case2_landing"
_ORDERING = {o.id: o for o in ORDERINGS}


def _case2(runs) -> tuple[dict[str, dict], dict[str, bool]]:
    """The per-run metric rows (:func:`reproduction.run_metrics.metrics_of`) of Case 2's SMC, PID
    and FLC runs, and whether each completed."""
    chosen = {c: controller_run(runs, CASE2, c) for c in PAPER}
    return {c: metrics_of(r) for c, r in chosen.items()}, {c: r.ok for c, r in chosen.items()}


def _ordering_claim(cid: str, paper: str, measured: str, rows, ok, value: float | None = None) -> Claim:
    o = _ORDERING[cid]
    return Claim(cid, "O", o.text, paper, measured, o.rule, judge(o, rows, ok), value)


def c8(runs):
    rows, ok = _case2(runs)
    tx, ty = target(controller_run(runs, CASE2, "smc"))
    text = "; ".join(f"{c}: miss {r['c8_miss_m']:.2f} m, z {r['c8_final_z_m']:.3f} m, overturned "
                     f"{'yes' if r['c8_overturned'] else 'no'}" for c, r in rows.items())
    return _ordering_claim("C8", "lands at the target", f"target ({tx:g}, {ty:g}), the reference's end; {text}",
                           rows, ok)

def c9(runs):
    rows, ok = _case2(runs)
    r = rows["pid"]
    a, b = r["c9_rms_inside_deg"], r["c9_rms_outside_deg"]
    return _ordering_claim("C9", "worst in 11-13 s", f"RMS |e_eta| {a:.2f} deg inside, {b:.2f} deg outside",
                           rows, ok, a / b if b else None)

def c10(runs):
    p = peaks(controller_run(runs, CASE2, "pid"))
    paper = {"phi": 13.0, "theta": 2.0, "psi": 5.2}
    ok = all(_within(p[a], paper[a], 2.0) for a in AXES)
    return Claim("C10", "M", "PID peaks about 13 deg roll, 2 deg pitch, 5.2 deg yaw in 11 < t < 13 s (V.3)",
                 "13, 2, 5.2 deg", ", ".join(f"{a} {p[a]:.2f}" for a in AXES) + " deg",
                 "each within x/÷ 2", ok, p["phi"])


def c11(runs):
    """The sentence of C10 and C12 ("reached about 13 deg for roll ...; for FLC the violent
    fluctuation is eliminated ...; for AL-SMC the corresponding values are nearly zero") compares
    the attitude each controller reaches in 11-13 s, so the peaks are of the attitude, as in C10
    and C12 (the tracking errors are C13's and C14's)."""
    rows, ok = _case2(runs)
    text = "; ".join(f"{a}: " + " / ".join(f"{rows[c][f'c12_peak_{a}_deg']:.2f}" for c in PAPER) for a in AXES)
    return _ordering_claim("C11", "PID > FLC > SMC",
                           f"peak |eta| about each run's ALCGP firing (-0.5 to +1.5 s), PID / FLC / SMC [deg]: {text}",
                           rows, ok)

def c12(runs):
    p = peaks(runs["case2_landing"])
    ok = p["phi"] < 1 and p["theta"] < 1 and 1.4 <= p["psi"] <= 5.6
    return Claim("C12", "M", "SMC roll and pitch nearly zero, yaw 2.8 deg (V.3)", "~0, ~0, 2.8 deg",
                 ", ".join(f"{a} {p[a]:.2f}" for a in AXES) + " deg", "roll, pitch < 1 deg; yaw 1.4-5.6 deg",
                 ok, p["psi"])


def c13(runs):
    """Overshoot: peak attitude error in the 2 s after each change of the desired values (the
    run's own: :func:`reproduction.events.events`); residual: RMS attitude error in the hover
    before the landing (:func:`~reproduction.measures.hover_before_landing`); chattering: share of
    the torque commands' energy above 20 Hz in that hover.  Chattering is a steady-state
    phenomenon: over the whole run the spectrum would be dominated by the torque steps that
    answer the jumps of the desired attitude at z_cg (broadband, and not chattering)."""
    rows, ok = _case2(runs)
    text = "; ".join(f"{c.upper()}: overshoot {rows[c]['c13_overshoot_deg']:.2f} deg, residual "
                     f"{rows[c]['c13_residual_deg']:.3f} deg, >20 Hz {rows[c]['c13_hf_fraction']:.2g}" for c in PAPER)
    return _ordering_claim("C13", "SMC best", text, rows, ok)

def c14(runs):
    rows, ok = _case2(runs)
    text = ", ".join(f"{c.upper()} {rows[c]['c14_rms_deg']:.3f}" for c in PAPER)
    return _ordering_claim("C14", "PID >> FLC >= SMC",
                           text + " deg RMS outside the 2 s after reference changes, airborne", rows, ok)

def c15(runs):
    """5 % settling of the pitch error after the ALCGP event: band 5 % of its peak between the
    run's ALCGP firing and the reference's next stop, but not narrower than the steady band (the
    peak pitch error of the disturbed hover), as in C4."""
    r, hover = runs["case2_landing"], runs["hover_disturbed"]
    e = angle_error(r, "theta")
    fired = (alcgp_firings(r) or [math.inf])[0]
    end = min([t for t in reference_events(r) if t > fired] or [math.inf])
    w = between(r.frame, fired, end)
    if not w.any():
        return Claim("C15", "M", "SMC pitch settles in < 0.5 s (V.3)", "< 0.5 s", "ALCGP never fired",
                     "5 % settling < 1 s (strict < 0.5 s)", False)
    floor = peak(angle_error(hover, "theta")[_steady_hover(hover)])
    band = max(0.05 * peak(e[w]), floor)
    start = float(r.frame["time"].to_numpy()[w][np.argmax(np.abs(e[w]))])
    value = settling_time(r.frame, e, start, end, band)
    return Claim("C15", "M", "SMC pitch settles in < 0.5 s (V.3)", "< 0.5 s", f"{value:.3f} s from the peak",
                 "5 % settling < 1 s (strict < 0.5 s)", value < 1.0, value,
                 note="" if value < 0.5 else "meets the 1 s band, not the strict 0.5 s")


def c16(runs):
    """Steady roll error (:func:`_steady_hover`) of the disturbed hover against the boundary-layer
    bound delta d_max / (lambda k1), with lambda above and below d_max.  delta, lambda and k1 are
    the controller's parameters in the run, d_max the peak of the recorded roll disturbance."""
    base, low = runs["hover_disturbed"], runs["hover_disturbed.lambda_below_dmax"]
    steady = _steady_hover(base)
    delta, lam, k1 = (_parameter(base, f"ctrl.{p}") for p in ("delta[1]", "lambda[1]", "k1[1]"))
    d_max = peak(series(base.frame, "dist.d_phi")[steady])
    bound = delta * d_max / (lam * k1)
    # the variant's window is the base run's (the same reference): the variant overturns
    t0 = float(base.frame["time"].to_numpy()[steady][0]) if steady.any() else math.inf
    e = {k: peak(angle_error(r, "phi")[between(r.frame, t0, math.inf)]) for k, r in (("base", base), ("low", low))}
    lam_low = _parameter(low, "ctrl.lambda[1]")
    ok = e["base"] <= bound and e["low"] > e["base"]
    return Claim("C16", "O", "Theorems 1-2: bounded error when d_max <= lambda",
                 f"bound delta d_max/(lambda k1) = {delta:g} x {d_max:.2f}/({lam:g} x {k1:g}) = {bound:.4f} rad",
                 f"peak |phi_e| {e['base']:.4f} rad (lambda {lam:g} N m), {e['low']:.4f} rad (lambda {lam_low:g} N m)",
                 "steady error within delta d_max/(lambda k1); worse when lambda < d_max", ok, e["base"])


# -- Flight -----------------------------------------------------------------------------

def flight_adjustments(run: Run) -> list[tuple[float, float]]:
    """The attitude adjustments of a flight (Fig. 12: 15, 25, 30, 38 s in the paper), from the
    run's own events: +/- 2 s about each start, change and stop of the horizontal reference, and
    from 1.5 s before to 4.5 s after ALCGP's first firing (the descent through z_cg)."""
    windows = [(t - 2.0, t + 2.0) for t in horizontal_events(run)]
    fired = alcgp_firings(run)
    if fired:
        windows.append((fired[0] - 1.5, fired[0] + 4.5))
    return sorted(windows)


def _steady_hover(run: Run) -> np.ndarray:
    """A disturbed hover's steady part: from 2 s after the reference's last stop."""
    stops = reference_events(run)
    return between(run.frame, (stops[-1] if stops else 0.0) + 2.0, math.inf)


def _steady_flight(run: Run) -> np.ndarray:
    """Steady flight: airborne above z_cg (the position loop and the ACM active), the reference
    not accelerating (|a_ref| < 0.1 m/s^2), ALCGP's Delta_h not moving, after the take-off
    (2 s after the first stop of the reference) and not within 2 s of ATCGP releasing the attitude."""
    f = run.frame
    t = f["time"].to_numpy()
    a = np.sqrt(sum(series(f, f"ref.a{c}_ref") ** 2 for c in "xyz"))
    low = series(f, "planner.c_z") > 0.5
    recent = np.zeros(len(t), dtype=bool)
    for k in np.flatnonzero(low[:-1] & ~low[1:]):
        recent |= (t > t[k]) & (t < t[k] + 2.0)
    moving = np.abs(np.gradient(series(f, "planner.dh"), t)) > 1e-3
    first_stop = next((e for e in reference_events(run) if e > liftoff(run)), math.inf)
    return (t > first_stop + 2.0) & (a < 0.1) & ~low & ~recent & ~moving


def _flight_rms(run: Run, windows) -> dict[str, float]:
    mask = np.zeros(len(run.frame), dtype=bool)
    for t0, t1 in windows:
        mask |= between(run.frame, t0, t1)
    return {a: rms(angle_error(run, a)[mask]) for a in ("phi", "theta")}


def c17(runs):
    smc = _flight_rms(runs["flight60"], flight_adjustments(runs["flight60"]))
    flc = _flight_rms(runs["flight60.flc"], flight_adjustments(runs["flight60.flc"]))
    cut = 1 - (smc["phi"] + smc["theta"]) / (flc["phi"] + flc["theta"])
    ok = cut > 0 and 0.2 <= cut <= 0.6
    return Claim("C17", "M", "Flight: angle fluctuation cut by about 40 % (V.4)", "~40 %",
                 f"{100 * cut:.1f} % (RMS roll+pitch error during the attitude adjustments)",
                 "SMC < FLC (O); cut 20-60 % (M)", ok, cut, ordering=cut > 0)


def c18(runs):
    r = runs["flight60"]
    f, mask = r.frame, _steady_flight(r)
    value = max(peak(series(f, "plant.phi")[mask]), peak(series(f, "plant.theta")[mask])) * DEG
    return Claim("C18", "M", "Roll and pitch below 2 deg in steady flight (V.4)", "< 2 deg",
                 f"{value:.2f} deg over {mask.sum() * float(np.median(np.diff(f['time']))):.1f} s of steady flight",
                 "max |phi|, |theta| < 2 deg in steady flight (above z_cg, reference not accelerating)",
                 value < 2.0, value)


def c19(runs):
    """A rate peak at each of the run's own attitude adjustments: each start, change and stop of
    the horizontal reference and ALCGP's first firing (the paper's 15, 25, 30, 38 s)."""
    r = runs["flight60"]
    f = r.frame
    t = f["time"].to_numpy()
    targets = sorted({round(t, 2) for t in horizontal_events(r) + alcgp_firings(r)[:1]})
    rate = np.hypot(series(f, "plant.p"), series(f, "plant.q"))
    kernel = np.ones(101) / 101
    smooth = np.convolve(rate, kernel, mode="same")
    found = []
    for event in targets:
        near = (t > event - 2) & (t < event + 2)
        baseline = np.median(smooth[between(f, event - 6, event + 6)])
        found.append(bool(near.any() and np.max(smooth[near]) > 1.5 * baseline))
    return Claim("C19", "O", "Rate peaks at t = 15, 25, 30, 38 s match the attitude adjustments (V.4)",
                 "15, 25, 30, 38 s", ", ".join(f"{tt:.1f} s: {'peak' if ok else 'none'}"
                                              for tt, ok in zip(targets, found)),
                 "a rate peak (1.5 x the local median) within +/- 2 s of each adjustment of the run "
                 "(horizontal reference starts, changes, stops; ALCGP's firing)", bool(found) and all(found))


def c20(runs):
    def top(key):
        f = runs[key].frame
        w = between(f, liftoff(runs[key]), math.inf)
        return max(peak(series(f, "plant.p")[w]), peak(series(f, "plant.q")[w]))

    smc, flc = top("flight60"), top("flight60.flc")
    order = smc < flc
    ok = order and 0.5 <= smc <= 1.5 and 1.0 <= flc <= 3.0
    # kind M like C6, C17, C21, C22, whose rules also join an ordering and a band; the note says
    # whether the ordering holds
    return Claim("C20", "M", "Body rates: FLC < 2 rad/s, SMC < 1 rad/s (V.4)", "FLC 2, SMC 1 rad/s",
                 f"FLC {flc:.2f} rad/s, SMC {smc:.2f} rad/s", "SMC < FLC (O); each within +/- 50 % (M)", ok, smc,
                 ordering=order)


def _table2_row(run: Run) -> dict[str, float]:
    """RMS errors against the planned trajectory while the scheme controls the position:
    airborne above z_cg.  Below z_cg ATCGP holds the attitude at zero by design, so the
    vehicle drifts with the wind (2.45 m/s) and x, y are not controlled there; over the whole
    run the landing drift (metres) would be all that x and y measure."""
    f = run.frame
    w = between(f, liftoff(run), math.inf) & (series(f, "planner.c_z") < 0.5)
    row = {a: rms((series(f, f"ref.{a}_ref") - series(f, f"plant.{a}"))[w]) for a in ("x", "y")}
    row["z"] = rms((series(f, "planner.z_d") - series(f, "plant.z"))[w])
    row.update({a: rms(angle_error(run, a)[w]) for a in ("phi", "theta")})
    return row


def c21(runs):
    smc, flc = _table2_row(runs["flight60"]), _table2_row(runs["flight60.flc"])
    order = all(smc[a] <= flc[a] for a in smc)
    bands = all(_within(smc[a], TABLE2["SMC"][a], 2) and _within(flc[a], TABLE2["FLC"][a], 2) for a in smc)
    text = "; ".join(f"{a}: FLC {flc[a]:.4f} / SMC {smc[a]:.4f}" for a in smc)
    return Claim("C21", "M", "Table 2: SMC RMS <= FLC RMS on x, y, z, phi, theta (V.4)",
                 "; ".join(f"{a}: {TABLE2['FLC'][a]} / {TABLE2['SMC'][a]}" for a in smc), text,
                 "SMC <= FLC on all five (O); each within x/÷ 2 of the table (M)", order and bands,
                 value=smc["phi"], ordering=order)


def c22(runs):
    smc, flc = _table2_row(runs["flight60"]), _table2_row(runs["flight60.flc"])
    cut = {a: 1 - smc[a] / flc[a] for a in ("phi", "theta")}
    table = {a: 1 - TABLE2["SMC"][a] / TABLE2["FLC"][a] for a in ("phi", "theta")}
    order = all(cut[a] > 0 for a in cut)
    ok = order and all(0.05 <= cut[a] <= 0.30 for a in cut)
    return Claim("C22", "M", "Roll and pitch RMS reduced by 15.48 % and 8.17 % (V.4)",
                 f"15.48 %, 8.17 % (Table 2 itself gives {100 * table['phi']:.2f} %, {100 * table['theta']:.2f} %)",
                 f"roll {100 * cut['phi']:.1f} %, pitch {100 * cut['theta']:.1f} %", "> 0 (O); 5-30 % (M)", ok,
                 cut["phi"], ordering=order)


def c23(runs):
    """The summary (V.5) says PID and FLC "did not adapt well to these random disturbances,
    resulting in relatively large oscillations in altitude, roll, pitch and yaw": the error RMS
    per channel is taken where the disturbances, not the jumps of the desired values, cause it
    (the mask of C14).  Over the whole run the altitude RMS would measure how fast each
    controller climbs after ALCGP's 3 m jump of z_d."""
    rows, ok = _case2(runs)
    text = "; ".join(f"{a}: " + " / ".join(f"{rows[c][f'c23_rms_{a}']:.4f}" for c in PAPER) for a in C23_CHANNELS)
    return _ordering_claim("C23", "PID, FLC > SMC",
                           f"error RMS outside the 2 s after reference changes, airborne, PID / FLC / SMC: {text}",
                           rows, ok)

ABLATION = (("1.5 rad misoperation at 0.5 m", "", "planners_off"),
            ("0.7 rad misoperation at 0.5 m", "moderate", "moderate_planners_off"),
            ("1.5 rad misoperation at 3 m (above z_cg)", "above_zcg", "above_zcg_planners_off"),
            ("gusts and top-of-range disturbances at 0.5 m", "gusts", "gusts_planners_off"))


def _ablation_outcome(run: Run) -> dict:
    f = run.frame
    tip = float(np.min(series(f, "plant.tipHeight")))
    drift = float(np.max(np.hypot(series(f, "plant.x") - series(f, "ref.x_ref"),
                                  series(f, "plant.y") - series(f, "ref.y_ref"))))
    return {"strike": tip <= 0.0, "tip": tip, "drift": drift}


def ablation(runs):
    """Not a claim of the paper but its point: near the ground the CG planners should prevent a rotor
    strike that happens without them.  The misoperation enters the desired attitude after the
    planners, so ATCGP cannot simply multiply it by 0: four conditions (a large and a moderate
    misoperation below z_cg, the large one above z_cg, gusts near the ground), each with the
    planners on and off.  It holds if with the planners on no condition strikes a rotor (the
    lowest rotor-disc point reaches the ground) that does not strike with them off, and at least
    one that strikes with them off does not with them on."""
    rows, prevented, caused = [], 0, 0
    for label, on, off in ABLATION:
        key_on = "ablation_misoperation" + (f".{on}" if on else "")
        r_on, r_off = _ablation_outcome(runs[key_on]), _ablation_outcome(runs[f"ablation_misoperation.{off}"])
        prevented += r_off["strike"] and not r_on["strike"]
        caused += r_on["strike"] and not r_off["strike"]
        rows.append(f"{label}: on {'strike' if r_on['strike'] else 'no strike'} (lowest tip {r_on['tip']:.2f} m, "
                    f"drift {r_on['drift']:.1f} m), off {'strike' if r_off['strike'] else 'no strike'} "
                    f"(lowest tip {r_off['tip']:.2f} m, drift {r_off['drift']:.1f} m)")
    ok = prevented > 0 and caused == 0
    return Claim("A1", "O", "Ablation: CG planners on and off near the ground (not in the paper)",
                 "on: fewer rotor strikes", "; ".join(rows),
                 "no strike with the planners on that is not one without them, and at least one prevented", ok)


CLAIMS: tuple[Callable, ...] = (c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12, c13, c14, c15, c16, c17,
                                c18, c19, c20, c21, c22, c23, ablation)
#: The claims' ids, in the order of CLAIMS.
CLAIM_IDS: tuple[str, ...] = tuple("A1" if f is ablation else f"C{f.__name__[1:]}" for f in CLAIMS)


def judge_all(runs: dict[str, Run]) -> list[Claim]:
    """C1-C23 and the ablation A1; a claim whose runs are missing is reported as not computed."""
    claims = []
    for function, cid in zip(CLAIMS, CLAIM_IDS):
        try:
            claims.append(function(runs))
        except KeyError as missing:
            claims.append(Claim(cid, "?", function.__doc__ or "", "", f"not computed: {missing}", "", False))
    return claims
