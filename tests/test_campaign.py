"""The campaign's verdicts (reproduction.campaign on reproduction.run_metrics rows) are the claims'
(reproduction.claims on the runs themselves: both with the rules of reproduction.orderings), the
rules themselves on hand-made rows, the Wilson interval and the verdicts, the held-out seed, and
the slow 200-sample campaign."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from pyharness.results import RunResult
from pyharness.scenario import load_scenario
from pyharness.errors import InputError
from reproduction.campaign import (NOT_APPLICABLE, held_out_seed, judge_samples, summarize, unjudged, verdict,
                                   wilson)
from reproduction.claims import c8, c9, c11, c13, c14, c23
from reproduction.orderings import ORDERINGS, judge
from reproduction.run_metrics import case2_landing
from reproduction.runs import Run
from tests.conftest import ROOT

CLAIMS = {"C8": c8, "C9": c9, "C11": c11, "C13": c13, "C14": c14, "C23": c23}
KEYS = {"smc": "case2_landing", "pid": "case2_landing.pid", "flc": "case2_landing.flc"}


def _frame(rng: np.random.Generator, level: float, burst: float, landing: tuple[float, float]) -> pd.DataFrame:
    """A Case 2 record: attitude errors of RMS ``level`` plus a burst in 11-13 s (ALCGP fires at
    11 s), the reference's manoeuvres, an altitude
    error, noisy torque commands, a landing at ``landing``."""
    t = np.arange(0.0, 32.0 + 1e-9, 0.01)
    frame = {"time": t}
    in_window = (t >= 11.0) & (t < 13.0)
    for a in ("phi", "theta", "psi"):
        desired = 0.05 * np.sin(0.3 * t + rng.uniform(0, 6))
        frame[f"planner.{a}_d"] = desired
        error = level * rng.standard_normal(t.size) + burst * in_window * np.sin(20 * t)
        frame[f"plant.{a}"] = desired - error
    frame["planner.z_d"] = 5.0 - 5.0 * (t > 27)
    frame["plant.z"] = frame["planner.z_d"] - level * rng.standard_normal(t.size)
    frame["plant.z"][-1] = 0.0
    frame["plant.x"] = np.full(t.size, landing[0])
    frame["plant.y"] = np.full(t.size, landing[1])
    frame["planner.dh"] = 3.0 * in_window  # ALCGP fires at 11 s: its window is 10.5-12.5 s
    frame["planner.c_z"] = np.zeros(t.size)
    # the reference moves in 5-14 s and 22-27 s (the events the claims' windows start at)
    moving = ((t > 5) & (t < 14)) | ((t > 22) & (t < 27))
    for c in ("vx", "vy", "vz", "psi_dot"):
        frame[f"ref.{c}_ref"] = 0.3 * moving
    frame["ref.x_ref"], frame["ref.y_ref"] = np.full(t.size, 6.0), np.full(t.size, 5.0)
    frame["plant.overturned"] = np.zeros(t.size)
    for u in ("U2", "U3", "U4"):
        frame[f"ctrl.{u}"] = np.sin(2 * t) + level * rng.standard_normal(t.size)
    return pd.DataFrame(frame)


def _sample(seed: int):
    """Three synthetic runs of one sample (in half the seeds ordered PID > FLC > SMC), as runs
    for reproduction.claims and as rows of a campaign."""
    rng = np.random.default_rng(seed)
    scenario = load_scenario(ROOT / "scenarios" / "case2_landing.toml")
    levels, bursts = rng.uniform(0.001, 0.05, 3), rng.uniform(0.0, 0.2, 3)
    if rng.random() < 0.5:
        levels, bursts = np.sort(levels)[::-1], np.sort(bursts)[::-1]
    runs, rows = {}, []
    for (label, key), level, burst in zip((("pid", KEYS["pid"]), ("flc", KEYS["flc"]), ("smc", KEYS["smc"])),
                                          levels, bursts):
        frame = _frame(rng, level, burst, landing=(6.0 + rng.uniform(-0.4, 0.4), 5.0))
        ok = bool(rng.random() > 0.1)
        runs[key] = Run(key, scenario, frame, {}, ok, None if ok else "failed")
        result = RunResult(frame=frame, status="completed" if ok else "failed")
        rows.append({"sample": seed, "run": label, "ok": ok, **case2_landing(result, scenario)})
    return runs, judge_samples(pd.DataFrame(rows)).iloc[0]


SEEDS = range(16)


@pytest.mark.parametrize("seed", SEEDS)
def test_campaign_verdicts_are_the_claims_verdicts(seed):
    runs, verdicts = _sample(seed)
    for claim in ORDERINGS:
        expected = CLAIMS[claim.id](runs).passed
        if not all(runs[KEYS[r]].ok for r in claim.needs):
            assert not expected, claim.id  # both count a failed run against the claim
        assert verdicts[claim.id] == expected, claim.id


def test_the_synthetic_samples_exercise_both_verdicts():
    """The comparison above is not vacuous: over its seeds each claim both holds and fails."""
    verdicts = [_sample(seed)[1] for seed in SEEDS]
    seen = {c.id: {bool(v[c.id]) for v in verdicts} for c in ORDERINGS}
    assert all(v == {True, False} for v in seen.values()), seen


def test_wilson_interval():
    assert wilson(0, 0) == (0.0, 1.0)
    low, high = wilson(0, 20)
    assert low == 0.0 and high == pytest.approx(0.1611, abs=1e-4)
    low, high = wilson(10, 20)
    assert (low, high) == (pytest.approx(0.2993, abs=1e-4), pytest.approx(0.7007, abs=1e-4))
    low, high = wilson(200, 200)
    assert high == 1.0 and low == pytest.approx(0.9812, abs=1e-4)
    summary = summarize(pd.DataFrame({"sample": range(4), **{c.id: [True, False, True, True]
                                                             for c in ORDERINGS}}))
    assert [s["holds"] for s in summary] == [3] * len(ORDERINGS)
    assert all(math.isclose(s["fraction"], 0.75) for s in summary)


def _rows(**changes):
    """Rows of one flight in which every ordering holds, with ``changes`` ({label: {column: value}})."""
    base = {"c8_lands": True, "c9_rms_inside_deg": 2.0, "c9_rms_outside_deg": 1.0,
            **{f"c12_peak_{a}_deg": 1.0 for a in ("phi", "theta", "psi")},
            "c13_overshoot_deg": 1.0, "c13_residual_deg": 0.1, "c13_hf_fraction": 0.0, "c14_rms_deg": 0.1,
            **{f"c23_rms_{a}": 0.01 for a in ("z", "phi", "theta", "psi")}}
    scale = {"smc": 1.0, "flc": 2.0, "pid": 5.0}
    rows = {c: {k: (v * s if isinstance(v, float) and not k.startswith("c9") else v) for k, v in base.items()}
            for c, s in scale.items()}
    for label, values in changes.items():
        rows[label].update(values)
    return rows


@pytest.mark.parametrize("cid, change", [
    ("C8", {"smc": {"c8_lands": False}}),
    ("C9", {"pid": {"c9_rms_inside_deg": 0.5}}),
    ("C11", {"flc": {"c12_peak_theta_deg": 0.5}}),
    ("C13", {"smc": {"c13_hf_fraction": 0.1}}),
    ("C14", {"pid": {"c14_rms_deg": 0.3}}),
    ("C23", {"pid": {"c23_rms_z": 0.005}}),
    ("C23", {"flc": {"c23_rms_psi": float("nan")}}),
])
def test_each_ordering_rule_fails_on_its_own_counterexample(cid, change):
    ok = {c: True for c in ("smc", "pid", "flc")}
    rules = {o.id: o for o in ORDERINGS}
    assert all(judge(o, _rows(), ok) for o in ORDERINGS)
    assert not judge(rules[cid], _rows(**change), ok)
    others = [o.id for o in ORDERINGS if o.id != cid and not judge(o, _rows(**change), ok)]
    assert not others, others  # the change breaks its own claim only
    assert not judge(rules[cid], _rows(), {**ok, rules[cid].needs[0]: False})  # a failed run counts against


def _table(samples: int, **changes) -> pd.DataFrame:
    """A campaign table of ``samples`` flights in which every ordering holds, with ``changes``
    ({label: {column: value}}, ``ok`` among them) in every sample."""
    rows = _rows(**{c: {k: v for k, v in values.items() if k != "ok"} for c, values in changes.items()})
    return pd.DataFrame([{"sample": i, "run": c, "ok": changes.get(c, {}).get("ok", True), **rows[c]}
                         for i in range(samples) for c in ("smc", "pid", "flc")])


def test_a_claim_whose_window_never_occurs_is_not_applicable_with_the_reason():
    """No ALCGP firing in the PID's runs (its window's measures are NaN): C9 and C11 cannot be
    judged in any sample, so they are not applicable, and say why; the other claims are judged."""
    nan = float("nan")
    table = _table(20, pid={"c9_rms_inside_deg": nan, **{f"c12_peak_{a}_deg": nan for a in ("phi", "theta", "psi")}})
    summary = {s["id"]: s for s in summarize(judge_samples(table), reasons=unjudged(table))}
    for cid in ("C9", "C11"):
        assert summary[cid]["verdict"] == NOT_APPLICABLE and summary[cid]["holds"] == 0
        assert summary[cid]["not_judged"] == ["PID: ALCGP never fired (no window about its firing) "
                                              "(in 20 of 20 samples)"]
    assert all(summary[c]["verdict"] == "holds" and not summary[c]["not_judged"] for c in ("C8", "C13", "C14", "C23"))


def test_a_window_missing_in_some_samples_counts_against_the_claim_with_the_reason():
    unmeasured = _table(2, flc={"c13_residual_deg": float("nan")}).assign(sample=lambda t: t["sample"] + 3)
    table = pd.concat([_table(3), unmeasured])
    c13 = {s["id"]: s for s in summarize(judge_samples(table), reasons=unjudged(table))}["C13"]
    assert (c13["holds"], c13["samples"], c13["verdict"]) == (3, 5, "depends")
    assert c13["not_judged"] == ["FLC: no hover before the landing (the reference's last manoeuvre) "
                                 "(in 2 of 5 samples)"]


def test_a_run_that_did_not_complete_is_a_reason_not_a_missing_window():
    table = _table(20, flc={"ok": False, "c14_rms_deg": float("nan")})
    c14 = {s["id"]: s for s in summarize(judge_samples(table), reasons=unjudged(table))}["C14"]
    assert (c14["holds"], c14["verdict"]) == (0, "does not hold")
    assert c14["not_judged"] == ["the FLC run did not complete (in 20 of 20 samples)"]


def test_verdicts_from_the_interval():
    assert verdict(*wilson(20, 20)) == "holds" and verdict(*wilson(19, 20)) == "holds"
    assert verdict(*wilson(18, 20)) == "depends" and verdict(*wilson(10, 20)) == "depends"
    assert verdict(*wilson(0, 20)) == "does not hold" and verdict(*wilson(1, 20)) == "does not hold"
    assert verdict(*wilson(2, 20)) == "depends" and verdict(*wilson(0, 0)) == "depends"


def test_the_campaign_is_judged_on_held_out_samples():
    scenario = load_scenario(ROOT / "scenarios" / "case2_landing.toml")
    tuned = scenario.tune["seed"]
    assert held_out_seed(scenario, None) != tuned
    assert held_out_seed(scenario, tuned + 7) == tuned + 7
    with pytest.raises(InputError, match="held-out"):
        held_out_seed(scenario, tuned)


@pytest.mark.slow
def test_case2_campaign_of_200_samples(hexlow_scenarios, tmp_path):
    """The issue's campaign: 200 samples of Case 2 on each vehicle, every registered controller (and
    the consistent vehicle's noise variant), full runs, on a local cluster."""
    from reproduction.campaign import VEHICLES, run_campaign

    section, figures = run_campaign(hexlow_scenarios, tmp_path / "results", tmp_path / "report", 200)
    controllers = list(load_scenario(hexlow_scenarios / "case2_landing.toml").controller.fmus)  # the registry's
    for scenario, extra in (("case2_landing", []), ("case2_landing_consistent", ["noise"])):
        table = pd.read_parquet(tmp_path / "results" / f"campaign_{scenario}" / "results.parquet")
        assert len(table) == 200 * (len(controllers) + len(extra)) and table["sample"].nunique() == 200
        assert list(dict.fromkeys(table["run"])) == controllers + extra
        assert not (table["status"] == "error").any(), table.loc[table["status"] == "error", "error"].head().tolist()
    assert len(figures) == len(VEHICLES) and all(f.exists() for f in figures)
    assert "C11" in section and "Wilson" in section and "held out" in section
