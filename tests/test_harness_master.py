"""The masters on a system with an analytic answer: a = cos t from two integrators and a gain.

With inputs held over a macro step (zero-order hold), both Gauss-Seidel and
Jacobi are first-order methods in the macro step h: halving h halves the
error.  The FMUs' own RK4 error is far below that (internal step 1 ms).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.ssp import read_ssd, write_ssd
from tests.conftest import ROOT
from tests.harness_systems import oscillator, write_scenario


@pytest.fixture
def osc(test_fmus, tmp_path):
    return oscillator(test_fmus, tmp_path / "sys")


def _error(tmp_path, ssd, step, algorithm="gauss-seidel"):
    scenario = write_scenario(tmp_path / f"s_{algorithm}_{step:.6f}.toml", str(ssd), step=step,
                              extra=f'algorithm = "{algorithm}"\n')
    result = run_scenario(load_scenario(scenario))
    assert result.ok, result.error
    t = result.frame["time"].to_numpy()
    return np.max(np.abs(result.frame["a.y"].to_numpy() - np.cos(t)))


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_error_falls_first_order_in_the_macro_step(tmp_path, osc, algorithm):
    h = 2 * math.pi / 250
    errors = [_error(tmp_path, osc, h / 2**k, algorithm) for k in range(3)]
    ratios = [errors[k] / errors[k + 1] for k in range(2)]
    assert all(1.8 < q < 2.2 for q in ratios), (errors, ratios)
    assert errors[-1] < 0.05


def test_gauss_seidel_is_more_accurate_than_jacobi(tmp_path, osc):
    h = 2 * math.pi / 500
    assert _error(tmp_path, osc, h, "gauss-seidel") < _error(tmp_path, osc, h, "jacobi")


def test_time_is_start_plus_n_h(tmp_path, osc):
    step = 0.1
    scenario = write_scenario(tmp_path / "t.toml", str(osc), stop_time=100.0, step=step)
    result = run_scenario(load_scenario(scenario))
    t = result.frame["time"].to_numpy()
    assert np.array_equal(t, 0.0 + np.arange(len(t)) * step)


def test_order_follows_feedthrough(test_fmus, osc):
    prepared = prepare(load_scenario(write_scenario(osc.parent / "o.toml", str(osc))))
    try:
        order = prepared.ordering.order
        assert order.index("a") < order.index("g")  # g's output depends on its input from a
        assert prepared.ordering.algebraic_loops == []
    finally:
        prepared.close()


def test_feedthrough_loop_is_detected_and_broken(test_fmus, tmp_path):
    # two gains feeding each other: an algebraic loop
    ssd = oscillator(test_fmus, tmp_path / "loop")
    system = read_ssd(ssd)
    system.connections = [c for c in system.connections if c.end != "a.u"]
    from sspsystem.system import Component, Connection, Connector

    system.components["h"] = Component("h", system.components["g"].source,
                                       {"u": Connector("u", "input", "Real", "1"),
                                        "y": Connector("y", "output", "Real", "1")}, {"k": 0.5})
    system.connections += [Connection("g", "y", "h", "u"), Connection("h", "y", "g", "u")]
    system.connections = [c for c in system.connections if c.end != "g.u" or c.start == "h.y"]
    write_ssd(system, ssd)
    prepared = prepare(load_scenario(write_scenario(tmp_path / "l.toml", str(ssd), stop_time=1.0, step=0.1)))
    try:
        loops = prepared.ordering.algebraic_loops
        assert loops and set(loops[0]) == {"g.y", "h.y"}
        assert len(prepared.ordering.delayed) == 1
        assert any("algebraic loop" in w for w in prepared.warnings)
    finally:
        prepared.close()


def test_files_written(tmp_path, osc):
    out = tmp_path / "run"
    scenario = write_scenario(tmp_path / "w.toml", str(osc), stop_time=1.0, step=0.01,
                              extra='[metrics.errors]\nab = { desired = "a.y", actual = "b.y", start = 0.5 }\n')
    result = run_scenario(load_scenario(scenario), out)
    frame = np.genfromtxt(out / "results.csv", delimiter=",", names=True)
    assert frame.dtype.names[0] == "time" and len(frame) == 101
    header = (out / "results.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time" and {"a.y", "b.y", "g.y"} <= set(header)
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "completed" and run["fmus"]["a"]["guid"].startswith("{")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["errors"]["ab"]["rms"] == pytest.approx(result.metrics["errors"]["ab"]["rms"])
    assert not list(out.glob("*.part"))


def test_cli_run_and_plot(tmp_path, osc):
    scenario = write_scenario(tmp_path / "c.toml", str(osc), stop_time=1.0, step=0.01)
    out = tmp_path / "cli"
    run = subprocess.run([sys.executable, "-m", "pyharness", "run", str(scenario), "--out", str(out),
                          "--quiet", "--set", "run.step=0.02", "--set", "a.y0=2"],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    lines = (out / "results.csv").read_text().splitlines()
    assert len(lines) == 1 + 51  # header + t = 0, 0.02, ..., 1
    assert lines[1].split(",")[1] == "2"  # a.y starts at the overridden y0
    plot = subprocess.run([sys.executable, "-m", "pyharness", "plot", str(out)],
                          capture_output=True, text=True, cwd=ROOT)
    assert plot.returncode == 0 and (out / "plots" / "a.png").exists()


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_compiled_core_is_bit_for_bit_the_python_master(tmp_path, osc, algorithm):
    frames = []
    for engine in ("python", "compiled"):
        scenario = write_scenario(tmp_path / f"{engine}.toml", str(osc), stop_time=3.0, step=0.001,
                                  extra=f'algorithm = "{algorithm}"\nengine = "{engine}"\n'
                                        '[record]\ninterval = 0.003\n')
        frames.append(run_scenario(load_scenario(scenario)).frame.to_numpy())
    assert frames[0].shape == frames[1].shape == (1001, 4)
    assert np.array_equal(frames[0], frames[1])
