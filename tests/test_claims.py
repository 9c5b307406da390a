"""The paper's claims, judged on fresh runs of every scenario (the runs ``make report`` makes).

Every O claim must hold, and so must the ordering part of every M rule that joins an ordering
and a band (C6, C17, C20, C21, C22). An M claim the reproduction cannot meet is not loosened
here: it is listed in :data:`CANNOT_MEET` with the reason ``docs/paper-notes.md`` gives, and
its test is a strict xfail. The run reports it as failing, with the measured value in the
assertion, and fails once it starts to pass, when the list and the notes are due an update.
"""

from __future__ import annotations

import pytest

from reproduction.claims import CLAIM_IDS, judge_all
from reproduction.runs import run_all

# every scenario and variant in full (what make report runs): minutes, so in the slow tier
pytestmark = pytest.mark.slow

#: The M claims that fail, each explained under "Claims that fail" in docs/paper-notes.md.
CANNOT_MEET = {
    "C10": "PID pitch and yaw peaks: our PID is equally weak on every axis against 1.5-8 N m",
    "C12": "SMC roll and pitch follow the ACM demand of 2.5-3.5 deg still present in 11-13 s (yaw holds)",
    "C15": "SMC pitch error leaves the steady band again at the arrival at 14 s",
    "C18": "2.3 deg of pitch where braking into the 25 s waypoint starts, on 1.6 deg of wind tilt",
    "C20": "body-rate peaks answer the jump of the attitude demand when ATCGP releases it",
    "C21": "Table 2 is of an outdoor flight; the analogue carries the simulation's disturbances",
    "C22": "the cut measures the rejection of the simulation's torque disturbances",
}


@pytest.fixture(scope="module")
def claims(hexlow_scenarios, tmp_path_factory):
    runs = run_all(hexlow_scenarios, tmp_path_factory.mktemp("results"), log=lambda _: None)
    failed = {key: run.error for key, run in runs.items() if not run.ok}
    assert not failed, failed
    return {c.id: c for c in judge_all(runs)}


def _describe(claim) -> str:
    return f"{claim.id} ({claim.kind}) {claim.text}: measured {claim.measured}; rule {claim.rule}"


@pytest.mark.parametrize("cid", [
    pytest.param(cid, marks=pytest.mark.xfail(strict=True, reason=CANNOT_MEET[cid])) if cid in CANNOT_MEET
    else cid for cid in CLAIM_IDS])
def test_claim(claims, cid):
    claim = claims[cid]
    assert claim.kind in ("O", "M"), _describe(claim)
    assert claim.passed, _describe(claim)


def test_only_magnitudes_are_excused(claims):
    """No O claim may be excused, and the ordering of every M rule that has one holds."""
    assert all(claims[cid].kind == "M" for cid in CANNOT_MEET)
    broken = [_describe(c) for c in claims.values() if c.ordering is False]
    assert not broken, broken
