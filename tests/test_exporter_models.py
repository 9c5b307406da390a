"""Exported test models against their analytic answers.

Model Exchange runs under fmpy's CVode at the models' Tolerance (1e-10), and must
match the analytic solution to 1e-6 relative.  Co-Simulation uses the FMU's own
fixed-step RK4; for a linear system that integrator is the matrix
P = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24 per step, so the CS result must equal
P^n x0 to rounding, and its distance from the exact solution must shrink like h^4.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from numpy.testing import assert_allclose
from scipy.integrate import quad
from scipy.linalg import expm

from tests.fmu_calls import cs_instance


def rk4_matrix(A: np.ndarray, h: float) -> np.ndarray:
    hA = A * h
    identity = np.eye(len(A))
    return identity + hA + hA @ hA / 2 + hA @ hA @ hA / 6 + hA @ hA @ hA @ hA / 24


@pytest.mark.parametrize(
    "name", ["HarmonicOscillator", "FirstOrder", "Saturation", "ArrayModel", "Coverage", "NanModel"]
)
def test_validates(test_fmus, name):
    assert validate_fmu(str(test_fmus[name])) == []


def test_harmonic_oscillator_me(test_fmus):
    w = 2 * math.pi * 0.25
    r = simulate_fmu(str(test_fmus["HarmonicOscillator"]), fmi_type="ModelExchange", output_interval=0.01)
    assert_allclose(r["x"], np.cos(w * r["time"]), rtol=0, atol=1e-6)
    assert_allclose(r["v"], -w * np.sin(w * r["time"]), rtol=0, atol=1e-6 * w)


@pytest.mark.parametrize("step", [1e-2, 5e-3])
def test_harmonic_oscillator_cs_is_rk4(test_fmus, step):
    w = 2 * math.pi * 0.25
    A = np.array([[0.0, 1.0], [-w * w, 0.0]])
    r = simulate_fmu(str(test_fmus["HarmonicOscillator"]), fmi_type="CoSimulation",
                     output_interval=0.1, start_values={"internalStepSize": step, "fixedStepSolver": True})
    P = np.linalg.matrix_power(rk4_matrix(A, step), round(0.1 / step))
    state = np.array([1.0, 0.0])
    expected = []
    for _ in r["time"]:
        expected.append(state)
        state = P @ state
    assert_allclose(np.column_stack([r["x"], r["v"]]), np.array(expected), rtol=0, atol=1e-12)


def test_rk4_error_falls_as_h4(test_fmus):
    w = 2 * math.pi * 0.25
    errors = []
    for step in (0.04, 0.02, 0.01):
        r = simulate_fmu(str(test_fmus["HarmonicOscillator"]), fmi_type="CoSimulation",
                         output_interval=0.2, start_values={"internalStepSize": step, "fixedStepSolver": True})
        errors.append(np.max(np.abs(r["x"] - np.cos(w * r["time"]))))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(13 < q < 19 for q in ratios), ratios  # 2^4 = 16


def test_first_order_both_modes(test_fmus):
    k, T, u = 1.5, 0.4, 2.0  # u's start is modified to 2 in the extends clause
    # CS: the adaptive Rosenbrock 2(3) at the experiment's tolerance (1e-10 per step) accumulates
    # over its steps to ~1e-8 of the range; the fixed-step RK4 is checked above
    for kind, tol in (("ModelExchange", 1e-6), ("CoSimulation", 1e-7)):
        r = simulate_fmu(str(test_fmus["FirstOrder"]), fmi_type=kind, output_interval=0.01)
        assert_allclose(r["y"], k * u * (1 - np.exp(-r["time"] / T)), rtol=0, atol=tol * k * u)


def test_saturation(test_fmus):
    def clamp_sine(t):
        return min(1.0, max(-1.0, 2 * math.sin(3 * t)))

    kinks = [t for t in np.arange(0, 3, 1e-4) if abs(abs(2 * math.sin(3 * t)) - 1) < 2e-4]
    for kind, tol in (("ModelExchange", 1e-6), ("CoSimulation", 1e-6)):
        r = simulate_fmu(str(test_fmus["Saturation"]), fmi_type=kind, output_interval=0.01)
        assert_allclose(r["y"], [clamp_sine(t) for t in r["time"]], rtol=0, atol=1e-12)
        integral = [quad(clamp_sine, 0, t, points=[k for k in kinks if k < t] or None, limit=200)[0]
                    for t in r["time"]]
        assert_allclose(r["z"], integral, rtol=0, atol=tol)


def test_saturation_assert_rejects_inconsistent_limits(test_fmus):
    fmu = cs_instance(test_fmus["Saturation"])
    fmu.setReal([fmu.vr["uMax"]], [-1.0])  # uMin = -uMax becomes 1 > uMax
    fmu.enterInitializationMode()
    with pytest.raises(Exception) as error:
        fmu.exitInitializationMode()
    assert getattr(error.value, "status", None) == 3
    assert any("uMax must not be below uMin" in m for m in fmu.messages)


def test_array_model(test_fmus):
    A = np.array([[-1.0, 2, 0], [-2, -1, 0], [0, 0, -3]])
    b = np.array([0.0, 1, 1]) * 0.5
    x0 = np.ones(3)
    r = simulate_fmu(str(test_fmus["ArrayModel"]), fmi_type="ModelExchange", output_interval=0.01,
                     output=["x[1]", "x[2]", "x[3]", "y"])
    exact = np.array([expm(A * t) @ x0 + np.linalg.solve(A, (expm(A * t) - np.eye(3)) @ b)
                      for t in r["time"]])
    got = np.column_stack([r["x[1]"], r["x[2]"], r["x[3]"]])
    assert_allclose(got, exact, rtol=0, atol=1e-6)
    assert_allclose(r["y"], exact.sum(axis=1), rtol=0, atol=3e-6)
    # CS: the affine system as a linear one on (x, 1)
    Aa = np.zeros((4, 4))
    Aa[:3, :3], Aa[:3, 3] = A, b
    h = 1e-3
    P = np.linalg.matrix_power(rk4_matrix(Aa, h), 10)
    r = simulate_fmu(str(test_fmus["ArrayModel"]), fmi_type="CoSimulation", output_interval=0.01,
                     output=["x[1]", "x[2]", "x[3]"], start_values={"fixedStepSolver": True})
    state, expected = np.append(x0, 1.0), []
    for _ in r["time"]:
        expected.append(state[:3])
        state = P @ state
    assert_allclose(np.column_stack([r["x[1]"], r["x[2]"], r["x[3]"]]), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("u, n, use_sqrt", [(0.3, 3, True), (-0.7, 5, False), (0.0, 0, True)])
def test_coverage_builtins(test_fmus, u, n, use_sqrt):
    c = 0.5
    fmu = cs_instance(test_fmus["Coverage"])
    fmu.setReal([fmu.vr["u"]], [u])
    fmu.setInteger([fmu.vr["n"]], [n])
    fmu.setBoolean([fmu.vr["useSqrt"]], [use_sqrt])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    a, s, t, r, q = fmu.getReal([fmu.vr[k] for k in "astrq"])
    sign = (u > 0) - (u < 0)
    assert a == pytest.approx(min(u, 0.2) + max(u, -0.1) + abs(u - 1) + sign, abs=1e-15)
    assert s == pytest.approx(math.sqrt(abs(u) + 1) if use_sqrt else math.exp(u), abs=1e-15)
    trig = (math.sin(u) + math.cos(u) + math.tan(u) + math.sinh(u) + math.cosh(u) + math.tanh(u)
            + math.exp(u) + math.log(abs(u) + 2))
    assert t == pytest.approx(trig, abs=1e-14)
    assert r == pytest.approx(math.asin(c) + math.acos(c) + math.atan(c) + math.atan2(u, c), abs=1e-15)
    assert q == pytest.approx((u * u if u > 0 else -u * u) + n, abs=1e-15)
    assert fmu.getBoolean([fmu.vr["positive"]]) == [u > 0]
    fmu.terminate()
    fmu.freeInstance()


def test_model_description_is_complete(test_fmus):
    md = read_model_description(str(test_fmus["HarmonicOscillator"]))
    by_name = {v.name: v for v in md.modelVariables}
    assert md.defaultExperiment.stopTime == "4" and md.defaultExperiment.stepSize == "0.01"
    assert by_name["w"].causality == "calculatedParameter"
    assert by_name["p.f"].start == "0.25" and by_name["p.f"].description == "Natural frequency"
    assert by_name["p.f"].unit == "Hz" and by_name["p.f"].min == "0"
    assert by_name["v"].derivative is by_name["x"]
    assert by_name["der_v"].derivative is by_name["v"]
    assert {u.name for u in md.unitDefinitions} >= {"Hz", "m", "m/s", "m/s2", "rad/s", "s"}
    assert [d.variable.name for d in md.derivatives] == ["v", "der_v"]
    der_v = next(d for d in md.derivatives if d.variable.name == "der_v")
    assert [v.name for v in der_v.dependencies] == ["x"]
    assert md.modelExchange and md.coSimulation
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
