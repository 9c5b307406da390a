"""Generated FMUs under misuse: each case answers fmi2Error with a message, never crashes."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from tests.fmu_calls import cs_instance, me_instance, remove

ERROR = 3


def _raises_error(call, *args):
    with pytest.raises(FMICallException) as info:
        call(*args)
    assert info.value.status == ERROR
    return info.value


@pytest.fixture
def first_order(test_fmus):
    fmu = cs_instance(test_fmus["FirstOrder"])
    yield fmu
    fmu.freeInstance()
    remove(fmu)


def test_call_in_wrong_state(first_order):
    _raises_error(first_order.doStep, 0.0, 0.1)
    assert any("illegal call sequence" in m for m in first_order.messages)


def test_parameter_outside_min_max(first_order):
    error = _raises_error(first_order.setReal, [first_order.vr["T"]], [-1.0])
    assert error is not None
    assert any("T" in m and "-1" in m for m in first_order.messages)
    # the rejected value is not stored: the run still uses T = 0.4
    first_order.enterInitializationMode()
    first_order.exitInitializationMode()
    assert first_order.getReal([first_order.vr["T"]]) == [0.4]


def test_set_calculated_variable_rejected(first_order):
    _raises_error(first_order.setReal, [first_order.vr["y"]], [1.0])
    assert any("y" in m for m in first_order.messages)


def test_nan_input_rejected(first_order):
    first_order.enterInitializationMode()
    first_order.exitInitializationMode()
    _raises_error(first_order.setReal, [first_order.vr["u"]], [math.nan])
    _raises_error(first_order.setReal, [first_order.vr["u"]], [math.inf])


def test_nan_reaching_an_output_stops_the_step(test_fmus):
    fmu = cs_instance(test_fmus["NanModel"])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    t, error = 0.0, None
    try:
        for k in range(20):
            t = k * 0.1
            fmu.doStep(t, 0.1)
    except FMICallException as raised:
        error = raised
    finally:
        fmu.freeInstance()
        remove(fmu)
    assert error is not None and error.status == ERROR and error.function == "fmi2DoStep"
    assert 0.9 <= t <= 1.0  # y = sqrt(1 - t) turns NaN just past t = 1
    assert any("y = " in m and "not finite" in m for m in fmu.messages)


def test_nan_reaching_an_output_in_model_exchange(test_fmus):
    fmu = me_instance(test_fmus["NanModel"])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.enterContinuousTimeMode()
    fmu.setTime(1.5)
    fmu.setContinuousStates((ctypes.c_double * 1)(1.5), 1)
    dx = (ctypes.c_double * 1)()
    # at a point an integrator tries, a warning and NaN derivatives (it shortens its step, as
    # CVode does); taken as a step, an error
    fmu.getDerivatives(dx, 1)
    assert any("y = " in m and "not finite at t = 1.5" in m for m in fmu.messages)
    _raises_error(fmu.completedIntegratorStep)
    fmu.freeInstance()
    remove(fmu)


def test_reset_then_rerun_is_identical(first_order):
    def run(fmu):
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        ys = []
        for k in range(20):
            fmu.doStep(k * 0.05, 0.05)
            ys.append(fmu.getReal([fmu.vr["y"]])[0])
        return ys

    first = run(first_order)
    first_order.reset()
    assert run(first_order) == first


def test_two_instances_are_independent(test_fmus):
    a = cs_instance(test_fmus["FirstOrder"], "a")
    b = cs_instance(test_fmus["FirstOrder"], "b", unzipped=a.directory)
    a.setReal([a.vr["k"]], [1.0])
    b.setReal([b.vr["k"]], [3.0])
    for fmu in (a, b):  # the same substeps in both: y scales exactly with k
        fmu.setBoolean([fmu.vr["fixedStepSolver"]], [True])
    for fmu in (a, b):
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
    for k in range(10):
        a.doStep(k * 0.1, 0.1)
        b.doStep(k * 0.1, 0.1)
    ya, yb = a.getReal([a.vr["y"]])[0], b.getReal([b.vr["y"]])[0]
    assert yb == pytest.approx(3 * ya, rel=1e-12)
    b.freeInstance()
    a.freeInstance()
    remove(a)


def test_fmu_state_round_trip_is_bit_for_bit(test_fmus):
    fmu = cs_instance(test_fmus["HarmonicOscillator"])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    for k in range(5):
        fmu.doStep(k * 0.1, 0.1)
    state = fmu.getFMUstate()
    blob = fmu.serializeFMUstate(state)

    def trajectory(start):
        out = []
        for k in range(5):
            fmu.doStep(start + k * 0.1, 0.1)
            out.append(fmu.getReal([fmu.vr["x"], fmu.vr["v"]]))
        return np.array(out)

    first = trajectory(0.5)
    fmu.setFMUstate(state)
    again = trajectory(0.5)
    restored = fmu.deSerializeFMUstate(blob)
    fmu.setFMUstate(restored)
    third = trajectory(0.5)
    assert np.array_equal(first, again) and np.array_equal(first, third)
    fmu.freeFMUstate(state)
    fmu.freeFMUstate(restored)
    fmu.freeInstance()
    remove(fmu)
