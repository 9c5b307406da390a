"""Shared fixtures: the exporter's test models, exported once per session."""

from __future__ import annotations

from pathlib import Path

import pytest

from fmuexport.export import export_fmu

ROOT = Path(__file__).resolve().parents[1]
TEST_MODELS = ROOT / "tests" / "models" / "ExporterTests"
FMU_DIR = ROOT / "fmus"


@pytest.fixture(scope="session")
def test_fmus(tmp_path_factory) -> dict[str, Path]:
    """Every exporter test model as an FMU, keyed by its short class name."""
    out = tmp_path_factory.mktemp("exporter-fmus")
    names = ["HarmonicOscillator", "FirstOrder", "Saturation", "ArrayModel", "Coverage", "NanModel",
             "Integrator", "Gain", "StiffDecay"]
    return {n: export_fmu([TEST_MODELS], f"ExporterTests.{n}", out) for n in names}
