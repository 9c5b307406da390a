"""The OpenModelica path: same classes exported by omc, where omc is installed."""

from __future__ import annotations

import shutil

import pytest
from fmpy.validation import validate_fmu

from fmuexport.omc import build_all_omc
from tests.conftest import ROOT

pytestmark = pytest.mark.skipif(shutil.which("omc") is None,
                                reason="OpenModelica's omc is not installed on this machine")


@pytest.mark.omc
def test_omc_exports_validate(tmp_path):
    results = build_all_omc(ROOT / "exports.toml", tmp_path, log=lambda _: None)
    assert results and all(r.action == "built" for r in results)
    for r in results:
        assert validate_fmu(str(r.path)) == []
