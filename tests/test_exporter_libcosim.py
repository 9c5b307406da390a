"""The exported FMUs load and run in OSP libcosim, and agree with fmpy."""

from __future__ import annotations

import pytest
from fmpy import simulate_fmu

from tests.libcosim_run import run_in_libcosim


@pytest.mark.parametrize("name, outputs", [
    ("HarmonicOscillator", ["x", "v"]),
    ("FirstOrder", ["y"]),
    ("Saturation", ["y", "z"]),
    ("ArrayModel", ["y"]),
    ("Coverage", ["a", "t"]),
])
def test_runs_in_libcosim(test_fmus, name, outputs):
    got = run_in_libcosim(test_fmus[name], stop_time=1.0, step=0.01, outputs=outputs)
    ref = simulate_fmu(str(test_fmus[name]), fmi_type="CoSimulation", stop_time=1.0,
                       output_interval=0.01, output=outputs)
    for o in outputs:
        assert got[o] == pytest.approx(ref[o][-1], rel=1e-12, abs=1e-12)
