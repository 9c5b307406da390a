"""Co-Simulation: a time event a few rounding errors before a communication point.

fmpy's communication points are n*h: the 600th of 1e-4 s is 0.060000000000000005, one ulp past
a time event at 0.06.  After the event the step's remaining 6.9e-18 s is no step of the method;
the integrator took it for a step that had shrunk below rounding and stopped with an error.  The
class of the MSL examples whose CS run "fell below rounding at a switching instant"
(TotalHarmonicDistortion, the two FFT rectifiers, the triacs, NandGate at 1 ns,
DifferentialAmplifier): such a sliver is now crossed by explicit Euler, exact to rounding."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.backend.compiler import LINUX64
from tests.exporting import export_text

MODEL = """model Sliver "a time event an ulp before a communication point"
  Real x(start = 0, fixed = true);
  Real u = if time >= 0.06 then 1 else 0;
equation
  der(x) = u - x;
end Sliver;
"""


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return export_text(tmp_path_factory.mktemp("sliver"), MODEL, "Sliver", platforms=(LINUX64,), frontend="new")


def test_a_step_that_ends_an_ulp_past_a_time_event_is_taken(fmu):
    assert 600 * 1e-4 > 0.06  # the premise: the communication point is past the event
    result = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=0.1, output_interval=1e-4,
                          output=["x"])
    t = result["time"]
    want = np.where(t > 0.06, 1 - np.exp(-(t - 0.06)), 0.0)
    assert t[-1] == pytest.approx(0.1)
    assert np.max(np.abs(result["x"] - want)) < 1e-9
