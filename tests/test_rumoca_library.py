"""rumoca, a second Modelica compiler, accepts every exported class of the library.

Needs a venv holding rumoca (``HEXLOW_RUMOCA_PYTHON=/tmp/rumoca-venv/bin/python``; how to make
one: ``tests/rumoca_library.py``); skipped, saying so, without it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.rumoca_library import ROOT, check_library, exported_classes

RUMOCA = os.environ.get("HEXLOW_RUMOCA_PYTHON", "")
pytestmark = pytest.mark.skipif(not (RUMOCA and Path(RUMOCA).exists()),
                                reason="HEXLOW_RUMOCA_PYTHON names no python with rumoca (tests/rumoca_library.py)")
PACKAGE = ROOT / "modelica" / "HexLow" / "package.mo"


def test_rumoca_accepts_every_exported_class():
    results = check_library(RUMOCA, PACKAGE, exported_classes())
    refused = [f"{r['class']}: {r['error']}" for r in results if not r["ok"]]
    assert refused == []
    assert all(r["balanced"] for r in results)
    by_class = {r["class"]: r for r in results}
    assert by_class["HexLow.Plant.Hexacopter"]["states"] == 12


def test_a_refusal_is_reported():
    (result,) = check_library(RUMOCA, PACKAGE, ["HexLow.Plant.NoSuchBlock"])
    assert not result["ok"] and result["error"]
