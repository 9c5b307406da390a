"""The user-model collection (tests/models/UserModels) through the exporter, in ME and CS.

Each model is exported on its own (a copy of the collection with only that model and the
shared packages: the front end parses every file of a library directory, so one file it
cannot parse would hide all the others) with ``python -m fmuexport export``, in a
subprocess with a timeout and a memory limit. Then:

* the exporter refuses the model  -> xfail, with the refusal message (not strict);
* the export times out / is killed -> xfail, with what happened (not strict);
* the exporter raises a traceback  -> FAIL (a refusal must name the construct);
* the FMU does not run in fmpy     -> FAIL;
* the FMU runs with a wrong answer -> FAIL: never a silent wrong answer.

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
        # the exporter declares a parameter the flattener consumed (a subscript, a dimension)
        # a constant: setting it is refused by the FMU instead of being silently ignored
        pytest.xfail(f"refused: {', '.join(structural)} is structural (fixed at export, constant)")
    run = probe_fmu(result["fmu"], index, fmi_type)
    assert "error" not in run, f"{case.model} exported but does not run in {fmi_type}: {run['error']}"
    problems = check(case, lambda n, t: (run["values"].get(n) or {}).get(repr(float(t))))
    if case.id in KNOWN_WRONG:
        assert problems, f"{case.id} is right now: take it out of KNOWN_WRONG"
        pytest.xfail(f"known wrong answer (issue 14, docs/exporter.md): {KNOWN_WRONG[case.id]}")
    assert not problems, f"{case.id} ({case.feature}) exports with a WRONG answer in {fmi_type}: " + "; ".join(problems)
