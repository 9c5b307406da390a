"""The robustness campaign of the report: Case 2 under sampled disturbances, misoperation and wind,
on each vehicle.

The campaign is run once per vehicle (:data:`VEHICLES`): Case 2 with the Table 1 vehicle as printed
(``scenarios/case2_landing.toml``) and with the physically consistent one
(``scenarios/case2_landing_consistent.toml``, which extends it: the same ``[sweep]`` and ``[tune]``).
Each sample runs with every controller the scenario flies (its ``[sweep]``; the controllers of
``controllers.toml``); for each sample, each ordering claim of Case 2 is judged from the sample's
rows with its rule in :mod:`reproduction.orderings` (the report's claims use the same rules on the
scenario's own runs).  A sample in which a run the claim needs did not complete, or did not have the
window the claim measures in (e.g. ALCGP never fired), counts against the claim, and the report
says why; a claim that no sample could measure is *not applicable* on that vehicle.

The samples are held out: drawn with another seed than the tuning's (``[tune] seed``), so no
verdict is judged on the samples the gains were tuned on.  Per claim and vehicle the report gives
the share of samples in which it holds, its 95 % Wilson score interval (a binomial interval over
the samples), and a verdict: **holds** when the whole interval lies above 3/4, **does not hold**
when it lies below 1/4, **depends** otherwise (it holds under some disturbances and not under
others, or the campaign is too small to tell); and per controller the distribution of what the
claims measure.
"""

from __future__ import annotations

import html
import json
import math
import shutil
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from pyharness.errors import InputError  # noqa: E402
from pyharness.scenario import load_scenario  # noqa: E402
from pyharness.sweep import dask_client, sweep  # noqa: E402
from pyharness.tune import tuning_seed  # noqa: E402
from reproduction.orderings import ORDERINGS, Ordering, judge, missing  # noqa: E402
from reproduction.run_metrics import unmeasured  # noqa: E402

__all__ = ["HOLDS_ABOVE", "NOT_APPLICABLE", "NOT_BELOW", "VEHICLES", "Unjudged", "VehicleCampaign", "campaign_of",
           "held_out_seed", "judge_samples", "per_controller", "run_campaign", "summarize", "unjudged", "verdict",
           "wilson"]

#: the vehicles, each Case 2's scenario for it and the label the report gives it
VEHICLES = (("case2_landing", "Table 1 as printed"), ("case2_landing_consistent", "physically consistent"))
#: the verdict's thresholds on the 95 % interval of the share of samples in which a claim holds
HOLDS_ABOVE = 0.75
NOT_BELOW = 0.25
#: the verdict of a claim that no sample could measure (the window it needs never occurs)
NOT_APPLICABLE = "not applicable"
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


@dataclass
class Unjudged:
    """Why the samples of one claim could not be judged."""
    reasons: Counter  # reason -> samples (a sample counts once per reason)
    unmeasured: int = 0  # samples whose runs completed but did not measure what the rule reads


def unjudged(table: pd.DataFrame, claims: tuple[Ordering, ...] = ORDERINGS) -> dict[str, Unjudged]:
    """Per claim, why samples could not be judged: a run it needs that did not complete, or a
    quantity it reads that a completed run did not measure (:func:`reproduction.run_metrics.unmeasured`
    says which window was absent)."""
    out = {claim.id: Unjudged(Counter()) for claim in claims}
    for _, rows in table.groupby("sample", sort=True):
        by_run = {r["run"]: r for r in rows.to_dict("records")}
        for claim in claims:
            why = {f"the {c.upper()} run did not complete" for c in claim.needs
                   if not bool(by_run.get(c, {}).get("ok", False))}
            if not why:
                absent: dict[str, list[str]] = {}  # the window absent -> the runs without it
                for c, column in missing(claim, by_run):
                    runs = absent.setdefault(unmeasured(column), [])
                    runs += [] if c.upper() in runs else [c.upper()]
                why = {f"{', '.join(runs)}: {window}" for window, runs in absent.items()}
                out[claim.id].unmeasured += bool(why)
            out[claim.id].reasons.update(why)
    return out


def summarize(verdicts: pd.DataFrame, claims: tuple[Ordering, ...] = ORDERINGS,
              reasons: dict[str, Unjudged] | None = None) -> list[dict]:
    """Per claim: the samples in which it holds, the 95 % interval, the verdict; with ``reasons``
    (:func:`unjudged`) why samples could not be judged, and *not applicable* when no sample could
    be for want of a measurement (the window the claim needs never occurs on that vehicle)."""
    summary = []
    n = len(verdicts)
    for claim in claims:
        k = int(verdicts[claim.id].sum()) if n else 0
        low, high = wilson(k, n)
        why = (reasons or {}).get(claim.id, Unjudged(Counter()))
        summary.append({"id": claim.id, "text": claim.text, "rule": claim.rule, "holds": k, "samples": n,
                        "fraction": k / n if n else math.nan, "ci95": [low, high],
                        "verdict": NOT_APPLICABLE if n and why.unmeasured == n else verdict(low, high),
                        "not_judged": [f"{text} (in {count} of {n} samples)"
                                       for text, count in sorted(why.reasons.items())]})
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


def draw_peak_errors(table: pd.DataFrame, out: Path, scenario: str = "case2_landing",
                     vehicle: str = "Table 1 as printed") -> Path:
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
    ax.set_title(f"Case 2 campaign, {vehicle} vehicle: peak attitude error per controller")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    path = out / f"campaign_peak_attitude_error_{scenario}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def _quartiles(q) -> str:
    return "-" if q is None else f"{q[1]:.3g} ({q[0]:.3g}-{q[2]:.3g})"


_VERDICT_CLASS = {"holds": "pass", "does not hold": "fail", "depends": "depends", NOT_APPLICABLE: "na"}


@dataclass
class VehicleCampaign:
    """One vehicle's campaign: its table (one row per sample and run) and what the report shows."""
    scenario: str  # the scenario's name, e.g. case2_landing
    vehicle: str  # the label, e.g. "Table 1 as printed"
    path: Path  # the scenario file
    seed: int
    tuning_seed: int
    samples: int
    wall_s: float
    table: pd.DataFrame
    claims: list[dict]
    controllers: list[dict]

    def as_json(self) -> dict:
        return {"scenario": self.scenario, "vehicle": self.vehicle, "samples": self.samples, "seed": self.seed,
                "tuning_seed": self.tuning_seed, "wall_s": self.wall_s, "claims": self.claims,
                "controllers": self.controllers, "runs_not_completed": int((~self.table["ok"].astype(bool)).sum())}


def campaign_of(path: Path, out: Path, samples: int, seed: int | None = None, vehicle: str = "",
                workers: int | None = None, scheduler: str | None = None, log=print,
                overrides: list[str] | None = None) -> VehicleCampaign:
    """The campaign of one scenario (``path``) run fresh into ``out`` on held-out samples
    (:func:`held_out_seed`), and its claims' verdicts."""
    scenario = load_scenario(path)
    seed = held_out_seed(scenario, seed)
    shutil.rmtree(out, ignore_errors=True)  # the report's numbers come from runs made for it
    began = time.perf_counter()
    table = sweep(scenario.with_overrides(list(overrides or [])), samples, seed, out, scheduler=scheduler,
                  workers=workers, log=log, overrides=list(overrides or []))
    wall = time.perf_counter() - began
    summary = summarize(judge_samples(table), reasons=unjudged(table))
    return VehicleCampaign(scenario.name, vehicle or scenario.name, Path(path), seed, tuning_seed(scenario), samples,
                           wall, table, summary, per_controller(table))


def _cell(s: dict) -> str:
    why = "".join(f"<br><small>{html.escape(w)}</small>" for w in s["not_judged"])
    return (f'<td class="{_VERDICT_CLASS[s["verdict"]]}">{s["holds"]}/{s["samples"]}</td>'
            f'<td class="{_VERDICT_CLASS[s["verdict"]]}">{100 * s["ci95"][0]:.0f}-{100 * s["ci95"][1]:.0f} %</td>'
            f'<td class="{_VERDICT_CLASS[s["verdict"]]}">{s["verdict"]}{why}</td>')


def _per_controller_html(c: VehicleCampaign) -> str:
    head = "".join(f"<th>{html.escape(label)}: median (quartiles)</th>" for _, label in PER_CONTROLLER)
    per = "\n".join(
        f"<tr><td>{html.escape(r['controller'])}</td><td>{r['completed']}/{r['runs']}</td><td>{r['lands']}</td>"
        + "".join(f"<td>{_quartiles(r[column])}</td>" for column, _ in PER_CONTROLLER) + "</tr>"
        for r in c.controllers)
    groups = ", ".join(f"{g} in {int(c.table.drop_duplicates('sample')[g].sum())}"
                       for g in ("misoperation", "wind") if g in c.table)
    failed = int((~c.table["ok"].astype(bool)).sum())
    return (f"<p><b>{html.escape(c.vehicle)}</b> (<code>scenarios/{c.path.name}</code>): {c.samples} samples of "
            f"seed {c.seed} (held out: its tuning draws seed {c.tuning_seed}), {groups}; {failed} of "
            f"{len(c.table)} runs did not complete; {c.wall_s:.0f} s on dask. Per run (completed runs; "
            "landings by C8's rule):</p>\n"
            f"<table><tr><th>run</th><th>completed</th><th>lands</th>{head}</tr>\n{per}</table>")


def _html(campaigns: list[VehicleCampaign]) -> str:
    top = "".join(f'<th colspan="3">{html.escape(c.vehicle)}</th>' for c in campaigns)
    sub = "<th>holds</th><th>95 % CI</th><th>verdict</th>" * len(campaigns)
    by_id = [{s["id"]: s for s in c.claims} for c in campaigns]
    rows = "\n".join(
        f"<tr><td>{o.id}</td><td>{html.escape(o.text)}</td><td>{html.escape(o.rule)}</td>"
        + "".join(_cell(claims[o.id]) for claims in by_id) + "</tr>" for o in ORDERINGS)
    names = ", ".join(r["controller"].upper() for r in campaigns[0].controllers)
    return f"""<h2>Robustness campaign: Case 2 under sampled disturbances, on each vehicle</h2>
<p>Case 2 is flown by {names} on each vehicle, over the scenario's span, in the samples of the
<code>[sweep]</code> of <code>scenarios/case2_landing.toml</code> (which the consistent vehicle's
scenario extends): per channel two sinusoids with amplitudes in [0.75, 4] (channel peaks in the
paper's [1.5, 8]) and frequencies in [0.02&pi;, 2.5&pi;] rad/s (log-uniform), random phases; a
misoperation pulse and wind in some samples. The samples are held out (another seed than the
tuning's). For each of the paper's ordering conclusions on Case 2 and each vehicle: the samples in
which it holds, the 95 % Wilson score interval of that share (binomial, over the samples), and the
verdict: <b>holds</b> if the whole interval is above {100 * HOLDS_ABOVE:.0f} %, <b>does not hold</b>
if it is below {100 * NOT_BELOW:.0f} %, <b>depends</b> otherwise, <b>{NOT_APPLICABLE}</b> if no sample
could measure it. A sample in which a run the claim needs did not complete, or did not have the
window the claim measures in, counts against the claim; the cell says why, in how many samples
(<code>make report SWEEP_SAMPLES=200</code> for narrower intervals):</p>
<table><tr><th rowspan="2">id</th><th rowspan="2">claim</th><th rowspan="2">rule (per sample)</th>{top}</tr>
<tr>{sub}</tr>
{rows}</table>
{"".join(_per_controller_html(c) for c in campaigns)}"""


def run_campaign(scenarios: Path, results: Path, report: Path, samples: int, seed: int | None = None,
                 workers: int | None = None, scheduler: str | None = None, log=print,
                 overrides: list[str] | None = None,
                 vehicles: tuple[tuple[str, str], ...] = VEHICLES) -> tuple[str, list[Path]]:
    """Run the Case 2 campaign of each vehicle fresh into ``results/campaign_<scenario>`` on held-out
    samples (:func:`held_out_seed`, per scenario); the report's section (HTML) and figures;
    ``report/campaign.json`` holds the numbers, per vehicle.  ``overrides``: ``--set`` assignments
    (the tests shorten the runs).  Without ``scheduler`` both campaigns share one local cluster."""
    paths = [(scenarios / f"{name}.toml", label) for name, label in vehicles]
    for path, _ in paths:
        if not path.is_file():
            raise InputError(f"{path}: no such scenario (the campaign flies Case 2 on each vehicle: "
                             f"{', '.join(name for name, _ in vehicles)})")
    client = cluster = None
    if scheduler is None:
        client, cluster = dask_client(None, workers)
        scheduler = cluster.scheduler_address
    try:
        campaigns = [campaign_of(path, results / f"campaign_{path.stem}", samples, seed, label, workers, scheduler,
                                 log, overrides) for path, label in paths]
    finally:
        if client is not None:
            client.close()
            cluster.close()
    report.mkdir(parents=True, exist_ok=True)
    (report / "campaign.json").write_text(json.dumps(
        {"interval": "95 % Wilson score interval over the samples",
         "verdict_thresholds": {"holds_above": HOLDS_ABOVE, "does_not_hold_below": NOT_BELOW},
         "vehicles": {c.scenario: c.as_json() for c in campaigns}}, indent=2) + "\n")
    for c in campaigns:
        for s in c.claims:
            log(f"{c.scenario}: {s['id']:>4} holds in {s['holds']}/{s['samples']} samples "
                f"(95 % CI {100 * s['ci95'][0]:.0f}-{100 * s['ci95'][1]:.0f} %): {s['verdict']}")
    return _html(campaigns), [draw_peak_errors(c.table, report, c.scenario, c.vehicle) for c in campaigns]
