"""The paper's claims, judged on fresh runs of every scenario (the runs ``make report`` makes).

Each claim's test asserts its verdict as measured, whatever it is: the claims that fail are
listed in :data:`FAILING`, each with the one-line reason ``docs/paper-notes.md`` gives ("Claims
that fail"), and their tests assert that they still fail; a claim that starts to pass, or one
that starts to fail, fails its test, and the list and the notes are due an update. The ordering
part of every M rule that joins an ordering and a band (C6, C17, C20, C21, C22) is asserted as
measured too.  So are the campaign's verdicts on Case 2's ordering claims, for each vehicle (what
``make report`` runs: 20 held-out samples, seed ``[tune] seed`` + 1, on Table 1 as printed and on
the consistent vehicle): holds / does not hold / depends, each one that does not hold explained in
one line (:data:`CAMPAIGN`, and "The campaign's verdicts" in ``docs/paper-notes.md``).
"""

from __future__ import annotations

import pytest

from reproduction.campaign import run_campaign
from reproduction.claims import CLAIM_IDS, judge_all
from reproduction.orderings import ORDERINGS
from reproduction.runs import run_all
from tests.conftest import ROOT

# every scenario and variant in full (what make report runs): minutes, so in the slow tier
pytestmark = pytest.mark.slow

#: The claims that fail as measured, each explained under "Claims that fail" in docs/paper-notes.md.
FAILING = {
    "A1": "a misoperation after the planners strikes with and without them; ATCGP's level attitude below "
          "z_cg cannot arrest it and only lets the vehicle drift",
    "C3": "tuned: the stiffer SMC tilts 3.6 deg at the disturbances' onset during the take-off",
    "C4": "tuned: the attitude settles in 0.08 s, far inside the band about the paper's 1.5 s",
    "C7": "tuned: ALCGP's dh = k_z*||e|| is 1.24 m, the tuned SMC's attitude error does not saturate it at 3 m",
    "C10": "tuned: the PID's peaks are 2.4, 3.6, 3.5 deg, far below the paper's 13 deg of roll",
    "C11": "tuned: the FLC's roll and pitch peaks are below the SMC's, the PID's yaw peak below the FLC's",
    "C12": "SMC roll and pitch follow the ACM demand of 2.5-3.5 deg still present about ALCGP's firing (yaw holds)",
    "C13": "tuned: the SMC's overshoot 2.81 deg is not below the PID's 2.77 deg",
    "C14": "tuned: the PID's attitude RMS is below the FLC's, so PID > 2 x FLC fails",
    "C17": "tuned: the SMC cuts the FLC's fluctuation by 81 %, beyond the 20-60 % band (ordering holds)",
    "C18": "2.15 deg of tilt in steady flight, on 1.6 deg of wind tilt",
    "C19": "tuned: no rate peak at the 38 s adjustment",
    "C20": "body-rate peaks answer the jump of the attitude demand when ATCGP releases it",
    "C21": "Table 2 is of an outdoor flight; the analogue carries the simulation's disturbances (and z: FLC < SMC)",
    "C22": "the cut measures the rejection of the simulation's torque disturbances",
}
#: The M claims whose ordering part fails as measured: C21 on z (FLC 0.164 m, SMC 0.197 m).
ORDERING_FAILS: set[str] = {"C21"}
#: The campaign's verdicts as measured (make report's 20 held-out samples), per vehicle (Case 2's
#: scenario for it), each with its share and, where it does not hold, why (the rule's part that
#: breaks, counted over the samples).
CAMPAIGN_SAMPLES = 20
CAMPAIGN = {
    "case2_landing": {
        "C8": ("depends", 16, "the 4 misses are all samples with wind or a misoperation (median miss 0.12 m)"),
        "C9": ("holds", 20, ""),
        "C11": ("does not hold", 0, "FLC > SMC in roll and pitch in 1 sample each: with equal tuning the FLC's peaks "
                "are below the SMC's"),
        "C13": ("depends", 9, "the SMC's overshoot, residual and >20 Hz share are all the least in 9 samples"),
        "C14": ("does not hold", 0, "PID > 2 x FLC in no sample (median PID 0.19, FLC 0.70, SMC 0.09 deg)"),
        "C23": ("depends", 17, "the PID or the FLC is not above the SMC on some channel in 3 samples"),
    },
    "case2_landing_consistent": {
        "C8": ("depends", 3, "ATCGP holds the attitude level below z_cg: nothing holds the position in the descent "
               "(median miss SMC 1.22 m, FLC 0.58, PID 0.89)"),
        "C9": ("depends", 16, "in 4 samples the PID's error about its ALCGP firing is not above its error elsewhere"),
        "C11": ("does not hold", 0, "PID > FLC in 15-16 samples in roll and pitch but 5 in yaw; FLC > SMC in 3-4 in "
                "roll and pitch, 15 in yaw; all six together in none"),
        "C13": ("depends", 11, "the SMC's overshoot is not the least in 9 samples (its residual and >20 Hz share are "
                "in 20 and 19)"),
        "C14": ("depends", 3, "PID > 2 x FLC in 3 samples (median PID 1.98, FLC 2.26, SMC 0.54 deg)"),
        "C23": ("does not hold", 1, "the FLC's altitude error is below the SMC's in 16 samples (medians FLC 0.003, "
                "SMC 0.012 m)"),
    },
}


@pytest.fixture(scope="module")
def claims(hexlow_scenarios, tmp_path_factory):
    runs = run_all(hexlow_scenarios, tmp_path_factory.mktemp("results"), log=lambda _: None)
    failed = {key: run.error for key, run in runs.items() if not run.ok}
    assert not failed, failed
    return {c.id: c for c in judge_all(runs)}


def _describe(claim) -> str:
    return f"{claim.id} ({claim.kind}) {claim.text}: measured {claim.measured}; rule {claim.rule}"


@pytest.mark.parametrize("cid", CLAIM_IDS)
def test_claim_verdict_as_measured(claims, cid):
    claim = claims[cid]
    assert claim.kind in ("O", "M"), _describe(claim)
    if cid in FAILING:
        assert not claim.passed, f"now passes (update FAILING and docs/paper-notes.md): {_describe(claim)}"
    else:
        assert claim.passed, _describe(claim)


def test_ordering_parts_as_measured(claims):
    broken = {c.id for c in claims.values() if c.ordering is False}
    assert broken == ORDERING_FAILS, [_describe(claims[cid]) for cid in broken ^ ORDERING_FAILS]


def test_every_failing_claim_is_explained_in_the_notes():
    notes = (ROOT / "docs" / "paper-notes.md").read_text()
    section = notes[notes.index("### Claims that fail"):]
    missing = [cid for cid in FAILING if f"**{cid}**" not in section]
    assert not missing, missing


@pytest.fixture(scope="module")
def campaign(hexlow_scenarios, tmp_path_factory):
    import json

    out = tmp_path_factory.mktemp("campaign")
    run_campaign(hexlow_scenarios, out / "results", out / "report", CAMPAIGN_SAMPLES, log=lambda _: None)
    vehicles = json.loads((out / "report" / "campaign.json").read_text())["vehicles"]
    return {scenario: {c["id"]: c for c in v["claims"]} for scenario, v in vehicles.items()}


@pytest.mark.parametrize("scenario", list(CAMPAIGN))
@pytest.mark.parametrize("cid", [o.id for o in ORDERINGS])
def test_campaign_verdict_as_measured(campaign, scenario, cid):
    verdict, holds, why = CAMPAIGN[scenario][cid]
    claim = campaign[scenario][cid]
    measured = (f"{scenario} {cid}: {claim['verdict']}, holds in {claim['holds']}/{claim['samples']} "
                f"(95 % CI {claim['ci95']}; not judged: {claim['not_judged']})")
    assert (claim["verdict"], claim["holds"]) == (verdict, holds), f"update CAMPAIGN and the notes: {measured}"
    assert bool(why) == (verdict != "holds"), cid  # every verdict but holds says why


def _vehicle_section(notes: str, scenario: str) -> str:
    """The notes' "The campaign's verdicts" subsection of ``scenario`` (its heading names it)."""
    section = notes[notes.index("### The campaign's verdicts"):]
    start = section.index(f"(`{scenario}`)\n")
    end = section.find("\n#### ", start)
    return section[start:] if end < 0 else section[start:end]


@pytest.mark.parametrize("scenario", list(CAMPAIGN))
def test_every_campaign_verdict_is_in_the_notes(scenario):
    section = _vehicle_section((ROOT / "docs" / "paper-notes.md").read_text(), scenario)
    missing = [f"**{cid}** ({verdict}, {holds}/{CAMPAIGN_SAMPLES}" for cid, (verdict, holds, _) in
               CAMPAIGN[scenario].items() if f"**{cid}** ({verdict}, {holds}/{CAMPAIGN_SAMPLES}" not in section]
    assert not missing, missing
