"""A limiter in a loop with positive feedback (a Schmitt trigger): the loop has three solutions in
the hysteresis band, and the model moves from one saturation to the other only where the one it
is on ceases to exist.  The class of the MSL's ``IdealizedOpAmpLimited`` with ``strict = false``
(``Modelica.Electrical.Analog.Examples.OpAmps.SignalGenerator``).

Two things had to hold, and did not:
- an event that leaves a saturation can end on the loop's unstable solution (``vout = V0*vin``
  at the limit, consistent to rounding).  Its indicator then rests within rounding of zero on the
  far side of its relation, and an importer's root finder never saw it cross: ``vout`` ran on
  along the unstable branch, past the limit, without an event (ME, silently wrong);
- ``smooth(0, ...)`` generated no events, so the loop's solution jumped at an integrator's trial
  point, to whichever branch Newton found.

The answer is a relay: with c = -10 cos(2 pi' t) and vin = k vout + c, the low saturation holds
while V0 (c - 15 k) < -15, i.e. until c > 15 k - 15/V0, and the high one until c < -(15 k - 15/V0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from fmuexport.backend.compiler import LINUX64
from fmuexport.export import export_fmu

V0, K, PI = 15000.0, 0.5, 3.14159
LIMITER = {
    "events": "if V0*vin > 15 then 15 else if V0*vin < -15 then -15 else V0*vin",
    "smooth0": "smooth(0, if V0*vin > 15 then 15 else if V0*vin < -15 then -15 else V0*vin)",
}


def _package() -> str:
    models = []
    for name, limiter in LIMITER.items():
        models.append(f"""  model Schmitt_{name} "a Schmitt trigger driven by a cosine"
    parameter Real V0 = {V0};
    parameter Real k = {K} "the fraction of vout fed back";
    Real c = -10*cos(2*{PI}*time) "the drive";
    Real vin;
    Real vout(start = -15);
  equation
    vin = k*vout + c;
    vout = {limiter};
  end Schmitt_{name};""")
    models.append("""  model Smooth1 "smooth(1, ...): continuous with its derivative, no events needed"
    Real x(start = -1, fixed = true);
    Real y;
  equation
    der(x) = 1;
    y = smooth(1, if x > 0 then x^2 else 0);
  end Smooth1;""")
    return "package Hysteresis\n" + "\n".join(models) + "\nend Hysteresis;\n"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("hysteresis")
    (out / "Hysteresis.mo").write_text(_package())
    return {name: export_fmu([out / "Hysteresis.mo"], f"Hysteresis.{name}", out, platforms=(LINUX64,),
                             frontend="new")
            for name in [f"Schmitt_{n}" for n in LIMITER] + ["Smooth1"]}


def _relay(t: np.ndarray) -> tuple[np.ndarray, list[float]]:
    """vout of the ideal relay, and its switching times."""
    threshold = 15 * K - 15 / V0
    omega = 2 * PI
    rise = math.acos(-threshold / 10)  # the phase where c rises through +threshold
    fall = 2 * math.pi - math.acos(threshold / 10)  # ... and falls through -threshold
    switches = [(angle + 2 * math.pi * n) / omega for n in range(3) for angle in (rise, fall)]
    phase = np.mod(omega * t, 2 * math.pi)
    return np.where((phase > rise) & (phase < fall), 15.0, -15.0), switches


@pytest.mark.parametrize("limiter", list(LIMITER))
@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_schmitt_trigger_switches_where_its_saturation_ends(exported, limiter, fmi_type):
    result = simulate_fmu(str(exported[f"Schmitt_{limiter}"]), fmi_type=fmi_type, stop_time=2.0,
                          output_interval=0.001, output=["vout"])
    t = result["time"]
    want, switches = _relay(t)
    # away from the switching instants (ME records an event's left limit too; CS locates it
    # within its own tolerance)
    away = np.min(np.abs(t[:, None] - np.array(switches)[None, :]), axis=1) > 1e-4
    assert np.max(np.abs(result["vout"][away] - want[away])) < 1e-6
    assert np.max(np.abs(result["vout"])) < 15 + 1e-6  # never along the unstable branch past a limit


def test_smooth_of_order_zero_generates_events_and_of_order_one_does_not(exported):
    def indicators(name: str) -> int:
        return read_model_description(str(exported[name])).numberOfEventIndicators

    assert indicators("Schmitt_smooth0") == indicators("Schmitt_events") == 2
    assert indicators("Smooth1") == 0
