"""Regression against references (pyharness.compare): the tube's construction, and on the FMUs:
a rerun passes, a run shifted by one recording step around an event passes, a 2 % gain change
fails with a plot of the failing signal; ``run --compare`` and the repository's references."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from pyharness.cli import main
from pyharness.compare import Tolerance, compare_frames, decimate, tube, tube_height
from pyharness.errors import EXIT_BAD_INPUT, EXIT_CHECKS_FAILED, EXIT_OK
from pyharness.references import reference_frame, runs, write_reference
from pyharness.scenario import load_scenario
from tests.conftest import ROOT

HOVER = ROOT / "scenarios" / "hover_disturbed.toml"
ABLATION = ROOT / "scenarios" / "ablation_misoperation.toml"
REFERENCES = ROOT / "tests" / "references" / "scenarios"


# -- the tube ----------------------------------------------------------------------------------------

def test_tube_is_the_min_and_max_of_the_reference_over_the_window():
    """Against brute force: sample the piecewise-linear reference densely over each window."""
    rng = np.random.default_rng(1)
    t_ref = np.sort(rng.uniform(0.0, 10.0, 60))
    y_ref = rng.normal(size=60)
    t = np.sort(rng.uniform(-1.0, 11.0, 200))
    dt, dy = 0.37, 0.05
    lower, upper = tube(t_ref, y_ref, t, dt, dy)
    for k, tk in enumerate(t):
        a, b = np.clip([tk - dt, tk + dt], t_ref[0], t_ref[-1])
        s = np.concatenate([np.linspace(a, b, 2001), t_ref[(t_ref > a) & (t_ref < b)]])
        values = np.interp(s, t_ref, y_ref)
        assert lower[k] == pytest.approx(values.min() - dy, abs=1e-12)
        assert upper[k] == pytest.approx(values.max() + dy, abs=1e-12)


def _step(t, at, height=1.0):
    return np.where(t < at, 0.0, height)


def test_a_jump_one_step_late_passes_only_thanks_to_the_time_tolerance():
    t = np.round(np.arange(0.0, 2.0005, 1e-3), 9)
    reference = pd.DataFrame({"time": t, "x": _step(t, 1.0) + 0.1 * np.sin(t)})
    late = reference.assign(x=_step(t, 1.001) + 0.1 * np.sin(t))
    assert compare_frames(late, reference)[0].passed
    verdict = compare_frames(late, reference, tolerance=Tolerance(time_tol=0.0))[0]
    assert not verdict.passed and verdict.signals[0].failed_points == 1
    assert verdict.signals[0].first_failure_time == pytest.approx(1.0)
    three_late = reference.assign(x=_step(t, 1.003) + 0.1 * np.sin(t))
    assert not compare_frames(three_late, reference)[0].passed  # not a one-step shift any more


def test_a_drift_and_a_gain_fail():
    t = np.linspace(0.0, 10.0, 1001)
    reference = pd.DataFrame({"time": t, "x": np.sin(t)})
    drift = reference.assign(x=np.sin(t) + 0.01 * t / 10.0)  # 0.5 % of the range by the end
    one = compare_frames(drift, reference)[0].signals[0]
    assert not one.passed and one.first_failure_time > 3.0
    assert not compare_frames(reference.assign(x=1.02 * np.sin(t)), reference)[0].passed
    assert compare_frames(reference.assign(x=1.001 * np.sin(t)), reference)[0].passed  # inside 2e-3


def test_tube_height_is_absolute_plus_relative_to_the_range():
    assert tube_height(np.array([1.0, 3.0]), Tolerance(rtol=0.01, atol=0.5)) == pytest.approx(0.52)
    assert tube_height(np.array([4.0, 4.0]), Tolerance(rtol=0.01, atol=0.0)) == pytest.approx(0.04)


def test_decimation_stays_within_its_bound():
    t = np.linspace(0.0, 10.0, 10001)
    y = np.sin(3 * t) + _step(t, 4.0) + 0.01 * np.sin(40 * t)
    eps = 1e-3
    kept = decimate(t, y, eps)
    assert kept[0] == 0 and kept[-1] == len(t) - 1 and len(kept) < len(t) / 5
    assert np.max(np.abs(np.interp(t, t[kept], y[kept]) - y)) <= eps


def test_results_must_cover_the_reference_and_hold_its_signals():
    t = np.linspace(0.0, 1.0, 11)
    reference = pd.DataFrame({"time": t, "x": t, "y": t})
    short = compare_frames(reference[t <= 0.5], reference)[0]
    assert not short.passed and "covers 0 to 0.5 s" in short.signals[0].reason
    missing = compare_frames(reference.drop(columns="y"), reference)[0]
    assert [s.signal for s in missing.failed] == ["y"] and "not in" in missing.failed[0].reason


# -- on the FMUs -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def hover_runs(tmp_path_factory):
    """hover_disturbed for 4 s: a reference run, a rerun, and one with the roll gain k1 2 % higher."""
    base = tmp_path_factory.mktemp("hover")
    runs = {"reference": [], "rerun": [], "gain": ["--set", "ctrl.k1[1]=6.12"]}  # k1[1] = 6 by default
    for name, extra in runs.items():
        assert main(["run", str(HOVER), "--out", str(base / name), "--quiet", "--set", "run.stop_time=4",
                     *extra]) == EXIT_OK
    return base


def test_compare_passes_a_rerun(hover_runs, capsys):
    out = hover_runs / "compare-rerun"
    code = main(["compare", str(hover_runs / "rerun" / "results.csv"), str(hover_runs / "reference" / "results.csv"),
                 "--out", str(out)])
    assert code == EXIT_OK, capsys.readouterr().out
    verdict = json.loads((out / "compare.json").read_text())
    assert verdict["verdict"] == "pass" and len(verdict["signals"]) > 20  # every recorded signal
    assert all(s["max_difference"] == 0.0 for s in verdict["signals"].values())  # bit for bit
    assert not list(out.glob("*.png"))


def test_compare_fails_a_2_percent_gain_change_with_a_plot(hover_runs, capsys):
    out = hover_runs / "compare-gain"
    code = main(["compare", str(hover_runs / "gain" / "results.csv"), str(hover_runs / "reference" / "results.csv"),
                 "--signals", "plant.phi", "plant.z", "--out", str(out)])
    text = capsys.readouterr().out
    assert code == EXIT_CHECKS_FAILED
    verdict = json.loads((out / "compare.json").read_text())
    assert verdict["verdict"] == "fail" and verdict["failed"] == ["plant.phi"]
    phi = verdict["signals"]["plant.phi"]
    assert phi["failed_points"] > 100 and phi["max_excess"] > 0
    png = out / "plant.phi.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and phi["plot"] == str(png)
    assert "FAIL    plant.phi" in text and "PASS    plant.z" in text


def test_compare_passes_a_run_whose_event_is_one_recording_step_late(tmp_path):
    """The misoperation pulse at 8 s (a 0.7 rad roll command rising in 0.1 s, the planners off: the
    1.5 rad one overturns the vehicle, after which two runs part) one recording step (1 ms) later:
    every recorded signal, the pulse's own included, stays in its tube, but the planner's filtered
    derivatives of its demand (``*_d_dot``): they differentiate the shift, and with the tuned gains
    theta_d_dot left its tube of 4.2e-6 rad/s by 2e-7 at one point, 36 ms after the pulse (array
    elements, e.g. plant.omega[1], are left out too: compare_frames refuses their names in
    ``signals``, a limit noticed here)."""
    for name, extra in (("reference", []), ("late", ["--set", "dist.misStart=8.001"])):
        assert main(["run", str(ABLATION), "--out", str(tmp_path / name), "--quiet", "--variant",
                     "moderate_planners_off", "--set", "run.stop_time=9", *extra]) == EXIT_OK
    late, reference = (pd.read_csv(tmp_path / n / "results.csv") for n in ("late", "reference"))
    signals = [c for c in reference.columns if c != "time" and not c.endswith("_d_dot") and "[" not in c]
    assert len(signals) > 10
    verdict, _ = compare_frames(late, reference, signals=signals)
    assert verdict.passed, [f"{s.signal}: {s.summary()}" for s in verdict.failed]
    strict, _ = compare_frames(late, reference, signals=["dist.phi_mis"], tolerance=Tolerance(time_tol=0.0))
    assert not strict.passed  # the shift is real: without the time tolerance the pulse's edge fails


def test_a_decimated_reference_passes_a_rerun_and_fails_the_gain(hover_runs, tmp_path):
    reference = pd.read_csv(hover_runs / "reference" / "results.csv")
    small = reference_frame(reference, ["plant.z", "plant.phi", "plant.theta"])
    assert len(small) < len(reference) / 3
    path = tmp_path / "hover_disturbed.csv.gz"
    small.to_csv(path, index=False, float_format="%.9g")
    assert main(["compare", str(hover_runs / "rerun" / "results.csv"), str(path),
                 "--out", str(tmp_path / "a")]) == EXIT_OK
    assert main(["compare", str(hover_runs / "gain" / "results.csv"), str(path),
                 "--out", str(tmp_path / "b")]) == EXIT_CHECKS_FAILED


def test_run_compare_with_the_repository_reference_and_junit(tmp_path, capsys):
    """The committed reference of hover_disturbed matches a fresh run (make references after an
    intended change); with the gain changed the comparison fails the run with exit 4."""
    out, junit = tmp_path / "run", tmp_path / "junit.xml"
    assert main(["run", str(HOVER), "--out", str(out), "--compare", str(REFERENCES), "--junit", str(junit)]) == EXIT_OK
    assert json.loads((out / "compare" / "compare.json").read_text())["verdict"] == "pass"
    import xml.etree.ElementTree as ET

    names = [c.get("name") for c in ET.parse(junit).getroot().iter("testcase")]
    assert "compare plant.z" in names and "simulation" in names
    capsys.readouterr()
    code = main(["run", str(HOVER), "--out", str(tmp_path / "gain"), "--compare", str(REFERENCES),
                 "--set", "ctrl.k1[1]=6.12"])
    assert code == EXIT_CHECKS_FAILED
    assert "FAIL    compare plant.phi" in capsys.readouterr().out


def test_bad_compare_input_exits_2(tmp_path, capsys):
    good = tmp_path / "a.csv"
    pd.DataFrame({"time": [0.0, 1.0], "x": [0.0, 1.0]}).to_csv(good, index=False)
    no_time = tmp_path / "b.csv"
    pd.DataFrame({"t": [0.0, 1.0]}).to_csv(no_time, index=False)
    assert main(["compare", str(good), str(tmp_path / "missing.csv")]) == EXIT_BAD_INPUT
    assert "missing.csv: no such file" in capsys.readouterr().err
    assert main(["compare", str(good), str(no_time)]) == EXIT_BAD_INPUT
    assert "b.csv: no 'time' column" in capsys.readouterr().err
    assert main(["compare", str(good), str(good), "--signals", "y"]) == EXIT_BAD_INPUT
    assert "--signals: 'y' is not a signal of" in capsys.readouterr().err
    assert main(["compare", str(good), str(good), "--rtol", "-1"]) == EXIT_BAD_INPUT
    out = tmp_path / "never"
    assert main(["run", str(HOVER), "--out", str(out), "--compare", str(tmp_path / "nowhere")]) == EXIT_BAD_INPUT
    assert "--compare" in capsys.readouterr().err and not out.exists()


def test_write_reference_is_small_and_deterministic(tmp_path):
    scenario = load_scenario(HOVER).with_overrides(["run.stop_time=4"])
    a, b = (write_reference(scenario, tmp_path / d, ["plant.z", "plant.phi"]) for d in "ab")
    assert a.name == "hover_disturbed.csv.gz" and a.read_bytes() == b.read_bytes()
    frame = pd.read_csv(a)
    assert list(frame.columns) == ["time", "plant.z", "plant.phi"] and len(frame) < 4001 / 4
    assert frame["plant.z"].notna().sum() < frame["plant.phi"].notna().sum()  # each signal its own rows


def test_the_repository_keeps_a_small_reference_for_every_run():
    """make references writes one per scenario and variant (Makefile's REFERENCE_EXCLUDE aside)."""
    expected = {name for toml in (ROOT / "scenarios").glob("*.toml") for name, _, _ in runs(load_scenario(toml))}
    expected -= {"hover_disturbed.lambda_below_dmax"}
    kept = {p.name.removesuffix(".csv.gz"): p for p in REFERENCES.glob("*.csv.gz")}
    assert set(kept) == expected
    assert sum(p.stat().st_size for p in kept.values()) < 400_000  # 19 runs, both vehicles
