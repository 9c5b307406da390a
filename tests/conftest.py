"""Shared fixtures: the exporter's test models, exported once per session."""

from __future__ import annotations

import sys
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

# the library's block tests import their helpers (hexlow_frontend, ...) by module name
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(scope="session")
def hexlow_build():
    """The FMUs and systems of exports.toml, built into fmus/ (incremental: make fmus did it)."""
    from fmuexport.build import build_all

    results = build_all(ROOT / "exports.toml", FMU_DIR, log=lambda _: None)
    failed = [r for r in results if r.action == "failed"]
    assert not failed, "\n".join(f"{r.name}: {r.message}" for r in failed)
    return results


@pytest.fixture(scope="session")
def hexlow_fmus(hexlow_build) -> dict[str, Path]:
    return {r.name: r.path for r in hexlow_build if r.path.suffix == ".fmu"}


@pytest.fixture(scope="session")
def hexlow_systems(hexlow_build) -> dict[str, Path]:
    return {r.name: r.path for r in hexlow_build if r.path.suffix == ".ssd"}


@pytest.fixture(scope="session")
def hexlow_ssps(hexlow_build) -> dict[str, Path]:
    """One SSP package per scenarios/*.toml, fmus/<scenario>.ssp (make ssp wrote them; rewritten here
    when missing or older than the scenario, its system or an FMU)."""
    from pyharness.package import package_scenario
    from pyharness.scenario import load_scenario

    packages = {}
    fmus = list(FMU_DIR.glob("*.fmu"))
    for toml in sorted((ROOT / "scenarios").glob("*.toml")):
        scenario = load_scenario(toml)
        path = FMU_DIR / f"{toml.stem}.ssp"
        inputs = [toml, scenario.system, *fmus]
        if not path.exists() or path.stat().st_mtime < max(p.stat().st_mtime for p in inputs if p.exists()):
            package_scenario(scenario, path)
        packages[toml.stem] = path
    return packages
