"""Shared fixtures: the exporter's test models, exported once per session."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from fmuexport.export import export_fmu

ROOT = Path(__file__).resolve().parents[1]
TEST_MODELS = ROOT / "tests" / "models" / "ExporterTests"
#: what make fmus built: read (to seed the session's build), never written by the tests
REPO_FMUS = ROOT / "fmus"


def absolute_paths(scenario_text: str, fmus: Path) -> str:
    """A scenario's text with its ``../fmus/`` paths, and its registry ``../controllers.toml``,
    leading to ``fmus`` and to the registry beside it (``fmus/../controllers.toml``: the
    repository's, or :func:`hexlow_tree`'s copy), so that it runs from another directory."""
    return (scenario_text.replace('"../fmus/', f'"{fmus.as_posix()}/')
            .replace('"../controllers.toml"', f'"{(fmus.parent / "controllers.toml").as_posix()}"'))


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
def hexlow_tree(tmp_path_factory) -> Path:
    """The repository's layout in a temporary directory: ``fmus/`` (the FMUs and systems of
    exports.toml, and the cross-check references, as make fmus puts them), ``scenarios/`` and the
    controller registry ``controllers.toml`` (copies, so that their ``fmus/`` paths lead to these
    FMUs), before the build (:func:`hexlow_build`).
    The repository's ``fmus/`` is only read: when make fmus left its FMUs and build records there,
    they seed the build here, which then rebuilds only what changed since."""
    import shutil

    tree = tmp_path_factory.mktemp("hexlow")
    out = tree / "fmus"
    out.mkdir()
    if (REPO_FMUS / ".build").is_dir():
        shutil.copytree(REPO_FMUS / ".build", out / ".build")
        for fmu in REPO_FMUS.glob("*.fmu"):
            shutil.copy2(fmu, out / fmu.name)
    for pattern in ("*_ref.csv", "*_ref.opt", "*_in.csv"):
        for reference in (ROOT / "tests" / "references").glob(pattern):
            shutil.copy2(reference, out / reference.name)
    shutil.copytree(ROOT / "scenarios", tree / "scenarios")
    shutil.copy2(ROOT / "controllers.toml", tree / "controllers.toml")  # the scenarios' registry
    return tree


@pytest.fixture(scope="session")
def hexlow_build(hexlow_tree):
    """The FMUs and systems of exports.toml, built into ``hexlow_tree/fmus`` (incremental)."""
    from fmuexport.build import build_all

    results = build_all(ROOT / "exports.toml", hexlow_tree / "fmus", log=lambda _: None)
    failed = [r for r in results if r.action == "failed"]
    assert not failed, "\n".join(f"{r.name}: {r.message}" for r in failed)
    return results


@pytest.fixture(scope="session")
def hexlow_dir(hexlow_tree, hexlow_build) -> Path:
    """The directory of the session's FMUs and systems (``hexlow_tree/fmus``)."""
    return hexlow_tree / "fmus"


@pytest.fixture(scope="session")
def hexlow_scenarios(hexlow_tree, hexlow_build) -> Path:
    """The scenarios, copied next to the session's FMUs (``hexlow_tree/scenarios``)."""
    return hexlow_tree / "scenarios"


@pytest.fixture(scope="session")
def hexlow_fmus(hexlow_build) -> dict[str, Path]:
    return {r.name: r.path for r in hexlow_build if r.path.suffix == ".fmu"}


@pytest.fixture(scope="session")
def hexlow_systems(hexlow_build) -> dict[str, Path]:
    return {r.name: r.path for r in hexlow_build if r.path.suffix == ".ssd"}


@pytest.fixture(scope="session")
def hexlow_ssps(hexlow_tree, hexlow_build) -> dict[str, Path]:
    """One SSP package per scenario, ``hexlow_tree/fmus/<scenario>.ssp``."""
    from pyharness.package import package_scenario
    from pyharness.scenario import load_scenario

    packages = {}
    for toml in sorted((hexlow_tree / "scenarios").glob("*.toml")):
        path = hexlow_tree / "fmus" / f"{toml.stem}.ssp"
        package_scenario(load_scenario(toml), path)
        packages[toml.stem] = path
    return packages
