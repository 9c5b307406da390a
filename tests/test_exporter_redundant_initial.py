"""Initial equations that the others already determine: ``fixed = true`` on two states that a
constraint ties (the MSL's ``GenerationOfFMUs`` examples, two capacitors' voltages through
adaptors).  Such an equation is not solved for but kept as a check: consistent starts export
with a warning and give the analytic answer; contradicting ones stop the FMU at
initialization with the equation named, never a silently chosen one."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

MODELS = """package Redundant
  model Tied "x2 = 2 x1 ties the states; both fixed, consistently"
    parameter Real x20 = 2;
    Real x1(start = 1, fixed = true);
    Real x2(start = x20, fixed = true);
    Real F "the constraint's force";
  equation
    der(x1) = -x1 + F;
    der(x2) = -x2 - F / 2;
    x2 = 2 * x1;
  end Tied;
end Redundant;
"""


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("redundant")
    (out / "Redundant.mo").write_text(MODELS)
    done = subprocess.run([sys.executable, "-m", "fmuexport", "export", "--frontend", "new", "--class",
                           "Redundant.Tied", "--out", str(out), str(out / "Redundant.mo"), "--platforms", "linux64"],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return out / "Tied.fmu", done.stderr


def test_the_export_says_which_equation_it_checks_instead_of_solving(exported):
    _, stderr = exported
    assert "warning:" in stderr and "redundant" in stderr and "x2 = x20" in stderr


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_consistent_starts_give_the_analytic_answer(exported, fmi_type):
    fmu, _ = exported
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01,
                          relative_tolerance=1e-8, output=["x1", "x2"])
    exact = np.exp(-result["time"])
    assert np.max(np.abs(result["x1"] - exact)) < 1e-5
    assert np.max(np.abs(result["x2"] - 2 * exact)) < 1e-5


def test_contradicting_starts_stop_at_initialization_naming_the_equation(exported):
    fmu, _ = exported
    messages = []
    with pytest.raises(FMICallException):
        simulate_fmu(str(fmu), stop_time=1.0, start_values={"x20": 3.0},
                     logger=lambda *args: messages.append(args[-1].decode() if isinstance(args[-1], bytes)
                                                          else str(args[-1])))
    assert any("inconsistent" in m and "x2 = x20" in m and "Redundant.mo" in m for m in messages), messages
