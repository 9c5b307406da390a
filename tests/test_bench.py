"""The benchmark runs end to end (a smoke run, not the numbers): slow, not in the default run."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from bench.targets import judge
from tests.conftest import ROOT


@pytest.mark.slow
def test_bench_quick_smoke_run(tmp_path, hexlow_systems):
    out = tmp_path / "results.json"
    run = subprocess.run([sys.executable, "-m", "bench", "--quick", "--span", "0.05", "--only",
                          "case1_takeoff", "--skip", "build", "--memory-steps", "2000", "--out", str(out)],
                         capture_output=True, text=True, cwd=ROOT, timeout=900)
    assert run.returncode == 0, run.stderr[-3000:]
    results = json.loads(out.read_text())
    case1 = results["scenarios"]["case1_takeoff"]
    assert case1["steps"] == 500 and case1["harness"]["compiled_jacobi"]["ok"]
    assert case1["harness"]["compiled_gauss_seidel"]["overhead_us_per_fmu_step"]["median"] > 0
    assert results["memory"]["returncode"] == 0 and results["memory"]["peak_rss_bytes"] > 0
    assert {t["target"].split(":")[0] for t in results["targets"]} >= {"closed loop", "memory"}
    assert "Targets" in run.stdout


def test_targets_are_judged_from_medians():
    def h(speedup, overhead):
        return {"speedup_vs_libcosim": {"median": speedup},
                "overhead_us_per_fmu_step": {"median": overhead}}

    results = {"scenarios": {"a": {"harness": {"compiled_gauss_seidel": h(5.0, 0.5),
                                               "compiled_jacobi": h(2.5, 0.4)}}}}
    speed, overhead = judge(results)
    assert speed["value"] == 2.5 and not speed["met"] and "compiled Jacobi" in speed["detail"]
    assert overhead["value"] == 0.5 and overhead["met"]
