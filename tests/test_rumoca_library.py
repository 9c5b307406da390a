"""rumoca, a second Modelica compiler, accepts every exported class of the library.

rumoca is a pinned test dependency (requirements.txt), run in a subprocess of this Python;
``HEXLOW_RUMOCA_PYTHON`` names another Python that has it (another version, say). Skipped, saying
so, where neither has it.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

from tests.rumoca_library import ROOT, check_library, exported_classes

RUMOCA = os.environ.get("HEXLOW_RUMOCA_PYTHON") or (sys.executable if importlib.util.find_spec("rumoca") else "")
pytestmark = pytest.mark.skipif(not (RUMOCA and Path(RUMOCA).exists()),
                                reason="rumoca is not installed here (make setup installs it) and "
                                       "HEXLOW_RUMOCA_PYTHON names no python with it")
PACKAGE = ROOT / "modelica" / "HexLow" / "package.mo"


def test_rumoca_accepts_every_exported_class():
    results = check_library(RUMOCA, PACKAGE, exported_classes())
    refused = [f"{r['class']}: {r['error']}" for r in results if not r["ok"]]
    assert refused == []
    assert all(r["balanced"] for r in results)
    by_class = {r["class"]: r for r in results}
    # eq 1-6's twelve scalar states and the rotor speeds omegaLag[6], which rumoca counts as one
    # (array) variable; our exporter has 18 scalar states
    assert by_class["HexLow.Plant.Hexacopter"]["states"] == 13


def test_a_refusal_is_reported():
    (result,) = check_library(RUMOCA, PACKAGE, ["HexLow.Plant.NoSuchBlock"])
    assert not result["ok"] and result["error"]
