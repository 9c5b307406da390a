"""FMUs that misbehave at t = 0.5 s (the framework fixture built with a fault): a hang is ended by
the run's timeout with the rows before it and the instance and time named."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from pyharness.ssp import write_ssd
from pyharness.system import Component, System
from tests.conftest import ROOT

BUILD = ROOT / "tests" / "framework_fixture" / "build.sh"
FAULTS = {"hang": "for(;;)pause()"}


@pytest.fixture(scope="session")
def faulty(tmp_path_factory):
    """kind -> a scenario running one fixture FMU that misbehaves from t = 0.5 s."""
    scenarios = {}
    for kind, statement in FAULTS.items():
        out = tmp_path_factory.mktemp(f"fault-{kind}")
        env = dict(os.environ, PYTHON=sys.executable,
                   FIXTURE_CFLAGS=f"-DFIXTURE_FAULT_AT=0.5 -DFIXTURE_FAULT={statement}")
        subprocess.run(["sh", str(BUILD), str(out)], check=True, capture_output=True, env=env)
        fmu = out / "VanDerPolFixture.fmu"
        write_ssd(System("F", {"vdp": Component("vdp", fmu, {}, {})}, []), out / "fault.ssd")
        scenario = out / "fault.toml"
        scenario.write_text('name = "fault"\nsystem = "fault.ssd"\n[run]\nstop_time = 2.0\nstep = 0.01\n')
        scenarios[kind] = scenario
    return scenarios


def _cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "pyharness", *map(str, args)], capture_output=True,
                          text=True, cwd=ROOT, timeout=timeout)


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
