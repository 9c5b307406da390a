"""The win64 (and aarch64-linux) binaries of every FMU simulate as the linux64 ones do.

Each FMU's ``binaries/win64/<id>.dll`` is a PE32+ x86-64 DLL that exports exactly the FMI 2.0
functions and imports nothing but KERNEL32.dll and msvcrt.dll (``x86_64-w64-mingw32-objdump
-p``).  It is then run by a small FMI 2.0 importer of our own, ``tests/win_importer/importer.c``,
cross-compiled for Windows and run under wine64; the same source compiled natively runs
``binaries/linux64/<id>.so``, so both platforms run the identical algorithm on identical inputs:
Co-Simulation with a fixed communication step, and Model Exchange with forward Euler at a fixed
step.  Every block FMU is driven by its cross-check inputs (``tests/references/<Name>_in.csv``)
over their first 2 s; two closed-loop monolithic FMUs fly 1 s of case 2.  Recorded: every
output of a block, every variable of a closed loop.

Tolerance: Integers and Booleans equal; Reals within ``RTOL * max|y|`` of the linux64 run, per
signal (``RTOL`` = 1e-9; ``CS_RTOL`` = 5e-9 in Co-Simulation, where Newton's method in the FMU's
integrator stops at a correction of that order).  The arithmetic is the same gcc 12 SSE2 code on both, but the maths
functions are not: mingw-w64's libmingwex and wine's msvcrt.dll (``sin``, ``atan2``, ``exp``,
...) against glibc's libm may differ in the last bit, and a closed loop carries such a bit on.
All jobs of one platform run in one importer process (wine's start-up is about 2 s, 11 s with a
fresh prefix).  ``binaries/aarch64-linux/`` (an extension: not one of FMI 2.0's platform names)
is compared the same way under qemu-aarch64.  Each platform skips, saying why, when its
cross-compiler or its emulator is missing (``make cross-tools`` installs them as root).
"""

from __future__ import annotations

import csv
import os
import shutil
import struct
import subprocess
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.util import read_csv

from fmuexport.build import read_exports_all, system_blocks
from fmuexport.backend.compiler import AARCH64_LINUX, LINUX64, WIN64, Platform, fmi_headers, resolve_platforms

ROOT = Path(__file__).resolve().parents[1]
IMPORTER = ROOT / "tests" / "win_importer" / "importer.c"
REFERENCES = ROOT / "tests" / "references"
RTOL = 1e-9
#: Co-Simulation: the FMU's TR-BDF2 ends Newton's method on a stage once the correction is below
#: 0.05 of the tightened tolerance (CVODE's test, docs/exporter.md), 5e-9 of the values at the
#: default 1e-6; a last-bit difference of the maths functions can end it an iteration sooner on
#: one platform (measured 2026-12-25: Case 2's ctrl.phi_d_dot on win64, 2.9e-9 of its range)
CS_RTOL = 5e-9
#: A floor for signals that are zero but for rounding (e.g. a yaw lag of 1e-25 rad in Case 2:
#: the adaptive integrator's Newton iterations round differently on each libm; since the tuned
#: gains Case 2's psiAcmLag, at most 8e-9 rad, differs by 1.8e-15 on win64 and its ctrl.psi_d_dot,
#: at most 4e-7 rad/s, by 9e-14)
ATOL = 1e-12
#: Known to differ beyond RTOL on win64 (strict: it must go when it passes), measured 2026-12-20:
#: Hexacopter in Co-Simulation, x 1.8e-7 m of 0.06 m after the 20 s open-loop tumble of its
#: reference input (rates up to 668 rad/s amplify a last-bit difference). It matched to the bit
#: before the allocation was written in matrix form (issue 14); aarch64-linux (glibc) still
#: does, so one of wine's msvcrt functions rounds differently from glibc's: which one is not found.
WIN64_KNOWN = {("Hexacopter", "cs")}
IMPORTER_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror")

#: blocks: the cross-check span and communication step; Euler at 1e-5 s (the SMC's boundary
#: layer, ~18 000 1/s, needs h < 1.1e-4)
BLOCK_SPAN, BLOCK_CS_STEP, EULER_STEP = 2.0, 1e-2, 1e-5
#: closed loops: 1 s of case 2 at the scenarios' macro step
CLOSED_LOOPS = ("Case2Landing", "Case2LandingFLC")
LOOP_SPAN, LOOP_CS_STEP = 1.0, 1e-4
RECORD_INTERVAL = 1e-2


def _blocks() -> list[str]:
    _, declarations, systems = read_exports_all(ROOT / "exports.toml")
    return [d.name for d in system_blocks(declarations, systems)]


CASES = [(name, interface) for name in (*_blocks(), *CLOSED_LOOPS) for interface in ("cs", "me")]


def _wine() -> str | None:
    for candidate in (shutil.which("wine64"), "/usr/lib/wine/wine64", shutil.which("wine")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


def _qemu() -> str | None:
    return shutil.which("qemu-aarch64") or shutil.which("qemu-aarch64-static")


@dataclass(frozen=True)
class Runner:
    """How a platform's importer is compiled and run, and how it spells paths."""

    platform: Platform
    missing: str | None      # why it cannot run here, or None

    def path(self, path: Path) -> str:
        return "Z:" + str(path).replace("/", "\\") if self.platform is WIN64 else str(path)


def _runner(platform: Platform) -> Runner:
    if not platform.available():
        return Runner(platform, f"{platform.command()} is not installed (apt-get install {platform.package}, "
                                "or make cross-tools as root)")
    if platform is WIN64 and _wine() is None:
        return Runner(platform, "wine64 is not installed (apt-get install wine64, or make cross-tools as root)")
    if platform is AARCH64_LINUX and (_qemu() is None or not Path("/usr/aarch64-linux-gnu").is_dir()):
        return Runner(platform, "qemu-aarch64 or the aarch64 C library is not installed "
                                "(apt-get install qemu-user gcc-aarch64-linux-gnu)")
    return Runner(platform, None)


def _skip_or_fail(platform: Platform, why: str) -> None:
    """Skip, unless HEXLOW_PLATFORMS asks for this platform (as CI does): then it is a failure."""
    required = [n.strip() for n in os.environ.get("HEXLOW_PLATFORMS", "").split(",")]
    if platform.name in required:
        pytest.fail(f"HEXLOW_PLATFORMS asks for {platform.name}, but {why}")
    pytest.skip(why)


def _unbuilt(platform: Platform, fmus: dict[str, Path]) -> str | None:
    """Why the FMUs cannot run on ``platform``: the first that holds no binary for it (None: all do)."""
    for name, fmu in sorted(fmus.items()):
        member = f"binaries/{platform.name}/{name}{platform.suffix}"
        with zipfile.ZipFile(fmu) as archive:
            if member not in archive.namelist():
                return f"{fmu} has no {member}"
    return None


def _skip_or_fail_unbuilt(platform: Platform, why: str) -> None:
    """Skip where the build leaves ``platform`` out by choice (``HEXLOW_PLATFORMS``, as
    :func:`fmuexport.backend.compiler.resolve_platforms` reads it for make fmus); fail otherwise: the build
    would have compiled it, so the FMUs should carry its binaries."""
    if platform not in resolve_platforms():
        pytest.skip(f"{why}: HEXLOW_PLATFORMS={os.environ.get('HEXLOW_PLATFORMS')} builds without {platform.name}")
    pytest.fail(f"{why} (built before its cross-compiler was installed? make fmus)")


def _bits(x: float) -> str:
    return format(struct.unpack("<Q", struct.pack("<d", float(x)))[0], "016x")


@dataclass(frozen=True)
class Case:
    name: str
    interface: str
    start: float
    step: float
    steps: int
    every: int


def _case(name: str, interface: str) -> Case:
    closed_loop = name in CLOSED_LOOPS
    span = LOOP_SPAN if closed_loop else BLOCK_SPAN
    step = EULER_STEP if interface == "me" else (LOOP_CS_STEP if closed_loop else BLOCK_CS_STEP)
    steps = round(span / step)
    return Case(name, interface, 0.0, step, steps, max(1, round(RECORD_INTERVAL / step)))


def _recorded(name: str, md) -> list:
    """Every output of a block; every variable of a closed loop (states, derivatives, every
    block's signals)."""
    variables = [v for v in md.modelVariables if v.type in ("Real", "Integer", "Boolean")]
    if name in CLOSED_LOOPS:
        return [v for v in variables if v.causality in ("output", "local", "calculatedParameter")]
    return [v for v in variables if v.causality == "output"]


def _inputs_table(fmu_name: str, md, directory: Path) -> tuple[Path, int, list[int]] | None:
    csv = REFERENCES / f"{fmu_name}_in.csv"
    if not csv.exists():
        return None
    table = read_csv(str(csv))
    by_name = {v.name: v for v in md.modelVariables}
    columns = [n for n in table.dtype.names if n != "time"]
    assert all(by_name[n].causality == "input" and by_name[n].type == "Real" for n in columns), columns
    data = np.column_stack([table["time"], *(table[n] for n in columns)]).astype("<f8")
    path = directory / f"{fmu_name}_in.bin"
    path.write_bytes(data.tobytes())
    return path, len(data), [by_name[n].valueReference for n in columns]


def _jobs(runner: Runner, fmus: dict[str, Path], work: Path) -> tuple[Path, dict[tuple[str, str], Path]]:
    """The job file of one platform and the result CSV of each case."""
    lines, results = [], {}
    for name in sorted({n for n, _ in CASES}):
        directory = work / name
        directory.mkdir(parents=True, exist_ok=True)
        md = read_model_description(str(fmus[name]))
        member = f"binaries/{runner.platform.name}/{name}{runner.platform.suffix}"
        with zipfile.ZipFile(fmus[name]) as archive:
            library = Path(archive.extract(member, directory))
        inputs = _inputs_table(name, md, directory)
        for interface in ("cs", "me"):
            case = _case(name, interface)
            result = directory / f"{interface}.csv"
            results[(name, interface)] = result
            lines += [f"job {name}.{interface}", f"library {runner.path(library)}", f"identifier {name}",
                      f"guid {md.guid}", f"interface {interface}", f"states {md.numberOfContinuousStates}",
                      f"start {_bits(case.start)}", f"step {_bits(case.step)}", f"steps {case.steps}",
                      f"every {case.every}"]
            if inputs:
                path, rows, vrs = inputs
                lines.append(f"inputs {runner.path(path)} {rows} {len(vrs)} " + " ".join(map(str, vrs)))
            kind = {"Real": "r", "Integer": "i", "Boolean": "b"}
            lines += [f"output {kind[v.type]} {v.valueReference} {v.name}" for v in _recorded(name, md)]
            lines += [f"result {runner.path(result)}", "end"]
    # a job that must fail, with the FMU's own message through the logger callback
    lines += ["job wrong-guid", f"library {runner.path(library)}", f"identifier {name}", "guid {not-this-fmu}",
              "interface cs", f"start {_bits(0.0)}", f"step {_bits(0.01)}", "steps 1",
              f"result {runner.path(work / 'wrong-guid.csv')}", "end"]
    jobs = work / "jobs.txt"
    jobs.write_text("\n".join(lines) + "\n")
    return jobs, results


def _compile_importer(runner: Runner, out: Path) -> Path:
    platform = runner.platform
    executable = out / ("importer.exe" if platform is WIN64 else f"importer-{platform.name}")
    extra = ("-D__USE_MINGW_ANSI_STDIO=1", "-static-libgcc") if platform is WIN64 else ("-ldl",)
    command = [platform.command(), *IMPORTER_FLAGS, f"-I{fmi_headers()}", str(IMPORTER), "-o", str(executable),
               *extra]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    assert done.returncode == 0, " ".join(command) + "\n" + done.stdout + done.stderr
    return executable


def _run_importer(runner: Runner, executable: Path, jobs: Path, work: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    if runner.platform is WIN64:
        # a 64-bit prefix of our own; no Mono/Gecko prompts, no display, no debug chatter
        env.update(WINEPREFIX=str(work / "wineprefix"), WINEARCH="win64", WINEDEBUG="-all",
                   WINEDLLOVERRIDES="mscoree,mshtml=")
        env.pop("DISPLAY", None)
        command = [_wine(), str(executable), runner.path(jobs)]
    elif runner.platform is AARCH64_LINUX:
        command = [_qemu(), "-L", "/usr/aarch64-linux-gnu", str(executable), str(jobs)]
    else:
        command = [str(executable), str(jobs)]
    return subprocess.run(command, capture_output=True, text=True, check=False, env=env, timeout=600)


@pytest.fixture(scope="module")
def runs(hexlow_fmus, tmp_path_factory):
    """platform -> (result CSV per case, the importer's line per job, its stderr); one importer
    process per platform, run once for all the tests (a failure to run it is kept too)."""
    cache: dict[str, tuple] = {}

    def run(platform: Platform):
        if platform.name not in cache:
            runner = _runner(platform)
            if runner.missing:
                cache[platform.name] = ("skip", runner.missing)
            elif unbuilt := _unbuilt(platform, hexlow_fmus):
                cache[platform.name] = ("unbuilt", unbuilt)
            else:
                try:
                    work = tmp_path_factory.mktemp(f"importer-{platform.name}")
                    executable = _compile_importer(runner, work)
                    jobs, results = _jobs(runner, hexlow_fmus, work)
                    done = _run_importer(runner, executable, jobs, work)
                    report = {line.split()[1].rstrip(":"): line for line in done.stdout.splitlines()
                              if line.startswith(("ok ", "FAILED "))}
                    assert report, f"{platform.name} importer ran no job:\n{done.stdout}{done.stderr[-4000:]}"
                    cache[platform.name] = ("ran", (results, _Report(report), done.stderr))
                except (AssertionError, OSError, subprocess.SubprocessError) as error:
                    cache[platform.name] = ("fail", f"{type(error).__name__}: {error}")
        outcome, value = cache[platform.name]
        if outcome == "skip":
            _skip_or_fail(platform, value)
        if outcome == "unbuilt":
            _skip_or_fail_unbuilt(platform, value)
        if outcome == "fail":
            pytest.fail(value)
        return value

    return run


class _Report(dict):
    """The importer's line per job; a job it never reached says so."""

    def __missing__(self, job: str) -> str:
        return f"MISSING {job}: the importer stopped before this job (see its stderr)"


def _read(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open(newline="") as f:
        header = next(csv.reader(f))
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def compare(reference: Path, other: Path, kinds: dict[str, str], rtol: float = RTOL) -> dict[str, float]:
    """Max |difference| / max|y| over the Real signals (and the count of values not bit-equal);
    asserts the discrete ones equal and the Real ones within ``rtol``."""
    names, a = _read(reference)
    names_b, b = _read(other)
    assert names == names_b and a.shape == b.shape, (a.shape, b.shape)
    assert np.array_equal(a[:, 0], b[:, 0]), "the times differ"
    worst, worst_signal, differing = 0.0, "", 0
    for k, name in enumerate(names[1:], start=1):
        if kinds[name] != "Real":
            assert np.array_equal(a[:, k], b[:, k]), f"{name} differs"
            continue
        scale = np.max(np.abs(a[:, k]))
        difference = np.max(np.abs(a[:, k] - b[:, k]))
        differing += int(np.count_nonzero(a[:, k] != b[:, k]))
        relative = difference / scale if scale > 0 else difference
        if relative > worst:
            worst, worst_signal = relative, name
        assert difference <= rtol * scale + ATOL, f"{name}: max |difference| {difference:.3g}, max |y| {scale:.3g}"
    return {"relative": worst, "signal": worst_signal, "differing": differing, "values": a[:, 1:].size}


def _check(runs, hexlow_fmus, platform: Platform, name: str, interface: str, record_property) -> None:
    results, report, stderr = runs(platform)
    native, native_report, _ = runs(LINUX64)
    job = f"{name}.{interface}"
    assert report[job].startswith("ok"), f"{report[job]}\n{stderr[-2000:]}"
    assert native_report[job].startswith("ok"), native_report[job]
    md = read_model_description(str(hexlow_fmus[name]))
    kinds = {v.name: v.type for v in md.modelVariables}
    stats = compare(native[(name, interface)], results[(name, interface)], kinds,
                    CS_RTOL if interface == "cs" else RTOL)
    record_property("max_relative_difference", float(stats["relative"]))  # a plain float: xdist sends it
    print(f"{platform.name} vs linux64 {job}: max |diff|/max|y| {stats['relative']:.3g} ({stats['signal']}), "
          f"{stats['differing']} of {stats['values']} values not bit-equal")


@pytest.mark.parametrize("name,interface", CASES)
def test_linux64_importer_runs(runs, name, interface):
    results, report, stderr = runs(LINUX64)
    assert report[f"{name}.{interface}"].startswith("ok"), f"{report[f'{name}.{interface}']}\n{stderr[-2000:]}"
    assert len(_read(results[(name, interface)])[1]) == _case(name, interface).steps // _case(name, interface).every + 1


@pytest.mark.parametrize("platform", [LINUX64, WIN64, AARCH64_LINUX], ids=lambda p: p.name)
def test_importer_reports_a_failed_job(runs, platform):
    """A wrong GUID: the job fails, the FMU's message arrives through the logger callback, and the
    other jobs still ran."""
    _, report, stderr = runs(platform)
    assert report["wrong-guid"].startswith("FAILED wrong-guid: fmi2Instantiate returned NULL"), report["wrong-guid"]
    assert 'wrong GUID "{not-this-fmu}"' in stderr, stderr[-2000:]
    assert sum(line.startswith("ok ") for line in report.values()) == len(CASES)


@pytest.mark.parametrize("name,interface", [
    pytest.param(n, i, marks=pytest.mark.xfail(strict=True, reason="see WIN64_KNOWN")) if (n, i) in WIN64_KNOWN
    else (n, i) for n, i in CASES])
def test_win64_matches_linux64(runs, hexlow_fmus, name, interface, record_property):
    _check(runs, hexlow_fmus, WIN64, name, interface, record_property)


@pytest.mark.parametrize("name,interface", CASES)
def test_aarch64_linux_matches_linux64(runs, hexlow_fmus, name, interface, record_property):
    _check(runs, hexlow_fmus, AARCH64_LINUX, name, interface, record_property)


FMI2_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2EnterEventMode", "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode", "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}
WINDOWS_SYSTEM_DLLS = {"KERNEL32.dll", "msvcrt.dll"}


def _objdump(dll: Path) -> str:
    objdump = shutil.which("x86_64-w64-mingw32-objdump")
    if objdump is None:
        _skip_or_fail(WIN64, f"x86_64-w64-mingw32-objdump is not installed (apt-get install {WIN64.package})")
    return subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True, check=True).stdout


@pytest.mark.parametrize("name", [d.name for d in read_exports_all(ROOT / "exports.toml")[1]])
def test_win64_dll_exports_fmi2_and_needs_only_system_dlls(name, hexlow_fmus, tmp_path):
    if not WIN64.available():
        _skip_or_fail(WIN64, _runner(WIN64).missing)
    member = f"binaries/win64/{name}.dll"
    if unbuilt := _unbuilt(WIN64, {name: hexlow_fmus[name]}):
        _skip_or_fail_unbuilt(WIN64, unbuilt)
    with zipfile.ZipFile(hexlow_fmus[name]) as archive:
        dll = Path(archive.extract(member, tmp_path))
    header = subprocess.run(["file", "-b", str(dll)], capture_output=True, text=True, check=False).stdout
    assert not header or header.startswith("PE32+ executable (DLL)") and "x86-64" in header, header
    _assert_exports_fmi2_and_needs_only_system_dlls(dll)


def _assert_exports_fmi2_and_needs_only_system_dlls(dll: Path) -> None:
    dump = _objdump(dll)
    table = dump.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    exports = {line.split()[-1] for line in table.splitlines()[1:] if line.strip()}
    imports = {line.split("DLL Name:")[1].strip() for line in dump.splitlines() if "DLL Name:" in line}
    assert exports == FMI2_FUNCTIONS, exports ^ FMI2_FUNCTIONS
    assert imports <= WINDOWS_SYSTEM_DLLS, imports


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")
def test_cmakelists_cross_compiles_the_win64_dll(hexlow_fmus, tmp_path):
    """The FMU's own sources/CMakeLists.txt, with mingw-w64 as the compiler of a Windows target,
    installs binaries/win64/<id>.dll with the same exports and imports as the shipped one."""
    if not WIN64.available():
        _skip_or_fail(WIN64, _runner(WIN64).missing)
    with zipfile.ZipFile(hexlow_fmus["PID"]) as archive:
        archive.extractall(tmp_path / "PID", [m for m in archive.namelist() if not m.startswith("binaries/")])
    sources, build = tmp_path / "PID" / "sources", tmp_path / "build"
    for command in (["cmake", "-S", str(sources), "-B", str(build), f"-DFMI_HEADERS={fmi_headers()}",
                     "-DCMAKE_SYSTEM_NAME=Windows", f"-DCMAKE_C_COMPILER={WIN64.command()}"],
                    ["cmake", "--build", str(build), "--target", "install"]):
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        assert done.returncode == 0, done.stdout + done.stderr
    _assert_exports_fmi2_and_needs_only_system_dlls(tmp_path / "PID" / "binaries" / "win64" / "PID.dll")


def test_guid_does_not_depend_on_the_platforms(tmp_path):
    """The same generated files, the same GUID, whichever binaries the FMU carries."""
    from fmuexport.export import export_fmu
    from tests.conftest import TEST_MODELS

    if not WIN64.available():
        _skip_or_fail(WIN64, _runner(WIN64).missing)
    one = export_fmu([TEST_MODELS], "ExporterTests.Gain", tmp_path / "a", platforms=(LINUX64,))
    both = export_fmu([TEST_MODELS], "ExporterTests.Gain", tmp_path / "b", platforms=(LINUX64, WIN64))
    assert read_model_description(str(one)).guid == read_model_description(str(both)).guid
    assert "binaries/win64/Gain.dll" in zipfile.ZipFile(both).namelist()
    assert "binaries/win64/Gain.dll" not in zipfile.ZipFile(one).namelist()


def test_incremental_build_notices_a_change_of_platforms(tmp_path):
    from fmuexport.build import build_all
    from tests.conftest import TEST_MODELS

    if not WIN64.available():
        _skip_or_fail(WIN64, _runner(WIN64).missing)
    shutil.copytree(TEST_MODELS, tmp_path / "ExporterTests")
    exports = tmp_path / "exports.toml"
    exports.write_text('[library]\npaths = ["ExporterTests"]\n[[fmu]]\nclass = "ExporterTests.Gain"\n')
    out = tmp_path / "fmus"

    def build(platforms):
        return {r.name: r.action for r in build_all(exports, out, log=lambda _: None, platforms=platforms)}

    assert build(["linux64"]) == {"Gain": "built"}
    assert build(["linux64"]) == {"Gain": "unchanged"}
    assert build(["linux64", "win64"]) == {"Gain": "built"}
    assert "binaries/win64/Gain.dll" in zipfile.ZipFile(out / "Gain.fmu").namelist()
    assert build(["linux64", "win64"]) == {"Gain": "unchanged"}
    assert build(["linux64"]) == {"Gain": "built"}
    assert "binaries/win64/Gain.dll" not in zipfile.ZipFile(out / "Gain.fmu").namelist()


@pytest.mark.parametrize("name", [d.name for d in read_exports_all(ROOT / "exports.toml")[1]])
def test_aarch64_library_is_arm64_and_needs_only_libc_and_libm(name, hexlow_fmus, tmp_path):
    if not AARCH64_LINUX.available():
        _skip_or_fail(AARCH64_LINUX, _runner(AARCH64_LINUX).missing)
    member = f"binaries/aarch64-linux/{name}.so"
    if unbuilt := _unbuilt(AARCH64_LINUX, {name: hexlow_fmus[name]}):
        _skip_or_fail_unbuilt(AARCH64_LINUX, unbuilt)
    with zipfile.ZipFile(hexlow_fmus[name]) as archive:
        library = Path(archive.extract(member, tmp_path))
    header = subprocess.run(["readelf", "-h", str(library)], capture_output=True, text=True, check=True).stdout
    assert "AArch64" in header, header
    dynamic = subprocess.run(["readelf", "-d", str(library)], capture_output=True, text=True, check=True).stdout
    needed = {line.split("[")[1].split("]")[0] for line in dynamic.splitlines() if "(NEEDED)" in line}
    assert "libc.so.6" in needed and needed <= {"libc.so.6", "libm.so.6"}, needed
