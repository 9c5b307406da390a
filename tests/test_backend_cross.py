"""The MSL's C libraries compiled for the cross platforms: one FMU with a CombiTimeTable (Akima,
extrapolated) and xorshift64* draws (ModelicaStandardTables, ModelicaIO, ModelicaMatIO, zlib,
ModelicaExternalC from ``Modelica/Resources/C-Sources``), built for linux64 and each cross
platform, run by the project's importer (tests/win_importer, as tests/test_win64.py does: under
wine64 for win64, qemu-aarch64 for aarch64-linux) and compared with the linux64 run within
test_win64's tolerance.  The win64 DLL imports nothing but KERNEL32.dll and msvcrt.dll.

Skips where ``../shared/msl`` or a platform's tools are absent (test_win64's rules)."""

from __future__ import annotations

import subprocess
import zipfile

import pytest
from fmpy import read_model_description

from fmuexport.backend.compiler import AARCH64_LINUX, LINUX64, WIN64
from fmuexport.backend.fmu import generate, write_fmu
from fmuexport.middle.causalization import model_of
from tests.flat_builders import call, equal, flat_class, unknown, v
from tests.msl_functions import C_SOURCES, Extrapolation, Smoothness, table_class, xorshift64star_functions
from tests.test_backend_tables import ROWS, draws, reference
from tests.test_win64 import _bits, _compile_importer, _run_importer, _runner, _skip_or_fail, compare

pytestmark = pytest.mark.skipif(not (C_SOURCES / "ModelicaStandardTables.c").is_file(),
                                reason=f"the MSL's C sources are not here ({C_SOURCES}): they come with ../shared/msl")

NAME = "MslCross"


def _flat_class():
    tables = table_class(NAME, ROWS, Smoothness.ContinuousDerivative, Extrapolation.LastTwoPoints)
    variables = [unknown(f"r[{k}]") for k in range(1, 4)]
    equations = [equal(v(f"r[{k}]"), call("Test.draws", 7, 11, 3, **{"$element": k})) for k in range(1, 4)]
    functions = {**tables.functions, **{f.name: f for f in xorshift64star_functions()}}
    model = tables.model
    return flat_class(NAME, (*model.variables, *variables), (*model.equations, *equations), functions.values(),
                      tables.external_objects, model.whens, experiment={"StopTime": 4.0})


@pytest.fixture(scope="module")
def cross_fmu(tmp_path_factory):
    platforms = (LINUX64, *(p for p in (WIN64, AARCH64_LINUX) if p.available()))
    path = tmp_path_factory.mktemp("cross") / f"{NAME}.fmu"
    return write_fmu(generate(model_of(_flat_class()), NAME), path, platforms)


def _run(runner, fmu, work, interface):
    md = read_model_description(str(fmu))
    member = f"binaries/{runner.platform.name}/{NAME}{runner.platform.suffix}"
    with zipfile.ZipFile(fmu) as archive:
        library = archive.extract(member, work)
    result = work / f"{interface}.csv"
    step = 0.01 if interface == "cs" else 1e-4
    lines = [f"job {NAME}.{interface}", f"library {runner.path(library)}", f"identifier {NAME}", f"guid {md.guid}",
             f"interface {interface}", f"states {md.numberOfContinuousStates}", f"start {_bits(0.0)}",
             f"step {_bits(step)}", f"steps {round(4.0 / step)}", f"every {round(0.05 / step)}"]
    outputs = [x for x in md.modelVariables if x.causality == "output" or x.name in ("t_min", "t_max")]
    lines += [f"output r {x.valueReference} {x.name}" for x in outputs]
    lines += [f"result {runner.path(result)}", "end"]
    jobs = work / f"jobs-{interface}.txt"
    jobs.write_text("\n".join(lines) + "\n")
    done = _run_importer(runner, _compile_importer(runner, work), jobs, work)
    assert f"ok {NAME}.{interface}" in done.stdout, done.stdout + done.stderr[-3000:]
    return result, {x.name: x.type for x in md.modelVariables}


@pytest.mark.parametrize("platform", [WIN64, AARCH64_LINUX], ids=lambda p: p.name)
@pytest.mark.parametrize("interface", ["cs", "me"])
def test_msl_libraries_on_a_cross_platform_agree_with_linux64(cross_fmu, platform, interface, tmp_path):
    runner = _runner(platform)
    if runner.missing:
        _skip_or_fail(platform, runner.missing)
    native, kinds = _run(_runner(LINUX64), cross_fmu, tmp_path / "linux64", interface)
    other, _ = _run(runner, cross_fmu, tmp_path / platform.name, interface)
    compare(native, other, kinds)
    lines = other.read_text().splitlines()
    values = dict(zip((h.strip('"') for h in lines[0].split(",")), map(float, lines[-1].split(","))))
    assert [values[f"r[{k}]"] for k in range(1, 4)] == draws(7, 11, 3)   # the same bits everywhere
    if interface == "cs":   # the importer's ME (fixed-step Euler) handles no events: the table stays put
        assert values["y[1]"] == pytest.approx(reference(4.0, ROWS, Smoothness.ContinuousDerivative,
                                                         Extrapolation.LastTwoPoints), rel=1e-12)
    if platform is WIN64:
        dump = subprocess.run([WIN64.command().replace("gcc", "objdump"), "-p",
                               str(tmp_path / platform.name / "binaries" / "win64" / f"{NAME}.dll")],
                              capture_output=True, text=True, check=True).stdout
        imports = sorted(line.split(":")[1].strip() for line in dump.splitlines() if "DLL Name" in line)
        assert imports == ["KERNEL32.dll", "msvcrt.dll"], imports
