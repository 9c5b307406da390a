"""The user-model collection (tests/models/UserModels) through the exporter, in ME and CS.

Each model is exported on its own (a copy of the collection with only that model and the
shared packages: the front end parses every file of a library directory, so one file it
cannot parse would hide all the others) with ``python -m fmuexport export``, in a
subprocess with a timeout and a memory limit. Then:

* the exporter refuses the model  -> xfail, with the refusal message (not strict);
* the export times out / is killed -> xfail, with what happened (not strict);
* the exporter raises a traceback  -> FAIL (a refusal must name the construct);
* the FMU does not run in fmpy     -> FAIL;
* the FMU runs with a wrong answer -> FAIL: never a silent wrong answer;
* a case sets a structural parameter (fixed at translation, a constant of the FMU) -> it
  passes only if fmpy and the FMU's fmi2SetXXX both refuse to set it.

Expected answers: tests/user_models.py.
"""

from __future__ import annotations

import pytest

from tests.measure_frontends import export, isolated, probe_fmu
from tests.user_models import CASES, check

# not marked slow: 74 cases in 47 s on this 2-core machine (2026-12-15)

TIMEOUT = 240.0


@pytest.fixture(scope="session")
def user_fmus(tmp_path_factory):
    """model -> the exporter's result (status, message, fmu), computed once per model."""
    work = tmp_path_factory.mktemp("user-models")
    cache: dict[str, dict] = {}

    def get(model: str) -> dict:
        if model not in cache:
            cache[model] = export(model, isolated(model, work), work / model, TIMEOUT)
        return cache[model]

    return get


#: Exported with a wrong answer, listed in docs/exporter.md ("Not refused, and wrong") and open in
#: issue 14.  Each still runs: the test fails as soon as the answer becomes right (then take the
#: entry out), and is an expected failure, with the reason, while it is wrong.
KNOWN_WRONG: dict[str, str] = {}


def _not_settable(fmu: str, names) -> list[str]:
    """The variables among ``names`` the FMU declares constant (structural parameters)."""
    from fmpy import read_model_description

    by_name = {v.name: v for v in read_model_description(fmu).modelVariables}
    return [n for n in names if n in by_name and by_name[n].variability == "constant"]


def _assert_set_refused(fmu: str, name: str, value, fmi_type: str) -> None:
    """fmi2SetInteger/Real/Boolean of ``name`` in the instantiated FMU returns fmi2Error."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Model, FMU2Slave

    md = read_model_description(fmu)
    variable = next(v for v in md.modelVariables if v.name == name)
    unzipped = extract(fmu)
    kind = FMU2Model if fmi_type == "ModelExchange" else FMU2Slave
    interface = md.modelExchange if fmi_type == "ModelExchange" else md.coSimulation
    instance = kind(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=interface.modelIdentifier,
                    instanceName="structural")
    instance.instantiate()
    setter = {"Integer": instance.setInteger, "Real": instance.setReal,
              "Boolean": instance.setBoolean, "Enumeration": instance.setInteger}[variable.type]
    try:
        with pytest.raises(FMICallException, match="status 3"):
            setter([variable.valueReference], [value])
    finally:
        instance.freeInstance()


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
@pytest.mark.parametrize("index", range(len(CASES)), ids=[c.id for c in CASES])
def test_user_model(user_fmus, index, fmi_type):
    case = CASES[index]
    result = user_fmus(case.model)
    status = result["status"]
    if status == "traceback":
        pytest.fail(f"{case.model}: the exporter raised instead of refusing: {result['message']}")
    if status == "refused":
        pytest.xfail(f"refused: {result['message']}")
    if status != "exported":
        pytest.xfail(f"{status} after {result['seconds']} s: {result.get('message', '')}")
    structural = _not_settable(result["fmu"], case.start_values)
    if structural:
        # a parameter the flattener consumed (a subscript, a dimension) is a constant of the
        # FMU: setting it must be refused (by fmpy and by the FMU), never silently ignored;
        # its other values are exported with a modifier (IntegerParameterModified)
        assert sorted(structural) == sorted(case.start_values), structural
        run = probe_fmu(result["fmu"], index, fmi_type)
        assert "could not be set" in run.get("error", ""), run
        for name in structural:
            _assert_set_refused(result["fmu"], name, case.start_values[name], fmi_type)
        return
    run = probe_fmu(result["fmu"], index, fmi_type)
    assert "error" not in run, f"{case.model} exported but does not run in {fmi_type}: {run['error']}"
    problems = check(case, lambda n, t: (run["values"].get(n) or {}).get(repr(float(t))))
    if case.id in KNOWN_WRONG:
        assert problems, f"{case.id} is right now: take it out of KNOWN_WRONG"
        pytest.xfail(f"known wrong answer (issue 14, docs/exporter.md): {KNOWN_WRONG[case.id]}")
    assert not problems, f"{case.id} ({case.feature}) exports with a WRONG answer in {fmi_type}: " + "; ".join(problems)
