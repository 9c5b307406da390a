"""Tests of the HexLow FMI 2.0 framework (fmuexport/backend/framework) through the
hand-written Van der Pol fixture in tests/framework_fixture.

Run with:  /tmp/ev/bin/python -m pytest tests/test_framework.py
"""

import ctypes
import math
import os
import re
import shutil
import subprocess
import sys
import textwrap
from ctypes import POINTER, byref, c_double, c_int, c_size_t, c_uint, c_void_p

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")
from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.fmi1 import FMICallException  # the class fmpy.fmi2 raises  # noqa: E402
from fmpy.fmi2 import (  # noqa: E402
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
    fmi2PendingStatus,
    fmi2DoStepStatus,
    fmi2Terminated,
)
from fmpy import calloc, free  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURE = os.path.join(HERE, "framework_fixture")
FRAMEWORK = os.path.join(HERE, "..", "fmuexport", "backend", "framework")
ID = "VanDerPolFixture"
CCODE = os.path.join(os.path.dirname(fmpy.__file__), "c-code")

# Value references (see tests/framework_fixture/model.c)
X0, DX0, X1, DX1, MU, MU2, U, STEP = range(8)
N_INT = 0
FLAG, BIG = 0, 1

FMI_ERROR = 3

# ---------------------------------------------------------------------------
# Build
# ---------------------------------------------------------------------------


@pytest.fixture(scope="session")
def fmu(tmp_path_factory):
    """Build the fixture FMU with build.sh; returns (fmu_file, unzipped_dir)."""
    out = tmp_path_factory.mktemp("fmu")
    env = dict(os.environ, PYTHON=sys.executable, FMPY_CCODE=CCODE)
    subprocess.run(["sh", os.path.join(FIXTURE, "build.sh"), str(out)], check=True, env=env)
    return str(out / (ID + ".fmu")), str(out / ID)


@pytest.fixture(scope="session")
def md(fmu):
    return read_model_description(fmu[0])


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------


class Logger:
    """fmi2CallbackFunctions whose logger records (status, category, message)."""

    def __init__(self, with_logger=True):
        from fmpy.logging import addLoggerProxy

        self.messages = []

        def log(env, name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._log = fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2CallbackFunctions()
        if with_logger:
            self.callbacks.logger = self._log
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        if with_logger:
            addLoggerProxy(byref(self.callbacks))

    def text(self):
        return "\n".join(m for _, _, m in self.messages)

    def clear(self):
        self.messages.clear()


def make(fmu, md, kind="cs", name="inst", logger=None, loggingOn=False):
    cls = FMU2Slave if kind == "cs" else FMU2Model
    inst = cls(guid=md.guid, unzipDirectory=fmu[1], modelIdentifier=ID, instanceName=name)
    inst.log = logger or Logger()
    inst.instantiate(callbacks=inst.log.callbacks, loggingOn=loggingOn)
    return inst


def init(inst, start=0.0, stop=None, params=()):
    inst.setupExperiment(startTime=start, stopTime=stop)
    for vr, v in params:
        inst.setReal([vr], [v])
    inst.enterInitializationMode()
    inst.exitInitializationMode()


def expect_error(fn, *args, log=None, match=None):
    """The call must fail with fmi2Error (and log a message matching `match`)."""
    if log is not None:
        log.clear()
    with pytest.raises(FMICallException) as e:
        fn(*args)
    assert e.value.status == FMI_ERROR
    if match is not None:
        assert re.search(match, log.text()), log.text()


def cs_run(inst, t0, h, nsteps, record=(X0, X1)):
    """Steps with communication points t0 + k*h; returns array of outputs."""
    rows = []
    for k in range(nsteps):
        inst.doStep(t0 + k * h, h)
        rows.append(inst.getReal(list(record)))
    return np.array(rows)


def vdp_reference(t_eval, mu=1.0, x=(2.0, 0.0), u=0.0):
    from scipy.integrate import solve_ivp

    def f(t, y):
        return [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0] + u]

    sol = solve_ivp(f, (0.0, t_eval[-1]), list(x), method="DOP853", t_eval=t_eval,
                    rtol=1e-12, atol=1e-12)
    assert sol.success
    return sol.y.T


def rk4_python(x, mu, u, h, step):
    """The FMU's CS step, operation for operation (for a bitwise comparison)."""
    n = max(1, math.ceil(h / step - 1e-9))
    dt = h / n

    def f(s):
        return [s[1], mu * (1.0 - s[0] * s[0]) * s[1] - s[0] + u]

    for _ in range(n):
        k1 = f(x)
        k2 = f([x[i] + 0.5 * dt * k1[i] for i in range(2)])
        k3 = f([x[i] + 0.5 * dt * k2[i] for i in range(2)])
        k4 = f([x[i] + dt * k3[i] for i in range(2)])
        x = [x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(2)]
    return x, n


# ---------------------------------------------------------------------------
# Static checks
# ---------------------------------------------------------------------------


def test_validation_has_no_problems(fmu):
    assert validate_fmu(fmu[0]) == []


def test_model_description_matches_config(fmu, md):
    config = open(os.path.join(FIXTURE, "config.h")).read()
    assert '"%s"' % md.guid in config
    assert md.coSimulation.modelIdentifier == ID == md.modelExchange.modelIdentifier
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert [c.name for c in md.logCategories] == [
        "logEvents", "logStatusWarning", "logStatusError", "logAll"]
    reals = {v.name: v.valueReference for v in md.modelVariables if v.type == "Real"}
    assert reals == {"x0": X0, "der(x0)": DX0, "x1": X1, "der(x1)": DX1, "mu": MU,
                     "mu2": MU2, "u": U, "internalStepSize": STEP}
    assert [d.variable.name for d in md.derivatives] == ["der(x0)", "der(x1)"]


def test_binary_needs_only_libc_and_libm(fmu):
    so = os.path.join(fmu[1], "binaries", "linux64", ID + ".so")
    dyn = subprocess.run(["readelf", "-d", so], capture_output=True, text=True, check=True).stdout
    needed = sorted(re.findall(r"\(NEEDED\).*\[(.*)\]", dyn))
    assert needed == ["libc.so.6", "libm.so.6"]
    syms = subprocess.run(["nm", "-D", "--defined-only", so], capture_output=True, text=True,
                          check=True).stdout.split("\n")
    exported = sorted(line.split()[-1] for line in syms if line.strip())
    assert all(s.startswith("fmi2") for s in exported), exported
    assert len(exported) == 44   # every FMI 2.0 ME + CS function, nothing else


def test_sources_are_shipped(fmu):
    src = sorted(os.listdir(os.path.join(fmu[1], "sources")))
    assert src == sorted(["config.h", "cosimulation.c", "cosimulation.h", "fmi2Functions.c",
                          "model.c", "model.h"])


# ---------------------------------------------------------------------------
# Numerics
# ---------------------------------------------------------------------------


def test_me_cvode_matches_scipy(fmu):
    res = simulate_fmu(fmu[0], fmi_type="ModelExchange", solver="CVode", stop_time=20.0,
                       relative_tolerance=1e-9, output_interval=0.05, output=["x0", "x1"])
    ref = vdp_reference(res["time"])
    err = np.max(np.abs(np.column_stack([res["x0"], res["x1"]]) - ref))
    assert err < 1e-4, err


def test_cs_matches_scipy(fmu):
    res = simulate_fmu(fmu[0], fmi_type="CoSimulation", stop_time=20.0, output_interval=0.01,
                       output=["x0", "x1", "mu2", "big"])
    ref = vdp_reference(res["time"])
    err = np.max(np.abs(np.column_stack([res["x0"], res["x1"]]) - ref))
    assert err < 1e-8, err            # RK4 with the default internal step 1e-3
    assert np.all(res["mu2"] == 2.0)
    assert np.array_equal(res["big"], res["x0"] > 1.0)


def test_cs_step_is_rk4_with_ceil_substeps(fmu, md):
    """One communication step equals a Python RK4 with n = ceil(h/step) bit for bit."""
    for h, step in [(0.05, 0.02), (0.04, 0.02), (0.1, 1.0), (0.3, 0.1)]:
        inst = make(fmu, md)
        init(inst, params=[(STEP, step)])
        inst.doStep(0.0, h)
        x = inst.getReal([X0, X1])
        expected, n = rk4_python([2.0, 0.0], 1.0, 0.0, h, step)
        assert x == expected, (h, step, n)
        assert inst.getRealStatus(fmi2LastSuccessfulTime) == h
        inst.terminate()
        inst.freeInstance()


def test_cs_internal_step_rk4_convergence(fmu, md):
    """Halving the internal step divides the global error by ~16."""
    tend, h = 4.0, 0.04
    ref = vdp_reference(np.array([0.0, tend]))[-1]
    errs = []
    for step in (0.02, 0.01, 0.005):
        inst = make(fmu, md)
        init(inst, params=[(STEP, step)])
        out = cs_run(inst, 0.0, h, int(round(tend / h)))
        errs.append(np.max(np.abs(out[-1] - ref)))
        inst.freeInstance()
    for a, b in zip(errs, errs[1:]):
        assert 13.0 < a / b < 19.0, errs


def test_input_is_held_and_flag_switches_it(fmu, md):
    inst = make(fmu, md)
    init(inst)
    inst.setReal([U], [0.5])
    inst.doStep(0.0, 0.1)
    assert inst.getReal([X0, X1]) == rk4_python([2.0, 0.0], 1.0, 0.5, 0.1, 1e-3)[0]
    x = inst.getReal([X0, X1])
    inst.setBoolean([FLAG], [False])           # tunable: allowed in StepComplete
    inst.doStep(0.1, 0.1)
    assert inst.getReal([X0, X1]) == rk4_python(x, 1.0, 0.0, 0.1, 1e-3)[0]
    inst.freeInstance()


def test_parameters_and_calculated_parameter(fmu, md):
    inst = make(fmu, md)
    inst.setupExperiment(startTime=0.0)
    inst.setReal([MU], [3.0])
    inst.setInteger([N_INT], [10])
    inst.enterInitializationMode()
    assert inst.getReal([MU2]) == [6.0]
    inst.setReal([MU], [4.0])                  # set in initialisation mode counts
    assert inst.getReal([MU2]) == [8.0]
    inst.exitInitializationMode()
    assert inst.getReal([MU2]) == [8.0]
    assert inst.getInteger([N_INT]) == [10]
    assert inst.getBoolean([FLAG, BIG]) == [1, 1]
    inst.freeInstance()


def test_booleans_stored_as_0_1(fmu, md):
    inst = make(fmu, md)
    inst.setBoolean([FLAG], [42])
    inst.enterInitializationMode()
    assert inst.getBoolean([FLAG]) == [1]
    inst.freeInstance()


# ---------------------------------------------------------------------------
# Misuse: every case answers fmi2Error with a message, and never crashes
# ---------------------------------------------------------------------------


def test_illegal_call_sequences(fmu, md):
    inst = make(fmu, md)
    log = inst.log
    expect_error(inst.doStep, 0.0, 0.1, log=log,
                 match=r"fmi2DoStep: illegal call sequence: called in state Instantiated")
    expect_error(inst.exitInitializationMode, log=log, match="called in state Instantiated")
    expect_error(inst.getReal, [X0], log=log, match="fmi2GetReal: illegal call sequence")
    expect_error(inst.terminate, log=log, match="called in state Instantiated")
    inst.enterInitializationMode()
    expect_error(inst.setupExperiment, None, 0.0, log=log,
                 match="called in state InitializationMode")
    expect_error(inst.enterInitializationMode, log=log, match="InitializationMode")
    inst.exitInitializationMode()
    expect_error(inst.cancelStep, log=log, match="fmi2CancelStep: illegal call sequence")
    inst.doStep(0.0, 0.1)                      # still usable after rejected calls
    inst.terminate()
    expect_error(inst.doStep, 0.1, 0.1, log=log, match="called in state Terminated")
    assert len(inst.getReal([X0])) == 1        # reading after terminate is allowed
    inst.freeInstance()


def test_wrong_interface_type(fmu, md):
    cs = make(fmu, md, "cs")
    init(cs)
    f = cs.dll.fmi2SetTime
    f.argtypes, f.restype = [c_void_p, c_double], c_int
    cs.log.clear()
    assert f(cs.component, 0.0) == FMI_ERROR
    assert "fmi2SetTime: not available for a CoSimulation instance" in cs.log.text()
    g = cs.dll.fmi2GetContinuousStates
    g.argtypes, g.restype = [c_void_p, POINTER(c_double), c_size_t], c_int
    assert g(cs.component, (c_double * 2)(), 2) == FMI_ERROR
    cs.freeInstance()

    me = make(fmu, md, "me")
    init(me)
    d = me.dll.fmi2DoStep
    d.argtypes, d.restype = [c_void_p, c_double, c_double, c_int], c_int
    me.log.clear()
    assert d(me.component, 0.0, 0.1, 1) == FMI_ERROR
    assert "fmi2DoStep: not available for a ModelExchange instance" in me.log.text()
    me.freeInstance()


def test_null_arguments(fmu, md):
    inst = make(fmu, md)
    init(inst)
    dll = inst.dll
    get = dll.fmi2GetReal
    get.argtypes, get.restype = [c_void_p, c_void_p, c_size_t, c_void_p], c_int
    assert get(None, None, 0, None) == FMI_ERROR                  # NULL instance
    inst.log.clear()
    assert get(inst.component, None, 1, None) == FMI_ERROR
    assert "fmi2GetReal: argument vr[] is NULL" in inst.log.text()
    vr = (c_uint * 1)(X0)
    assert get(inst.component, vr, 1, None) == FMI_ERROR
    assert "argument value[] is NULL" in inst.log.text()
    assert get(inst.component, None, 0, None) == 0                # nvr = 0 is fine
    step = dll.fmi2DoStep
    step.argtypes, step.restype = [c_void_p, c_double, c_double, c_int], c_int
    assert step(None, 0.0, 0.1, 1) == FMI_ERROR
    dll.fmi2FreeInstance.argtypes = [c_void_p]
    dll.fmi2FreeInstance(None)                                    # harmless
    inst.freeInstance()


def test_value_reference_out_of_range(fmu, md):
    inst = make(fmu, md)
    init(inst)
    expect_error(inst.getReal, [8], log=inst.log,
                 match=r"value reference 8 is out of range \(Real value references are 0\.\.7\)")
    expect_error(inst.setReal, [99], [1.0], log=inst.log, match="value reference 99")
    expect_error(inst.getInteger, [1], log=inst.log, match="value reference 1")
    expect_error(inst.getBoolean, [2], log=inst.log, match="value reference 2")
    expect_error(inst.getString, [0], log=inst.log, match="no String variables")
    expect_error(inst.setString, [0], ["x"], log=inst.log, match="no String variables")
    inst.freeInstance()


def test_set_out_of_bounds_is_refused_and_not_stored(fmu, md):
    inst = make(fmu, md)
    expect_error(inst.setReal, [MU], [-1.0], log=inst.log,
                 match=r"fmi2SetReal: mu = -1 is outside \[0, inf\]; value not set")
    expect_error(inst.setReal, [STEP], [0.0], log=inst.log,
                 match=r"internalStepSize = 0 is outside \[1e-12, inf\]")
    expect_error(inst.setInteger, [N_INT], [11], log=inst.log,
                 match=r"fmi2SetInteger: n = 11 is outside \[0, 10\]")
    # atomic: a bad value anywhere in the call stores nothing
    expect_error(inst.setReal, [U, MU], [0.25, -5.0], log=inst.log, match="mu = -5")
    inst.enterInitializationMode()
    inst.exitInitializationMode()
    assert inst.getReal([MU, U, STEP]) == [1.0, 0.0, 1e-3]
    assert inst.getInteger([N_INT]) == [3]
    inst.freeInstance()


def test_set_non_finite_is_refused(fmu, md):
    inst = make(fmu, md)
    init(inst)
    expect_error(inst.setReal, [U], [float("nan")], log=inst.log,
                 match=r"fmi2SetReal: u = nan is not finite; value not set")
    expect_error(inst.setReal, [U], [float("inf")], log=inst.log, match="u = inf is not finite")
    assert inst.getReal([U]) == [0.0]
    inst.doStep(0.0, 0.1)                      # not in Error: the call was refused
    inst.freeInstance()


def test_set_by_causality_and_state(fmu, md):
    inst = make(fmu, md)
    log = inst.log
    expect_error(inst.setReal, [MU2], [1.0], log=log,
                 match=r"cannot set mu2 \(causality calculatedParameter, variability fixed\)")
    expect_error(inst.setReal, [DX0], [1.0], log=log, match="cannot set der\\(x0\\).*computed")
    expect_error(inst.setBoolean, [BIG], [True], log=log, match="cannot set big")
    inst.setReal([X0, X1], [1.5, 0.5])          # states: start values settable
    inst.enterInitializationMode()
    inst.setReal([X1], [0.25])
    inst.exitInitializationMode()
    assert inst.getReal([X0, X1]) == [1.5, 0.25]
    expect_error(inst.setReal, [MU], [2.0], log=log,
                 match=r"cannot set mu \(causality parameter, variability fixed\) in state StepComplete")
    expect_error(inst.setReal, [X0], [2.0], log=log, match="cannot set x0.*StepComplete")
    expect_error(inst.setInteger, [N_INT], [1], log=log, match="cannot set n")
    inst.setReal([STEP, U], [0.01, 0.1])        # tunable parameter and input: allowed
    inst.freeInstance()

    me = make(fmu, md, "me")
    init(me)
    me.enterContinuousTimeMode()
    me.setReal([U], [1.0])                      # continuous input in CT mode
    expect_error(me.setReal, [STEP], [0.01], log=me.log, match="ContinuousTimeMode")
    expect_error(me.setBoolean, [FLAG], [False], log=me.log, match="illegal call sequence")
    me.enterEventMode()
    me.setBoolean([FLAG], [False])              # tunable in event mode
    me.freeInstance()


def test_me_wrong_sizes_and_api(fmu, md):
    me = make(fmu, md, "me")
    init(me)
    x = (c_double * 3)()
    expect_error(me.getContinuousStates, x, 3, log=me.log,
                 match=r"fmi2GetContinuousStates: nx = 3, expected 2")
    expect_error(me.getDerivatives, x, 1, log=me.log, match="nx = 1, expected 2")
    expect_error(me.getNominalsOfContinuousStates, x, 0, log=me.log, match="nx = 0, expected 2")
    expect_error(me.getEventIndicators, x, 1, log=me.log, match="ni = 1, expected 0")
    me.getEventIndicators(x, 0)
    assert me.newDiscreteStates() == (False, False, False, False, False, 0.0)
    expect_error(me.setContinuousStates, x, 2, log=me.log, match="called in state EventMode")
    me.enterContinuousTimeMode()
    expect_error(me.setContinuousStates, x, 3, log=me.log, match="nx = 3, expected 2")
    # NaN states (an integrator's iterate after NaN derivatives, see test_exporter_loops): a
    # warning, and NaN derivatives, so that the integrator shortens its step
    me.log.clear()
    me.setContinuousStates((c_double * 2)(1.0, float("nan")), 2)
    assert (1, "logStatusWarning") in {m[:2] for m in me.log.messages}, me.log.messages
    assert "x1 = nan is not finite" in me.log.text()
    me.getDerivatives(x, 2)
    assert any(math.isnan(v) for v in x[:2])
    me.getNominalsOfContinuousStates(x, 2)
    assert list(x[:2]) == [1.0, 1.0]
    me.setTime(0.5)
    me.setContinuousStates((c_double * 2)(1.0, 2.0), 2)
    me.getDerivatives(x, 2)
    assert list(x[:2]) == [2.0, 1.0 * (1 - 1.0) * 2.0 - 1.0]
    assert me.completedIntegratorStep() == (False, False)
    expect_error(me.newDiscreteStates, log=me.log, match="called in state ContinuousTimeMode")
    me.freeInstance()


def test_do_step_wrong_time_and_size(fmu, md):
    inst = make(fmu, md)
    init(inst, stop=1.0)
    log = inst.log
    expect_error(inst.doStep, 0.5, 0.1, log=log,
                 match=r"currentCommunicationPoint = 0\.5 differs from the FMU's time t = 0")
    expect_error(inst.doStep, 0.0, 0.0, log=log, match="communicationStepSize = 0 must be positive")
    expect_error(inst.doStep, 0.0, -0.1, log=log, match="must be positive")
    expect_error(inst.doStep, 0.0, 2.0, log=log, match="beyond stopTime = 1")
    inst.doStep(1e-12, 0.5)                     # within 1e-9: accepted
    inst.doStep(0.5, 0.5)
    inst.freeInstance()


def test_model_check_failure_enters_error_and_reset_recovers(fmu, md):
    inst = make(fmu, md)
    inst.setupExperiment(startTime=0.0)
    inst.setReal([MU], [150.0])                 # within [0, inf], but violates the assert
    inst.enterInitializationMode()
    expect_error(inst.exitInitializationMode, log=inst.log,
                 match=r"model check failed at t = 0: assert\(mu <= 100\)")
    expect_error(inst.doStep, 0.0, 0.1, log=inst.log, match="called in state Error")
    assert inst.getReal([MU]) == [150.0]        # values stay readable in Error
    inst.reset()
    init(inst)
    inst.doStep(0.0, 0.1)
    inst.freeInstance()


def test_non_finite_mid_step(fmu, md):
    inst = make(fmu, md)
    init(inst, params=[(STEP, 0.5)])
    inst.doStep(0.0, 0.5)
    good = inst.getReal([X0, X1])
    inst.setReal([U], [1e300])
    expect_error(inst.doStep, 0.5, 2.0, log=inst.log,
                 match=r"fmi2DoStep: x[01] = -?(nan|inf) is not finite at t = ")
    # the values of the last communication point are still there
    assert inst.getReal([X0, X1]) == good
    expect_error(inst.doStep, 0.5, 0.1, log=inst.log, match="called in state Error")
    inst.reset()
    inst.freeInstance()


def test_non_finite_output_in_me(fmu, md):
    me = make(fmu, md, "me")
    init(me)
    me.enterContinuousTimeMode()
    me.setContinuousStates((c_double * 2)(1e200, 1e200), 2)
    # at a point an integrator tries: a warning and the non-finite derivative, for it to shorten
    # its step; a step completed there is an error
    me.log.clear()
    dx = (c_double * 2)()
    me.getDerivatives(dx, 2)
    assert not math.isfinite(dx[1])
    assert re.search(r"der\(x1\) = -?inf is not finite at t = 0", me.log.text()), me.log.text()
    assert (1, "logStatusWarning") in {m[:2] for m in me.log.messages}
    expect_error(me.completedIntegratorStep, log=me.log, match=r"der\(x1\) = -?inf is not finite at t = 0")
    me.freeInstance()


def test_unsupported_functions(fmu, md):
    inst = make(fmu, md)
    init(inst)
    log = inst.log
    expect_error(inst.getStatus, fmi2DoStepStatus, log=log, match="fmi2GetStatus: status kind")
    expect_error(inst.getStringStatus, fmi2PendingStatus, log=log, match="never asynchronous")
    expect_error(inst.getRealStatus, fmi2DoStepStatus, log=log, match="fmi2GetRealStatus")
    assert not inst.getBooleanStatus(fmi2Terminated)
    assert inst.getRealStatus(fmi2LastSuccessfulTime) == 0.0
    expect_error(inst.setRealInputDerivatives, [U], [1], [1.0], log=log,
                 match="canInterpolateInputs is false")
    expect_error(inst.getRealOutputDerivatives, [X0], [1], log=log,
                 match="maxOutputDerivativeOrder is 0")
    expect_error(inst.getDirectionalDerivative, [DX1], [X0], [1.0], log=log,
                 match="providesDirectionalDerivative is false")
    inst.freeInstance()


def test_instantiate_refusals(fmu, md):
    log = Logger()
    inst = FMU2Slave(guid="{wrong}", unzipDirectory=fmu[1], modelIdentifier=ID, instanceName="x")
    with pytest.raises(Exception, match="Failed to instantiate"):
        inst.instantiate(callbacks=log.callbacks)
    assert 'wrong GUID "{wrong}"' in log.text()
    inst.freeLibrary()

    dll = ctypes.CDLL(os.path.join(fmu[1], "binaries", "linux64", ID + ".so"))
    f = dll.fmi2Instantiate
    f.argtypes = [ctypes.c_char_p, c_int, ctypes.c_char_p, ctypes.c_char_p, c_void_p, c_int, c_int]
    f.restype = c_void_p
    guid = md.guid.encode()
    assert f(b"x", 1, guid, b"", None, 0, 0) is None             # NULL callbacks
    nolog = Logger(with_logger=False)
    noalloc = fmi2CallbackFunctions()                             # NULL allocateMemory
    assert f(b"x", 1, guid, b"", ctypes.addressof(noalloc), 0, 0) is None
    assert f(b"", 1, guid, b"", ctypes.addressof(log.callbacks), 0, 0) is None
    assert f(b"x", 7, guid, b"", ctypes.addressof(log.callbacks), 0, 0) is None
    c = f(b"x", 1, guid, b"", ctypes.addressof(nolog.callbacks), 0, 0)
    assert c                                                      # a NULL logger is tolerated
    step = dll.fmi2DoStep
    step.argtypes, step.restype = [c_void_p, c_double, c_double, c_int], c_int
    assert step(c, 0.0, 1.0, 1) == FMI_ERROR                      # logging to NULL: no crash
    dll.fmi2FreeInstance.argtypes = [c_void_p]
    dll.fmi2FreeInstance(c)


def test_free_instance_twice_and_with_live_states(fmu, md):
    """The instance owns its FMU states: freeing it frees those left; a second fmi2FreeInstance
    (or one of a pointer the library never made) is a no-op, not a double free."""
    code = textwrap.dedent(f"""\
        import ctypes, sys
        from fmpy.fmi2 import FMU2Slave
        from fmpy import extract
        fmu = FMU2Slave(guid={md.guid!r}, unzipDirectory={fmu[1]!r}, modelIdentifier="{ID}", instanceName="x")
        fmu.instantiate()
        c = fmu.component
        states = [fmu.getFMUstate() for _ in range(3)]
        free = fmu.dll.fmi2FreeInstance
        free.argtypes, free.restype = [ctypes.c_void_p], None
        free(c)
        free(c)
        stranger = ctypes.create_string_buffer(4096)
        free(ctypes.addressof(stranger))
        print("freed twice")
        """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "freed twice" in p.stdout, p.stderr[-2000:]


def test_debug_logging(fmu, md):
    inst = make(fmu, md)
    log = inst.log
    expect_error(inst.setDebugLogging, True, ["logNonsense"], log=log,
                 match='unknown log category "logNonsense"')
    inst.setDebugLogging(True, [])             # nCategories = 0: all
    init(inst)
    inst.doStep(0.0, 0.1)
    cats = {c for _, c, _ in log.messages}
    assert "logAll" in cats and "logEvents" in cats
    inst.setDebugLogging(False, [])            # all off, errors included
    log.clear()
    with pytest.raises(FMICallException):
        inst.doStep(5.0, 0.1)
    assert log.messages == []
    inst.setDebugLogging(True, ["logStatusError"])
    expect_error(inst.doStep, 5.0, 0.1, log=log, match="differs")
    assert {c for _, c, _ in log.messages} == {"logStatusError"}
    inst.freeInstance()


# ---------------------------------------------------------------------------
# Reset, FMU states, independence
# ---------------------------------------------------------------------------


def test_reset_reproduces_run(fmu, md):
    inst = make(fmu, md)
    init(inst, params=[(MU, 2.0)])
    a = cs_run(inst, 0.0, 0.1, 50)
    inst.reset()
    init(inst, params=[(MU, 2.0)])
    b = cs_run(inst, 0.0, 0.1, 50)
    assert np.array_equal(a, b)
    inst.reset()                               # start values back: mu = 1 again
    init(inst)
    assert inst.getReal([MU, MU2]) == [1.0, 2.0]
    inst.freeInstance()

    me = make(fmu, md, "me")
    r1 = simulate_fmu(fmu[0], fmi_type="ModelExchange", stop_time=5.0, fmu_instance=me,
                      output=["x0", "x1"], terminate=False)
    me.reset()
    r2 = simulate_fmu(fmu[0], fmi_type="ModelExchange", stop_time=5.0, fmu_instance=me,
                      output=["x0", "x1"], terminate=False)
    assert np.array_equal(r1["x0"], r2["x0"]) and np.array_equal(r1["x1"], r2["x1"])
    me.freeInstance()


def test_fmu_state_get_set_bitwise(fmu, md):
    inst = make(fmu, md)
    init(inst, params=[(STEP, 0.01)])
    cs_run(inst, 0.0, 0.1, 30)
    state = inst.getFMUstate()
    a = cs_run(inst, 3.0, 0.1, 40)
    inst.setFMUstate(state)
    b = cs_run(inst, 3.0, 0.1, 40)
    assert np.array_equal(a, b)
    assert inst.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(7.0)
    # a stored state also recovers from Error
    inst.setFMUstate(state)
    inst.setReal([U], [1e300])
    with pytest.raises(FMICallException):
        inst.doStep(3.0, 5.0)
    inst.setFMUstate(state)
    c = cs_run(inst, 3.0, 0.1, 40)
    assert np.array_equal(a, c)
    # re-using an existing state object for fmi2GetFMUstate
    inst.fmi2GetFMUstate(inst.component, byref(state))
    inst.freeFMUstate(state)
    assert not state
    inst.freeInstance()


def test_fmu_state_serialize_bitwise_in_another_instance(fmu, md):
    a = make(fmu, md, name="a")
    init(a, params=[(MU, 1.5)])
    cs_run(a, 0.0, 0.1, 25)
    state = a.getFMUstate()
    blob = a.serializeFMUstate(state)
    a.freeFMUstate(state)
    ref = cs_run(a, 2.5, 0.1, 40)

    b = make(fmu, md, name="b")                # fresh instance, just instantiated
    s2 = b.deSerializeFMUstate(blob)
    b.setFMUstate(s2)
    b.freeFMUstate(s2)
    assert b.getReal([MU]) == [1.5]
    out = cs_run(b, 2.5, 0.1, 40)
    assert np.array_equal(ref, out)
    assert b.serializeFMUstate(b.getFMUstate())[:8] == b"HEXLOWS\0"

    # corrupted blobs are refused with a message
    expect_error(b.deSerializeFMUstate, blob[:-1], log=b.log, match=r"size = \d+, expected \d+")
    expect_error(b.deSerializeFMUstate, blob + b"\0", log=b.log, match="expected")
    bad = bytearray(blob)
    bad[16] ^= 0xFF                            # inside the token hash
    expect_error(b.deSerializeFMUstate, bytes(bad), log=b.log, match="instantiation token")
    bad = bytearray(blob)
    bad[0] = ord("X")
    expect_error(b.deSerializeFMUstate, bytes(bad), log=b.log, match="bad magic")

    bad = bytearray(blob)
    bad[-1] ^= 0x01                            # inside the payload: the checksum catches it
    expect_error(b.deSerializeFMUstate, bytes(bad), log=b.log, match="checksum does not match")

    me = make(fmu, md, "me", name="me")         # a CS state does not fit an ME instance
    expect_error(me.deSerializeFMUstate, blob, log=me.log, match="CoSimulation instance")
    me.freeInstance()
    a.freeInstance()
    b.freeInstance()


def test_me_fmu_state_bitwise(fmu, md):
    me = make(fmu, md, "me")
    init(me)
    me.enterContinuousTimeMode()
    me.setTime(1.0)
    me.setContinuousStates((c_double * 2)(0.5, -0.5), 2)
    s = me.getFMUstate()
    me.setTime(2.0)
    me.setContinuousStates((c_double * 2)(3.0, 3.0), 2)
    me.setFMUstate(s)
    dx = (c_double * 2)()
    me.getDerivatives(dx, 2)
    assert list(dx) == [-0.5, 1.0 * (1 - 0.25) * -0.5 - 0.5]
    blob = me.serializeFMUstate(s)
    s2 = me.deSerializeFMUstate(blob)
    me.setFMUstate(s2)
    me.getDerivatives(dx, 2)
    assert list(dx) == [-0.5, 1.0 * (1 - 0.25) * -0.5 - 0.5]
    me.freeFMUstate(s)
    me.freeFMUstate(s2)
    me.freeInstance()


def test_two_instances_are_independent(fmu, md):
    def alone(mu, u):
        i = make(fmu, md)
        init(i, params=[(MU, mu), (U, u)])
        r = cs_run(i, 0.0, 0.1, 30)
        i.freeInstance()
        return r

    ra, rb = alone(0.5, 0.0), alone(3.0, 0.2)
    a, b = make(fmu, md, name="a"), make(fmu, md, name="b")
    init(a, params=[(MU, 0.5)])
    init(b, params=[(MU, 3.0), (U, 0.2)])
    a_out, b_out = [], []
    for k in range(30):                          # interleaved
        a.doStep(k * 0.1, 0.1)
        b.doStep(k * 0.1, 0.1)
        a_out.append(a.getReal([X0, X1]))
        b_out.append(b.getReal([X0, X1]))
    assert np.array_equal(ra, np.array(a_out)) and np.array_equal(rb, np.array(b_out))
    b.freeInstance()
    a.doStep(3.0, 0.1)                           # a survives b's destruction
    a.freeInstance()


# ---------------------------------------------------------------------------
# Other importers
# ---------------------------------------------------------------------------


def test_libcosim_runs_fixture(fmu):
    pytest.importorskip("libcosimpy")
    script = textwrap.dedent(f"""
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimSlave import CosimLocalSlave
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
        log_output_level(CosimLogLevel.ERROR)
        ex = CosimExecution.from_step_size(step_size=int(1e7))
        idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path={fmu[0]!r}, instance_name="vdp"))
        ex.real_initial_value(slave_index=idx, variable_reference={MU}, value=1.0)
        obs = CosimObserver.create_last_value()
        ex.add_observer(observer=obs)
        assert ex.simulate_until(target_time=int(10e9))
        print(*obs.last_real_values(slave_index=idx, variable_references=[{X0}, {X1}, {MU2}]))
    """)
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-3000:]
    x0, x1, mu2 = map(float, p.stdout.split()[-3:])
    ref = vdp_reference(np.array([0.0, 10.0]))[-1]
    assert abs(x0 - ref[0]) < 1e-8 and abs(x1 - ref[1]) < 1e-8
    assert mu2 == 2.0


def test_valgrind_clean(fmu, md, tmp_path):
    """Drive ME and CS (including misuse and FMU states) under valgrind."""
    if shutil.which("valgrind") is None:
        pytest.skip("valgrind not installed")
    driver = tmp_path / "driver"
    subprocess.run(["gcc", "-std=c99", "-O1", "-g", "-Wall", "-Wextra", "-Werror",
                    "-I" + CCODE, "-DGUID=\"%s\"" % md.guid,
                    os.path.join(FIXTURE, "valgrind_driver.c"), "-ldl", "-o", str(driver)],
                   check=True)
    so = os.path.join(fmu[1], "binaries", "linux64", ID + ".so")
    p = subprocess.run(["valgrind", "--error-exitcode=1", "--leak-check=full",
                        "--errors-for-leak-kinds=definite,indirect", "-q", str(driver), so],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "driver ok" in p.stdout


def test_framework_without_states(tmp_path):
    """N_STATES == 0 compiles with the production flags; a CS step only advances
    time and evaluates, ME vector functions want nx = 0."""
    src = tmp_path / "src"
    src.mkdir()
    for f in ("model.h", "cosimulation.h", "cosimulation.c", "fmi2Functions.c"):
        shutil.copy(os.path.join(FRAMEWORK, f), src / f)
    (src / "config.h").write_text(textwrap.dedent("""\
        #define MODEL_IDENTIFIER      NoStates
        #define INSTANTIATION_TOKEN   "{00000000-0000-0000-0000-000000000000}"
        #define N_REALS    3
        #define N_INTEGERS 1
        #define N_BOOLEANS 1
        #define N_REAL_VARIABLES    3
        #define N_INTEGER_VARIABLES 0
        #define N_BOOLEAN_VARIABLES 0
        #define N_STATES   0
        #define DEFAULT_INTERNAL_STEP 1e-3
        #define VR_INTERNAL_STEP      1
        """))
    (src / "model.c").write_text(textwrap.dedent("""\
        #include <math.h>
        #include "model.h"
        const VariableInfo modelRealInfo[N_REALS] = {
            { "y", CausalityOutput, VariabilityContinuous, InitialCalculated, 0, -INFINITY, INFINITY },
            { "internalStepSize", CausalityParameter, VariabilityTunable, InitialExact, 1e-3, 1e-12, INFINITY },
            { "k", CausalityParameter, VariabilityFixed, InitialExact, 2, -INFINITY, INFINITY },
        };
        const VariableInfo modelIntegerInfo[N_INTEGERS] = {
            { "unusedInteger", CausalityLocal, VariabilityConstant, InitialNone, 0, -INFINITY, INFINITY } };
        const VariableInfo modelBooleanInfo[N_BOOLEANS] = {
            { "unusedBoolean", CausalityLocal, VariabilityConstant, InitialNone, 0, -INFINITY, INFINITY } };
        const fmi2ValueReference modelStateVR[1] = { 0 };
        const fmi2ValueReference modelDerivativeVR[1] = { 0 };
        void modelSetStartValues(ModelData *d) { d->r[0] = 0; d->r[1] = 1e-3; d->r[2] = 2;
                                                 d->i[0] = 0; d->b[0] = 0; }
        void modelCalculateParameters(ModelData *d) { (void)d; }
        void modelEvaluate(ModelData *d) { d->r[0] = d->r[2] * d->time; }
        const char *modelCheck(const ModelData *d) { (void)d; return 0; }
        """))
    so = tmp_path / "NoStates.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Wpedantic",
                    "-Werror", "-fvisibility=hidden", "-I" + CCODE, "-I.", "fmi2Functions.c",
                    "cosimulation.c", "model.c", "-lm", "-o", str(so)], cwd=src, check=True)
    log = Logger()
    dll = ctypes.CDLL(str(so))
    dll.fmi2Instantiate.argtypes = [ctypes.c_char_p, c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    c_void_p, c_int, c_int]
    dll.fmi2Instantiate.restype = c_void_p
    for name, args in [("fmi2SetupExperiment", [c_void_p, c_int, c_double, c_double, c_int, c_double]),
                       ("fmi2EnterInitializationMode", [c_void_p]),
                       ("fmi2ExitInitializationMode", [c_void_p]),
                       ("fmi2DoStep", [c_void_p, c_double, c_double, c_int]),
                       ("fmi2GetReal", [c_void_p, c_void_p, c_size_t, c_void_p]),
                       ("fmi2GetContinuousStates", [c_void_p, c_void_p, c_size_t]),
                       ("fmi2GetDerivatives", [c_void_p, c_void_p, c_size_t])]:
        getattr(dll, name).argtypes, getattr(dll, name).restype = args, c_int
    dll.fmi2FreeInstance.argtypes = [c_void_p]
    guid = b"{00000000-0000-0000-0000-000000000000}"
    cb = ctypes.addressof(log.callbacks)
    cs = dll.fmi2Instantiate(b"cs", 1, guid, b"", cb, 0, 0)
    assert dll.fmi2SetupExperiment(cs, 0, 0.0, 1.0, 0, 0.0) == 0
    assert dll.fmi2EnterInitializationMode(cs) == 0 and dll.fmi2ExitInitializationMode(cs) == 0
    for k in range(10):
        assert dll.fmi2DoStep(cs, 1.0 + k * 0.25, 0.25, 1) == 0
    vr, y = (c_uint * 1)(0), (c_double * 1)()
    assert dll.fmi2GetReal(cs, vr, 1, y) == 0 and y[0] == 2 * 3.5
    dll.fmi2FreeInstance(cs)
    me = dll.fmi2Instantiate(b"me", 0, guid, b"", cb, 0, 0)
    assert dll.fmi2EnterInitializationMode(me) == 0 and dll.fmi2ExitInitializationMode(me) == 0
    assert dll.fmi2GetDerivatives(me, None, 0) == 0
    assert dll.fmi2GetContinuousStates(me, y, 1) == FMI_ERROR
    assert "nx = 1, expected 0" in log.text()
    dll.fmi2FreeInstance(me)
