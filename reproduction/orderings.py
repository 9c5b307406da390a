"""The ordering claims of Case 2, each defined once: a rule over the per-run metric rows.

A row is what :func:`reproduction.run_metrics.metrics_of` measures on one run (the columns of a
campaign's table); the rows of one flight of Case 2 are keyed by controller label (``smc``,
``pid``, ``flc``: the registry's, ``controllers.toml``).  The report judges the claim on the
scenario's own runs (:mod:`reproduction.claims`), the campaign on each sample's runs
(:mod:`reproduction.campaign`), both with :func:`judge`; a run the rule needs that did not complete
counts against the claim, and so does a run on which a quantity the rule reads was not measured
(NaN: the window it needs, e.g. about ALCGP's firing, does not occur in that run; :func:`missing`
says which, the campaign reports it as the reason).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from reproduction.measures import AXES

__all__ = ["ORDERINGS", "Ordering", "judge", "missing"]

#: the controllers the paper compares in Case 2, by registry label
PAPER = ("pid", "flc", "smc")


@dataclass(frozen=True)
class Ordering:
    id: str
    text: str  # the paper's statement
    rule: str  # the rule, in words
    needs: tuple[str, ...]  # the controllers (registry labels) whose rows the rule reads
    holds: Callable[[Mapping[str, Mapping]], bool]  # rows by controller -> verdict
    reads: tuple[str, ...] = ()  # the columns the rule reads in each of those rows


def missing(ordering: Ordering, rows: Mapping[str, Mapping]) -> list[tuple[str, str]]:
    """The (controller, column) pairs the rule reads that the rows do not hold a value for (NaN)."""
    def absent(value) -> bool:
        return value is None or (isinstance(value, float) and math.isnan(value))

    return [(c, column) for c in ordering.needs for column in ordering.reads
            if absent(rows.get(c, {}).get(column))]


def judge(ordering: Ordering, rows: Mapping[str, Mapping], ok: Mapping[str, bool]) -> bool:
    """The verdict on one flight: the rule, if every run it needs completed and measured what it
    reads (:func:`missing`); else False."""
    return (all(ok.get(c, False) for c in ordering.needs) and not missing(ordering, rows)
            and bool(ordering.holds(rows)))


def _c8(r) -> bool:
    return bool(r["smc"]["c8_lands"])


def _c9(r) -> bool:
    return r["pid"]["c9_rms_inside_deg"] > r["pid"]["c9_rms_outside_deg"]


def _c11(r) -> bool:
    return all(r["pid"][f"c12_peak_{a}_deg"] > r["flc"][f"c12_peak_{a}_deg"] > r["smc"][f"c12_peak_{a}_deg"]
               for a in AXES)


#: C13's three measures: the SMC must be least on each
C13_MEASURES = ("c13_overshoot_deg", "c13_residual_deg", "c13_hf_fraction")


def _c13(r) -> bool:
    return all(r["smc"][m] <= min(r["pid"][m], r["flc"][m]) for m in C13_MEASURES)


def _c14(r) -> bool:
    return r["pid"]["c14_rms_deg"] > 2 * r["flc"]["c14_rms_deg"] and r["flc"]["c14_rms_deg"] >= r["smc"]["c14_rms_deg"]


#: C23's channels
C23_CHANNELS = ("z", *AXES)


def _c23(r) -> bool:
    return all(r["pid"][f"c23_rms_{a}"] > r["smc"][f"c23_rms_{a}"] and r["flc"][f"c23_rms_{a}"] > r["smc"][f"c23_rms_{a}"]
               for a in C23_CHANNELS)


ORDERINGS: tuple[Ordering, ...] = (
    Ordering("C8", "Then level flight, hover, landing at the target (V.3)",
             "SMC lands within 0.3 m of the target, z < 5 cm, no overturn", ("smc",), _c8, ("c8_lands",)),
    Ordering("C9", "PID fluctuates, worst in 11 < t < 13 s (V.3)",
             "PID error RMS larger about its ALCGP firing (-0.5 to +1.5 s) than outside it (airborne)", ("pid",), _c9,
             ("c9_rms_inside_deg", "c9_rms_outside_deg")),
    Ordering("C11", "FLC removes the violent fluctuation, a small one remains (V.3)",
             "peak |eta| about each run's ALCGP firing (-0.5 to +1.5 s): PID > FLC > SMC on each axis", PAPER, _c11,
             tuple(f"c12_peak_{a}_deg" for a in AXES)),
    Ordering("C13", "SMC: no oscillation, no steady-state error, no chattering (V.3)",
             "SMC least overshoot, residual error and >20 Hz control energy of the three", PAPER, _c13, C13_MEASURES),
    Ordering("C14", "Disturbance-caused error almost eliminated by FLC and SMC (V.3)",
             "attitude RMS airborne, outside the 2 s after the run's events: PID > 2 x FLC and FLC >= SMC",
             PAPER, _c14, ("c14_rms_deg",)),
    Ordering("C23", "PID and FLC oscillate more in z, phi, theta, psi (V.5)",
             "error RMS (C14's mask) PID > SMC and FLC > SMC on each channel", PAPER, _c23,
             tuple(f"c23_rms_{a}" for a in C23_CHANNELS)),
)
