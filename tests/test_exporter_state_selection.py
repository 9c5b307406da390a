"""Index-reduced models: the front end's index reduction, one state set kept for the run
(``fmuexport/state_selection.py``), and a refusal wherever that set is singular.

The index-3 pendulum of the user-model collection (``UserModels.Pendulum``: x^2 + y^2 = L^2
with the rod force as a Lagrange multiplier) is checked in ME and CS over several swings
against the angle form ``phi'' = -g/L sin(phi)`` integrated by scipy: positions, the
constraint, the energy and the period (also against the closed form 4 sqrt(L/g) K(sin^2(phi0/2))).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from fmuexport.errors import ExportError
from fmuexport.export import export_fmu
from tests.measure_frontends import isolated

L, G, PHI0 = 1.0, 9.81, 0.5
STOP = 5.0  # about 2.5 periods

#: Variants of the pendulum, each chosen to meet one rule of the state selection.
VARIANTS = """package Pendulums
  model OverTheTop "Thrown hard enough to go over the top: (x, vx) becomes singular at the side"
    parameter Real L = 1;
    parameter Real g = 9.81;
    Real x(start = 0, fixed = true);
    Real y(start = -L);
    Real vx(start = 8, fixed = true);
    Real vy(start = 0);
    Real F;
  equation
    der(x) = vx;
    der(y) = vy;
    der(vx) = -F * x;
    der(vy) = -F * y - g;
    x ^ 2 + y ^ 2 = L ^ 2;
  end OverTheTop;
  model Horizontal "Released with the rod horizontal, x fixed: (x, vx) is singular at the start"
    parameter Real L = 1;
    parameter Real g = 9.81;
    Real x(start = L, fixed = true);
    Real y(start = 0);
    Real vx(start = 0, fixed = true);
    Real vy(start = 0);
    Real F;
  equation
    der(x) = vx;
    der(y) = vy;
    der(vx) = -F * x;
    der(vy) = -F * y - g;
    x ^ 2 + y ^ 2 = L ^ 2;
  end Horizontal;
  model BothFixed "x and y both fixed = true: only one of them can be a state"
    parameter Real L = 1;
    parameter Real g = 9.81;
    Real x(start = 0.6, fixed = true);
    Real y(start = -0.8, fixed = true);
    Real vx(start = 0);
    Real vy(start = 0);
    Real F;
  equation
    der(x) = vx;
    der(y) = vy;
    der(vx) = -F * x;
    der(vy) = -F * y - g;
    x ^ 2 + y ^ 2 = L ^ 2;
  end BothFixed;
  model Sideways "Gravity along -x, y fixed: the states must be (y, vy), not the front end's first"
    parameter Real L = 1;
    parameter Real g = 9.81;
    parameter Real phi0 = 0.5;
    Real x(start = -L * cos(phi0));
    Real y(start = L * sin(phi0), fixed = true);
    Real vx(start = 0);
    Real vy(start = 0, fixed = true);
    Real F;
  equation
    der(x) = vx;
    der(y) = vy;
    der(vx) = -F * x - g;
    der(vy) = -F * y;
    x ^ 2 + y ^ 2 = L ^ 2;
  end Sideways;
end Pendulums;
"""


def _angle_form(times):
    """phi(t) of the pendulum, and its period from the upward zero crossings of phi."""
    def rhs(_, s):
        return [s[1], -G / L * math.sin(s[0])]

    def upward(_, s):
        return s[0]
    upward.direction = 1
    sol = solve_ivp(rhs, (0, STOP), [PHI0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14,
                    t_eval=times, events=upward, dense_output=True)
    crossings = sol.t_events[0]
    return sol.y[0], float(np.mean(np.diff(crossings)))


def _upward_crossings(t, x):
    """Times where x goes from negative to positive, linearly interpolated."""
    k = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])


def _run(fmu, fmi_type, stop=STOP):
    messages: list[str] = []

    def logger(*args):
        message = args[-1]
        messages.append(message.decode() if isinstance(message, bytes) else str(message))

    try:
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=stop, output_interval=0.01,
                              relative_tolerance=1e-8, output=["x", "y", "vx", "vy", "F"],
                              logger=logger, debug_logging=True)
    except Exception:  # noqa: BLE001 - fmpy raises a plain Exception for an FMU's error status
        return None, "\n".join(messages)
    return result, "\n".join(messages)


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory):
    work = tmp_path_factory.mktemp("pendulum")
    return export_fmu([isolated("Pendulum", work)], "UserModels.Pendulum", work / "out")


@pytest.fixture(scope="module")
def variants(tmp_path_factory):
    root = tmp_path_factory.mktemp("pendulums")
    (root / "Pendulums.mo").write_text(VARIANTS)
    return root


def test_the_pendulum_integrates_x_and_vx_with_y_vy_as_dummies(pendulum):
    md = read_model_description(str(pendulum))
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["x", "vx"]
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["y"].initial == "calculated" and by_name["vy"].initial == "calculated"


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_pendulum_agrees_with_the_angle_form(pendulum, fmi_type):
    result, log = _run(pendulum, fmi_type)
    assert result is not None, log
    t, x, y, vx, vy = (result[n] for n in ("time", "x", "y", "vx", "vy"))
    phi, period = _angle_form(t)
    # positions over the whole trajectory, at the tolerance of tests/user_models.py for the
    # pendulum (measured: 2e-6 in ME, 1e-5 in CS's TR-BDF2 after 5 s, a phase error)
    assert np.max(np.abs(x - L * np.sin(phi))) < 1e-4
    assert np.max(np.abs(y + L * np.cos(phi))) < 1e-4
    # the constraint holds to rounding: y is solved from it, vy from its derivative
    assert np.max(np.abs(x ** 2 + y ** 2 - L ** 2)) < 1e-12
    assert np.max(np.abs(x * vx + y * vy)) < 1e-12
    # energy per mass is conserved (the integrator's tolerance, not a drift of the constraint)
    energy = 0.5 * (vx ** 2 + vy ** 2) + G * y
    assert np.max(np.abs(energy - energy[0])) < 1e-5 * G * L
    # the period: from the FMU's zero crossings of x, against scipy's and the closed form
    crossings = _upward_crossings(t, x)
    assert len(crossings) >= 2
    measured = float(np.mean(np.diff(crossings)))
    exact = 4 * math.sqrt(L / G) * ellipk(math.sin(PHI0 / 2) ** 2)
    assert period == pytest.approx(exact, rel=1e-9)
    assert measured == pytest.approx(exact, rel=1e-4)  # linear interpolation at 10 ms


# fmpy's CVode callback reports the FMU's fmi2Error as an exception it cannot raise
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_trajectory_that_needs_the_other_set_is_refused_at_run_time(variants, tmp_path, fmi_type):
    fmu = export_fmu([variants / "Pendulums.mo"], "Pendulums.OverTheTop", tmp_path)
    result, log = _run(fmu, fmi_type, stop=1.0)
    assert result is None, "the pendulum went over the top with the states (x, vx) and no error"
    assert "Pendulums.mo:15: the states (x, vx) chosen at export become singular" in log, log
    assert "(the states (y, vy))" in log and "dynamic state selection" in log, log


def test_a_start_where_the_fixed_states_are_singular_is_refused_at_export(variants, tmp_path):
    with pytest.raises(ExportError) as refused:
        export_fmu([variants / "Pendulums.mo"], "Pendulums.Horizontal", tmp_path)
    message = str(refused.value)
    assert "Pendulums.mo:30: no static state selection is usable at the start values" in message
    assert "x, vx (fixed = true)" in message and "(x, vx): |2.0 * y * (2.0 * y)| = 0" in message


def test_fixed_on_a_variable_the_constraint_determines_is_refused(variants, tmp_path):
    with pytest.raises(ExportError) as refused:
        export_fmu([variants / "Pendulums.mo"], "Pendulums.BothFixed", tmp_path)
    message = str(refused.value)
    assert "Pendulums.mo:45: x, y are declared fixed = true, but no admissible state set" in message


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_set_that_keeps_the_fixed_states_is_chosen(variants, tmp_path, fmi_type):
    fmu = export_fmu([variants / "Pendulums.mo"], "Pendulums.Sideways", tmp_path)
    result, log = _run(fmu, fmi_type, stop=2.0)
    assert result is not None, log
    phi, _ = _angle_form(result["time"])  # the same swing, turned by 90 degrees
    assert np.max(np.abs(result["y"] - L * np.sin(phi))) < 1e-5
    assert np.max(np.abs(result["x"] + L * np.cos(phi))) < 1e-5
