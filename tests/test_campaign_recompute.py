"""The report's campaign verdicts, recomputed independently from its ``results.csv``, per vehicle.

For each vehicle (Case 2 with Table 1 as printed, and on the physically consistent vehicle) the
report's campaign (:func:`reproduction.campaign.run_campaign`, what ``make report`` runs) is run on
samples of a seed that neither the tuning (``[tune] seed``) nor the report (that + 1) uses: disturbance
draws the project never tuned or judged on.  Then this file reads the campaign's ``results.csv``
with the csv module and judges every ordering claim of Case 2 with its own code, written from the
claims' definitions in docs/paper-notes.md and docs/campaigns.md (it does not import
reproduction.orderings or reproduction.campaign's judging): per sample, the rule on the rows of the
runs it needs, false if one of them did not complete or has no value for what the rule reads; over the
samples, the 95 % Wilson score interval and the verdict (holds above 75 %, does not hold below 25 %,
depends otherwise, not applicable when no sample could be measured).  Each must equal what the report
wrote into ``campaign.json`` for that table, sample by sample and claim by claim.

Claims need whole runs (ALCGP fires near 11.5 s, the landing is at 27 s), so the runs are never
shortened: the default tier recomputes a small campaign (the consistent vehicle at 2 ms is cheap, the
Table 1 vehicle at 0.1 ms is not: one sample), the slow tier 20 samples of each.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from pyharness.scenario import load_scenario

#: the seed of the recomputation's samples: [tune] seed + 2 (the tuning draws + 0, the report + 1)
OFFSET = 2
AXES = ("phi", "theta", "psi")
Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def _value(text: str) -> float:
    """A number of results.csv (empty: not measured)."""
    return math.nan if text in ("", "nan", "NaN") else float(text)


def _true(text: str) -> bool:
    return text.strip().lower() in ("true", "1", "1.0")


def read_samples(path: Path) -> dict[int, dict[str, dict[str, str]]]:
    """results.csv as {sample: {run label: row}}."""
    samples: dict[int, dict[str, dict[str, str]]] = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            samples.setdefault(int(row["sample"]), {})[row["run"]] = row
    return samples


# -- the claims, from their definitions (docs/paper-notes.md, "Definitions chosen") ---------------
# Each: the runs it needs, the columns it reads in each, and the ordering on those numbers.

def _c8(v):  # the SMC lands within 0.3 m of the target, below 5 cm, without overturning
    return v["smc"]["c8_miss_m"] < 0.3 and v["smc"]["c8_final_z_m"] < 0.05 and v["smc"]["c8_overturned"] == 0


def _c9(v):  # the PID's attitude error RMS is larger about its ALCGP firing than elsewhere airborne
    return v["pid"]["c9_rms_inside_deg"] > v["pid"]["c9_rms_outside_deg"]


def _c11(v):  # peak attitude about each run's ALCGP firing: PID > FLC > SMC, roll, pitch and yaw
    return all(v["pid"][f"c12_peak_{a}_deg"] > v["flc"][f"c12_peak_{a}_deg"] > v["smc"][f"c12_peak_{a}_deg"]
               for a in AXES)


C13 = ("c13_overshoot_deg", "c13_residual_deg", "c13_hf_fraction")


def _c13(v):  # the SMC has the least overshoot, residual and >20 Hz share of the three (ties allowed)
    return all(v["smc"][m] <= v["pid"][m] and v["smc"][m] <= v["flc"][m] for m in C13)


def _c14(v):  # attitude RMS outside the events: PID more than twice the FLC's, FLC at least the SMC's
    return v["pid"]["c14_rms_deg"] > 2 * v["flc"]["c14_rms_deg"] and v["flc"]["c14_rms_deg"] >= v["smc"]["c14_rms_deg"]


C23 = ("z", *AXES)


def _c23(v):  # error RMS (C14's mask) of z, phi, theta, psi: PID and FLC each above the SMC
    return all(v["pid"][f"c23_rms_{c}"] > v["smc"][f"c23_rms_{c}"] < v["flc"][f"c23_rms_{c}"] for c in C23)


PAPER = ("pid", "flc", "smc")
CLAIMS = {
    "C8": (("smc",), ("c8_miss_m", "c8_final_z_m", "c8_overturned"), _c8),
    "C9": (("pid",), ("c9_rms_inside_deg", "c9_rms_outside_deg"), _c9),
    "C11": (PAPER, tuple(f"c12_peak_{a}_deg" for a in AXES), _c11),
    "C13": (PAPER, C13, _c13),
    "C14": (PAPER, ("c14_rms_deg",), _c14),
    "C23": (PAPER, tuple(f"c23_rms_{c}" for c in C23), _c23),
}


def judge_sample(cid: str, runs: dict[str, dict[str, str]]) -> tuple[bool, bool]:
    """(holds, measured) of claim ``cid`` on one sample: measured when every run it needs
    completed and has a value for every column the rule reads."""
    needs, columns, rule = CLAIMS[cid]
    if not all(c in runs and runs[c]["status"] == "completed" for c in needs):
        return False, True  # a run that did not complete counts against the claim
    values = {c: {k: (float(_true(runs[c][k])) if k == "c8_overturned" else _value(runs[c][k])) for k in columns}
              for c in needs}
    if any(math.isnan(x) for v in values.values() for x in v.values()):
        return False, False
    return bool(rule(values)), True


def wilson(k: int, n: int) -> tuple[float, float]:
    """The Wilson score interval (Wilson 1927): the p for which |k/n - p| <= z sqrt(p (1 - p) / n)."""
    if n == 0:
        return 0.0, 1.0
    # the roots of (1 + z^2/n) p^2 - (2 k/n + z^2/n) p + (k/n)^2 = 0
    a, b, c = 1 + Z95 ** 2 / n, -(2 * k / n + Z95 ** 2 / n), (k / n) ** 2
    root = math.sqrt(max(b * b - 4 * a * c, 0.0))
    return max(0.0, (-b - root) / (2 * a)), min(1.0, (-b + root) / (2 * a))


def recompute(results_csv: Path) -> dict[str, dict]:
    samples = read_samples(results_csv)
    out = {}
    for cid in CLAIMS:
        judged = [judge_sample(cid, runs) for _, runs in sorted(samples.items())]
        n, k = len(judged), sum(h for h, _ in judged)
        low, high = wilson(k, n)
        if n and not any(m for _, m in judged):
            verdict = "not applicable"
        else:
            verdict = "holds" if low > 0.75 else "does not hold" if high < 0.25 else "depends"
        out[cid] = {"holds": k, "samples": n, "ci95": [low, high], "verdict": verdict,
                    "per_sample": [h for h, _ in judged]}
    return out


def _campaign(scenarios: Path, scenario: str, samples: int, tmp: Path) -> tuple[Path, dict, int]:
    """The report's campaign of ``scenario`` on the recomputation's seed: its results.csv and campaign.json."""
    from reproduction.campaign import VEHICLES, held_out_seed, run_campaign

    s = load_scenario(scenarios / f"{scenario}.toml")
    seed = s.tune["seed"] + OFFSET
    assert seed not in (s.tune["seed"], held_out_seed(s, None))  # neither the tuning's nor the report's
    vehicle = [v for v in VEHICLES if v[0] == scenario]
    run_campaign(scenarios, tmp / "results", tmp / "report", samples, seed=seed, log=lambda _: None,
                 vehicles=tuple(vehicle))
    report = json.loads((tmp / "report" / "campaign.json").read_text())["vehicles"][scenario]
    return tmp / "results" / f"campaign_{scenario}" / "results.csv", report, seed


def _check(results_csv: Path, report: dict, samples: int) -> dict:
    import pandas as pd

    from reproduction.campaign import judge_samples

    mine = recompute(results_csv)
    theirs = {c["id"]: c for c in report["claims"]}
    assert set(theirs) == set(CLAIMS)
    for cid, m in mine.items():
        t = theirs[cid]
        assert (m["holds"], m["samples"], m["verdict"]) == (t["holds"], t["samples"], t["verdict"]), (cid, m, t)
        assert m["ci95"] == pytest.approx(t["ci95"], abs=1e-12), cid
        assert m["samples"] == samples
    # sample by sample: the report's rules on the same table (read back from results.csv)
    per_sample = judge_samples(pd.read_csv(results_csv).assign(ok=lambda t: t["ok"].astype(bool)))
    for cid, m in mine.items():
        assert per_sample[cid].astype(bool).tolist() == m["per_sample"], cid
    return mine


def test_the_recomputation_fails_on_a_changed_table(tmp_path):
    """Not vacuous: the independent rules see a change of one number."""
    rows = [{"sample": 0, "run": c, "status": "completed", "c8_miss_m": "0.1", "c8_final_z_m": "0.01",
             "c8_overturned": "False", "c9_rms_inside_deg": "2", "c9_rms_outside_deg": "1",
             **{f"c12_peak_{a}_deg": str(s) for a in AXES}, **{m: str(s) for m in C13}, "c14_rms_deg": str(s),
             **{f"c23_rms_{ch}": str(s) for ch in C23}} for c, s in (("smc", 1.0), ("flc", 2.0), ("pid", 5.0))]
    path = tmp_path / "results.csv"

    def write(rows):
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        return {cid: r["holds"] for cid, r in recompute(path).items()}

    assert write(rows) == {cid: 1 for cid in CLAIMS}
    rows[0]["c8_miss_m"], rows[1]["c12_peak_theta_deg"], rows[2]["c14_rms_deg"] = "0.4", "0.5", "3"
    rows[0]["c13_hf_fraction"], rows[1]["c23_rms_psi"], rows[2]["c9_rms_inside_deg"] = "9", "", "0.5"
    assert write(rows) == {cid: 0 for cid in CLAIMS}
    assert wilson(0, 20)[1] == pytest.approx(0.1611, abs=1e-4)
    assert wilson(200, 200)[0] == pytest.approx(0.9812, abs=1e-4)


#: per vehicle, the samples of the default tier's recomputation (full runs): the consistent vehicle's
#: runs take about 1 s, the Table 1 vehicle's about 10 s
SMALL = {"case2_landing_consistent": 3, "case2_landing": 1}


@pytest.mark.parametrize("scenario", list(SMALL))
def test_verdicts_recomputed_from_results_csv(hexlow_scenarios, tmp_path, scenario):
    results_csv, report, _ = _campaign(hexlow_scenarios, scenario, SMALL[scenario], tmp_path)
    _check(results_csv, report, SMALL[scenario])


@pytest.mark.slow
@pytest.mark.parametrize("scenario", list(SMALL))
def test_verdicts_of_20_samples_recomputed_from_results_csv(hexlow_scenarios, tmp_path, scenario):
    results_csv, report, _ = _campaign(hexlow_scenarios, scenario, 20, tmp_path)
    _check(results_csv, report, 20)
