"""delay(): a history buffer in the FMU, sampled at accepted points (issue 14).

``UserModels.Delay`` holds delay(u, 0.5, 1.0) of sin(time); these hold the other forms: a delay
time that is a parameter (no delayMax), one that varies in time, a delayed value that drives a
state, a delay time outside [0, delayMax] (an error, not a wrong answer), and a history much
longer than the buffer (the ring must still span delayMax).  ME in fmpy's CVode, CS in the
FMU's TR-BDF2 and its fixed-step RK4.
"""

from __future__ import annotations

import math

import pytest
from fmpy import read_model_description, simulate_fmu

from fmuexport.errors import ExportError
from fmuexport.export import export_fmu
from fmuexport.export import read_model

PACKAGE = '''package Dl
  model Forms
    parameter Real T = 0.3;
    Real u = sin(time);
    output Real yT = delay(u, T) "a parameter delay time, its own maximum";
    output Real yv = delay(u, 0.2 + 0.1 * time, 1.0) "a delay time that varies";
    Real x(start = 0, fixed = true);
  equation
    der(x) = delay(u, 0.5, 0.5) "x = 1 - cos(t - 0.5) after 0.5";
  end Forms;
  model TooLong
    Real u = time;
    output Real y = delay(u, 0.1 + time, 0.5);
  end TooLong;
  model NotParameterMax
    Real u = time;
    output Real y = delay(u, time);
  end NotParameterMax;
  model LongHistory "many more samples than the buffer holds within the stop time"
    Real x(start = 1, fixed = true);
    output Real y = delay(x, 2.0);
  equation
    der(x) = cos(time);
  end LongHistory;
end Dl;
'''


def _forms(t: float) -> dict[str, float]:
    lag = 0.2 + 0.1 * t
    return {"yT": math.sin(max(t - 0.3, 0.0)), "yv": math.sin(max(t - lag, 0.0)),
            "x": 1 - math.cos(t - 0.5) if t > 0.5 else 0.0}


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    path = tmp_path_factory.mktemp("delay") / "Dl.mo"
    path.write_text(PACKAGE)
    return path


@pytest.fixture(scope="module")
def forms(package, tmp_path_factory):
    return export_fmu([package], "Dl.Forms", tmp_path_factory.mktemp("forms"))


def test_the_fmu_asks_for_completed_integrator_steps(forms):
    assert not read_model_description(str(forms)).modelExchange.completedIntegratorStepNotNeeded


@pytest.mark.parametrize("fmi_type, start_values", [
    ("ModelExchange", {}), ("CoSimulation", {}),
    ("CoSimulation", {"fixedStepSolver": True, "internalStepSize": 1e-3})])
def test_delay_forms_give_the_closed_form(forms, fmi_type, start_values):
    result = simulate_fmu(str(forms), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01,
                          relative_tolerance=1e-8, start_values=start_values, output=["yT", "yv", "x"])
    for row in result[::10]:
        t = float(row["time"])
        for name, want in _forms(t).items():
            # linear between the samples, 10 ms apart at most here: h^2/8 |u''| = 1.25e-5
            assert abs(row[name] - want) <= 3e-5, (fmi_type, t, name, row[name], want)


def test_a_delay_time_beyond_delay_max_is_an_error(package, tmp_path):
    fmu = export_fmu([package], "Dl.TooLong", tmp_path)
    messages = []
    with pytest.raises(Exception, match="fmi2DoStep failed"):
        simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.01,
                     logger=lambda *args: messages.append(args[-1].decode()))
    # 0.1 + t passes delayMax = 0.5 after t = 0.4
    assert any("y = nan is not finite at t = 0.41" in m for m in messages), messages


def test_delay_max_must_be_a_parameter_expression(package):
    with pytest.raises(ExportError, match="delayTime .without a delayMax. of delay.. must be a parameter"):
        from fmuexport.backend.codegen import generate_model

        generate_model(read_model([package], "Dl.NotParameterMax"))


def test_a_history_longer_than_the_buffer(package, tmp_path):
    """1 ms fixed steps for 5 s: 5000 accepted points, the buffer holds 1024 spanning 2 s."""
    fmu = export_fmu([package], "Dl.LongHistory", tmp_path)
    result = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=5.0, output_interval=0.001,
                          start_values={"fixedStepSolver": True, "internalStepSize": 1e-3}, output=["y"])
    for row in result[::250]:
        t = float(row["time"])
        want = 1 + math.sin(max(t - 2.0, 0.0))
        # samples 2 s / 512 apart at most: h^2/8 |x''| < 2e-6
        assert abs(row["y"] - want) <= 1e-5, (t, row["y"], want)


def test_the_history_is_part_of_the_fmu_state(forms):
    """Back to a saved (and to a serialized) state at t = 1: the steps after it repeat exactly."""
    from tests.fmu_calls import cs_instance, remove

    fmu = cs_instance(forms, "delay-state")
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        vr = [fmu.vr["yT"], fmu.vr["yv"], fmu.vr["x"]]
        t = 0.0
        for _ in range(100):
            fmu.doStep(t, 0.01)
            t += 0.01
        saved = fmu.getFMUstate()
        serialized = fmu.serializeFMUstate(saved)

        def run_on():
            time = 1.0
            for _ in range(60):
                fmu.doStep(time, 0.01)
                time += 0.01
            return fmu.getReal(vr)

        first = run_on()
        fmu.setFMUstate(saved)
        assert run_on() == first
        fmu.setFMUstate(fmu.deSerializeFMUstate(serialized))
        assert run_on() == first
        assert abs(first[0] - math.sin(1.6 - 0.3)) < 3e-5, first
        fmu.freeFMUstate(saved)
        fmu.terminate()
        fmu.freeInstance()
    finally:
        remove(fmu)
