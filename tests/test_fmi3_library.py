"""Issue 30's criterion on the library (slow tier): every class of ``exports.toml`` exports as an
FMI 3.0 FMU (Model Exchange and Co-Simulation), passes the FMI 3.0 XSD and fmpy's validation,
and runs in fmpy and fmusim with the results of its FMI 2.0 twin.

The FMI 3.0 FMUs are built as ``make fmus3`` builds them (into a temporary directory, seeded
from what ``make fmus3`` left in ``fmus/fmi3/``); the twins are the session's FMI 2.0 FMUs
(:func:`tests.conftest.hexlow_build`).  Each run is compared element by element: a scalar of the
FMI 2.0 FMU (``omega[3]``) is that element of the FMI 3.0 array (``omega``, row-major).  Model
Exchange: fmpy's CVode at rtol 1e-8 and fmusim's CVode, within 1e-9 relative; Co-Simulation
(the FMU's TR-BDF2 at the experiment's tolerance, 10 ms communication steps), within that
tolerance; both are the same to the bit today.  ``make test-slow`` runs it.
"""

from __future__ import annotations

import csv
import re
import shutil
import subprocess
import zipfile
from functools import cache
from pathlib import Path

import lxml.etree as ET
import numpy as np
import pytest
import fmpy
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmuexport.build import read_exports

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
REPO_FMUS3 = ROOT / "fmus" / "fmi3"
SCHEMA = Path(fmpy.__file__).parent / "schema" / "fmi3"
FMUSIM = ROOT.parent / "shared" / "tools" / "fmi-importers" / "bin" / "fmusim"
NAMES = [d.name for d in read_exports(ROOT / "exports.toml")[1]]
CLOSED_LOOPS = [d.name for d in read_exports(ROOT / "exports.toml")[1] if ".Examples." in d.class_name]
COMMUNICATION_STEP = 0.01


@pytest.fixture(scope="session")
def fmus3(tmp_path_factory) -> dict[str, Path]:
    """Every FMU of exports.toml as FMI 3.0 (make fmus3's build, incremental from fmus/fmi3/)."""
    from fmuexport.build import build_all

    out = tmp_path_factory.mktemp("fmus3")
    if (REPO_FMUS3 / ".build").is_dir():
        shutil.copytree(REPO_FMUS3 / ".build", out / ".build")
        for fmu in REPO_FMUS3.glob("*.fmu"):
            shutil.copy2(fmu, out / fmu.name)
    results = build_all(ROOT / "exports.toml", out, log=lambda _: None, fmi_version=3)
    failed = [r for r in results if r.action == "failed"]
    assert not failed, "\n".join(f"{r.name}: {r.message}" for r in failed)
    return {r.name: r.path for r in results}


@cache
def _schema() -> ET.XMLSchema:
    return ET.XMLSchema(ET.parse(str(SCHEMA / "fmi3ModelDescription.xsd")))


def _element(result, name: str) -> np.ndarray:
    """A scalar's values from a run of either FMU: ``omega[3]`` of an FMI 3.0 array ``omega``."""
    if name in result.dtype.names:
        return np.asarray(result[name], dtype=float)
    match = re.fullmatch(r"(.+)\[([0-9, ]+)\]", name)
    base, indices = match.group(1).replace(", ", ","), [int(i) for i in match.group(2).split(",")]
    column = np.asarray(result[base], dtype=float)
    shape = column.shape[1:]
    flat = np.ravel_multi_index([i - 1 for i in indices], shape) if len(shape) > 1 else indices[0] - 1
    return column.reshape(len(column), -1)[:, flat]


@pytest.mark.parametrize("name", NAMES)
def test_every_class_exports_as_fmi3_and_passes_the_xsd(fmus3, name):
    fmu = fmus3[name]
    with zipfile.ZipFile(fmu) as z:
        assert _schema().validate(ET.fromstring(z.read("modelDescription.xml"))), str(_schema().error_log)
        assert f"binaries/x86_64-linux/{name}.so" in z.namelist()
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0" and md.modelExchange and md.coSimulation


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_runs_of_every_fmu_give_the_fmi2_twins_results(fmus3, hexlow_fmus, name):
    twin = hexlow_fmus[name]
    md2 = read_model_description(str(twin))
    exp = md2.defaultExperiment
    stop, tolerance = float(exp.stopTime), float(exp.tolerance)
    # ME: reported every stepSize, not coarser than stop/5000 (fmuexport.check: CVode's mxstep
    # of 500 steps between reports is too few for the tuned FLC over stop/1000)
    interval = max(float(exp.stepSize) if exp.stepSize else stop / 500, stop / 5000)
    outputs = [v.name for v in md2.modelVariables if v.causality == "output"]
    md3 = read_model_description(str(fmus3[name]))
    outputs3 = [v.name for v in md3.modelVariables if v.causality == "output"]
    for kind, options, rtol in (
            ("ModelExchange", dict(relative_tolerance=1e-8, output_interval=interval), 1e-9),
            ("CoSimulation", dict(output_interval=COMMUNICATION_STEP), tolerance)):
        r2 = simulate_fmu(str(twin), fmi_type=kind, output=outputs, **options)
        r3 = simulate_fmu(str(fmus3[name]), fmi_type=kind, output=outputs3, **options)
        np.testing.assert_array_equal(r3["time"], r2["time"])
        for n in outputs:
            np.testing.assert_allclose(_element(r3, n), _element(r2, n), rtol=rtol, atol=rtol * 1e-3,
                                       err_msg=f"{name} {kind} {n}")


def _fmusim_csv(fmu: Path, out: Path, *options: str) -> dict[str, np.ndarray]:
    run = subprocess.run([str(FMUSIM), *options, "--output-file", str(out), str(fmu)],
                         capture_output=True, text=True, timeout=1200)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    columns = {}
    for k, name in enumerate(rows[0]):
        cells = [r[k].split() for r in rows[1:]]
        values = np.array([[float(x in ("1", "true")) if x in ("true", "false") else float(x) for x in c]
                           for c in cells])
        if values.shape[1] == 1:
            columns[name] = values[:, 0]
        else:   # an array: its elements, as the FMI 2.0 FMU names them
            for j in range(values.shape[1]):
                columns[f"{name}[{j + 1}]"] = values[:, j]
    return columns


@pytest.mark.parametrize("name", CLOSED_LOOPS)
def test_closed_loops_run_in_fmusim_with_the_fmi2_twins_results(fmus3, hexlow_fmus, name, tmp_path):
    if not FMUSIM.exists():
        pytest.skip(f"fmusim is not here ({FMUSIM}): it comes with ../shared/tools")
    setup = subprocess.run(["sh", str(FMUSIM.parent.parent / "setup.sh")], capture_output=True, text=True)
    if setup.returncode != 0:
        pytest.skip(f"fmusim cannot run here: {setup.stdout.strip()}")
    tolerance = float(read_model_description(str(hexlow_fmus[name])).defaultExperiment.tolerance)
    for options, rtol in ((("--interface-type", "me", "--solver", "cvode", "--output-interval", "0.01"), 1e-9),
                          (("--interface-type", "cs", "--output-interval", str(COMMUNICATION_STEP)), tolerance)):
        a = _fmusim_csv(hexlow_fmus[name], tmp_path / "2.csv", *options)
        b = _fmusim_csv(fmus3[name], tmp_path / "3.csv", *options)
        assert set(a) == set(b) and len(a["time"]) == len(b["time"]) > 100
        for n in a:
            np.testing.assert_allclose(b[n], a[n], rtol=rtol, atol=rtol * 1e-3, err_msg=f"{name} {options} {n}")


def test_cross_compiled_binaries_export_the_fmi3_api_and_need_only_the_c_library(fmus3, tmp_path):
    """The win64 and aarch64-linux binaries that make fmus3 compiles where the cross-compilers
    are (FMI 3.0's x86_64-windows and aarch64-linux): the 75 FMI 3.0 functions, and no
    dependency but the C library (and libm).  They are compiled, not run, here."""
    from fmuexport.backend.compiler import AARCH64_LINUX, WIN64

    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    api = sorted({line.split()[2].rstrip(";") for line in header.splitlines() if line.startswith("FMI3_Export")})
    with zipfile.ZipFile(fmus3["Hexacopter"]) as z:
        z.extractall(tmp_path)
    checked = 0
    if WIN64.available() and shutil.which("x86_64-w64-mingw32-objdump"):
        dump = subprocess.run(["x86_64-w64-mingw32-objdump", "-p",
                               str(tmp_path / "binaries" / "x86_64-windows" / "Hexacopter.dll")],
                              capture_output=True, text=True, check=True).stdout
        assert sorted(set(re.findall(r"\] (fmi3\w+)", dump))) == api
        assert sorted(re.findall(r"DLL Name: (\S+)", dump)) == ["KERNEL32.dll", "msvcrt.dll"]
        checked += 1
    if AARCH64_LINUX.available() and shutil.which("aarch64-linux-gnu-readelf"):
        elf = str(tmp_path / "binaries" / "aarch64-linux" / "Hexacopter.so")
        needed = subprocess.run(["aarch64-linux-gnu-readelf", "-d", elf], capture_output=True, text=True,
                                check=True).stdout
        assert sorted(re.findall(r"Shared library: \[(\S+)\]", needed)) == ["libc.so.6", "libm.so.6"]
        symbols = subprocess.run(["aarch64-linux-gnu-readelf", "--dyn-syms", "-W", elf], capture_output=True,
                                 text=True, check=True).stdout
        assert sorted({s for s in re.findall(r" (fmi3\w+)$", symbols, re.M)}) == api
        checked += 1
    if not checked:
        pytest.skip("no cross-compiler here (make cross-tools as root)")


def test_a_package_of_the_fmi3_fmus_gives_the_fmi2_packages_results(fmus3, hexlow_ssps, hexlow_tree, tmp_path):
    """make ssp3's package (the scenario's FMUs taken from fmus/fmi3 by name) runs in the harness
    as the FMI 2.0 package does, over the first 0.3 s of a flight."""
    from pyharness.package import package_scenario
    from pyharness.runner import run_scenario
    from pyharness.scenario import load_scenario

    name = "hover_disturbed"
    ssp3 = package_scenario(load_scenario(hexlow_tree / "scenarios" / f"{name}.toml"), tmp_path / f"{name}.ssp",
                            fmu_directory=fmus3["Hexacopter"].parent)
    with zipfile.ZipFile(ssp3) as z:
        for fmu in (n for n in z.namelist() if n.endswith(".fmu")):
            with z.open(fmu) as f, zipfile.ZipFile(f) as inner:
                assert 'fmiVersion="3.0"' in inner.read("modelDescription.xml").decode(), fmu
    overrides = ["run.stop_time=0.3"]
    r2 = run_scenario(load_scenario(hexlow_ssps[name]).with_overrides(overrides))
    r3 = run_scenario(load_scenario(ssp3).with_overrides(overrides))
    assert r2.ok and r3.ok, (r2.error, r3.error)
    f2, f3 = r2.frame, r3.frame
    for signal in ("plant.x", "plant.z", "plant.phi", "plant.psi", "planner.z_d"):
        a, b = f2[signal].to_numpy(), f3[signal].to_numpy()
        assert len(a) == len(b) > 100
        assert np.max(np.abs(a - b)) <= 1e-9 * max(1.0, np.max(np.abs(a))), signal
