"""The robustness campaign of the report: Case 2 under sampled disturbances, misoperation and wind.

Each sample runs with every controller the scenario flies (``scenarios/case2_landing.toml``'s
``[sweep]``; the controllers of ``controllers.toml``); for each sample, each ordering claim of
Case 2 is judged from the sample's rows with its rule in :mod:`reproduction.orderings` (the
report's claims use the same rules on the scenario's own runs).  A sample in which a run the claim
needs did not complete counts against the claim.

The samples are held out: drawn with another seed than the tuning's (``[tune] seed``), so no
verdict is judged on the samples the gains were tuned on.  Per claim the report gives the share of
samples in which it holds, its 95 % Wilson score interval (a binomial interval over the samples),
and a verdict: **holds** when the whole interval lies above 3/4, **does not hold** when it lies
below 1/4, **depends** otherwise (it holds under some disturbances and not under others, or the
campaign is too small to tell); and per controller the distribution of what the claims measure.
"""

from __future__ import annotations

import html
import json
import math
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pyharness.errors import InputError  # noqa: E402
from pyharness.scenario import load_scenario  # noqa: E402
from pyharness.sweep import sweep  # noqa: E402
from pyharness.tune import tuning_seed  # noqa: E402
from reproduction.orderings import ORDERINGS, Ordering, judge  # noqa: E402

__all__ = ["HOLDS_ABOVE", "NOT_BELOW", "held_out_seed", "judge_samples", "per_controller", "run_campaign",
           "summarize", "verdict", "wilson"]

SCENARIO = "case2_landing"
#: the verdict's thresholds on the 95 % interval of the share of samples in which a claim holds
HOLDS_ABOVE = 0.75
NOT_BELOW = 0.25
#: what the per-controller table shows of each run's row (column, label)
PER_CONTROLLER = (("c8_miss_m", "landing miss [m]"), ("c14_rms_deg", "attitude error RMS, C14's mask [deg]"),
                  ("c23_rms_z", "altitude error RMS, C14's mask [m]"),
                  ("peak_attitude_error_deg", "peak attitude error [deg]"))


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a proportion k/n (95 % by default); (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def verdict(low: float, high: float) -> str:
    """holds / does not hold / depends, from the 95 % interval of the share of samples."""
    if low > HOLDS_ABOVE:
        return "holds"
    if high < NOT_BELOW:
        return "does not hold"
    return "depends"


def held_out_seed(scenario, seed: int | None) -> int:
    """The campaign's seed: ``seed``, which must differ from the tuning's (``[tune] seed``);
    None: the tuning's + 1."""
    tuned = tuning_seed(scenario)
    if seed is None:
        return tuned + 1
    if seed == tuned:
        raise InputError(f"--sweep-seed {seed}: the seed the gains are tuned on ({scenario.path}: [tune] seed); "
                         "the claims are judged on held-out samples: choose another seed")
    return seed


def judge_samples(table: pd.DataFrame, claims: tuple[Ordering, ...] = ORDERINGS) -> pd.DataFrame:
    """One row per sample, one Boolean column per claim."""
    verdicts = []
    for sample, rows in table.groupby("sample", sort=True):
        by_run = {r["run"]: r for r in rows.to_dict("records")}
        ok = {run: bool(r["ok"]) for run, r in by_run.items()}
        row = {"sample": sample}
        for claim in claims:
            row[claim.id] = judge(claim, by_run, ok)
        verdicts.append(row)
    return pd.DataFrame(verdicts)


def summarize(verdicts: pd.DataFrame, claims: tuple[Ordering, ...] = ORDERINGS) -> list[dict]:
    summary = []
    n = len(verdicts)
    for claim in claims:
        k = int(verdicts[claim.id].sum()) if n else 0
        low, high = wilson(k, n)
        summary.append({"id": claim.id, "text": claim.text, "rule": claim.rule, "holds": k, "samples": n,
                        "fraction": k / n if n else math.nan, "ci95": [low, high], "verdict": verdict(low, high)})
    return summary


def per_controller(table: pd.DataFrame) -> list[dict]:
    """Per controller (every run label of the table): completed runs, landings (C8's rule) and
    the quartiles of :data:`PER_CONTROLLER`'s columns over the samples."""
    out = []
    for run in dict.fromkeys(table["run"]):
        rows = table[table["run"] == run]
        done = rows[rows["ok"].astype(bool)]
        entry = {"controller": run, "runs": len(rows), "completed": len(done),
                 "lands": int(done["c8_lands"].astype(bool).sum()) if "c8_lands" in done else 0}
        for column, _ in PER_CONTROLLER:
            values = done[column].dropna().to_numpy(dtype=float) if column in done else np.array([])
            entry[column] = [float(q) for q in np.quantile(values, (0.25, 0.5, 0.75))] if values.size else None
        out.append(entry)
    return out


def draw_peak_errors(table: pd.DataFrame, out: Path) -> Path:
    """Histograms of the peak attitude error (t > 1 s) per controller, on a log axis."""
    fig, ax = plt.subplots(figsize=(8, 4))
    values = {c: table.loc[(table["run"] == c) & table["ok"], "peak_attitude_error_deg"].dropna().to_numpy()
              for c in dict.fromkeys(table["run"])}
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


def _quartiles(q) -> str:
    return "-" if q is None else f"{q[1]:.3g} ({q[0]:.3g}-{q[2]:.3g})"


_VERDICT_CLASS = {"holds": "pass", "does not hold": "fail", "depends": "depends"}


def _html(summary: list[dict], controllers: list[dict], table: pd.DataFrame, seed: int, tuned_seed: int,
          wall: float) -> str:
    rows = "\n".join(
        f'<tr class="{_VERDICT_CLASS[s["verdict"]]}"><td>{s["id"]}</td>'
        f"<td>{html.escape(s['text'])}</td><td>{html.escape(s['rule'])}</td>"
        f"<td>{s['holds']}/{s['samples']}</td><td>{100 * s['fraction']:.0f} %</td>"
        f"<td>{100 * s['ci95'][0]:.0f}-{100 * s['ci95'][1]:.0f} %</td><td>{s['verdict']}</td></tr>" for s in summary)
    head = "".join(f"<th>{html.escape(label)}: median (quartiles)</th>" for _, label in PER_CONTROLLER)
    per = "\n".join(
        f"<tr><td>{html.escape(c['controller'])}</td><td>{c['completed']}/{c['runs']}</td><td>{c['lands']}</td>"
        + "".join(f"<td>{_quartiles(c[column])}</td>" for column, _ in PER_CONTROLLER) + "</tr>"
        for c in controllers)
    samples = table["sample"].nunique()
    failed = int((~table["ok"]).sum())
    groups = ", ".join(f"{g} in {int(table.drop_duplicates('sample')[g].sum())}"
                       for g in ("misoperation", "wind") if g in table)
    names = ", ".join(c["controller"].upper() for c in controllers)
    return f"""<h2>Robustness campaign: Case 2 under sampled disturbances</h2>
<p>{samples} samples (seed {seed}, held out: the gains' tuning draws seed {tuned_seed}) of
<code>scenarios/case2_landing.toml</code>'s <code>[sweep]</code>, each run with {names} over the
scenario's span: per channel two sinusoids with amplitudes in [0.75, 4] (channel peaks in the paper's
[1.5, 8]) and frequencies in [0.02&pi;, 2.5&pi;] rad/s (log-uniform), random phases; a misoperation
pulse and wind in some samples ({groups}). {failed} of {len(table)} runs did not complete; such a sample
counts against every claim that needs the run. For each of the paper's ordering conclusions on Case 2:
the share of samples in which it holds, its 95 % Wilson score interval (binomial, over the samples),
and the verdict: <b>holds</b> if the whole interval is above {100 * HOLDS_ABOVE:.0f} %, <b>does not
hold</b> if it is below {100 * NOT_BELOW:.0f} %, <b>depends</b> otherwise ({wall:.0f} s on dask;
<code>make report SWEEP_SAMPLES=200</code> for narrower intervals):</p>
<table><tr><th>id</th><th>claim</th><th>rule (per sample)</th><th>holds</th><th>fraction</th><th>95 % CI</th>
<th>verdict</th></tr>
{rows}</table>
<p>Per controller, over the samples (completed runs; landings by C8's rule):</p>
<table><tr><th>controller</th><th>completed</th><th>lands</th>{head}</tr>
{per}</table>"""


def run_campaign(scenarios: Path, results: Path, report: Path, samples: int, seed: int | None = None,
                 workers: int | None = None, scheduler: str | None = None, log=print,
                 overrides: list[str] | None = None) -> tuple[str, list[Path]]:
    """Run the Case 2 campaign fresh into ``results/campaign_case2_landing`` on held-out samples
    (:func:`held_out_seed`); the report's section (HTML) and figures; ``report/campaign.json``
    holds the numbers.  ``overrides``: ``--set`` assignments (the tests shorten the runs)."""
    import time

    scenario = load_scenario(scenarios / f"{SCENARIO}.toml")
    seed = held_out_seed(scenario, seed)
    out = results / f"campaign_{SCENARIO}"
    shutil.rmtree(out, ignore_errors=True)  # the report's numbers come from runs made for it
    began = time.perf_counter()
    table = sweep(scenario.with_overrides(list(overrides or [])), samples, seed, out, scheduler=scheduler,
                  workers=workers, log=log, overrides=list(overrides or []))
    wall = time.perf_counter() - began
    summary = summarize(judge_samples(table))
    controllers = per_controller(table)
    report.mkdir(parents=True, exist_ok=True)
    (report / "campaign.json").write_text(json.dumps(
        {"scenario": SCENARIO, "samples": samples, "seed": seed, "tuning_seed": tuning_seed(scenario),
         "wall_s": wall, "interval": "95 % Wilson score interval over the samples",
         "verdict_thresholds": {"holds_above": HOLDS_ABOVE, "does_not_hold_below": NOT_BELOW},
         "claims": summary, "controllers": controllers,
         "runs_not_completed": int((~table["ok"]).sum())}, indent=2) + "\n")
    for s in summary:
        log(f"{s['id']:>4} holds in {s['holds']}/{s['samples']} samples "
            f"(95 % CI {100 * s['ci95'][0]:.0f}-{100 * s['ci95'][1]:.0f} %): {s['verdict']}")
    return _html(summary, controllers, table, seed, tuning_seed(scenario), wall), [draw_peak_errors(table, report)]
