"""The shipped gains are the tuner's output (issue 15): reproduction.shipped_gains against tuned/."""

from __future__ import annotations

import json
import shutil

import pytest

from pyharness.errors import InputError
from reproduction.shipped_gains import RTOL, compare, rounded, tuned_scenarios
from tests.conftest import ROOT

TUNED = ROOT / "tuned"


def test_every_vehicle_has_a_tuning_scenario():
    names = {s.name for s in tuned_scenarios(ROOT / "scenarios")}
    assert {"case2_landing", "case2_landing_consistent"} <= names


def test_the_shipped_gains_are_the_recorded_tuning(hexlow_scenarios):
    rows = [r for s in tuned_scenarios(hexlow_scenarios) for r in compare(s, TUNED)]
    assert {(r["scenario"], r["controller"]) for r in rows} >= {
        (v, c) for v in ("case2_landing", "case2_landing_consistent") for c in ("smc", "pid", "flc")}
    assert [r for r in rows if not r["agree"]] == []


def test_the_recorded_tuning_says_how_it_was_made():
    for path in sorted(TUNED.glob("*/*/tuned.json")):
        held = json.loads(path.read_text())
        for key in ("scenario", "controller", "seed", "samples", "budget", "cost", "start_cost", "converged",
                    "wall_time_s"):
            assert key in held, f"{path}: {key}"
        assert held["cost"] <= held["start_cost"], path


def test_a_shipped_value_that_is_not_the_tuners_is_found(hexlow_scenarios, tmp_path):
    scenario = next(s for s in tuned_scenarios(hexlow_scenarios) if s.name == "case2_landing")
    copy = tmp_path / "tuned"
    shutil.copytree(TUNED / scenario.name, copy / scenario.name)
    path = copy / scenario.name / "pid" / "tuned.json"
    held = json.loads(path.read_text())
    held["knob_values"]["ctrl.pAtt"] *= 1 + 4 * RTOL
    path.write_text(json.dumps(held))
    wrong = [r for r in compare(scenario, copy) if not r["agree"]]
    assert [(r["controller"], r["knob"]) for r in wrong] == [("pid", "ctrl.pAtt")]
    path.unlink()
    with pytest.raises(InputError, match="pid/tuned.json.*make tune"):
        compare(scenario, copy)


def test_values_are_shipped_to_four_significant_digits():
    assert rounded(111.69407575466477) == 111.7 and rounded(0.017226765907) == 0.01723


@pytest.mark.parametrize("tuned, require, code", [(True, True, 0), (False, False, 0), (False, True, 1)])
def test_require_refuses_gains_a_one_knob_change_beats(monkeypatch, capsys, tuned, require, code):
    """make tune's held-out check: --require exits 1 (ship nothing) when a controller is not tuned."""
    import reproduction.one_knob as one_knob

    monkeypatch.setattr(one_knob, "load_scenario", lambda path: None)
    monkeypatch.setattr(one_knob, "one_knob_check", lambda *a, **k: {
        "samples": 12, "seed": 1, "controllers": {"smc": {"tuned": tuned}, "pid": {"tuned": True}}})
    argv = ["--scheduler", "tcp://nowhere:1"] + (["--require"] if require else [])
    assert one_knob.main(argv) == code
    verdict = capsys.readouterr().out.splitlines()[-1]
    assert verdict.startswith("held-out check (12 samples, seed 1): ")
    assert ("NOT TUNED: smc" in verdict) == (not tuned)
