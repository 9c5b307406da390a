"""Every closed-loop FMU in two FMI importers we did not write, with the FMU's defaults.

Reference-FMUs' fmusim and the FMU Compliance Checker (``../shared/tools/fmi-importers``;
the tests skip, saying why, where they are absent) run each example in Co-Simulation and in
Model Exchange with nothing but its DefaultExperiment: fmusim's CS steps at its stepSize and
its ME is forward Euler at that step; the Checker's CS communicates at StopTime/500, and its
ME is forward Euler at the DefaultExperiment's step, given with ``-h`` (its own default,
StopTime/500, is 0.03-0.12 s: no explicit method integrates the SMC loops, whose fastest
eigenvalues reach 1.8e4 1/s, there, and the FMU then stops with an error rather than return
garbage; docs/integrators.md).  Each run is compared with a tight reference, fmpy's CVode at
rtol 1e-9: positions within 1 cm, roll and pitch within 0.1 degree, over the experiment, or,
where ALCGP's firing is decided by less than that (the attitude error reaches the threshold eLim
within the bound), with the reference of a threshold that close (:func:`_threshold_scan`).
"""

from __future__ import annotations

import math
import subprocess
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ROOT.parent / "shared" / "tools" / "fmi-importers"
FMUS = ROOT / "fmus"

CLOSED_LOOPS = ["Hover", "HoverDisturbed", "Case1Takeoff", "Case2Landing", "Case2LandingPID",
                "Case2LandingFLC", "Flight60", "Flight60FLC", "MisoperationWithPlanners",
                "MisoperationWithoutPlanners"]
POSITION = ("x", "y", "z")
ATTITUDE = ("phi", "theta")
POSITION_TOL = 0.01             # m
ATTITUDE_TOL = math.radians(0.1)

#: The ablation overturns and tumbles, without the planners and (the misoperation entering after
#: them, issue 15) with them: after the overturn the flight is chaotic (any two correct
#: integrators part), so it is compared up to the overturn only.
UNTIL_OVERTURN = {"MisoperationWithoutPlanners", "MisoperationWithPlanners"}


@cache
def _tools() -> Path:
    if not (TOOLS / "bin" / "fmusim").exists():
        pytest.skip(f"the independent importers are not here ({TOOLS}): they come with shared/")
    setup = subprocess.run(["sh", str(TOOLS / "setup.sh")], capture_output=True, text=True)
    if setup.returncode != 0:
        pytest.skip(f"the importers cannot run here: {setup.stdout.strip()} {setup.stderr.strip()}")
    return TOOLS / "bin"


def _fmu(name: str) -> Path:
    path = FMUS / f"{name}.fmu"
    if not path.exists():
        pytest.skip(f"{path} is not built (make fmus)")
    return path


@cache
def _reference(name: str, threshold: float = 1.0) -> pd.DataFrame:
    """fmpy's CVode at rtol 1e-9; ``threshold`` scales ALCGP's eLim (see :func:`_threshold_scan`)."""
    start = {} if threshold == 1.0 else {"planner.eLim": threshold * _elim(name)}
    r = simulate_fmu(str(_fmu(name)), fmi_type="ModelExchange", solver="CVode",
                     relative_tolerance=1e-9, output_interval=1e-3, start_values=start,
                     output=[*POSITION, *ATTITUDE, "overturned"])
    return pd.DataFrame({k: r[k] for k in r.dtype.names})


@cache
def _elim(name: str) -> float | None:
    """ALCGP's threshold eLim of the example [rad], None if it has no planner."""
    for v in read_model_description(str(_fmu(name))).modelVariables:
        if v.name == "planner.eLim":
            return float(v.start)
    return None


def _run(tool: str, interface: str, name: str, out: Path) -> pd.DataFrame:
    bin_ = _tools()
    fmu = _fmu(name)
    if tool == "fmusim":
        command = [str(bin_ / "fmusim"), "--interface-type", interface, "--output-file", str(out), str(fmu)]
    else:
        command = [str(bin_ / "fmuCheck.linux64"), "-k", interface, "-o", str(out)]
        if interface == "me":
            command += ["-h", str(float(read_model_description(str(fmu)).defaultExperiment.stepSize))]
        command.append(str(fmu))
    done = subprocess.run(command, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, \
        f"{' '.join(command)} exited {done.returncode}:\n{done.stdout[-2000:]}{done.stderr[-2000:]}"
    frame = pd.read_csv(out)
    frame.columns = [c.strip().strip('"') for c in frame.columns]
    return frame


#: Known to miss the bound, measured 2026-12-20 with the tuned gains (issue 15), each for its own
#: reason (the scan of :func:`_threshold_scan` explains none of them; it is not run for them):
#: - Flight60FLC in ME, forward Euler at the DefaultExperiment's 1e-4 s: 0.48 (fmusim) and 0.43
#:   (Checker) degree of roll at 2.40 s.  The tuned Table 1 FLC's roll loop is fast and lightly
#:   damped (Kp 545 N m/rad, Kd 0.5 N m s/rad: about 310 rad/s at a damping ratio of 0.14), ATCGP's
#:   step of the demand at z_cg (2.36 s) rings it, and Euler at h*omega = 0.03 changes the ringing
#:   by that much; elsewhere the flights agree within 0.013 degree.
#: (Flight60FLC in fmusim's CS, 0.19 degree of roll at 39 s, was here until 2026-12-25: it agrees
#: since the FMU's TR-BDF2 holds each step's local error to a tenth of the tolerance.)
#: Strict: an entry must go when it passes.
KNOWN_FAILING = {("Flight60FLC", "fmusim", "me"), ("Flight60FLC", "checker", "me")}
_IMPORTERS = [("fmusim", "cs"), ("fmusim", "me"), ("checker", "cs"), ("checker", "me")]


#: the longest runs (fmusim's forward Euler at 1e-4 s over the longest flights: 36 to 74 s each on
#: 2 cores, 2026-12-25; the Compliance Checker's ME run of Case2LandingFLC, 74 s loaded) are in the
#: slow tier, to keep .ci/run within its budget; the others of their flights, and these loops in
#: the other importers, stay in the default tier
SLOW = {("Flight60", "fmusim", "me"), ("Case2LandingFLC", "fmusim", "me"), ("Case2Landing", "fmusim", "me"),
        ("Case2LandingFLC", "checker", "me")}


def _case(name: str, tool: str, interface: str):
    marks = [pytest.mark.slow] if (name, tool, interface) in SLOW else []
    if (name, tool, interface) in KNOWN_FAILING:
        marks.append(pytest.mark.xfail(strict=True, reason="see KNOWN_FAILING"))
    return pytest.param(name, tool, interface, marks=marks)


def _worst(name: str, got: pd.DataFrame, ref: pd.DataFrame) -> tuple[float, str]:
    """The largest error over the bound (< 1: within) and where it is."""
    t = got["time"].to_numpy()
    keep = np.ones_like(t, dtype=bool)
    if name in UNTIL_OVERTURN:
        over = ref["time"][ref["overturned"] > 0.5]
        assert len(over), "the reference overturns"
        keep = t < over.iloc[0]
    worst, where = 0.0, ""
    for signal, tol in [*((s, POSITION_TOL) for s in POSITION), *((s, ATTITUDE_TOL) for s in ATTITUDE)]:
        error = np.abs(got[signal].to_numpy() - np.interp(t, ref["time"], ref[signal]))[keep]
        i = int(np.argmax(error))
        if error[i] / tol > worst:
            worst, where = error[i] / tol, f"|d{signal}| = {error[i]:.3g} at t = {t[keep][i]:.4g} s (bound {tol:.3g})"
    return worst, where


def _threshold_scan(name: str, got: pd.DataFrame) -> tuple[float, float]:
    """The ALCGP threshold within the attitude bound of eLim that fits ``got`` best: (factor, worst).

    ALCGP fires when the attitude error ||e|| exceeds eLim, and Delta_h rises to k_z*||e|| >= 2.5 m:
    a flight whose ||e|| reaches eLim to within the test's own attitude bound has its firing, and
    all that follows, decided by the integration error (the tuned Case 2 SMC crosses eLim by 2e-6
    rad at 11.62 s, fmusim's Euler sees it 1.1 ms later; the tuned FLC's error peaks 1e-5 rad below
    it at 11.48 s in CVode, just above it in forward Euler, and fires 0.2 s earlier).  Such a flight
    is right when it is the flight of a threshold that close: eLim*(1 + f), |f| <= ATTITUDE_TOL/eLim
    (3.5 %), searched on 15 points, then refined 8 times by halves around the best (to 2e-5: the
    error is V-shaped in f about the threshold that fires at the importer's instant, 1.5e-4 wide
    within the bound on Flight60)."""
    elim = _elim(name)
    span = ATTITUDE_TOL / elim

    @cache
    def worst(factor: float) -> float:
        return _worst(name, got, _reference(name, round(factor, 9)))[0]

    grid = np.linspace(1 - span, 1 + span, 15)
    best = min(grid, key=worst)
    step = grid[1] - grid[0]
    for _ in range(8):
        step /= 2
        best = min((best - step, best, best + step), key=worst)
    return float(best), worst(best)


@pytest.mark.parametrize("name, tool, interface", [_case(n, t, i) for n in CLOSED_LOOPS for t, i in _IMPORTERS])
def test_closed_loop_in_an_independent_importer(tmp_path, name, tool, interface):
    got = _run(tool, interface, name, tmp_path / "out.csv")
    ref = _reference(name)
    t = got["time"].to_numpy()
    # the run reached the experiment's stop time (fmusim's last rows may fall a few steps short:
    # it counts time by accumulation)
    stop = ref["time"].iloc[-1]
    assert t[-1] >= stop - max(1e-3, 2e-5 * stop), f"the run ended at t = {t[-1]}"
    worst, where = _worst(name, got, ref)
    if worst < 1 or _elim(name) is None or (name, tool, interface) in KNOWN_FAILING:
        assert worst < 1, f"{name} {tool} {interface}: {where}"
        return
    factor, fitted = _threshold_scan(name, got)
    assert fitted < 1, (f"{name} {tool} {interface}: {where}; nor is it the flight of an ALCGP threshold "
                        f"within the attitude bound (best eLim x {factor:.5f}: {fitted:.2f} of the bound)")


def test_hover_stays_on_the_axis(tmp_path):
    # the first observation: fmusim CS at its defaults drifted 0.33 m in a hover
    got = _run("fmusim", "cs", "Hover", tmp_path / "hover.csv")
    assert np.max(np.abs(got["x"])) < 1e-3 and np.max(np.abs(got["y"])) < 1e-3
