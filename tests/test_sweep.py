"""Robustness campaigns (pyharness.sampling, pyharness.sweep): the sample table, determinism,
resuming a killed campaign, failed samples, a separately started dask scheduler and worker.

Runs are Case 2 shortened with ``--set run.stop_time=...`` (the machinery under test does
not depend on the span); the full 200-sample campaign is in the slow tier.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from pyharness.errors import InputError
from pyharness.sampling import draw_samples
from pyharness.scenario import load_scenario
from pyharness.sweep import TIMING_COLUMNS, sweep
from tests.conftest import ROOT

#: the paper's campaign, as declared (its sample table is read, nothing run)
CASE2 = ROOT / "scenarios" / "case2_landing.toml"


@pytest.fixture(scope="module")
def case2(hexlow_scenarios) -> Path:
    """Case 2, next to the session's FMUs."""
    return hexlow_scenarios / "case2_landing.toml"


def _case2(case2: Path, stop_time: float):
    overrides = [f"run.stop_time={stop_time!r}"]
    return load_scenario(case2).with_overrides(overrides), overrides


def _without_timing(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.drop(columns=list(TIMING_COLUMNS))


@pytest.fixture(scope="module")
def cluster(hexlow_build):
    """Two local dask workers, shared by the tests of this module (a cluster takes seconds to start)."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        yield c.scheduler_address


# -- the sample table ---------------------------------------------------------------------


def test_sample_table_is_a_function_of_seed_and_index():
    spec = load_scenario(CASE2).sweep
    a, b = draw_samples(spec, 7, 40), draw_samples(spec, 7, 40)
    pd.testing.assert_frame_equal(a, b)
    pd.testing.assert_frame_equal(draw_samples(spec, 7, 5), a.head(5))  # sample i does not depend on N
    assert not draw_samples(spec, 8, 5).equals(a.head(5))
    amplitudes = a[[c for c in a.columns if c.startswith("dist.A_")]].to_numpy()
    frequencies = a[[c for c in a.columns if c.startswith("dist.w_")]].to_numpy()
    assert amplitudes.min() >= 0.75 and amplitudes.max() <= 4.0
    assert frequencies.min() >= 0.02 * math.pi and frequencies.max() <= 2.5 * math.pi
    assert a["disturbance"].all() and 0 < a["misoperation"].sum() < 40 and 0 < a["wind"].sum() < 40
    # a group not drawn leaves the scenario's values: NaN in the table, absent from the run
    assert a.loc[~a["wind"], "dist.windSpeed"].isna().all()
    assert a.loc[a["wind"], "dist.windSpeed"].between(1.6, 3.3).all()


def _scenario_file(tmp_path: Path, sweep_table: str, fmus: Path | None = None) -> Path:
    """A small campaign of Case 2's system, the FMUs in ``fmus`` (not read when only loaded)."""
    fmus = tmp_path / "fmus" if fmus is None else fmus
    path = tmp_path / "case2_sweep.toml"
    path.write_text(f"""
name = "case2_sweep"
system = "{fmus / 'case2_landing.ssd'}"
[run]
stop_time = 1.5
step = 1e-4
[controller]
component = "ctrl"
choice = "smc"
fmus = {{ smc = "{fmus / 'SMC.fmu'}", pid = "{fmus / 'PID.fmu'}" }}
[record]
interval = 1e-3
[metrics.errors]
phi = {{ desired = "planner.phi_d", actual = "plant.phi" }}
[variants.pid]
controller = "pid"
{sweep_table}
""")
    return path


@pytest.mark.parametrize("table, message", [
    ('[sweep.d.parameters]\n"dist.A_z1" = { normal = [1, 2] }', 'sweep].d.parameters."dist.A_z1": unknown key'),
    ('[sweep.d.parameters]\n"dist.A_z1" = { uniform = [3, 2] }', "low < high"),
    ('[sweep.d]\nprobability = 2\nparameters = { "dist.A_z1" = { uniform = [1, 2] } }', "d.probability"),
    ('[sweep]\nvariants = ["flc"]\n[sweep.d.parameters]\n"dist.A_z1" = { uniform = [1, 2] }', "no variant 'flc'"),
    ('[sweep.d]\nparameters = {}\ncount = 3', "unknown key 'count'"),
])
def test_bad_sweep_tables_name_the_file_and_field(tmp_path, table, message):
    with pytest.raises(InputError, match="case2_sweep.toml") as error:
        load_scenario(_scenario_file(tmp_path, table))
    assert message in str(error.value)


def test_a_name_the_fmu_lacks_is_refused_before_running(hexlow_dir, tmp_path, capsys):
    from pyharness.cli import main

    path = _scenario_file(tmp_path, '[sweep.d.parameters]\n"dist.A_zz" = { uniform = [1, 2] }', hexlow_dir)
    with pytest.raises(InputError, match=r"\[sweep\].d.parameters.'dist.A_zz'.*no variable 'A_zz'"):
        sweep(load_scenario(path), 1, 0, tmp_path / "out", scheduler="tcp://127.0.0.1:9")
    assert main(["sweep", str(path), "--samples", "1", "--seed", "0", "--out", str(tmp_path / "o")]) == 2
    assert "case2_sweep.toml: [sweep].d.parameters.'dist.A_zz'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()  # nothing ran, nothing was claimed


# -- campaigns ----------------------------------------------------------------------------


def test_same_seed_same_table(cluster, case2, tmp_path):
    scenario, overrides = _case2(case2, 0.5)
    a = sweep(scenario, 3, 11, tmp_path / "a", scheduler=cluster, overrides=overrides, progress=False)
    b = sweep(scenario, 3, 11, tmp_path / "b", scheduler=cluster, overrides=overrides, progress=False)
    assert len(a) == 9 and list(a["run"][:3]) == ["smc", "pid", "flc"]
    assert a["ok"].all(), a.loc[~a["ok"], "error"].tolist()
    pd.testing.assert_frame_equal(_without_timing(a), _without_timing(b))
    assert (a["rms_phi"] > 0).all()  # the runs measured something
    c = sweep(scenario, 3, 12, tmp_path / "c", scheduler=cluster, overrides=overrides, progress=False)
    assert not _without_timing(c).equals(_without_timing(a))
    # written tables are the returned one, Parquet exactly, CSV to the last digit
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "a" / "results.parquet"), a)
    csv = pd.read_csv(tmp_path / "a" / "results.csv", keep_default_na=False, na_values=[""])
    assert csv["rms_phi"].tolist() == a["rms_phi"].tolist()


def test_a_directory_of_another_campaign_is_refused(cluster, case2, tmp_path):
    scenario, overrides = _case2(case2, 0.2)
    sweep(scenario, 1, 1, tmp_path / "a", scheduler=cluster, overrides=overrides, progress=False)
    with pytest.raises(InputError, match="another seed"):
        sweep(scenario, 1, 2, tmp_path / "a", scheduler=cluster, overrides=overrides, progress=False)


def _cli(*args: str, **kwargs) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "pyharness", "sweep", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kwargs)


def test_killed_campaign_resumes_to_the_same_table(cluster, case2, tmp_path):
    scenario, overrides = _case2(case2, 3.0)
    args = [str(case2), "--samples", "5", "--seed", "3", "--out", str(tmp_path / "killed"), "--jobs", "2",
            "--set", overrides[0], "--quiet"]
    rows = tmp_path / "killed" / "rows"
    process = _cli(*args, start_new_session=True)  # its own group: the kill takes its workers too
    try:
        deadline = time.monotonic() + 120
        while len(list(rows.glob("*.json"))) < 3:
            assert process.poll() is None, process.stdout.read()
            assert time.monotonic() < deadline, "no run finished in 2 minutes"
            time.sleep(0.05)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    kept = {p.name: p.read_text() for p in rows.glob("*.json")}
    assert 3 <= len(kept) < 15, "killed midway"
    assert not (tmp_path / "killed" / "results.parquet").exists()
    resumed = _cli(*args)
    output, _ = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, output
    for name, text in kept.items():  # finished runs were not redone
        assert (rows / name).read_text() == text
    whole = sweep(scenario, 5, 3, tmp_path / "whole", scheduler=cluster, overrides=overrides, progress=False)
    table = pd.read_parquet(tmp_path / "killed" / "results.parquet")
    assert len(table) == 15
    pd.testing.assert_frame_equal(_without_timing(table), _without_timing(whole))


def test_a_draw_outside_the_fmus_range_stops_the_sweep_before_any_sample(hexlow_dir, tmp_path):
    # misRise = 0 is below the Disturbance block's min: an input error of the [sweep] table
    path = _scenario_file(tmp_path, '[sweep.d.parameters]\n"dist.misRise" = { choice = [0.1, 0.0] }\n', hexlow_dir)
    with pytest.raises(InputError, match=r"\[sweep\].d.parameters.'dist.misRise': dist.misRise = 0.0 is "
                                         r"outside its range \[0.001, inf\]"):
        sweep(load_scenario(path), 6, 5, tmp_path / "out", scheduler="tcp://127.0.0.1:9", progress=False)
    assert not (tmp_path / "out").exists()


def test_a_failing_sample_is_recorded_not_fatal(cluster, hexlow_dir, tmp_path):
    # the metrics function raises on the worker for misRise = 0.1: that task is a row with the error
    path = _scenario_file(tmp_path, '[sweep]\nmetrics = "tests.sweep_metrics:refuses_fast_rise"\n'
                                    '[sweep.d.parameters]\n"dist.misRise" = { choice = [0.1, 0.2] }\n'
                                    '"dist.A_phi1" = { uniform = [1.0, 2.0] }', hexlow_dir)
    table = sweep(load_scenario(path), 6, 5, tmp_path / "out", scheduler=cluster, progress=False)
    assert len(table) == 12
    bad = table["dist.misRise"] == 0.1
    assert 0 < bad.sum() < 12
    assert (table.loc[bad, "status"] == "error").all() and not table.loc[bad, "ok"].any()
    assert table.loc[bad, "error"].str.contains("misRise = 0.1: this test's metrics refuse it").all()
    good = table[~bad]
    assert good["ok"].all() and (good["error"] == "").all() and good["peak_attitude_error_deg"].notna().all()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_sweep_on_a_separately_started_scheduler_and_worker(cluster, case2, tmp_path):
    """`dask scheduler` and `dask worker` as their own processes on loopback, the sweep a third."""
    dask = Path(sys.executable).with_name("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    scheduler = subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([str(dask), "worker", address, "--nworkers", "1", "--nthreads", "1",
                               "--no-dashboard", "--local-directory", str(tmp_path / "worker")],
                              cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from dask.distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(1, timeout=60)
            workers = list(client.scheduler_info()["workers"])
        scenario, overrides = _case2(case2, 0.5)
        run = _cli(str(case2), "--samples", "2", "--seed", "4", "--out", str(tmp_path / "remote"),
                   "--scheduler", address, "--set", overrides[0])
        output, _ = run.communicate(timeout=300)
        assert run.returncode == 0, output
        assert "6 runs (2 samples x 3 runs), 0 not completed" in output
        remote = pd.read_parquet(tmp_path / "remote" / "results.parquet")
    finally:
        for process in (worker, scheduler):
            process.terminate()
        for process in (worker, scheduler):
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
    assert len(workers) == 1
    local = sweep(scenario, 2, 4, tmp_path / "local", scheduler=cluster, overrides=overrides, progress=False)
    pd.testing.assert_frame_equal(_without_timing(remote), _without_timing(local))
