"""Issue 16: every bad input is found before the run and named; a run that fails, is interrupted,
times out or is killed keeps what it computed and never looks complete; .ssp packages leave nothing."""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyharness.errors import InputError
from pyharness.fmu import FMUInstance
from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.errors import SSPError
from sspsystem.ssp import read_ssp, write_ssd
from sspsystem.system import Component, System
from tests.conftest import ROOT, absolute_paths
from tests.harness_systems import oscillator, write_scenario



@pytest.fixture
def case1(hexlow_scenarios) -> Path:
    """Case 1, next to the session's FMUs."""
    return hexlow_scenarios / "case1_takeoff.toml"


@pytest.fixture
def case2(hexlow_scenarios) -> Path:
    """Case 2, next to the session's FMUs."""
    return hexlow_scenarios / "case2_landing.toml"


def _cli(*args, env=None, module="pyharness"):
    run = subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True, text=True,
                         cwd=ROOT, env=env)
    assert "Traceback" not in run.stderr, run.stderr
    return run


@pytest.fixture
def osc(test_fmus, tmp_path):
    return oscillator(test_fmus, tmp_path / "sys")


# -- the summary and the initialisation failure ----------------------------------------------


def test_a_metrics_window_without_samples_is_a_warning_not_a_crash(tmp_path, osc):
    scenario = write_scenario(tmp_path / "w.toml", str(osc), stop_time=1.0, step=0.01, extra=(
        '[metrics.errors]\ne = { desired = "a.y", actual = "b.y", start = 5.0 }\n'))
    run = _cli("run", scenario, "--out", tmp_path / "out")
    assert run.returncode == 0, run.stderr
    assert "e: not measured (no recorded time at or after t = 5)" in run.stdout
    assert "window starts at t = 5, not before stop_time = 1" in run.stdout
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "completed"


def test_a_run_that_fails_at_initialisation_says_so(case1, tmp_path):
    out = tmp_path / "out"
    run = _cli("run", case1, "--out", out, "--set", "run.stop_time=0.01", "--set", "plant.par.m=0")
    assert run.returncode == 3, run.stderr
    assert "plant: fmi2GetReal returned fmi2Error at t = 0" in run.stderr and "is not finite" in run.stderr
    assert "failed during initialisation" in run.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["instance"] == "plant"
    assert list(pd.read_csv(out / "results.csv").columns)[0] == "time"


# -- the scenario file -----------------------------------------------------------------------


@pytest.mark.parametrize("extra, message", [
    ("controller = 5\n", "'controller' must be a table"),
    ("run = 5\n", "'run' must be a table"),
    ("parameters = 3\n", "must be a table of component.variable = value"),
    ("record = 'x'\n", "'record' must be a table"),
    ("metrics = 1\n", "'metrics' must be a table"),
    ("variants = 2\n", "'variants' must be a table"),
    ("[metrics]\nerrors = 3\n", "'errors' must be a table"),
    ("[metrics.errors]\nz = 3\n", "metrics.errors.z: expected a table"),
    ("[metrics.errors]\nz = { desired = 1, actual = 'a.y' }\n", "metrics.errors.z.desired: expected a string"),
    ("[variants]\nv = 4\n", "variants.v: expected a table"),
    ("[variants.v]\nparameters = 4\n", "variants.v.parameters: must be a table"),
    ("[parameters]\n'a.y0' = [1, 2]\n", "'a.y0': expected a number, a Boolean or a string"),
    ("[controller]\nfmus = 3\n", "'fmus' must be a table"),
    ("[controller]\nchoice = 3\n", "controller.choice: expected a string"),
])
def test_wrongly_typed_tables_are_bad_input(tmp_path, osc, extra, message):
    text = f'name = "t"\nsystem = "{osc}"\n{extra}'
    path = tmp_path / "t.toml"
    path.write_text(text)
    with pytest.raises(InputError, match="t.toml: .*" + message.replace("[", r"\[").replace("(", r"\(")):
        load_scenario(path)


def test_a_typed_table_error_from_the_command_line(tmp_path, osc):
    path = tmp_path / "t.toml"
    path.write_text(f'name = "t"\nsystem = "{osc}"\nrun = 5\n')
    run = _cli("validate", path)
    assert run.returncode == 2 and "'run' must be a table" in run.stderr


def test_a_scenario_that_is_not_utf8(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes('name = "t"\ndescription = "Höhe"\nsystem = "x.ssd"\n'.encode("latin-1"))
    run = _cli("validate", path)
    assert run.returncode == 2 and "not UTF-8 text (byte 0xf6 on line 2)" in run.stderr


def test_a_package_given_as_a_scenario(tmp_path):
    package = tmp_path / "p.ssp"
    with zipfile.ZipFile(package, "w") as z:
        z.writestr("SystemStructure.ssd", "<x/>")
    # a package runs as it comes (tests/test_harness_foreign.py); a broken one is bad input, named
    run = _cli("run", package, "--out", tmp_path / "out")
    assert run.returncode == 2 and "SystemStructure.ssd: not an SSP system structure description" in run.stderr
    assert "Traceback" not in run.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("override, message", [
    ("run.step=1e-300", r".*more than 9.01e\+15 \(2\^53"),
    ("run.step=0.3333334", r".*does not divide the span.*3 steps end at 1.0000002.*the FMUs allow 1e-09"),
    ("run.step=1e-17", ".*makes 1e\\+17 macro steps"),
])
def test_steps_are_checked_against_numerics_and_the_fmus_tolerance(tmp_path, osc, override, message):
    path = write_scenario(tmp_path / "s.toml", str(osc), stop_time=1.0, step=0.01)
    with pytest.raises(InputError, match=r"--set run.step: " + message):
        load_scenario(path).with_overrides([override])
    run = _cli("run", path, "--out", tmp_path / "out", "--set", override)
    assert run.returncode == 2 and "run.step" in run.stderr


def test_a_step_below_the_resolution_of_time(tmp_path, osc):
    path = write_scenario(tmp_path / "s.toml", str(osc), stop_time=1e9 + 1, step=1.0,
                          extra="start_time = 1e9\n")
    with pytest.raises(InputError, match="below the resolution of time"):
        load_scenario(path).with_overrides(["run.step=1e-8"])


def test_a_recording_larger_than_memory_is_refused_before_the_run(tmp_path, osc):
    path = write_scenario(tmp_path / "m.toml", str(osc), stop_time=1e12, step=1e-3)
    with pytest.raises(InputError, match=r"m.toml: recording 1000000000000002 rows x 3 signals needs "
                                         r".* GiB, more than the .* GiB of memory available"):
        prepare(load_scenario(path))


# -- values against the FMUs -----------------------------------------------------------------


@pytest.mark.parametrize("value, message", [
    ("true", r"a.y0 is a Real, got the Boolean true"),
    ('"heavy"', r"a.y0 is a Real, got str 'heavy'"),
    ("nan", r"a.y0 = nan: a Real parameter must be finite"),
    ("inf", r"a.y0 = inf: a Real parameter must be finite"),
])
def test_parameter_values_are_checked_against_their_type(tmp_path, osc, value, message):
    path = write_scenario(tmp_path / "p.toml", str(osc), extra=f'[parameters]\n"a.y0" = {value}\n')
    with pytest.raises(InputError, match=r"p.toml: parameter 'a.y0': " + message):
        prepare(load_scenario(path))
    run = _cli("validate", path)
    assert run.returncode == 2 and "a.y0" in run.stderr


def test_parameter_values_are_checked_against_min_and_max(case1, tmp_path):
    with pytest.raises(InputError, match=r"parameter 'plant.par.m': plant.par.m = -2.0 is outside its "
                                         r"range \[0, inf\] \(FMU Hexacopter.fmu\)"):
        prepare(load_scenario(case1).with_overrides(["plant.par.m=-2"]))
    run = _cli("run", case1, "--out", tmp_path / "out", "--set", "plant.par.m=true")
    assert run.returncode == 2 and "plant.par.m is a Real, got the Boolean true" in run.stderr
    assert not (tmp_path / "out").exists()  # refused before anything was written


@pytest.mark.parametrize("name, value, message", [
    ("n", 3.0, None), ("n", 2.5, "c.n is an Integer, got 2.5"), ("n", math.nan, "c.n is an Integer, got nan"),
    ("n", 11, r"c.n = 11 is outside its range \[0, 10\]"), ("n", True, "c.n is an Integer, got the Boolean true"),
    ("useSqrt", False, None), ("useSqrt", 1, "c.useSqrt is a Boolean, got 1"),
])
def test_integer_and_boolean_values(test_fmus, name, value, message):
    fmu = FMUInstance(test_fmus["Coverage"], "c")
    try:
        if message is None:
            assert fmu.check_value(name, value, "w") == value and type(fmu.check_value(name, value, "w")) in (int, bool)
        else:
            with pytest.raises(InputError, match="w: " + message):
                fmu.check_value(name, value, "w")
    finally:
        fmu.free()


def test_ssd_parameter_bindings_are_checked(tmp_path, osc):
    text = osc.read_text().replace('<ssv:Real value="1.0" />', '<ssv:Boolean value="true" />')
    assert text != osc.read_text()
    osc.write_text(text)
    run = _cli("validate", write_scenario(tmp_path / "b.toml", str(osc)))
    assert run.returncode == 2
    assert "oscillator.ssd: parameter binding of 'a': a.y0 is a Real, got the Boolean true" in run.stderr


def test_validate_checks_every_variant(tmp_path, osc):
    path = write_scenario(tmp_path / "v.toml", str(osc), extra=(
        '[variants.good]\nparameters = { "a.y0" = 2.0 }\n'
        '[variants.broken]\nparameters = { "a.nothing" = 1.0 }\n'))
    run = _cli("validate", path)
    assert run.returncode == 2 and "no variable 'nothing'" in run.stderr
    path.write_text(path.read_text().replace("a.nothing", "g.k").replace("= 1.0", "= false"))
    run = _cli("validate", path)
    assert run.returncode == 2 and "g.k is a Real, got the Boolean false" in run.stderr


def test_a_wrong_metrics_signal_is_found_before_the_run(tmp_path, osc):
    path = write_scenario(tmp_path / "e.toml", str(osc), stop_time=1e6, step=1e-3, extra=(
        '[record]\ninterval = 1.0\n[metrics.errors]\nz = { desired = "a.y", actual = "b.yy" }\n'))
    began = time.perf_counter()
    with pytest.raises(InputError, match=r"e.toml: metrics.errors.z.actual: 'b.yy' is not a recorded signal"):
        prepare(load_scenario(path))
    assert time.perf_counter() - began < 5  # not after a 1e9-step run


def test_an_fmu_without_a_binary_for_this_platform(test_fmus, tmp_path):
    broken = tmp_path / "NoBinary.fmu"
    with zipfile.ZipFile(test_fmus["Gain"]) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            if not item.filename.startswith("binaries/"):
                target.writestr(item, source.read(item))
    with pytest.raises(InputError, match=r"NoBinary.fmu: cannot load the FMU's binary \(component 'g'\)"):
        FMUInstance(broken, "g")


def test_an_fmu_whose_binary_lacks_an_fmi_function(test_fmus, tmp_path):
    source = tmp_path / "nothing.c"
    source.write_text("int hexlow_nothing(void) { return 0; }\n")
    library = tmp_path / "nothing.so"
    subprocess.run(["cc", "-shared", "-fPIC", str(source), "-o", str(library)], check=True)
    broken = tmp_path / "NoSymbols.fmu"
    with zipfile.ZipFile(test_fmus["Gain"]) as original, zipfile.ZipFile(broken, "w") as target:
        for item in original.infolist():
            target.writestr(item, library.read_bytes() if item.filename.endswith(".so") else original.read(item))
    with pytest.raises(InputError, match=r"NoSymbols.fmu: cannot load the FMU's binary \(component 'g'\): "
                                         r".*undefined symbol: fmi2"):
        FMUInstance(broken, "g")


# -- --out -----------------------------------------------------------------------------------


def test_an_out_that_is_a_file_or_unwritable_is_refused_before_the_run(tmp_path, osc):
    path = write_scenario(tmp_path / "o.toml", str(osc))
    (tmp_path / "file").write_text("mine")
    run = _cli("run", path, "--out", tmp_path / "file")
    assert run.returncode == 2 and "--out" in run.stderr and "is a file, not a directory" in run.stderr
    assert (tmp_path / "file").read_text() == "mine"
    run = _cli("run", path, "--out", "/proc/no/such/dir")
    assert run.returncode == 2 and "--out /proc/no/such/dir: cannot write there" in run.stderr


def test_an_earlier_run_is_cleared_from_out(tmp_path, osc):
    out = tmp_path / "out"
    (out / "plots").mkdir(parents=True)
    for name in ("results.csv", "metrics.json", "run.json", "plots/a.png"):
        (out / name).write_text("an earlier run")
    (out / "notes.txt").write_text("the user's")
    # a run that fails at its first step leaves its own files, none of the earlier run's
    path = write_scenario(tmp_path / "c.toml", str(osc), stop_time=1.0, step=0.01)
    scenario = load_scenario(path).with_overrides(["run.timeout_s=1e-9"])
    result = run_scenario(scenario, out)
    assert result.status == "failed" and result.error.startswith("timeout")
    assert json.loads((out / "run.json").read_text())["status"] == "failed"
    assert "wall_time_s" in json.loads((out / "metrics.json").read_text())
    assert pd.read_csv(out / "results.csv").columns[0] == "time"
    assert not (out / "plots" / "a.png").exists() and (out / "notes.txt").read_text() == "the user's"


# -- streaming, signals, kill, timeout -------------------------------------------------------


def _start(*args, tmp_path):
    env = dict(os.environ, TMPDIR=str(tmp_path))
    return subprocess.Popen([sys.executable, "-m", "pyharness", *map(str, args)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _rows_when_streaming(out: Path, process, at_least: int = 100, limit: float = 60.0) -> int:
    """Wait until results.csv holds ``at_least`` rows (a flush happened) while the run goes on."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()
        csv = out / "results.csv"
        if csv.exists():
            rows = csv.read_bytes().count(b"\n") - 1
            if rows >= at_least:
                return rows
        time.sleep(0.05)
    raise AssertionError("no rows streamed")


def _long_case2(case2, tmp_path):
    """Case 2 recorded every step, long enough that a signal reaches it mid-run."""
    scenario = tmp_path / "long.toml"
    fmus = case2.parent.parent / "fmus"
    scenario.write_text(absolute_paths(case2.read_text(), fmus)
                        .replace("stop_time = 32.0", "stop_time = 3000.0")
                        .replace("interval = 1e-3", "interval = 1e-2"))
    return scenario


def test_a_run_killed_with_sigkill_leaves_its_rows_and_no_completed_run(case2, tmp_path):
    out = tmp_path / "out"
    process = _start("run", _long_case2(case2, tmp_path), "--out", out, "--quiet", tmp_path=tmp_path)
    try:
        seen = _rows_when_streaming(out, process)
        info = json.loads((out / "run.json").read_text())
        assert info["status"] == "running" and not (out / "metrics.json").exists()
        time.sleep(1.5)
        process.kill()
        process.wait()
    finally:
        if process.poll() is None:
            process.kill()
    frame = pd.read_csv(out / "results.csv")
    assert len(frame) > seen and np.all(np.isfinite(frame.to_numpy()))
    assert np.allclose(np.diff(frame["time"]), 1e-2)  # whole rows, in order
    assert json.loads((out / "run.json").read_text())["status"] == "running"


def test_an_isolated_run_whose_parent_is_killed_ends_its_child(case2, tmp_path):
    """SIGKILL of the harness (the parent): its child gets SIGTERM (PR_SET_PDEATHSIG) and ends the run
    as interrupted with its rows, instead of running on unwatched to 'completed'."""
    if not sys.platform.startswith("linux"):
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    out = tmp_path / "out"
    process = _start("run", _long_case2(case2, tmp_path), "--out", out, "--quiet", "--isolate", tmp_path=tmp_path)
    children = []
    try:
        _rows_when_streaming(out, process)
        children = _children(process.pid)
        process.kill()
        process.wait()
    finally:
        if process.poll() is None:
            process.kill()
    deadline = time.monotonic() + 30
    status = None
    while time.monotonic() < deadline:
        status = json.loads((out / "run.json").read_text())["status"]
        if status != "running":
            break
        time.sleep(0.1)
    # what the child was doing if it did not end (this test failed once in a loaded CI run);
    # killed before its stderr (which it shares) can be read to the end
    states = [_process_state(c) for c in children] if status == "running" else []
    for child in children if status == "running" else ():
        with contextlib.suppress(OSError):
            os.kill(child, signal.SIGKILL)
    assert status == "interrupted", (children, states, process.stderr.read()[-2000:])
    assert len(pd.read_csv(out / "results.csv")) > 0


def _children(pid: int) -> list[int]:
    """The pids of ``pid``'s children (Linux's /proc)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        with contextlib.suppress(OSError):
            found += [int(c) for c in (task / "children").read_text().split()]
    return found


def _process_state(pid: int) -> str:
    """State, pending, blocked and caught signals and the kernel's wait channel of ``pid``."""
    try:
        status = Path(f"/proc/{pid}/status").read_text().splitlines()
        wchan = Path(f"/proc/{pid}/wchan").read_text()
    except OSError as error:
        return f"{pid}: gone ({error.strerror})"
    keep = ("State", "PPid", "SigPnd", "ShdPnd", "SigBlk", "SigIgn", "SigCgt", "Threads")
    return f"{pid}: " + ", ".join(line for line in status if line.split(":")[0] in keep) + f", wchan {wchan}"


@pytest.mark.parametrize("signum, code, isolate", [(signal.SIGTERM, 143, False), (signal.SIGINT, 130, False),
                                                   (signal.SIGTERM, 143, True)])
def test_sigterm_and_sigint_end_the_run_cleanly_with_what_was_computed(case2, tmp_path, signum, code,
                                                                       isolate):
    out = tmp_path / "out"
    process = _start("run", _long_case2(case2, tmp_path), "--out", out, "--quiet", *(["--isolate"] if isolate else []),
                     tmp_path=tmp_path)
    _rows_when_streaming(out, process)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr and f"interrupted by {signal.Signals(signum).name} at t = " in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted"
    frame = pd.read_csv(out / "results.csv")
    assert frame["time"].iloc[-1] == pytest.approx(info["error"]["time"])
    assert 0 < info["error"]["time"] < 3000
    assert json.loads((out / "metrics.json").read_text())["errors"]["z"]["rms"] is not None
    assert not list(tmp_path.glob("pyharness-*"))  # the FMUs' directories are removed


def test_a_value_the_fmu_refuses_when_set_is_bad_input_and_the_run_says_failed(tmp_path, osc, monkeypatch):
    monkeypatch.setattr(FMUInstance, "check_value", lambda self, name, value, where: value)  # let it through
    out = tmp_path / "out"
    scenario = load_scenario(write_scenario(tmp_path / "r.toml", str(osc), extra='[parameters]\n"a.y0" = nan\n'))
    with pytest.raises(InputError, match=r"a.y0 = nan was rejected by the FMU: .*not finite"):
        run_scenario(scenario, out)
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and "rejected by the FMU" in info["error"]["message"]


def test_a_keyboard_interrupt_in_a_library_call_writes_the_run_and_is_raised_again(tmp_path, osc):
    out = tmp_path / "out"
    scenario = load_scenario(write_scenario(tmp_path / "k.toml", str(osc), stop_time=200.0, step=1e-3,
                                            extra="engine = \"python\"\n"))
    calls = []

    def progress(done, total):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scenario(scenario, out, progress)
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "interrupted" and "interrupted by SIGINT" in info["error"]["message"]
    frame = pd.read_csv(out / "results.csv")
    # progress(done, total) after each chunk of steps, both engines: every step done is a row, and t = 0
    assert frame["time"].iloc[-1] == pytest.approx(info["error"]["time"]) and len(frame) == calls[-1] + 1


def test_a_timeout_fails_the_run_and_keeps_its_rows(case2, tmp_path):
    out = tmp_path / "out"
    run = _cli("run", _long_case2(case2, tmp_path), "--out", out, "--timeout", "1.5", "--quiet")
    assert run.returncode == 3, run.stderr
    assert "timeout: the run took longer than 1.5 s of wall time" in run.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["message"].startswith("timeout")
    assert pd.read_csv(out / "results.csv")["time"].iloc[-1] == pytest.approx(info["error"]["time"])


def test_streamed_results_equal_the_frame(tmp_path, osc):
    out = tmp_path / "out"
    result = run_scenario(load_scenario(write_scenario(tmp_path / "f.toml", str(osc))), out)
    streamed = pd.read_csv(out / "results.csv")
    np.testing.assert_array_equal(streamed.to_numpy(), result.frame.to_numpy())
    from pyharness.results import write_csv

    write_csv(result.frame, tmp_path / "whole.csv")
    assert (tmp_path / "whole.csv").read_bytes() == (out / "results.csv").read_bytes()


# -- one message path ------------------------------------------------------------------------


def test_fmu_messages_reach_their_own_instance(test_fmus):
    first = FMUInstance(test_fmus["Integrator"], "first")
    second = FMUInstance(test_fmus["Gain"], "second")  # loaded after: fmpy's proxy would now be its
    try:
        for fmu in (first, second):
            fmu.instantiate()
            fmu.setup_experiment(0.0, 1.0)
        with pytest.raises(InputError, match=r"first.y0 = nan was rejected by the FMU: .*y0.*not finite"):
            first.set_value("y0", math.nan, "test")
        assert any("not finite" in m for m in first.messages)
        assert not second.messages
    finally:
        first.free()
        second.free()


def test_fmu_messages_reach_their_own_instance_without_the_compiled_core(test_fmus, monkeypatch):
    import pyharness.core

    def unavailable(receive):
        raise pyharness.core.CoreUnavailable("no compiler in this test")

    monkeypatch.setattr(pyharness.core, "log_target", unavailable)
    test_fmu_messages_reach_their_own_instance(test_fmus)


def test_a_wrong_guid_fails_the_run_with_the_fmus_reason(test_fmus, tmp_path):
    bad = tmp_path / "WrongGuid.fmu"
    with zipfile.ZipFile(test_fmus["Gain"]) as source, zipfile.ZipFile(bad, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                start = text.index('guid="') + 6
                data = (text[:start] + "{00000000-0000-0000-0000-000000000000}"
                        + text[text.index('"', start):]).encode()
            target.writestr(item, data)
    write_ssd(System("One", {"g": Component("g", bad, {}, {})}, []), tmp_path / "one.ssd")
    run = _cli("run", write_scenario(tmp_path / "g.toml", str(tmp_path / "one.ssd")), "--out", tmp_path / "out")
    assert run.returncode == 3, run.stderr
    assert "g: fmi2Instantiate returned fmi2Error at t = 0: fmi2Instantiate: wrong GUID" in run.stderr
    assert "failed during initialisation" in run.stderr


# -- .ssp packages ---------------------------------------------------------------------------


def _package(osc: Path, path: Path, source_of=None, extra: dict[str, bytes] | None = None) -> Path:
    from sspsystem.ssp import read_ssd

    system = read_ssd(osc)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        ssd = path.with_suffix(".ssd")
        write_ssd(system, ssd, source_of=source_of or (lambda c: f"resources/{c.source.name}"))
        z.write(ssd, "SystemStructure.ssd")
        for c in system.components.values():
            if f"resources/{c.source.name}" not in z.namelist():
                z.write(c.source, f"resources/{c.source.name}")
        for name, data in (extra or {}).items():
            z.writestr(name, data)
    return path


def test_ssp_runs_leave_nothing_in_tmpdir(tmp_path, osc, monkeypatch):
    import tempfile

    package = _package(osc, tmp_path / "osc.ssp")
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    scenario = load_scenario(write_scenario(tmp_path / "s.toml", str(package), stop_time=1.0, step=0.1))
    for _ in range(5):
        assert run_scenario(scenario).ok
        prepare(scenario).close()
    with pytest.raises(InputError):  # a failure in prepare cleans up too
        prepare(scenario.with_overrides(["a.nothing=1"]))
    assert list(scratch.iterdir()) == []
    run = _cli("run", tmp_path / "s.toml", "--out", tmp_path / "out", env=dict(os.environ, TMPDIR=str(scratch)))
    assert run.returncode == 0, run.stderr
    assert list(scratch.iterdir()) == []


def test_an_ssp_larger_than_the_limit_is_refused(tmp_path, osc):
    package = _package(osc, tmp_path / "bomb.ssp", extra={"resources/zeros.bin": bytes(4 << 20)})
    assert package.stat().st_size < 1 << 20  # compressed
    with pytest.raises(SSPError, match=r"bomb.ssp: the package holds more than 2 MiB uncompressed"):
        read_ssp(package, limit=2 << 20)
    read_ssp(package, limit=8 << 20).close()


def test_ssp_sources_must_lie_inside_the_package(tmp_path, osc):
    outside = tmp_path / "outside.fmu"
    shutil.copy(osc.parent / "Gain.fmu", outside)
    package = _package(osc, tmp_path / "escape.ssp",
                       source_of=lambda c: str(outside) if c.name == "g" else f"resources/{c.source.name}")
    with pytest.raises(SSPError, match=r"component 'g': source '.*outside.fmu' points outside the package"):
        read_ssp(package)
    package = _package(osc, tmp_path / "dots.ssp",
                       source_of=lambda c: "../outside.fmu" if c.name == "g" else f"resources/{c.source.name}")
    with pytest.raises(SSPError, match=r"source '../outside.fmu' points outside the package"):
        read_ssp(package)


@pytest.mark.parametrize("old, new, message", [
    ("<ssd:Connection ", '<ssd:Connection ><ssc:LinearTransformation factor="nan"/></ssd:Connection><ssd:Connection ',
     "LinearTransformation factor: 'nan' is not a finite number"),
    ("</ssd:System>", '</ssd:System><ssd:DefaultExperiment startTime="zero"/>',
     "DefaultExperiment startTime: 'zero' is not a number"),
    ("</ssd:System>", '</ssd:System><ssd:Units><ssc:Unit name="u"><ssc:BaseUnit m="one"/></ssc:Unit></ssd:Units>',
     "unit 'u' BaseUnit m: 'one' is not a number"),
])
def test_non_numeric_ssd_attributes_are_bad_input(tmp_path, osc, old, new, message):
    text = osc.read_text()
    if old == "<ssd:Connection ":
        # a LinearTransformation inside the first connection
        start = text.index("<ssd:Connection ")
        end = text.index("/>", start)
        text = text[:end] + '><ssc:LinearTransformation factor="nan" /></ssd:Connection>' + text[end + 2:]
    else:
        text = text.replace(old, new)
    osc.write_text(text)
    run = _cli("validate", write_scenario(tmp_path / "n.toml", str(osc)))
    assert run.returncode == 2 and message in run.stderr, run.stderr


# -- sweeps ----------------------------------------------------------------------------------


def test_a_sweep_with_an_input_error_stops_before_any_sample(case2, tmp_path):
    from pyharness.sweep import sweep

    scenario = load_scenario(case2).with_overrides(["run.stop_time=0.01"])
    broken = replace(scenario, variants={**scenario.variants,
                                         "flc": replace(scenario.variants["flc"], parameters={"ctrl.k": True})})
    with pytest.raises(InputError, match=r"parameter 'ctrl.k'"):
        sweep(broken, 2, 0, tmp_path / "campaign", progress=False, log=lambda _: None)
    assert not (tmp_path / "campaign").exists()


def test_a_sweep_task_past_its_timeout_is_a_failed_row(case2):
    from pyharness.sampling import draw_samples
    from pyharness.sweep import plan, run_task

    scenario = load_scenario(case2).with_overrides(["run.timeout_s=1e-6"])
    task = plan(scenario, draw_samples(scenario.sweep, 0, 1))[0]
    row = run_task(scenario, task)
    assert row["status"] == "failed" and not row["ok"] and row["error"].startswith("timeout")


def test_an_unreachable_scheduler_is_bad_input(case2, tmp_path):
    run = _cli("sweep", case2, "--samples", "1", "--seed", "0", "--out", tmp_path / "c", "--quiet",
               "--scheduler", "tcp://127.0.0.1:9", "--set", "run.stop_time=0.01")
    assert run.returncode == 2 and "--scheduler tcp://127.0.0.1:9: cannot reach a dask scheduler" in run.stderr


def test_fmuexport_check_on_a_non_zip(tmp_path):
    (tmp_path / "text.fmu").write_text("not a zip")
    run = _cli("check", tmp_path / "text.fmu", module="fmuexport")
    assert run.returncode == 2 and "text.fmu: not an FMU (not a zip file)" in run.stderr


def test_a_second_signal_ends_a_run_at_once_unless_it_is_already_ending():
    """Before the run has seen the first signal (stuck in an FMU), a second one raises; once it has
    seen it, the run is ending (writing what it computed) and a second one must not cut that short."""
    from pyharness.runner import _stop_on_signals

    with _stop_on_signals() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    with _stop_on_signals() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop() == signal.SIGTERM
        os.kill(os.getpid(), signal.SIGINT)  # held: the run is ending
        assert stop() == signal.SIGTERM
