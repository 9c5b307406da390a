"""Declared checks (``[checks]``, pyharness.checks): every check type on known signals, bad
declarations rejected before the run naming the field, a broken controller failing with exit 4."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from pyharness.checks import evaluate_checks, parse_checks
from pyharness.cli import _Progress, main
from pyharness.errors import EXIT_BAD_INPUT, EXIT_CHECKS_FAILED, EXIT_OK, InputError
from pyharness.scenario import ErrorMetric, load_scenario
from tests.conftest import ROOT, absolute_paths

SCENARIO = ROOT / "scenarios" / "hover_disturbed.toml"
ERRORS = {"e": ErrorMetric("a.d", "a.x")}

# t = 0..10 s every 0.1 s: x = t (a ramp), d = 2 t (so e = d - x = t), flag true from 6 s, z falls
T = np.round(np.arange(0.0, 10.05, 0.1), 10)
FRAME = pd.DataFrame({"time": T, "a.x": T, "a.d": 2 * T, "a.flag": (T >= 6.0).astype(float),
                      "a.y": np.full_like(T, 4.0), "a.z": 10.0 - T})
METRICS = {"wall_time_s": 0.5, "errors": {"e": {"rms": 0.25, "max_abs": None}}}


def judge(spec: dict, variant=None, frame=FRAME):
    checks = parse_checks({"c": spec}, "s.toml", ERRORS, ["v1"])
    results = evaluate_checks(checks, frame, METRICS, ERRORS, variant)
    return results[0] if results else None


# -- every check type, on a frame whose answers are known ------------------------------------------

def test_never_true_flag():
    r = judge({"signal": "a.flag", "never": True})
    assert (r.status, r.time) == ("fail", 6.0) and "t = 6 s" in r.message
    assert judge({"signal": "a.flag", "never": True, "to": 5.0}).status == "pass"


def test_ever_true_flag():
    r = judge({"signal": "a.flag", "ever": True})
    assert (r.status, r.time) == ("pass", 6.0)
    assert judge({"signal": "a.flag", "ever": True, "to": 5.5}).status == "fail"


def test_bounds_at_all_times_report_the_worst_sample_and_its_time():
    r = judge({"signal": "a.x", "min": 0.0, "max": 7.5})
    assert r.status == "fail" and r.value == 10.0 and r.time == 10.0
    assert "above max 7.5" in r.message and "outside from t = 7.6 s, 25 samples" in r.message
    ok = judge({"signal": "a.x", "min": -1.0, "max": 11.0})
    assert ok.status == "pass" and ok.message.endswith("in [0, 10]")
    low = judge({"signal": "a.x", "min": 2.0})
    assert (low.status, low.value, low.time) == ("fail", 0.0, 0.0) and "below min 2" in low.message


def test_bounds_in_a_time_window():
    assert judge({"signal": "a.x", "from": 2.0, "to": 7.0, "min": 2.0, "max": 7.0}).status == "pass"
    assert judge({"signal": "a.x", "from": 2.0, "to": 7.1, "min": 2.0, "max": 7.0}).status == "fail"


def test_window_from_an_event():
    # a.z = 10 - t falls below 3 at t = 7.1 (the first sample with z < 3); 0.5 s later: 7.6
    spec = {"signal": "a.x", "from": {"signal": "a.z", "below": 3.0, "delay": 0.5}, "min": 7.55}
    r = judge(spec)
    assert r.status == "pass" and r.value == pytest.approx(7.6)
    spec["min"] = 7.65
    assert judge(spec).status == "fail"


def test_event_that_never_happens_fails():
    r = judge({"signal": "a.x", "at": {"signal": "a.z", "below": -1.0}, "max": 100.0})
    assert r.status == "fail" and "never happened" in r.message


def test_value_at_an_event_after_a_time():
    # a.flag > 0.5 first after 7 s: at 7.0; the distance of (a.x, a.y) to (7, 0) there is 4
    r = judge({"distance": {"of": ["a.x", "a.y"], "to": [7.0, 0.0]},
               "at": {"signal": "a.flag", "above": 0.5, "after": 7.0}, "max": 4.01})
    assert r.status == "pass" and r.value == pytest.approx(4.0) and r.time == pytest.approx(7.0)


def test_distance_to_recorded_signals():
    """A target given as signals (the reference's, written once in the model): (a.x, a.y) to
    (a.d, a.z) = (2t, 10 - t) at t = 7: |(7, 4) - (14, 3)| = sqrt(50)."""
    r = judge({"distance": {"of": ["a.x", "a.y"], "to": ["a.d", "a.z"]},
               "at": {"signal": "a.flag", "above": 0.5, "after": 7.0}, "max": 7.1})
    assert r.status == "pass" and r.value == pytest.approx(50 ** 0.5) and "(a.d, a.z)" in r.criterion
    assert judge({"distance": {"of": ["a.x", "a.y"], "to": ["a.d", 3.0]},
                  "at": {"signal": "a.flag", "above": 0.5, "after": 7.0}, "max": 7.1}).value == pytest.approx(50 ** 0.5)


@pytest.mark.parametrize("measure, expected", [("max_abs", 10.0), ("max", 10.0), ("min", 0.0),
                                               ("final", 10.0), ("mean", 5.0)])
def test_measures_over_the_run(measure, expected):
    r = judge({"signal": "a.x", "measure": measure, "max": expected + 1e-9})
    assert r.status == "pass" and r.value == pytest.approx(expected)
    assert judge({"signal": "a.x", "measure": measure, "max": expected - 1e-6}).status == "fail"


def test_rms_limit():
    expected = math.sqrt(np.mean(T ** 2))
    r = judge({"signal": "a.x", "measure": "rms", "max": expected * 1.001})
    assert r.status == "pass" and r.value == pytest.approx(expected)
    assert judge({"signal": "a.x", "measure": "rms", "max": expected * 0.999}).status == "fail"


def test_error_is_desired_minus_actual():
    r = judge({"error": "e", "from": 4.0, "to": 5.0, "measure": "max_abs", "max": 5.0})
    assert r.status == "pass" and r.value == pytest.approx(5.0) and r.time == pytest.approx(5.0)


def test_final_value_at_the_end_and_at_a_time():
    assert judge({"signal": "a.x", "at": "end", "min": 9.99}).value == 10.0
    r = judge({"signal": "a.x", "at": 2.55, "max": 3.0})  # between samples: interpolated
    assert r.value == pytest.approx(2.55) and r.status == "pass"


def test_metric_limits():
    assert judge({"metric": "errors.e.rms", "max": 0.3}).status == "pass"
    r = judge({"metric": "wall_time_s", "max": 0.1})
    assert r.status == "fail" and r.value == 0.5 and "above max 0.1" in r.message
    assert judge({"metric": "errors.e.max_abs", "max": 1.0}).status == "skipped"


def test_nan_fails():
    frame = FRAME.assign(**{"a.x": np.where(T > 3.0, np.nan, T)})
    r = judge({"signal": "a.x", "max": 100.0}, frame=frame)
    assert r.status == "fail" and "NaN at t = 3.1 s" in r.message


def test_a_window_past_the_end_of_a_short_run_is_skipped():
    r = judge({"signal": "a.x", "from": 20.0, "max": 1.0})
    assert r.status == "skipped" and "not reached" in r.message
    assert judge({"signal": "a.x", "at": 20.0, "max": 1.0}).status == "skipped"


def test_variants_select_runs():
    spec = {"signal": "a.x", "max": 100.0, "variants": ["v1"]}
    assert judge(spec) is None and judge(spec, "v1").status == "pass"
    assert judge({**spec, "variants": ["base"]}).status == "pass"


# -- bad declarations ---------------------------------------------------------------------------------

@pytest.mark.parametrize("spec, field", [
    ({"signal": "a.x", "max": "high"}, r"checks\.c\.max: expected a number, got 'high'"),
    ({"signal": "a.x", "min": 2.0, "max": 1.0}, r"checks\.c: min 2\.0 is above max 1\.0"),
    ({"signal": "a.x", "from": 5.0, "to": 1.0, "max": 1.0}, r"checks\.c: from 5\.0 is not before to 1\.0"),
    ({"signal": "a.x"}, r"checks\.c: no criterion"),
    ({"signal": "a.x", "error": "e", "max": 1.0}, r"checks\.c: needs exactly one of"),
    ({"signal": "a.x", "maximum": 1.0}, r"checks\.c: unknown key 'maximum'"),
    ({"signal": "a.x", "measure": "median", "max": 1.0}, r"checks\.c\.measure: 'median' is not one of"),
    ({"metric": "errors.nope.rms", "max": 1.0}, r"checks\.c\.metric: 'errors\.nope\.rms': no error 'nope'"),
    ({"metric": "speed", "max": 1.0}, r"checks\.c\.metric: unknown metric 'speed'"),
    ({"error": "nope", "max": 1.0}, r"checks\.c\.error: 'nope' is not in \[metrics\.errors\]"),
    ({"signal": "a.x", "never": False}, r"checks\.c\.never: only 'never = true'"),
    ({"signal": "a.x", "never": True, "max": 1.0}, r"checks\.c: give one criterion"),
    ({"signal": "a.x", "at": {"signal": "a.z"}, "max": 1.0}, r"checks\.c\.at: an event needs exactly one of"),
    ({"signal": "a.x", "at": "start", "max": 1.0}, r"checks\.c\.at: expected a number, got 'start'"),
    ({"signal": "a.x", "max": 1.0, "variants": ["v2"]}, r"checks\.c\.variants: 'v2' is neither 'base' nor"),
    ({"distance": {"of": ["a.x"], "to": [1.0, 2.0]}, "max": 1.0}, r"checks\.c\.distance: 'of' and 'to'"),
])
def test_malformed_declarations_name_the_field(spec, field):
    with pytest.raises(InputError, match=field):
        parse_checks({"c": spec}, "s.toml", ERRORS, ["v1"])


def _scenario_with(tmp_path, checks: str, record: str = "") -> str:
    """hover_disturbed.toml with more checks (and record lines), its system given absolutely."""
    text = absolute_paths(SCENARIO.read_text(), ROOT / "fmus")
    text = text.replace('[record]\ninterval = 1e-3\n', f'[record]\ninterval = 1e-3\n{record}')
    path = tmp_path / "hover.toml"
    path.write_text(text + "\n" + checks)
    return str(path)


@pytest.mark.parametrize("checks, record, message", [
    ('[checks.bad]\nsignal = "plant.altitude"\nmax = 1.0\n', "",
     r"checks\.bad: signal 'plant\.altitude': no such variable in the system"),
    ('[checks.bad]\nsignal = "ctrl.U1"\nmax = 1.0\n', 'signals = ["plant.*", "planner.*"]\n',
     r"checks\.bad: signal 'ctrl\.U1': it is not recorded"),
    ('[checks.bad]\nsignal = "plant.x"\nat = { signal = "plant.height", below = 0.1 }\nmax = 1.0\n', "",
     r"checks\.bad: signal 'plant\.height'"),
    ('[checks.bad]\nmetric = "errors.psi.rms"\nmax = 1.0\n', "", r"checks\.bad\.metric: 'errors\.psi\.rms'"),
    ('[checks.bad]\nsignal = "plant.z"\nmax = [1.0]\n', "", r"checks\.bad\.max: expected a number"),
    ('[checks.bad]\nsignal = "plant.z"\nnever = true\n', "", r"checks\.bad\.never: 'plant\.z' is a Real"),
])
def test_bad_declarations_exit_2_before_the_run(tmp_path, capsys, checks, record, message):
    path = _scenario_with(tmp_path, checks, record)
    out = tmp_path / "out"
    assert main(["run", path, "--out", str(out), "--set", "run.stop_time=0.5"]) == EXIT_BAD_INPUT
    error = capsys.readouterr().err
    assert re.search(message, error) and "hover.toml" in error, error
    assert not out.exists()  # nothing ran
    assert main(["validate", path]) == EXIT_BAD_INPUT


# -- on the FMUs: a passing short run, and a broken controller gain -------------------------------------

def test_short_run_passes_and_skips_windows_it_does_not_reach(tmp_path, capsys):
    out = tmp_path / "ok"
    assert main(["run", str(SCENARIO), "--out", str(out), "--set", "run.stop_time=2"]) == EXIT_OK
    text = capsys.readouterr().out
    assert re.search(r"PASS +no_overturn .*\(\d+\.\d ms\)", text)
    assert re.search(r"SKIPPED +roll_error_hover .*not reached", text)
    report = json.loads((out / "checks.json").read_text())
    assert report["passed"] and report["variant"] is None
    assert {c["name"]: c["status"] for c in report["checks"]}["no_overturn"] == "pass"


def test_a_broken_controller_gain_fails_with_exit_4_naming_check_and_value(tmp_path, capsys):
    """lambda = 2 below the disturbance's 5.5 N m (Theorems 1-2): the vehicle overturns (at 2.27 s)."""
    out, junit = tmp_path / "broken", tmp_path / "junit.xml"
    code = main(["run", str(SCENARIO), "--out", str(out), "--set", "run.stop_time=3",
                 "--set", "ctrl.lambda[1]=2.0", "--junit", str(junit)])
    captured = capsys.readouterr()
    assert code == EXIT_CHECKS_FAILED
    line = next(x for x in captured.out.splitlines() if "no_overturn" in x)
    assert line.strip().startswith("FAIL") and re.search(r"plant\.overturned is true at t = 2\.\d+ s", line)
    assert "checks failed" in captured.err
    failed = [c for c in json.loads((out / "checks.json").read_text())["checks"] if c["status"] == "fail"]
    assert [c["name"] for c in failed] == ["no_overturn"] and 2 < failed[0]["time"] < 3
    case = ET.parse(junit).getroot().find("testsuite/testcase[@name='no_overturn']")
    assert case.get("classname") == "hover_disturbed"
    assert re.search(r"true at t = 2\.\d+ s", case.find("failure").get("message"))


def test_the_variant_label_selects_its_checks(tmp_path, capsys):
    out = tmp_path / "v"
    assert main(["run", str(SCENARIO), "--out", str(out), "--variant", "lambda_below_dmax",
                 "--set", "run.stop_time=3"]) == EXIT_OK
    report = json.loads((out / "checks.json").read_text())
    assert report["variant"] == "lambda_below_dmax"
    assert [(c["name"], c["status"]) for c in report["checks"]] == [("overturns_with_lambda_below_dmax", "pass")]


def test_every_scenario_declares_the_expected_checks():
    for toml in sorted((ROOT / "scenarios").glob("*.toml")):
        scenario = load_scenario(toml)
        names = set(scenario.checks)
        assert any(c.signal == "plant.overturned" for c in scenario.checks.values()), toml
        assert any(c.error in ("phi", "theta", "psi") for c in scenario.checks.values()), toml
        if "landing" in scenario.description or "landing" in toml.stem:
            assert any(c.distance for c in scenario.checks.values()), f"{toml}: no touchdown check ({names})"


def test_no_progress_bar_off_a_terminal():
    assert _Progress(quiet=False).quiet  # pytest captures stdout and stderr: not a terminal


def test_an_infinite_value_fails_and_is_written_as_null(tmp_path):
    from pyharness.verdict import write_checks

    frame = FRAME.assign(**{"a.x": np.where(T > 3.0, np.inf, T)})
    r = judge({"signal": "a.x", "measure": "max", "max": 100.0}, frame=frame)
    assert r.status == "fail" and r.value == math.inf
    write_checks(tmp_path / "checks.json", load_scenario(SCENARIO), None, [r])
    assert json.loads((tmp_path / "checks.json").read_text())["checks"][0]["value"] is None


def test_check_rejects_a_bad_signal_before_any_run(tmp_path, capsys):
    path = _scenario_with(tmp_path, '[checks.bad]\nsignal = "plant.altitude"\nmax = 1.0\n')
    out = tmp_path / "runs"
    assert main(["check", str(SCENARIO), path, "--out", str(out), "--jobs", "1",
                 "--set", "run.stop_time=0.5"]) == EXIT_BAD_INPUT
    assert "checks.bad: signal 'plant.altitude'" in capsys.readouterr().err
    assert not out.exists()  # not even the good scenario ran


@pytest.mark.parametrize("flag", ["--jobs", "--workers"])
def test_jobs_is_the_flag_and_workers_its_old_spelling(tmp_path, capsys, flag):
    import argparse

    from pyharness.cli import DeprecatedAlias

    path = _scenario_with(tmp_path, '[checks.bad]\nsignal = "plant.altitude"\nmax = 1.0\n')
    assert main(["check", path, "--out", str(tmp_path / "runs"), flag, "1"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert ("note: --workers is deprecated, write --jobs" in err) == (flag == "--workers"), err
    parser = argparse.ArgumentParser()
    parser.add_argument("--jobs", type=int)
    parser.add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias, instead="--jobs")
    assert parser.parse_args([flag, "3"]).jobs == 3 and "--workers" not in parser.format_help()
