"""Index-reduced models: the front end's index reduction, and the state set the FMU
integrates, changed during the run where the current one becomes singular
(``fmuexport/state_selection.py``: dynamic dummy derivatives).

The index-3 pendulum of the user-model collection (``UserModels.Pendulum``: x^2 + y^2 = L^2
with the rod force as a Lagrange multiplier) is checked in ME and CS over several swings
against the angle form ``phi'' = -g/L sin(phi)`` integrated by scipy: positions, the
constraint, the energy and the period (also against the closed form 4 sqrt(L/g) K(sin^2(phi0/2))).
Swings past 45 degrees and a pendulum thrown over the top need both state sets, (x, vx) and
(y, vy), and are checked the same way.
"""

from __future__ import annotations

import math

import dataclasses

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from fmuexport.middle import state_selection
from fmuexport.errors import ExportError
from fmuexport.export import export_fmu
from tests.measure_frontends import isolated

L, G, PHI0 = 1.0, 9.81, 0.5
STOP = 5.0  # about 2.5 periods

#: Variants of the pendulum, each chosen to meet one rule of the state selection.
VARIANTS = """package Pendulums
  model OverTheTop "Thrown hard enough to go over the top: both sets are needed, in turn"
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
  model Swing "Released at 74 degrees with x fixed: (x, vx) at the start, (y, vy) at the bottom"
    parameter Real L = 1;
    parameter Real g = 9.81;
    parameter Real phi0 = 1.3;
    Real x(start = L * sin(phi0), fixed = true);
    Real y(start = -L * cos(phi0));
    Real vx(start = 0, fixed = true);
    Real vy(start = 0);
    Real F;
  equation
    der(x) = vx;
    der(y) = vy;
    der(vx) = -F * x;
    der(vy) = -F * y - g;
    x ^ 2 + y ^ 2 = L ^ 2;
  end Swing;
end Pendulums;
"""


def _angle_form(times, phi0=PHI0, rate0=0.0):
    """phi(t) of the pendulum, and its period from the upward zero crossings of phi."""
    def rhs(_, s):
        return [s[1], -G / L * math.sin(s[0])]

    def upward(_, s):
        return s[0]
    upward.direction = 1
    sol = solve_ivp(rhs, (0, float(times[-1])), [phi0, rate0], method="DOP853", rtol=1e-12, atol=1e-14,
                    events=upward, dense_output=True)
    crossings = sol.t_events[0]
    period = float(np.mean(np.diff(crossings))) if len(crossings) > 1 else math.nan
    return sol.sol(times)[0], period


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
                              relative_tolerance=1e-8,
                              output=["x", "y", "vx", "vy", "F", state_selection.MODE],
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


def test_the_pendulum_integrates_a_state_set_that_starts_as_x_vx(pendulum):
    md = read_model_description(str(pendulum))
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["stateSet.s[1]", "stateSet.s[2]"]
    by_name = {v.name: v for v in md.modelVariables}
    assert all(by_name[n].initial == "calculated" for n in ("x", "y", "vx", "vy"))
    mode = by_name[state_selection.MODE]
    assert (mode.type, mode.variability, mode.start) == ("Integer", "discrete", "0")
    assert "0 = (x, vx), 1 = (y, vy)" in mode.description
    assert md.numberOfEventIndicators == 2  # one relation for each switch


def _check_swing(result, phi0, rate0):
    """The FMU's pendulum against the angle form; the constraint and the energy."""
    t, x, y, vx, vy = (result[n] for n in ("time", "x", "y", "vx", "vy"))
    phi, _ = _angle_form(t, phi0, rate0)
    assert np.max(np.abs(x - L * np.sin(phi))) < 1e-4
    assert np.max(np.abs(y + L * np.cos(phi))) < 1e-4
    assert np.max(np.abs(x ** 2 + y ** 2 - L ** 2)) < 1e-12
    # to the loop's Newton tolerance: x and vx come from the constraints by Newton from the last
    # solution, whose residual creeps up between iterations (1.1e-12 at 8 rad/s measured, 6.6e-13
    # on another integrator path; rounding alone: 4e-16)
    assert np.max(np.abs(x * vx + y * vy)) < 5e-12
    energy = 0.5 * (vx ** 2 + vy ** 2) + G * y
    assert np.max(np.abs(energy - energy[0])) < 1e-5 * (G * L + 0.5 * (L * rate0) ** 2)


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
    # |x| <= sin(0.5) < sqrt(2)|y| throughout: the set never changes
    assert set(result[state_selection.MODE]) == {0}


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
@pytest.mark.parametrize(("model", "phi0", "rate0", "switches"), [
    ("OverTheTop", 0.0, 8.0, 12),  # 1.3 turns in 3 s: 4 changes a turn
    ("Swing", 1.3, 0.0, 8),  # 2.5 swings past 54.7 degrees in 5 s
])
def test_swings_that_need_both_sets_change_them_and_stay_right(variants, tmp_path, fmi_type, model, phi0,
                                                               rate0, switches):
    fmu = export_fmu([variants / "Pendulums.mo"], f"Pendulums.{model}", tmp_path)
    result, log = _run(fmu, fmi_type, stop=3.0 if model == "OverTheTop" else 5.0)
    assert result is not None, log
    _check_swing(result, phi0, rate0)
    mode = np.asarray(result[state_selection.MODE])
    assert mode[0] == 0 and int(np.sum(mode[1:] != mode[:-1])) == switches


def test_a_start_where_the_fixed_states_are_singular_is_refused_at_export(variants, tmp_path):
    with pytest.raises(ExportError) as refused:
        export_fmu([variants / "Pendulums.mo"], "Pendulums.Horizontal", tmp_path)
    message = str(refused.value)
    assert "Pendulums.mo:30: no state selection is usable at the start values" in message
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
    assert np.max(np.abs(result["y"] - L * np.sin(phi))) < 1e-4
    assert np.max(np.abs(result["x"] + L * np.cos(phi))) < 1e-4
    # the set (y, vy) throughout (its number is the front end's order, in the description)
    description = {v.name: v.description for v in read_model_description(str(fmu)).modelVariables}
    (used,) = set(result[state_selection.MODE])
    assert f"{used} = (y, vy)" in description[state_selection.MODE]


def test_sets_that_differ_in_a_torn_block_are_kept_static_and_checked(tmp_path):
    """Where the sets do not solve the same equations for the same variables (here: the
    second set's constraint block made torn), the start set is kept for the run and the FMU
    checks that it stays usable."""
    from modelica import ir
    from modelica.ir.causalize import causalize
    from modelica.ir.evaluate import evaluate
    from modelica.ir.flatten import flatten

    from fmuexport.legacy.library import load_files

    program, _ = load_files([isolated("Pendulum", tmp_path)])
    system = causalize(flatten(program, "UserModels.Pendulum"))
    first, second = system.modes
    torn = dataclasses.replace(second.blocks[0], torn=(("F", ir.RealLiteral(0.0)),))
    system = dataclasses.replace(system, modes=(first, dataclasses.replace(
        second, blocks=(torn, *second.blocks[1:]))))
    variables = {v.name: v for v in system.variables}
    selection = state_selection.select(system, variables, {"L": 1.0, "g": 9.81, "phi0": 0.5}, "Pendulum.mo")
    assert not selection.dynamic and selection.mode.states == ("x", "vx")
    assert "Pendulum.mo:16: the states (x, vx) chosen at export become singular" in selection.message
    assert evaluate(selection.guard, {"x": math.sin(0.5), "y": -math.cos(0.5)}) is True
    assert evaluate(selection.guard, {"x": 0.999, "y": -math.sqrt(1 - 0.999 ** 2)}) is False
