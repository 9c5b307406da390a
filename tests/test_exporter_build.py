"""The build pipeline: editing a model changes the FMU, unchanged models are not rebuilt,
errors point at the .mo file and line, and the binaries need nothing but libc and libm."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu

from fmuexport.build import ExportsError, build_all, read_exports
from fmuexport.export import export_fmu
from fmuexport.errors import ExportError
from fmuexport.export import read_model
from tests.conftest import ROOT, TEST_MODELS


@pytest.fixture
def library(tmp_path) -> Path:
    copy = tmp_path / "ExporterTests"
    shutil.copytree(TEST_MODELS, copy)
    return copy


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new))


def _start(fmu: Path, name: str) -> str:
    md = read_model_description(str(fmu))
    return next(v.start for v in md.modelVariables if v.name == name)


def test_editing_a_parameter_default_changes_the_start_value(library, tmp_path):
    before = export_fmu([library], "ExporterTests.FirstOrder", tmp_path / "a")
    _edit(library / "FirstOrder.mo", '"s", min = 1e-6) = 0.4', '"s", min = 1e-6) = 0.8')
    after = export_fmu([library], "ExporterTests.FirstOrder", tmp_path / "b")
    assert (_start(before, "T"), _start(after, "T")) == ("0.4", "0.8")
    assert read_model_description(str(before)).guid != read_model_description(str(after)).guid


def test_editing_an_equation_changes_behaviour(library, tmp_path):
    before = export_fmu([library], "ExporterTests.FirstOrder", tmp_path / "a")
    _edit(library / "FirstOrder.mo", "der(x) = e / T;", "der(x) = 2 * e / T;")
    after = export_fmu([library], "ExporterTests.FirstOrder", tmp_path / "b")
    y0 = simulate_fmu(str(before), stop_time=0.4, output=["y"])["y"][-1]
    y1 = simulate_fmu(str(after), stop_time=0.4, output=["y"])["y"][-1]
    assert y0 == pytest.approx(3 * (1 - 2.718281828459045**-1), rel=1e-6)
    assert y1 == pytest.approx(3 * (1 - 2.718281828459045**-2), rel=1e-6)


def test_same_model_same_guid(tmp_path):
    a = export_fmu([TEST_MODELS], "ExporterTests.FirstOrder", tmp_path / "a")
    b = export_fmu([TEST_MODELS], "ExporterTests.FirstOrder", tmp_path / "b")
    assert read_model_description(str(a)).guid == read_model_description(str(b)).guid


def test_incremental_build(library, tmp_path):
    exports = tmp_path / "exports.toml"
    exports.write_text(
        '[library]\npaths = ["ExporterTests"]\n'
        '[[fmu]]\nclass = "ExporterTests.FirstOrder"\n'
        '[[fmu]]\nclass = "ExporterTests.HarmonicOscillator"\nname = "Oscillator"\n'
    )
    out = tmp_path / "fmus"
    first = {r.name: r.action for r in build_all(exports, out, log=lambda _: None)}
    assert first == {"FirstOrder": "built", "Oscillator": "built"}
    again = {r.name: r.action for r in build_all(exports, out, log=lambda _: None)}
    assert again == {"FirstOrder": "unchanged", "Oscillator": "unchanged"}
    _edit(library / "FirstOrder.mo", "= 1.5", "= 2.5")
    edited = {r.name: r.action for r in build_all(exports, out, log=lambda _: None)}
    assert edited == {"FirstOrder": "built", "Oscillator": "unchanged"}
    assert _start(out / "FirstOrder.fmu", "k") == "2.5"


def test_systems_only_selects_the_blocks_not_the_monolithic_examples():
    from fmuexport.build import read_exports_all, system_blocks

    _, declarations, systems = read_exports_all(ROOT / "exports.toml")
    chosen = {d.class_name for d in system_blocks(declarations, systems)}
    examples = {s.example for s in systems}
    assert chosen and not chosen & examples
    assert not {c for c in chosen if c.startswith("HexLow.Examples.")}
    assert {"HexLow.Plant.Hexacopter", "HexLow.Controllers.SMC", "HexLow.Controllers.FLC"} <= chosen
    assert chosen | {d.class_name for d in declarations if d.class_name.startswith("HexLow.Examples.")} \
        == {d.class_name for d in declarations}


def test_exports_file_errors_name_the_key(tmp_path):
    exports = tmp_path / "exports.toml"
    exports.write_text('[library]\npaths = ["x"]\n[[fmu]]\nclass = "A"\ncolour = "red"\n')
    with pytest.raises(ExportsError, match=r"exports.toml: unknown key fmu\[0\].colour"):
        read_exports(exports)


def test_syntax_error_names_file_and_line(library):
    _edit(library / "FirstOrder.mo", "e = k * u - x;", "e = k * u - ;")
    with pytest.raises(ExportError, match=r"FirstOrder.mo:11:\d+: expected an expression"):
        read_model([library], "ExporterTests.FirstOrder")


def test_unsupported_construct_names_file_and_construct(library):
    _edit(library / "FirstOrder.mo", "  y = x;\n",
          "  y = x;\n  when x > 1 then\n    terminate(\"done\");\n  end when;\n")
    with pytest.raises(ExportError, match=r"FirstOrder.mo.*'CallStatement' in a when clause"):
        read_model([library], "ExporterTests.FirstOrder")


def test_unknown_name_points_at_line(library):
    _edit(library / "FirstOrder.mo", "e = k * u - x;", "e = k * u - xx;")
    with pytest.raises(ExportError, match=r"FirstOrder.mo:11"):
        read_model([library], "ExporterTests.FirstOrder")


def test_partial_class_refused():
    with pytest.raises(ExportError, match="partial"):
        read_model([TEST_MODELS], "ExporterTests.Interfaces.SISO")


def test_fmu_layout_and_dependencies(test_fmus, tmp_path):
    path = test_fmus["FirstOrder"]
    names = zipfile.ZipFile(path).namelist()
    assert {"modelDescription.xml", "binaries/linux64/FirstOrder.so", "sources/model.c",
            "sources/config.h", "sources/fmi2Functions.c", "sources/cosimulation.c",
            "sources/model.h", "documentation/index.html"} <= set(names)
    zipfile.ZipFile(path).extract("binaries/linux64/FirstOrder.so", tmp_path)
    dynamic = subprocess.run(["readelf", "-d", str(tmp_path / "binaries/linux64/FirstOrder.so")],
                             capture_output=True, text=True, check=True).stdout
    needed = {line.split("[")[1].split("]")[0] for line in dynamic.splitlines() if "(NEEDED)" in line}
    assert needed <= {"libc.so.6", "libm.so.6"}, needed


def test_cli_reports_bad_class(tmp_path):
    run = subprocess.run([sys.executable, "-m", "fmuexport", "export", str(TEST_MODELS),
                          "--class", "ExporterTests.Nope", "--out", str(tmp_path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "ExporterTests.Nope" in run.stderr


def test_omc_path_says_plainly_when_missing(tmp_path):
    if shutil.which("omc"):
        pytest.skip("omc is installed: tests/test_omc.py covers that path")
    run = subprocess.run([sys.executable, "-m", "fmuexport", "build", "--exporter", "omc",
                          "--out", str(tmp_path)], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2 and "omc is not installed" in run.stderr


def test_every_exporter_error_is_an_export_error():
    from fmuexport.backend.cexpr import CExpressionError
    from fmuexport.backend.compiler import CompileError
    from fmuexport.errors import ExportError as Base
    from fmuexport.legacy.library import LibraryError
    from fmuexport.omc import OmcNotFound

    assert ExportError is Base  # the front end's name for it is the same class
    for error in (ExportsError, CExpressionError, CompileError, LibraryError, OmcNotFound):
        assert issubclass(error, Base), error


@pytest.mark.parametrize("compiler, message", [("false", "FirstOrder"), ("/nowhere/cc", "not found")])
def test_cli_reports_a_compiler_failure_without_a_traceback(tmp_path, compiler, message):
    from fmuexport.backend.compiler import LINUX64

    env = {**os.environ, LINUX64.compiler_variable: compiler}
    run = subprocess.run([sys.executable, "-m", "fmuexport", "export", str(TEST_MODELS),
                          "--class", "ExporterTests.FirstOrder", "--out", str(tmp_path), "--platforms", "linux64"],
                         capture_output=True, text=True, cwd=ROOT, env=env)
    assert run.returncode == 2, run.stderr
    assert run.stderr.startswith("error: ") and message in run.stderr and "Traceback" not in run.stderr


def test_cli_reports_a_library_error_without_a_traceback(tmp_path):
    (tmp_path / "Broken.mo").write_text("model Broken\n  Real x(\nend Broken;\n")
    run = subprocess.run([sys.executable, "-m", "fmuexport", "export", str(tmp_path / "Broken.mo"),
                          "--class", "Broken", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 2, run.stderr
    assert "Broken.mo" in run.stderr and "Traceback" not in run.stderr
