"""Portability: what the linux64 binaries need, and the shipped sources rebuilt without the exporter.

- Every FMU's ``binaries/linux64/<id>.so`` needs nothing but libc and libm (its dynamic
  section, read with ``readelf -d``).
- An FMU whose ``binaries/`` was deleted is rebuilt from ``sources/`` alone, the way an
  importer does it, and simulates bit for bit as the original (same compiler, no FMA on the
  x86-64 baseline, and IEEE arithmetic in the same order: the same results):
  * by fmpy's own builder, ``fmpy.build.build_platform_binary`` (what ``python -m fmpy compile``
    runs; fmpy 0.3.32 has no ``fmpy.util.compile_platform_binary`` any more).  Its generic CMake
    project does not link libm, so the rebuilt library records only libc.so.6 and takes the
    maths functions from the process (every FMI host has libm loaded);
  * by the FMU's own ``sources/CMakeLists.txt``
    (``cmake -S sources -B build -DFMI_HEADERS=... && cmake --build build --target install``),
    which links libm like fmuexport does.
  One block FMU and one closed-loop FMU each (the closed-loop sources take ~10 s to compile).
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract
from fmpy.build import build_platform_binary
from fmpy.util import create_zip_archive, read_csv, read_ref_opt_file

from fmuexport.build import read_exports_all
from fmuexport.backend.compiler import fmi_headers
from tests.make_references import REFERENCES, reference_signals, run_reference
from tests.test_conformance import TEST_MODELS

ROOT = Path(__file__).resolve().parents[1]
ALLOWED = {"libc.so.6", "libm.so.6"}

needs_cmake = pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")


def _declared() -> list[str]:
    return [d.name for d in read_exports_all(ROOT / "exports.toml")[1]]


def _needed(library: Path) -> set[str]:
    dynamic = subprocess.run(["readelf", "-d", str(library)], capture_output=True, text=True, check=True).stdout
    return {line.split("[")[1].split("]")[0] for line in dynamic.splitlines() if "(NEEDED)" in line}


@pytest.mark.parametrize("name", [*_declared(), *(f"ExporterTests.{n}" for n in TEST_MODELS)])
def test_binary_needs_only_libc_and_libm(name, request, tmp_path):
    short = name.removeprefix("ExporterTests.")
    fmus = request.getfixturevalue("test_fmus" if name.startswith("ExporterTests.") else "hexlow_fmus")
    with zipfile.ZipFile(fmus[short]) as archive:
        library = Path(archive.extract(f"binaries/linux64/{short}.so", tmp_path))
    needed = _needed(library)
    assert needed <= ALLOWED, needed
    assert "libc.so.6" in needed


def _without_binaries(fmu: Path, directory: Path) -> Path:
    extract(str(fmu), unzipdir=str(directory))
    shutil.rmtree(directory / "binaries")
    return directory


def _assert_simulates_identically(original: Path, rebuilt: Path) -> None:
    name = original.stem
    opt, inputs = REFERENCES / f"{name}_ref.opt", REFERENCES / f"{name}_in.csv"
    options = read_ref_opt_file(str(opt)) if opt.exists() else \
        {"StartTime": 0.0, "StopTime": 1.0, "StepSize": 1e-2, "RelTol": 1e-6}
    table = read_csv(inputs) if inputs.exists() else None
    signals = reference_signals(original)
    a = run_reference(original, options, table, signals)
    b = run_reference(rebuilt, options, table, signals)
    for signal in signals:
        assert np.array_equal(a[signal], b[signal]), signal


@needs_cmake
@pytest.mark.parametrize("name", ["Hexacopter", pytest.param("Case2Landing", marks=pytest.mark.slow)])
def test_rebuilt_by_fmpy_simulates_identically(name, hexlow_fmus, tmp_path):
    unzipped = _without_binaries(hexlow_fmus[name], tmp_path / name)
    (tmp_path / "build").mkdir()
    build_platform_binary(unzipped, build_dir=tmp_path / "build")
    library = unzipped / "binaries" / "linux64" / f"{name}.so"
    assert library.exists()
    assert _needed(library) <= ALLOWED
    rebuilt = tmp_path / f"{name}.fmu"
    create_zip_archive(rebuilt, unzipped)
    _assert_simulates_identically(hexlow_fmus[name], rebuilt)


@needs_cmake
@pytest.mark.parametrize("name", ["SMC", "MisoperationWithoutPlanners"])
def test_rebuilt_by_its_cmakelists_simulates_identically(name, hexlow_fmus, tmp_path):
    unzipped = _without_binaries(hexlow_fmus[name], tmp_path / name)
    assert (unzipped / "sources" / "CMakeLists.txt").exists()
    build = tmp_path / "build"
    for command in (["cmake", "-S", str(unzipped / "sources"), "-B", str(build), f"-DFMI_HEADERS={fmi_headers()}"],
                    ["cmake", "--build", str(build), "--target", "install"]):
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stdout + done.stderr
    library = unzipped / "binaries" / "linux64" / f"{name}.so"
    assert _needed(library) == ALLOWED
    rebuilt = tmp_path / f"{name}.fmu"
    create_zip_archive(rebuilt, unzipped)
    _assert_simulates_identically(hexlow_fmus[name], rebuilt)


@needs_cmake
def test_cmakelists_asks_for_the_fmi_headers(hexlow_fmus, tmp_path):
    unzipped = _without_binaries(hexlow_fmus["PID"], tmp_path / "PID")
    done = subprocess.run(["cmake", "-S", str(unzipped / "sources"), "-B", str(tmp_path / "build")],
                          capture_output=True, text=True, check=False)
    assert done.returncode != 0 and "FMI_HEADERS" in done.stderr


def _plain_file_mode(tmp_path: Path) -> int:
    plain = tmp_path / "plain"
    plain.write_bytes(b"")
    return plain.stat().st_mode & 0o777


def test_fmus_and_packages_get_the_mode_of_a_plainly_written_file(test_fmus, hexlow_fmus, tmp_path):
    """Written atomically through a temporary file (mode 0600), but then given the mode open()
    would give, so that another user or a CI cache can read them."""
    from pyharness.package import package_scenario
    from pyharness.scenario import load_scenario

    expected = _plain_file_mode(tmp_path)
    assert test_fmus["Gain"].stat().st_mode & 0o777 == expected
    scenario = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "case1_takeoff.toml")
    package = package_scenario(scenario, tmp_path / "case1_takeoff.ssp")
    assert package.stat().st_mode & 0o777 == expected
