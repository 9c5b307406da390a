"""The robustness campaign of the report: Case 2 under sampled disturbances, misoperation and wind.

Each sample runs with SMC, PID and FLC (``scenarios/case2_landing.toml``'s ``[sweep]``);
for each sample, each ordering (O) claim of Case 2 is judged from the three rows
with the rule of :mod:`reproduction.claims`, on the per-run quantities of
:mod:`reproduction.run_metrics`.  A sample in which a run the claim needs did
not complete counts against the claim.  The report gives, per claim, the share
of samples in which it holds with a 95 % Wilson interval, and the distribution
of the peak attitude error per controller.
"""

from __future__ import annotations

import html
import json
import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pyharness.scenario import load_scenario  # noqa: E402
from pyharness.sweep import sweep  # noqa: E402
from reproduction.claims import AXES  # noqa: E402

__all__ = ["CASE2_O_CLAIMS", "CampaignClaim", "judge_samples", "run_campaign", "summarize", "wilson"]

SCENARIO = "case2_landing"
CONTROLLERS = ("pid", "flc", "smc")


@dataclass(frozen=True)
class CampaignClaim:
    id: str
    text: str
    rule: str
    needs: tuple[str, ...]  # the runs of a sample the rule reads
    holds: Callable[[dict[str, dict]], bool]  # rows of one sample by run label -> verdict


def _c11(r):
    return all(r["pid"][f"c12_peak_{a}_deg"] > r["flc"][f"c12_peak_{a}_deg"] > r["smc"][f"c12_peak_{a}_deg"]
               for a in AXES)


def _c13(r):
    return all(r["smc"][m] <= min(r["pid"][m], r["flc"][m])
               for m in ("c13_overshoot_deg", "c13_residual_deg", "c13_hf_fraction"))


def _c23(r):
    return all(r["pid"][f"c23_rms_{a}"] > r["smc"][f"c23_rms_{a}"] and r["flc"][f"c23_rms_{a}"] > r["smc"][f"c23_rms_{a}"]
               for a in ("z", *AXES))


CASE2_O_CLAIMS = (
    CampaignClaim("C8", "Then level flight, hover, landing at the target (V.3)",
                  "SMC lands within 0.3 m of the target, z < 5 cm, no overturn", ("smc",),
                  lambda r: bool(r["smc"]["c8_lands"])),
    CampaignClaim("C9", "PID fluctuates, worst in 11 < t < 13 s (V.3)",
                  "PID error RMS larger inside the window than outside it (airborne)", ("pid",),
                  lambda r: r["pid"]["c9_rms_inside_deg"] > r["pid"]["c9_rms_outside_deg"]),
    CampaignClaim("C11", "FLC removes the violent fluctuation, a small one remains (V.3)",
                  "peak |eta| about ALCGP's firing (-0.5 to +1.5 s): PID > FLC > SMC on each axis",
                  CONTROLLERS, _c11),
    CampaignClaim("C13", "SMC: no oscillation, no steady-state error, no chattering (V.3)",
                  "SMC least overshoot, residual error and >20 Hz control energy of the three", CONTROLLERS, _c13),
    CampaignClaim("C14", "Disturbance-caused error almost eliminated by FLC and SMC (V.3)",
                  "attitude RMS airborne, outside the 2 s after reference changes: PID > 2 x FLC and FLC >= SMC",
                  CONTROLLERS, lambda r: r["pid"]["c14_rms_deg"] > 2 * r["flc"]["c14_rms_deg"]
                  and r["flc"]["c14_rms_deg"] >= r["smc"]["c14_rms_deg"]),
    CampaignClaim("C23", "PID and FLC oscillate more in z, phi, theta, psi (V.5)",
                  "error RMS (C14's mask) PID > SMC and FLC > SMC on each channel", CONTROLLERS, _c23),
)


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a proportion k/n (95 % by default); (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def judge_samples(table: pd.DataFrame, claims=CASE2_O_CLAIMS) -> pd.DataFrame:
    """One row per sample, one Boolean column per claim."""
    verdicts = []
    for sample, rows in table.groupby("sample", sort=True):
        by_run = {r["run"]: r for r in rows.to_dict("records")}
        verdict = {"sample": sample}
        for claim in claims:
            usable = all(run in by_run and bool(by_run[run]["ok"]) for run in claim.needs)
            verdict[claim.id] = bool(usable and claim.holds(by_run))
        verdicts.append(verdict)
    return pd.DataFrame(verdicts)


def summarize(verdicts: pd.DataFrame, claims=CASE2_O_CLAIMS) -> list[dict]:
    summary = []
    n = len(verdicts)
    for claim in claims:
        k = int(verdicts[claim.id].sum()) if n else 0
        low, high = wilson(k, n)
        summary.append({"id": claim.id, "text": claim.text, "rule": claim.rule, "holds": k, "samples": n,
                        "fraction": k / n if n else math.nan, "ci95": [low, high]})
    return summary


def draw_peak_errors(table: pd.DataFrame, out: Path) -> Path:
    """Histograms of the peak attitude error (t > 1 s) per controller, on a log axis."""
    fig, ax = plt.subplots(figsize=(8, 4))
    values = {c: table.loc[(table["run"] == c) & table["ok"], "peak_attitude_error_deg"].dropna().to_numpy()
              for c in CONTROLLERS}
    every = np.concatenate([v for v in values.values() if v.size] or [np.array([1.0])])
    every = every[every > 0]
    edges = np.geomspace(max(every.min(), 1e-3) / 1.2, every.max() * 1.2, 30) if every.size else 30
    for c, v in values.items():
        ax.hist(v[v > 0], bins=edges, histtype="step", lw=1.5, label=f"{c.upper()} (n = {v.size}, "
                f"median {np.median(v) if v.size else math.nan:.2f} deg)")
    ax.set_xscale("log")
    ax.set_xlabel("peak attitude error max |eta_d - eta| over t > 1 s [deg]")
    ax.set_ylabel("samples")
    ax.set_title("Case 2 campaign: peak attitude error per controller")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    path = out / "campaign_peak_attitude_error.png"
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def _html(summary: list[dict], table: pd.DataFrame, seed: int, wall: float) -> str:
    rows = "\n".join(
        f"<tr><td>{s['id']}</td><td>{html.escape(s['text'])}</td><td>{html.escape(s['rule'])}</td>"
        f"<td>{s['holds']}/{s['samples']}</td><td>{100 * s['fraction']:.0f} %</td>"
        f"<td>{100 * s['ci95'][0]:.0f}-{100 * s['ci95'][1]:.0f} %</td></tr>" for s in summary)
    samples = table["sample"].nunique()
    failed = int((~table["ok"]).sum())
    groups = ", ".join(f"{g} in {int(table.drop_duplicates('sample')[g].sum())}"
                       for g in ("misoperation", "wind") if g in table)
    return f"""<h2>Robustness campaign: Case 2 under sampled disturbances</h2>
<p>{samples} samples (seed {seed}) of <code>scenarios/case2_landing.toml</code>'s <code>[sweep]</code>, each
run with PID, FLC and SMC over the full 32 s: per channel two sinusoids with amplitudes in [1.5, 8] and
frequencies in [0.02&pi;, 2.5&pi;] rad/s (log-uniform), random phases; a misoperation pulse and wind
in some samples ({groups}). {failed} of {len(table)} runs did not complete; such a sample counts against
every claim that needs the run. Fraction of samples in which each ordering claim of Case 2 holds, with
the 95 % Wilson interval ({wall:.0f} s on dask; <code>make report SWEEP_SAMPLES=200</code> for more):</p>
<table><tr><th>id</th><th>claim</th><th>rule (per sample)</th><th>holds</th><th>fraction</th><th>95 % CI</th></tr>
{rows}</table>"""


def run_campaign(scenarios: Path, results: Path, report: Path, samples: int, seed: int = 0,
                 workers: int | None = None, scheduler: str | None = None, log=print) -> tuple[str, list[Path]]:
    """Run the Case 2 campaign fresh into ``results/campaign_case2_landing``; the report's section
    (HTML) and figures; ``report/campaign.json`` holds the fractions."""
    import time

    scenario = load_scenario(scenarios / f"{SCENARIO}.toml")
    out = results / f"campaign_{SCENARIO}"
    shutil.rmtree(out, ignore_errors=True)  # the report's numbers come from runs made for it
    began = time.perf_counter()
    table = sweep(scenario, samples, seed, out, scheduler=scheduler, workers=workers, log=log)
    wall = time.perf_counter() - began
    verdicts = judge_samples(table)
    summary = summarize(verdicts)
    report.mkdir(parents=True, exist_ok=True)
    (report / "campaign.json").write_text(json.dumps(
        {"scenario": SCENARIO, "samples": samples, "seed": seed, "wall_s": wall, "claims": summary,
         "runs_not_completed": int((~table["ok"]).sum())}, indent=2) + "\n")
    for s in summary:
        log(f"{s['id']:>4} holds in {s['holds']}/{s['samples']} samples "
            f"(95 % CI {100 * s['ci95'][0]:.0f}-{100 * s['ci95'][1]:.0f} %)")
    return _html(summary, table, seed, wall), [draw_peak_errors(table, report)]
