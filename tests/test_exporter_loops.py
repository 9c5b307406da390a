"""Algebraic loops: Newton's method in the FMU, and a clear error where it finds no solution."""

from __future__ import annotations

import ctypes
import math
import os
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from fmuexport.backend.compiler import LINUX64
from fmuexport.export import export_fmu
from regression.run import default_library
from tests.fmu_calls import me_instance, remove

#: the MSL beside the repository, else the first on the MODELICAPATH
_PATH = [Path(p) for p in os.environ.get("MODELICAPATH", "").split(os.pathsep) if p]
MSL = next((p for p in (default_library(), *_PATH) if (p / "Modelica" / "package.mo").is_file()), default_library())

NO_SOLUTION = """package Loops
  model NoSolution "x^2 + 1 + time = 0 has no real solution"
    Real x(start = 1);
  equation
    x * x + 1 + time = 0;
  end NoSolution;
  model Cubic "x^3 + x = 2 + time: one real root, from a poor start"
    Real x(start = -10);
  equation
    x ^ 3 + x = 2 + time;
  end Cubic;
  model Kink "an amplifier (gain 1e4, saturating at 15 V) drives 10 kOhm, its input fed back by
    100 kOhm: a Jacobian column by a step of 1.5e-8 A is 15 V, across the saturation"
    Real i(start = 0) "the output current, about -1 mA";
    Real vout;
    Real s = -100.001 - 1e-4 * time;
  equation
    vout = min(max(1e4 * (s - 1e5 * i), -15), 15);
    vout = 1e4 * i;
  end Kink;
  model Runaway "y^2 = 1 - x: the loop for y has no solution where x > 1"
    Real x(start = 0, fixed = true);
    Real y(start = 1);
  equation
    der(x) = y - 2;
    y * y = 1 - x;
  end Runaway;
  model AfterLoop "b reads two unknowns of one loop and, reused, the alias a = -x computed after it"
    Real x(start = 1);
    Real y(start = 0);
    Real b;
    Real a;
  equation
    x ^ 3 + y = 1 + time;
    y ^ 3 - x = 0;
    b = -(-x - y);
    a = -x;
  end AfterLoop;
  model FixedZero "a capacitance fixed at 0 (Evaluate = true), passed on: v = sin(time), no state"
    parameter Real C0 = 0 annotation(Evaluate = true);
    parameter Real C = C0;
    Real v(start = 0);
  equation
    C * der(v) + v = sin(time);
  end FixedZero;
  model Schmitt "an inverting Schmitt trigger: gain 1e5 saturating at 15 V, 1/15 of the output fed
    back; a branch ends where the input crosses the threshold, +-1 V, and the output jumps"
    Real vIn = -5 + 250 * time "a ramp from below the lower threshold (one solution at the start)";
    Real x(start = -1) "the fed-back input";
    Real vOut;
  equation
    vOut = noEvent(if 1e5 * (x - vIn) > 15 then 15 else if 1e5 * (x - vIn) < -15 then -15 else 1e5 * (x - vIn));
    vOut - x = 14 * x;
  end Schmitt;
end Loops;
"""


@pytest.fixture(scope="module")
def loops(tmp_path_factory):
    root = tmp_path_factory.mktemp("loops")
    (root / "Loops.mo").write_text(NO_SOLUTION)
    return {name: export_fmu([root / "Loops.mo"], f"Loops.{name}", root / "out")
            for name in ("NoSolution", "Cubic", "Kink", "Runaway", "AfterLoop", "Schmitt")} | {
        # the compiler's own front end (the one of the CLI) reads Evaluate = true
        "FixedZero": export_fmu([root / "Loops.mo"], "Loops.FixedZero", root / "out", frontend="new")}


def test_a_loop_without_solution_is_an_error_naming_the_loop(loops):
    messages = []
    with pytest.raises(Exception):  # noqa: B017 - fmpy raises a plain Exception for an FMU's error status
        simulate_fmu(str(loops["NoSolution"]), stop_time=1.0,
                     logger=lambda *args: messages.append(args[-1].decode() if isinstance(args[-1], bytes)
                                                          else str(args[-1])),
                     debug_logging=True)
    text = "\n".join(messages)
    assert "the algebraic loop for x" in text and "Newton did not converge" in text, text


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_newton_finds_the_root_from_a_poor_start(loops, fmi_type):
    result = simulate_fmu(str(loops["Cubic"]), fmi_type=fmi_type, stop_time=1.0, output=["x"])
    for t, x in zip(result["time"], result["x"]):
        assert abs(x ** 3 + x - 2 - t) < 1e-10, (t, x)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_newton_solves_a_saturating_amplifier_to_its_precision(loops, fmi_type):
    # a Jacobian by steps relative to the unknowns (not 1.5e-8 A for a milliampere), and
    # convergence on the full Newton step, not on a step the line search shortened
    result = simulate_fmu(str(loops["Kink"]), fmi_type=fmi_type, stop_time=1.0, output=["i", "vout"])
    for t, i, vout in zip(result["time"], result["i"], result["vout"]):
        s = -100.001 - 1e-4 * t
        assert abs(vout - 1e4 * i) < 1e-7 and abs(vout - 1e4 * (s - 1e5 * i)) < 1e-6, (t, i, vout)


def test_a_loop_failing_at_a_trial_point_of_me_is_a_warning_with_nan_derivatives(loops):
    """An integrator's trial point where a loop has no solution: NaN derivatives and a warning
    (the integrator shortens its step), the instance usable; at a completed step, an error."""
    fmu = me_instance(loops["Runaway"])
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        assert not fmu.newDiscreteStates()[0]
        fmu.enterContinuousTimeMode()
        fmu.setContinuousStates((ctypes.c_double * 1)(2.0), 1)   # y * y = -1
        dx = (ctypes.c_double * 1)()
        fmu.getDerivatives(dx, 1)
        assert math.isnan(dx[0])
        assert any("the algebraic loop for" in m and "NaN" in m for m in fmu.messages), fmu.messages
        fmu.setContinuousStates((ctypes.c_double * 1)(float("nan")), 1)  # the integrator's next iterate
        fmu.getDerivatives(dx, 1)
        assert math.isnan(dx[0])
        fmu.setContinuousStates((ctypes.c_double * 1)(0.75), 1)  # the shorter step
        fmu.getDerivatives(dx, 1)
        assert abs(dx[0] - (0.5 - 2)) < 1e-12
        assert fmu.completedIntegratorStep() == (False, False)
        fmu.setContinuousStates((ctypes.c_double * 1)(2.0), 1)
        with pytest.raises(FMICallException):   # never an accepted step with NaN
            fmu.completedIntegratorStep()
        assert "has no solution" in fmu.messages[-1], fmu.messages
    finally:
        fmu.freeInstance()
        remove(fmu)


SWITCHED_CAPACITOR = """model SwitchedCapacitorCharging
  "a switched capacitor (0.1 F, 10 Hz) pumps a 1 V step at t = 1 into 1 F: each cycle moves
  a tenth-and-a-bit of the difference, vC = 1 - (10/11)^k after k cycles"
  Modelica.Electrical.Analog.Sources.StepVoltage V(startTime = 1, V = 1);
  Modelica.Electrical.Analog.Examples.Utilities.SwitchedCapacitor R1(clock = 0.1, R = 1);
  Modelica.Electrical.Analog.Basic.Capacitor C(C = 1, v(start = 0, fixed = true));
  Modelica.Electrical.Analog.Basic.Ground G;
equation
  connect(V.p, R1.p);
  connect(R1.n, C.p);
  connect(C.n, G.p);
  connect(V.n, G.p);
end SwitchedCapacitorCharging;
"""


@pytest.mark.skipif(not (MSL / "Modelica" / "package.mo").is_file(), reason=f"the MSL is not at {MSL}")
@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_linear_loop_of_ideal_switches_is_solved_at_the_event_that_switches_them(tmp_path, fmi_type):
    # CauerLowPassSC: at the step, the ideal switches' loop from its last values (currents of
    # 1e5 A) has a finite-difference Jacobian that lost their 1e-5 Ohm; solved as linear
    (tmp_path / "SC.mo").write_text(SWITCHED_CAPACITOR)
    fmu = export_fmu([tmp_path / "SC.mo"], "SwitchedCapacitorCharging", tmp_path / "out", library_path=[MSL],
                     frontend="new", platforms=(LINUX64,))
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=2.1, output=["C.v"], output_interval=0.025)
    for k in range(10):
        t = 1.075 + 0.1 * k
        v = float(np.interp(t, result["time"], result["C.v"]))
        assert abs(v - (1 - (10 / 11) ** (k + 1))) < 1e-4, (k, t, v)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_an_equation_after_a_loop_waits_for_the_variable_it_reuses(loops, fmi_type):
    # it read two unknowns of the loop, and the loop's completion counted twice: b came before
    # the alias a it reads, from the value a had at the last evaluation (HeatingNPN_NORGate's
    # heat flow into its capacitor)
    result = simulate_fmu(str(loops["AfterLoop"]), fmi_type=fmi_type, stop_time=1.0, output=["x", "y", "b"])
    for t, x, y, b in zip(result["time"], result["x"], result["y"], result["b"]):
        assert abs(x ** 3 + y - 1 - t) < 1e-9 and abs(b - (x + y)) < 1e-9, (t, x, y, b)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_factor_fixed_at_zero_takes_its_derivative_out(loops, fmi_type):
    result = simulate_fmu(str(loops["FixedZero"]), fmi_type=fmi_type, stop_time=1.0, output=["v"])
    assert np.allclose(result["v"], np.sin(result["time"]), atol=1e-12)
    md = read_model_description(str(loops["FixedZero"]))
    assert md.numberOfContinuousStates == 0
    assert {v.name: v.variability for v in md.modelVariables if v.name in ("C0", "C")} == \
        {"C0": "constant", "C": "constant"}   # fixed at export: not tunable


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_schmitt_trigger_jumps_to_its_other_branch(loops, fmi_type):
    # Newton's method stalls at the kink where the branch ends (a local minimum of the residual,
    # no root); the one-unknown loop's bracketing search finds the other branch
    result = simulate_fmu(str(loops["Schmitt"]), fmi_type=fmi_type, stop_time=0.05, output=["vIn", "x", "vOut"],
                          output_interval=0.001)
    for t, v, x, out in zip(result["time"], result["vIn"], result["x"], result["vOut"]):
        assert abs(out - 15 * x) < 1e-9 and abs(abs(out) - 15) < 1e-9, (t, v, x, out)
        if abs(abs(v) - 1) > 0.05:   # away from the thresholds: the branch hysteresis selects
            expected = -15 if v > 1 else 15
            assert abs(out - expected) < 1e-9, (t, v, out)
