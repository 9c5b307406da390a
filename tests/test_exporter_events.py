"""Events in the exporter and the framework, on models with analytic answers.

Each model runs in Model Exchange (fmpy's CVode, which locates the zero crossings through
the event indicators and stops at the time events) and in Co-Simulation (the FMU's own
adaptive integrator, and its fixed-step RK4 where that is exact enough).  A test drives
Model Exchange by hand to check FMI 2.0's rule that discrete variables change only in
Event Mode.
"""

from __future__ import annotations

import math
import textwrap
from ctypes import c_double
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

from fmuexport.export import export_fmu
from fmuexport.errors import ExportError
from tests.conftest import TEST_MODELS
from tests.exporting import export_text

EVENT_MODELS = ["StateEvent", "TimeEvent", "BouncingBall", "Thermostat", "SampledIntegrator"]


@pytest.fixture(scope="module")
def event_fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("event-fmus")
    return {n: str(export_fmu([TEST_MODELS], f"ExporterTests.{n}", out)) for n in EVENT_MODELS}


def _both(fmu, outputs, stop, **cs):
    me = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                      output=outputs, stop_time=stop, output_interval=0.01)
    co = simulate_fmu(fmu, fmi_type="CoSimulation", output=outputs, stop_time=stop,
                      output_interval=0.01, **cs)
    return {"ME": me, "CS": co}


def _indicators(fmu) -> int:
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return int(root.get("numberOfEventIndicators"))


def test_state_event_is_not_dropped(event_fmus):
    # the example: without an event CVode stepped over the kink (x(2) = 1.15)
    assert _indicators(event_fmus["StateEvent"]) == 1
    for kind, r in _both(event_fmus["StateEvent"], ["x"], 2.0).items():
        assert r["x"][-1] == pytest.approx(1.1, abs=1e-9), kind
        t = r["time"]
        exact = np.where(t < 1, t, 1 + 0.1 * (t - 1))
        assert np.max(np.abs(r["x"] - exact)) < 1e-8, kind


def test_relation_on_time_is_a_time_event(event_fmus):
    assert _indicators(event_fmus["TimeEvent"]) == 0  # no zero crossing: nextEventTime
    for kind, r in _both(event_fmus["TimeEvent"], ["x"], 1.0).items():
        assert r["x"][-1] == pytest.approx(0.5, abs=1e-12), kind
    # the fixed-step RK4 stops at the time event too
    r = simulate_fmu(event_fmus["TimeEvent"], fmi_type="CoSimulation", output=["x"], stop_time=1.0,
                     output_interval=0.3, start_values={"fixedStepSolver": True})
    assert r["x"][-1] == pytest.approx(0.5, abs=1e-12)


def _bounces(h0=1.0, e=0.8, g=9.81, until=3.0):
    v = math.sqrt(2 * g * h0)
    t = math.sqrt(2 * h0 / g)
    times = []
    while t < until:
        times.append(t)
        v *= e
        t += 2 * v / g
    return times


def test_bouncing_ball_reinit_pre_and_discrete_variables(event_fmus):
    times = _bounces()
    for kind, r in _both(event_fmus["BouncingBall"], ["h", "v", "bounces", "tBounce"], 3.0).items():
        assert r["bounces"][-1] == len(times) == 6, kind
        assert r["tBounce"][-1] == pytest.approx(times[-1], abs=1e-6), kind
        # the counter steps exactly at the bounces
        for k, tb in enumerate(times):
            before = r["bounces"][r["time"] < tb - 0.011]
            assert before.size == 0 or before[-1] == k, (kind, k)
        assert np.all(r["h"] > -1e-6), kind


def test_thermostat_hysteresis_edge_change_initial(event_fmus):
    r = _both(event_fmus["Thermostat"], ["T", "on", "switches", "switchedOn", "TStart", "changing", "hot"], 6.0)
    for kind, res in r.items():
        t = res["time"]
        # triangle between 19 and 21 K: up to 21 at t = 1, down to 19 at 3, up at 5, down after
        exact = np.interp(t, [0, 1, 3, 5, 7], [20, 21, 19, 21, 19])
        assert np.max(np.abs(res["T"] - exact)) < 1e-6, kind
        assert res["switches"][-1] == 3 and res["switchedOn"][-1] == 1, kind
        assert res["TStart"][-1] == 20.0 and not res["on"][-1], kind
        assert not np.any(res["changing"]), kind   # change() is true only inside events
        between = np.abs(res["T"] - 20.5) > 1e-6
        assert np.array_equal(res["hot"][between], (res["T"] > 20.5)[between]), kind


def test_sampled_integrator_and_zero_order_hold(event_fmus):
    for kind, r in _both(event_fmus["SampledIntegrator"], ["y", "hold", "ticks"], 0.95).items():
        between = np.abs(r["time"] / 0.1 - np.round(r["time"] / 0.1)) > 1e-6  # not at a sample
        t = r["time"][between]
        ticks = np.floor(t / 0.1) + 1  # samples at 0, 0.1, ... up to t
        assert between.sum() > 50 and np.array_equal(r["ticks"][between], ticks.astype(int)), kind
        assert np.allclose(r["y"][between], 0.1 * ticks, atol=1e-12), kind
        assert np.allclose(r["hold"][between], np.sin(0.1 * (ticks - 1)), atol=1e-12), kind


def _me_euler(fmu, stop, h):
    """Forward Euler in Model Exchange with state and time events, as fmusim does; returns
    every (time, Booleans, Integers) seen in Continuous-Time Mode and at each event."""
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    m = FMU2Model(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier=md.modelExchange.modelIdentifier, instanceName="drv")
    discrete = [v.valueReference for v in md.modelVariables if v.type == "Boolean"
                and v.causality != "parameter"]
    integers = [v.valueReference for v in md.modelVariables if v.type == "Integer"
                and v.causality != "parameter"]
    nx, nz = md.numberOfContinuousStates, md.numberOfEventIndicators

    def vector(getter, n):
        buffer = (c_double * n)()
        getter(buffer, n)
        return np.array(buffer)

    def snapshot():
        return (tuple(m.getBoolean(discrete)) if discrete else (),
                tuple(m.getInteger(integers)) if integers else ())

    m.instantiate()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()

    class Info:
        nextEventTimeDefined, nextEventTime = False, 0.0

    def event_iteration():
        info, needed = Info(), True
        while needed:
            needed, _, _, _, info.nextEventTimeDefined, info.nextEventTime = m.newDiscreteStates()
        return info

    info = event_iteration()
    m.enterContinuousTimeMode()
    continuous, events = [], []
    x = vector(m.getContinuousStates, nx) if nx else np.zeros(0)
    z = vector(m.getEventIndicators, nz) if nz else np.zeros(0)
    t, k = 0.0, 0
    while t < stop - 1e-12:
        k += 1
        t_next = min(k * h, stop)
        time_event = info.nextEventTimeDefined and info.nextEventTime <= t_next
        if time_event:
            t_next = info.nextEventTime
        if nx:
            dx = vector(m.getDerivatives, nx)
            x = x + (t_next - t) * dx
        t = t_next
        m.setTime(t)
        if nx:
            m.setContinuousStates((c_double * nx)(*x), nx)
        z_new = vector(m.getEventIndicators, nz) if nz else z
        state_event = bool(np.any(np.sign(z_new) != np.sign(z)))
        continuous.append((t, snapshot()))  # still Continuous-Time Mode: the old discrete values
        if state_event or time_event:
            m.enterEventMode()
            info = event_iteration()
            m.enterContinuousTimeMode()
            if nx:
                x = vector(m.getContinuousStates, nx)
            events.append((t, snapshot()))
            z_new = vector(m.getEventIndicators, nz) if nz else z
        z = z_new
    m.terminate()
    m.freeInstance()
    return continuous, events


@pytest.mark.parametrize("name", ["Thermostat", "BouncingBall", "SampledIntegrator"])
def test_discrete_variables_change_only_in_event_mode(event_fmus, name):
    continuous, events = _me_euler(event_fmus[name], 2.0, 1e-3)
    assert events, "the run had events"
    # between two events every Continuous-Time Mode read gives the values of the last event
    current, pending = continuous[0][1], list(events)
    for t, values in continuous:
        while pending and pending[0][0] < t:
            current = pending.pop(0)[1]
        assert values == current, f"{name}: a discrete variable changed outside Event Mode at t = {t}"


def test_closed_loop_fmu_declares_its_switches(tmp_path):
    fmu = export_fmu(["modelica/HexLow"], "HexLow.Plant.Hexacopter", tmp_path)
    assert _indicators(fmu) >= 3  # ground contact, rotor-disc contact, tilt


def _export_text(tmp_path, text, name):
    return export_text(tmp_path, text, name, out=tmp_path / "out")


def test_boolean_from_noevent_relation_is_refused(tmp_path):
    with pytest.raises(ExportError, match=r"discrete-time expression.*noEvent|noEvent.*discrete-time"):
        _export_text(tmp_path, """
            model NoEventBoolean
              Real x(start = 0, fixed = true);
              Boolean b;
            equation
              der(x) = 1;
              b = noEvent(if x > 0.5 then true else false);
            end NoEventBoolean;
            """, "NoEventBoolean")


def test_piecewise_equation_is_not_read_as_a_constant(tmp_path):
    # the front end's alias elimination once made y = if h > 0.5 then 1 else 2 the constant 2
    fmu = str(_export_text(tmp_path, """
        model Piecewise
          Real h(start = 1, fixed = true);
          Real y;
        equation
          der(h) = -1;
          y = if h > 0.5 then 1 else 2;
        end Piecewise;
        """, "Piecewise"))
    r = simulate_fmu(fmu, fmi_type="CoSimulation", output=["y"], stop_time=1.0, output_interval=0.1)
    assert r["y"][0] == 1 and r["y"][-1] == 2


def test_event_function_of_a_continuous_argument_is_refused(tmp_path):
    with pytest.raises(ExportError, match=r"floor\(\).*events"):
        _export_text(tmp_path, """
            model Floor
              Real x(start = 0, fixed = true);
              Real y;
            equation
              der(x) = 1;
              y = floor(x);
            end Floor;
            """, "Floor")


def test_relations_of_nanoseconds_switch_at_their_own_crossings(tmp_path):
    # the tolerance a crossing counts within is at most 1e-6 of the indicator's size: x < 3.5e-9
    # is not crossed yet at the event of x < 3e-9 (a logic gate's pulse edges, ns apart)
    fmu = str(_export_text(tmp_path, """
        model Nanoseconds
          Real x(start = 0, fixed = true);
          Real a;
          Real b;
        equation
          der(x) = 1;
          a = if x < 3e-9 then 1 else 0;
          b = if x < 3.5e-9 then 1 else 0;
        end Nanoseconds;
        """, "Nanoseconds"))
    r = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", output=["a", "b"], stop_time=1e-8,
                     output_interval=1e-10)
    for t, a, b in zip(r["time"], r["a"], r["b"]):
        if abs(t - 3e-9) > 2e-11 and abs(t - 3.5e-9) > 2e-11:
            assert (a, b) == ((t < 3e-9) * 1.0, (t < 3.5e-9) * 1.0), (t, a, b)


def test_an_event_within_rounding_of_a_time_event_is_that_time_event(tmp_path):
    # a state event an importer locates an ulp before a time event (NandGate: a pulse's end at
    # the end of the supply's ramp): the time event is handled with it, not announced for the
    # next instant, a step no integrator can take
    fmu = _export_text(tmp_path, """
        model NearTimeEvent
          Real x(start = 0, fixed = true);
          Real y;
        equation
          der(x) = 1;
          y = if time < 1e-9 then 0 else 1;
        end NearTimeEvent;
        """, "NearTimeEvent")
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(str(fmu)),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="near")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    while fmu.newDiscreteStates()[0]:
        pass
    fmu.enterContinuousTimeMode()
    t = math.nextafter(1e-9, 0.0)
    fmu.setTime(t)
    fmu.setContinuousStates((c_double * 1)(t), 1)
    fmu.enterEventMode()
    info = fmu.newDiscreteStates()
    while info[0]:
        info = fmu.newDiscreteStates()
    assert not info[4], info   # no next time event: the one at 1e-9 is handled
    assert fmu.getReal([vr["y"]]) == [1.0]
    fmu.terminate()
    fmu.freeInstance()


_STICK_SLIP = """
    model StickSlip "a mass on the MSL's PartialFriction mode logic, pushed by F = 0.5 + time"
      parameter Real m = 0.1, f0 = 1, peak = 1.5;
      Real v(start = -1, fixed = true);
      Real a, f, sa, F;
      Boolean startForward(start = false, fixed = true), startBackward(start = false, fixed = true);
      Boolean locked(start = false);
      Integer mode(start = 3, fixed = true) "-1 backward, 0 stuck, 1 forward, 3 unknown";
    equation
      F = 0.5 + time;
      der(v) = a;
      m*a = F - f;
      startForward = pre(mode) == 0 and (sa > peak*f0 or pre(startForward) and sa > f0)
        or pre(mode) == -1 and v > 1e10 or initial() and v > 0;
      startBackward = pre(mode) == 0 and (sa < -peak*f0 or pre(startBackward) and sa < -f0)
        or pre(mode) == 1 and v < -1e10 or initial() and v < 0;
      locked = not (pre(mode) == 1 or startForward or pre(mode) == -1 or startBackward);
      a = if locked then 0 else if startForward then sa - peak*f0 else if startBackward then sa + peak*f0
          else if pre(mode) == 1 then sa - peak*f0 else if pre(mode) == -1 then sa + peak*f0
          else sa - sign(v)*peak*f0;
      f = if locked then sa else if startForward then f0 else if startBackward then -f0
          else if pre(mode) == 1 then f0 else -f0;
      mode = if (pre(mode) == 1 or startForward) and v > 0 then 1
             else if (pre(mode) == -1 or startBackward) and v < 0 then -1 else 0;
    end StickSlip;
    """


def test_friction_mode_logic_sticks_where_the_mixed_loop_says_so(tmp_path):
    # Backward sliding until v = 0 at t1 (m dv/dt = F + f0), then stuck while F < peak*f0 (t < 1),
    # then forward sliding (m dv/dt = F - f0).  At t1 the mixed loop {sa, locked, startForward,
    # startBackward} must be solved within each event pass: read with the previous pass's values
    # (pre()), the continuous part cycled between startForward and startBackward (guesses that give
    # each other; m = 0.1 makes the inertia term dominate) and the element slid off in the wrong
    # direction or the event iteration never ended.
    path = tmp_path / "StickSlip.mo"
    path.write_text(textwrap.dedent(_STICK_SLIP))
    fmu = str(export_fmu([path], "StickSlip", tmp_path / "out", frontend="new"))
    t1 = (-15 + math.sqrt(245)) / 10

    def v(t):
        return -1 + 15 * t + 5 * t * t if t < t1 else (0.0 if t < 1 else 5 * (t * t - t))

    me = simulate_fmu(fmu, fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
                      output=["v", "mode"], stop_time=2.0, output_interval=0.01, timeout=60)
    co = simulate_fmu(fmu, fmi_type="CoSimulation", output=["v", "mode"], stop_time=2.0, output_interval=0.01,
                      timeout=60)
    for name, r in (("ME", me), ("CS", co)):
        for t, mode in ((0.03, -1), (0.5, 0), (0.99, 0), (1.5, 1), (2.0, 1)):
            k = int(np.abs(r["time"] - t).argmin())
            assert abs(r["v"][k] - v(t)) <= 1e-5 * (1 + abs(v(t))), (name, t, r["v"][k], v(t))
            assert r["mode"][k] == mode, (name, t, r["mode"][k])
