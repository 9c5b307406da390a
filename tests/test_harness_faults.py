"""FMUs that misbehave at t = 0.5 s (the framework fixture built with a fault): a hang is ended by
the run's timeout, and with ``--isolate`` a crash, an abort or an ``exit()`` is a failed run (exit
3); each keeps the rows before the fault and names the instance and the time."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pandas as pd
import pytest

from sspsystem.ssp import write_ssd
from sspsystem.system import Component, System
from tests.conftest import ROOT

BUILD = ROOT / "tests" / "framework_fixture" / "build.sh"
FAULTS = {"hang": "for(;;)pause()", "segv": "raise(SIGSEGV)", "abort": "abort()", "exit": "exit(7)",
          "none": "(void)0", "slow": "fixtureSpin()"}


@pytest.fixture(scope="session")
def faulty(tmp_path_factory):
    """kind -> a scenario running one fixture FMU that misbehaves from t = 0.5 s."""
    scenarios = {}
    for kind, statement in FAULTS.items():
        out = tmp_path_factory.mktemp(f"fault-{kind}")
        at = {"none": 1e9, "slow": 0.0}.get(kind, 0.5)
        env = dict(os.environ, PYTHON=sys.executable,
                   FIXTURE_CFLAGS=f"-DFIXTURE_FAULT_AT={at} -DFIXTURE_FAULT={statement}")
        subprocess.run(["sh", str(BUILD), str(out)], check=True, capture_output=True, env=env)
        fmu = out / "VanDerPolFixture.fmu"
        write_ssd(System("F", {"vdp": Component("vdp", fmu, {}, {})}, []), out / "fault.ssd")
        scenario = out / "fault.toml"
        scenario.write_text('name = "fault"\nsystem = "fault.ssd"\n[run]\nstop_time = 2.0\nstep = 0.01\n')
        scenarios[kind] = scenario
    return scenarios


def _cli(*args, timeout=60, env=None):
    return subprocess.run([sys.executable, "-m", "pyharness", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, timeout=timeout, env=env)


def test_a_hanging_fmu_is_ended_by_the_timeout(faulty, tmp_path):
    out = tmp_path / "out"
    began = time.monotonic()
    run = _cli("run", faulty["hang"], "--out", out, "--timeout", "1")
    assert run.returncode == 3, run.stderr
    assert time.monotonic() - began < 30
    assert "Traceback" not in run.stderr
    assert "timeout: vdp did not return from fmi2DoStep at t = 0.49" in run.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["instance"] == "vdp"
    assert info["error"]["time"] == pytest.approx(0.49)
    frame = pd.read_csv(out / "results.csv")
    assert frame["time"].iloc[-1] == pytest.approx(0.49) and len(frame) == 50


@pytest.mark.parametrize("isolate", [(), ("--isolate",)])
def test_a_hanging_step_is_ended_by_the_step_timeout(faulty, tmp_path, isolate):
    """No limit on the run, 1 s on one step: the hang at t = 0.5 s ends within seconds, naming vdp."""
    out = tmp_path / "out"
    began = time.monotonic()
    run = _cli("run", faulty["hang"], "--out", out, "--step-timeout", "1", *isolate)
    assert run.returncode == 3, run.stderr
    assert time.monotonic() - began < 30
    assert "Traceback" not in run.stderr
    assert "timeout: vdp did not return from fmi2DoStep at t = 0.49" in run.stderr
    assert "run.step_timeout_s" in run.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["instance"] == "vdp"
    assert len(pd.read_csv(out / "results.csv")) == 50


def test_a_slow_run_whose_steps_return_is_not_ended_by_the_step_timeout(faulty, tmp_path):
    """The slow fixture takes longer than 1.5 s in all (see the run timeout's test below), each step
    a few ms: a 0.5 s step limit lets it finish."""
    began = time.monotonic()
    run = _cli("run", faulty["slow"], "--out", tmp_path / "out", "--step-timeout", "0.5", "--quiet")
    assert run.returncode == 0, run.stderr
    assert time.monotonic() - began > 0.5


@pytest.mark.parametrize("kind, death", [("segv", "died of SIGSEGV"), ("abort", "died of SIGABRT"),
                                         ("exit", "exited with status 7")])
def test_an_fmu_that_crashes_in_an_isolated_run_is_a_failed_run(faulty, tmp_path, kind, death):
    out = tmp_path / "out"
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    run = _cli("run", faulty[kind], "--out", out, "--isolate", env=dict(os.environ, TMPDIR=str(scratch)))
    assert run.returncode == 3, run.stderr
    assert f"vdp: the run's process {death} in vdp's step from t = 0.49" in run.stderr
    assert "results up to t = 0.49 written to" in run.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["instance"] == "vdp"
    assert info["error"]["time"] == pytest.approx(0.49) and info["fmus"]["vdp"]["path"]
    frame = pd.read_csv(out / "results.csv")
    assert len(frame) == 50 and frame["time"].iloc[-1] == pytest.approx(0.49)
    assert list(scratch.iterdir()) == []  # neither the shared recording nor the FMUs' directories


def test_the_same_crash_without_isolation_kills_the_process_and_never_says_completed(faulty, tmp_path):
    out = tmp_path / "out"
    run = _cli("run", faulty["segv"], "--out", out)
    assert run.returncode == -11
    assert json.loads((out / "run.json").read_text())["status"] == "running"
    assert list(pd.read_csv(out / "results.csv").columns)[0] == "time"


def test_an_isolated_run_gives_the_same_files_as_a_run_in_process(faulty, tmp_path):
    here, isolated = tmp_path / "here", tmp_path / "isolated"
    assert _cli("run", faulty["none"], "--out", here, "--quiet").returncode == 0
    run = _cli("run", faulty["none"], "--out", isolated, "--quiet", "--isolate")
    assert run.returncode == 0, run.stderr
    assert (here / "results.csv").read_bytes() == (isolated / "results.csv").read_bytes()
    assert json.loads((isolated / "run.json").read_text())["status"] == "completed"


def test_an_isolated_run_whose_checks_fail_exits_4_like_one_in_process(faulty, tmp_path):
    """The child's own exit code 4 (its [checks] failed, the run completed) is the run's, not a crash."""
    scenario = tmp_path / "checked.toml"
    scenario.write_text(faulty["none"].read_text().replace('system = "fault.ssd"',
                                                           f'system = "{faulty["none"].parent / "fault.ssd"}"')
                        + '[checks.impossible]\nsignal = "vdp.x0"\nat = "end"\nmin = 1e9\n')
    for flags in ((), ("--isolate",)):
        out = tmp_path / f"out{len(flags)}"
        run = _cli("run", scenario, "--out", out, "--quiet", *flags)
        assert run.returncode == 4, run.stderr
        assert "exited with status 4" not in run.stderr
        assert json.loads((out / "run.json").read_text())["status"] == "completed"


def test_fmuexport_check_goes_on_past_a_crashing_fmu(faulty):
    crashing = faulty["segv"].parent / "VanDerPolFixture.fmu"
    good = faulty["none"].parent / "VanDerPolFixture.fmu"
    run = subprocess.run([sys.executable, "-m", "fmuexport", "check", str(crashing), str(good)],
                         capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert run.returncode == 1, run.stderr
    assert f"FAILED  {crashing}\n        the check's process died of SIGSEGV (the FMU crashed)" in run.stdout
    assert f"    ok  {good}" in run.stdout


def test_a_slow_fmu_still_meets_the_timeout_between_steps(faulty, tmp_path):
    """The compiled core steps in chunks of about a quarter second, so a slow FMU (tens of ms a
    step) is stopped by the soft timeout, streamed, without the watchdog."""
    out = tmp_path / "out"
    began = time.monotonic()
    run = _cli("run", faulty["slow"], "--out", out, "--timeout", "1.5")
    assert run.returncode == 3, run.stderr
    assert time.monotonic() - began < 15
    assert "timeout: the run took longer than 1.5 s of wall time" in run.stderr  # not the watchdog's
    info = json.loads((out / "run.json").read_text())
    frame = pd.read_csv(out / "results.csv")
    assert 0 < info["error"]["time"] < 2.0 and frame["time"].iloc[-1] == pytest.approx(info["error"]["time"])


# only the hanging FMU needs a short timeout: the others get one that a loaded machine's start of
# the child process (Python, fmpy, the FMU) cannot reach, so what is tested is the fault, not the load
@pytest.mark.parametrize("kind, error, timeout_s", [("segv", "the run's process died of SIGSEGV (sweep --isolate)", 60),
                                                    ("hang", "timeout: the run did not end within 3 s", 1),
                                                    ("none", "", 60)])
def test_a_sweep_task_in_its_own_process_survives_its_fmu(faulty, kind, error, timeout_s):
    from pyharness.scenario import load_scenario
    from pyharness.sweep import Task, run_task_isolated

    path = faulty[kind]
    path.with_name("sweep.toml").write_text(path.read_text() + f"timeout_s = {timeout_s:.1f}\n"
                                             '[sweep.g.parameters]\n"vdp.mu" = { uniform = [1.0, 1.1] }\n')
    scenario = load_scenario(path.with_name("sweep.toml"))
    began = time.monotonic()
    row = run_task_isolated(scenario, Task(0, "base", None, {"vdp.mu": 1.05}), grace_s=2.0)
    assert time.monotonic() - began < 30 + (timeout_s if kind == "none" else 0)
    assert row["error"].startswith(error) and row["ok"] == (kind == "none"), row
    assert row["status"] == ("completed" if kind == "none" else "failed")
