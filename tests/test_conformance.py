"""FMI 2.0 conformance of every FMU: the HexLow FMUs of exports.toml and the exporter's test models.

In the spirit of the FMI cross-check rules and the Reference FMUs' tests, each FMU is driven
through the C API (fmpy's low-level classes, log captured) and must

- answer an illegal call sequence with fmi2Error and a logged message, and carry on as if the
  call had not been made (doStep before initialisation, exitInitializationMode twice,
  setupExperiment after initialisation, doStep after terminate, ME calls on a CS instance, ...);
- accept fmi2SetXXX exactly where FMI 2.0 (tables 3.2.3 and 4.2.4) allows it for the variable's
  kind -- parameters before and during initialisation, inputs also in step mode, start values of
  states before initialisation -- and reject it, leaving the value alone, for calculated
  parameters, computed outputs and locals, and fixed parameters and states after initialisation;
  read every variable in initialisation mode, in step mode and after terminate, none before;
- reject every parameter and input value just outside its ``min``/``max`` (read from the
  modelDescription), and NaN, and accept the bounds themselves;
- after ``fmi2Reset`` and a second initialisation, reproduce the first run bit for bit;
- reproduce a trajectory bit for bit after fmi2GetFMUstate/fmi2SetFMUstate, and after
  serializing the state and deserializing it into a second instance;
- run two instances in one process (one loaded library) without either changing the other's
  trajectory by a bit;
- in Model Exchange, refuse a wrong ``nx`` and derivatives before initialisation.

Runs are N = 20 steps of H = 1 ms (blocks with inputs are driven by their cross-check input
file, tests/references/<Name>_in.csv), so the closed-loop FMUs stay fast.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.util import read_csv

from fmuexport.build import read_exports_all
from tests.fmu_calls import instantiate

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ROOT / "tests" / "references"
TEST_MODELS = ("HarmonicOscillator", "FirstOrder", "Saturation", "ArrayModel", "Coverage", "NanModel",
               "Integrator", "Gain", "StiffDecay")  # = conftest.test_fmus
H = 1e-3
N = 20
ERROR = 3


def _cases():
    _, declarations, _ = read_exports_all(ROOT / "exports.toml")
    return ([pytest.param(("hexlow", d.name), id=d.name) for d in declarations]
            + [pytest.param(("test", n), id=f"ExporterTests.{n}") for n in TEST_MODELS])


# -- the FMU under test ------------------------------------------------------------------

def _kind(v, states: set[str]) -> str:
    if v.variability == "constant":
        return "constant"
    if v.causality == "parameter":
        return "tunable parameter" if v.variability == "tunable" else "parameter"
    if v.causality == "calculatedParameter":
        return "calculated parameter"
    if v.causality == "input":
        return "input"
    if v.name in states:
        return "state" if v.initial in ("exact", "approx") else "state with calculated start"
    if v.causality == "independent":
        return "independent"
    return "computed"


@dataclass
class Subject:
    """One FMU, unzipped once, with its variables sorted by kind."""

    name: str
    path: Path
    directory: str
    md: object
    kinds: dict[str, list] = field(default_factory=dict)
    inputs: tuple[np.ndarray, list, np.ndarray] | None = None  # time, input variables, values

    @classmethod
    def load(cls, name: str, path: Path, directory: Path) -> Subject:
        md = read_model_description(str(path))
        subject = cls(name, path, extract(str(path), unzipdir=str(directory)), md)
        states = {u.variable.derivative.name for u in md.derivatives}
        for v in md.modelVariables:
            subject.kinds.setdefault(_kind(v, states), []).append(v)
        table = REFERENCES / f"{name}_in.csv"
        if table.exists():
            data = read_csv(table)
            by_name = {v.name: v for v in md.modelVariables}
            columns = [c for c in data.dtype.names if c != "time"]
            subject.inputs = (data["time"], [by_name[c] for c in columns],
                              np.column_stack([data[c] for c in columns]))
        return subject

    def variables(self, type_: str) -> list:
        return [v for v in self.md.modelVariables if v.type == type_]

    @property
    def n_states(self) -> int:
        return len(self.md.derivatives)

    def instance(self, interface=FMU2Slave, name: str = "instance"):
        """An instantiated instance with logging on; ``.messages`` holds its log."""
        return instantiate(interface, self.md, self.directory, name)

    def read(self, fmu) -> np.ndarray:
        """Every Real, Integer and Boolean value, as float64."""
        values = []
        for type_, get in (("Real", fmu.getReal), ("Integer", fmu.getInteger), ("Boolean", fmu.getBoolean)):
            vrs = [v.valueReference for v in self.variables(type_)]
            if vrs:
                values += [float(x) for x in get(vrs)]
        return np.array(values)

    def drive(self, fmu, t: float) -> None:
        """Set the inputs from the cross-check input file (linear interpolation), if there is one."""
        if self.inputs is not None:
            times, variables, values = self.inputs
            fmu.setReal([v.valueReference for v in variables],
                        [float(np.interp(t, times, values[:, k])) for k in range(len(variables))])


@pytest.fixture(scope="module")
def _unzipped():
    return {}


@pytest.fixture(params=_cases())
def subject(request, _unzipped, tmp_path_factory) -> Subject:
    origin, name = request.param
    if name not in _unzipped:
        fmus = request.getfixturevalue("hexlow_fmus" if origin == "hexlow" else "test_fmus")
        _unzipped[name] = Subject.load(name, fmus[name], tmp_path_factory.mktemp(f"conformance-{name}"))
    return _unzipped[name]


# -- helpers --------------------------------------------------------------------------------


def _error(fmu, call, *args) -> None:
    """``call`` returns fmi2Error and logs why; nothing else happens."""
    before = len(fmu.messages)
    with pytest.raises(FMICallException) as raised:
        call(*args)
    assert raised.value.status == ERROR, raised.value
    assert len(fmu.messages) > before, f"{raised.value.function}: fmi2Error without a message"


def _initialize(fmu, start: float = 0.0, parameters: dict | None = None) -> None:
    fmu.setupExperiment(startTime=start)
    for vr, value in (parameters or {}).items():
        fmu.setReal([vr], [value])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()


def _run(fmu, subject: Subject, start: float = 0.0, steps: int = N, step: float = H) -> np.ndarray:
    """``steps`` communication steps from ``start``: every value after each step."""
    rows = []
    for k in range(steps):
        t = start + k * step
        subject.drive(fmu, t)
        fmu.doStep(t, step)
        rows.append(subject.read(fmu))
    return np.array(rows)


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def _assert_bit_identical(a: np.ndarray, b: np.ndarray, what: str) -> None:
    assert a.shape == b.shape, what
    differs = _bits(a) != _bits(b)
    if differs.any():
        step, column = np.argwhere(differs)[0]
        raise AssertionError(f"{what}: first difference at step {step}, value {column}: "
                             f"{a[step, column]!r} != {b[step, column]!r}")


def _setter(fmu, v):
    return {"Real": lambda x: fmu.setReal([v.valueReference], [float(x)]),
            "Integer": lambda x: fmu.setInteger([v.valueReference], [int(x)]),
            "Boolean": lambda x: fmu.setBoolean([v.valueReference], [bool(x)])}[v.type]


def _getter(fmu, v):
    return {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean}[v.type]


def _start(v):
    if v.start is None:
        return 0
    if v.type == "Boolean":
        return v.start in (True, "true", "1", 1)
    return float(v.start) if v.type == "Real" else int(v.start)


def _raw(fmu, function: str, argtypes: list, *args) -> int:
    """Call an FMI function the fmpy class for this interface does not bind."""
    f = getattr(fmu.dll, function)
    f.argtypes = [ctypes.c_void_p, *argtypes]
    f.restype = ctypes.c_int
    return f(fmu.component, *args)


def _free(*fmus) -> None:
    for fmu in fmus:
        fmu.freeInstance()


# -- the suite ------------------------------------------------------------------------------


def test_illegal_call_sequences_are_errors(subject):
    fmu = subject.instance()
    try:
        _error(fmu, fmu.doStep, 0.0, H)                      # not initialised
        _error(fmu, fmu.exitInitializationMode)
        _error(fmu, fmu.terminate)
        _error(fmu, fmu.getReal, [0])                        # no getXXX before initialisation mode
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        _error(fmu, fmu.enterInitializationMode)             # twice
        _error(fmu, fmu.setupExperiment, None, 0.0)          # after entering initialisation
        _error(fmu, fmu.doStep, 0.0, H)
        fmu.exitInitializationMode()
        _error(fmu, fmu.exitInitializationMode)              # twice
        _error(fmu, fmu.enterInitializationMode)
        _error(fmu, fmu.setupExperiment, None, 0.0)
        _error(fmu, fmu.doStep, 0.5, H)                      # not the FMU's time
        _error(fmu, fmu.doStep, 0.0, -H)
        _error(fmu, fmu.doStep, 0.0, 0.0)
        _error(fmu, fmu.doStep, 0.0, math.nan)
        before = len(fmu.messages)
        status = _raw(fmu, "fmi2GetDerivatives", [ctypes.POINTER(ctypes.c_double), ctypes.c_size_t],
                      (ctypes.c_double * 1)(), subject.n_states)
        assert status == ERROR and len(fmu.messages) > before   # a Model Exchange function
        # none of that changed anything: the instance steps as a fresh one does
        first = _run(fmu, subject, steps=3)
        fresh = subject.instance(name="fresh")
        _initialize(fresh)
        _assert_bit_identical(first, _run(fresh, subject, steps=3), "after rejected calls")
        _free(fresh)
        fmu.terminate()
        _error(fmu, fmu.doStep, 3 * H, H)                    # after terminate
        _error(fmu, fmu.terminate)
        assert np.array_equal(subject.read(fmu), first[-1])  # still readable
        fmu.reset()                                           # and reusable
        _initialize(fmu)
        _run(fmu, subject, steps=1)
    finally:
        _free(fmu)


def test_model_exchange_call_sequences(subject):
    fmu = subject.instance(FMU2Model)
    nx = subject.n_states
    buffer = (ctypes.c_double * (nx + 1))()
    try:
        _error(fmu, fmu.getDerivatives, buffer, nx)           # in Instantiated
        _error(fmu, fmu.getContinuousStates, buffer, nx)
        _error(fmu, fmu.enterContinuousTimeMode)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        _error(fmu, fmu.getDerivatives, buffer, nx)           # not in initialisation mode either
        fmu.exitInitializationMode()                          # -> event mode
        _error(fmu, fmu.setContinuousStates, buffer, nx)      # only in continuous-time mode
        fmu.newDiscreteStates()
        fmu.enterContinuousTimeMode()
        _error(fmu, fmu.enterContinuousTimeMode)
        _error(fmu, fmu.getDerivatives, buffer, nx + 1)       # wrong nx
        _error(fmu, fmu.getContinuousStates, buffer, nx + 1)
        _error(fmu, fmu.setContinuousStates, buffer, nx + 1)
        nz = subject.md.numberOfEventIndicators
        _error(fmu, fmu.getEventIndicators, (ctypes.c_double * (nz + 1))(), nz + 1)   # wrong nz
        before = len(fmu.messages)
        status = _raw(fmu, "fmi2DoStep", [ctypes.c_double, ctypes.c_double, ctypes.c_int], 0.0, H, 1)
        assert status == ERROR and len(fmu.messages) > before   # a Co-Simulation function
        # one explicit Euler step: all of it still works
        x, dx = (ctypes.c_double * max(nx, 1))(), (ctypes.c_double * max(nx, 1))()
        fmu.getContinuousStates(x, nx)
        fmu.getDerivatives(dx, nx)
        assert all(math.isfinite(dx[k]) for k in range(nx))
        fmu.setTime(H)
        for k in range(nx):
            x[k] += H * dx[k]
        fmu.setContinuousStates(x, nx)
        fmu.getDerivatives(dx, nx)
        assert fmu.completedIntegratorStep() == (False, False)
        fmu.terminate()
    finally:
        _free(fmu)


def test_set_and_get_by_variable_kind(subject):
    """fmi2SetXXX where FMI 2.0 allows it for the variable, fmi2Error elsewhere."""
    kinds = subject.kinds
    assert not set(kinds) - {"parameter", "tunable parameter", "calculated parameter", "input", "state",
                             "state with calculated start", "computed"}, set(kinds)
    fmu = subject.instance()
    try:
        def accepted(names, value=_start):
            for v in (v for k in names for v in kinds.get(k, [])):
                _setter(fmu, v)(value(v))

        def refused(names, check_unchanged: bool):
            for v in (v for k in names for v in kinds.get(k, [])):
                before = _getter(fmu, v)([v.valueReference]) if check_unchanged else None
                _error(fmu, _setter(fmu, v), _start(v))
                if check_unchanged:
                    assert _getter(fmu, v)([v.valueReference]) == before, v.name

        # Instantiated: start values of parameters, inputs and states (initial exact)
        accepted(["parameter", "tunable parameter", "input", "state"])
        refused(["calculated parameter", "computed"], check_unchanged=False)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        accepted(["parameter", "tunable parameter", "input", "state"])
        refused(["calculated parameter", "computed"], check_unchanged=True)
        everything = subject.read(fmu)
        assert np.all(np.isfinite(everything))
        fmu.exitInitializationMode()
        # step mode: inputs and tunable parameters only
        accepted(["input", "tunable parameter"])
        refused(["parameter", "state", "state with calculated start", "calculated parameter", "computed"],
                check_unchanged=True)
        subject.drive(fmu, 0.0)
        fmu.doStep(0.0, H)
        assert np.all(np.isfinite(subject.read(fmu)))
        # value references outside the tables (a type without variables still has a table of one
        # unused entry, so its reference 0 reads as 0 instead of failing: start at 1 there)
        for type_, get in (("Real", fmu.getReal), ("Integer", fmu.getInteger), ("Boolean", fmu.getBoolean)):
            top = max((v.valueReference for v in subject.variables(type_)), default=0)
            _error(fmu, get, [top + 1])
        fmu.terminate()
        assert np.all(np.isfinite(subject.read(fmu)))
    finally:
        _free(fmu)


def test_state_with_a_calculated_start_is_not_settable(hexlow_fmus, tmp_path):
    """FMI 2.0 allows fmi2SetReal before initialisation only for initial = exact or approx:
    the plant's z starts at the ground contact height, computed from its parameters."""
    subject = Subject.load("Hexacopter", hexlow_fmus["Hexacopter"], tmp_path)
    z = next(v for v in subject.kinds["state with calculated start"] if v.name == "z")
    assert z.initial == "calculated"
    fmu = subject.instance()
    try:
        before = len(fmu.messages)
        _error(fmu, fmu.setReal, [z.valueReference], [2.0])
        assert "z" in fmu.messages[before] and "calculated" in fmu.messages[before]
    finally:
        _free(fmu)


def test_value_references_past_the_last_are_refused(subject):
    """Per type, value references run 0..n-1; n is refused, also when n = 0 (the C table then
    holds one padding row that no value reference may reach)."""
    fmu = subject.instance()
    try:
        _initialize(fmu)
        for type_ in ("Real", "Integer", "Boolean"):
            n = len(subject.variables(type_))
            _error(fmu, getattr(fmu, f"get{type_}"), [n])
            _error(fmu, getattr(fmu, f"set{type_}"), [n], [0.0 if type_ == "Real" else 0])
            expected = f"no {type_} variables" if n == 0 else f"0..{n - 1}"
            assert expected in fmu.messages[-1], fmu.messages[-1]
    finally:
        _free(fmu)


def _bounded(subject: Subject):
    for v in subject.kinds.get("parameter", []) + subject.kinds.get("tunable parameter", []) \
            + subject.kinds.get("input", []):
        if v.type in ("Real", "Integer"):
            low = -math.inf if v.min is None else float(v.min)
            high = math.inf if v.max is None else float(v.max)
            if math.isfinite(low) or math.isfinite(high):
                yield v, low, high


def _outside(v, bound: float, direction: float):
    if v.type == "Integer":
        return int(bound + direction)
    return float(np.nextafter(bound, direction * math.inf))


def test_values_outside_min_max_are_rejected(subject):
    bounded = list(_bounded(subject))
    assert bounded, "every FMU has at least internalStepSize with min > 0"
    fmu = subject.instance()
    try:
        fmu.setupExperiment(startTime=0.0)
        for v, low, high in bounded:
            if v.causality == "input":
                continue  # checked in step mode below
            set_ = _setter(fmu, v)
            for bound, direction in ((low, -1.0), (high, 1.0)):
                if math.isfinite(bound):
                    before = len(fmu.messages)
                    _error(fmu, set_, _outside(v, bound, direction))
                    assert v.name in fmu.messages[before], fmu.messages[before]
            if v.type == "Real":
                _error(fmu, set_, math.nan)
        fmu.enterInitializationMode()
        for v, low, high in bounded:
            if v.causality == "input":
                continue
            # the refused values were not stored
            assert _getter(fmu, v)([v.valueReference])[0] == _start(v), v.name
            for bound, direction in ((low, -1.0), (high, 1.0)):  # in initialisation mode too
                if math.isfinite(bound):
                    _error(fmu, _setter(fmu, v), _outside(v, bound, direction))
        fmu.exitInitializationMode()
        for v, low, high in bounded:
            if v.causality == "input":
                for bound, direction in ((low, -1.0), (high, 1.0)):
                    if math.isfinite(bound):
                        _error(fmu, _setter(fmu, v), _outside(v, bound, direction))
    finally:
        _free(fmu)
    # the bounds themselves are inside
    fmu = subject.instance()
    try:
        for v, low, high in bounded:
            for bound in (low, high):
                if math.isfinite(bound):
                    _setter(fmu, v)(bound)
    finally:
        _free(fmu)


def test_reset_then_reinitialise_is_identical(subject):
    fmu = subject.instance()
    step_vr = next(v.valueReference for v in subject.kinds["parameter"] if v.name == "internalStepSize")
    try:
        _initialize(fmu)
        first = _run(fmu, subject)
        fmu.reset()
        _initialize(fmu)
        _assert_bit_identical(first, _run(fmu, subject), "after fmi2Reset")
        # a parameter set before a reset is back at its start value after it
        fmu.reset()
        _initialize(fmu, parameters={step_vr: H / 3})
        _run(fmu, subject, steps=2)
        fmu.reset()
        _initialize(fmu)
        _assert_bit_identical(first, _run(fmu, subject), "after fmi2Reset of a changed parameter")
    finally:
        _free(fmu)


def test_fmu_state_round_trips_bit_for_bit(subject):
    fmu = subject.instance()
    second = subject.instance(name="second")
    states = []
    try:
        _initialize(fmu)
        _run(fmu, subject, steps=5)
        state = fmu.getFMUstate()
        states.append((fmu, state))
        after = _run(fmu, subject, start=5 * H)
        fmu.setFMUstate(state)
        _assert_bit_identical(after, _run(fmu, subject, start=5 * H), "after fmi2SetFMUstate")
        blob = fmu.serializeFMUstate(state)
        _error(fmu, fmu.deSerializeFMUstate, blob[:-1])      # truncated
        _error(fmu, fmu.deSerializeFMUstate, b"X" + blob[1:])  # not ours
        # into another instance, which was never initialised
        copy = second.deSerializeFMUstate(blob)
        states.append((second, copy))
        second.setFMUstate(copy)
        _assert_bit_identical(after, _run(second, subject, start=5 * H),
                              "after serialize, deserialize into a second instance")
        # and back into the first, reusing its state
        fmu.deSerializeFMUstate(second.serializeFMUstate(copy), state)
        fmu.setFMUstate(state)
        _assert_bit_identical(after, _run(fmu, subject, start=5 * H), "after a serialized round trip")
    finally:
        for owner, s in states:
            owner.freeFMUstate(s)
        _free(second, fmu)


def test_two_instances_do_not_interfere(subject):
    step_vr = next(v.valueReference for v in subject.kinds["parameter"] if v.name == "internalStepSize")
    other = {"start": 0.37, "parameters": {step_vr: H / 3}}   # b runs elsewhere in time, with another step

    def solo(start, parameters):
        fmu = subject.instance(name="solo")
        try:
            _initialize(fmu, start, parameters)
            return _run(fmu, subject, start)
        finally:
            _free(fmu)

    a, b = subject.instance(name="a"), subject.instance(name="b")
    try:
        a.setupExperiment(startTime=0.0)
        _initialize(b, other["start"], other["parameters"])
        a.enterInitializationMode()
        a.exitInitializationMode()
        rows_a, rows_b = [], []
        for k in range(N):
            ta, tb = k * H, other["start"] + k * H
            subject.drive(a, ta)
            subject.drive(b, tb)
            a.doStep(ta, H)
            b.doStep(tb, H)
            rows_a.append(subject.read(a))
            rows_b.append(subject.read(b))
    finally:
        _free(a, b)
    _assert_bit_identical(np.array(rows_a), solo(0.0, {}), "instance a next to b")
    _assert_bit_identical(np.array(rows_b), solo(**other), "instance b next to a")


def test_wrong_guid_is_refused(subject):
    md = subject.md
    fmu = FMU2Slave(guid="{00000000-0000-4000-8000-000000000000}", unzipDirectory=subject.directory,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="wrong")
    with pytest.raises(Exception, match="nstantiate"):
        fmu.instantiate()
    fmu.freeLibrary()


def test_test_model_list_matches_the_fixture(test_fmus):
    assert set(test_fmus) == set(TEST_MODELS)
