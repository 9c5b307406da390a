"""Each FMU against its cross-check reference: a fresh run reproduces ``tests/references/<Name>_ref.csv``.

The layout is the FMI cross-check rules' (tests/make_references.py writes it): ``_ref.opt``
gives StartTime, StopTime, StepSize and RelTol, ``_in.csv`` the inputs of a block, ``_ref.csv``
time and the listed signals.  The fresh run is fmpy's ``simulate_fmu`` in Co-Simulation with
exactly those settings.

Tolerance, per signal y with reference y_ref: |y - y_ref| <= 1e-6 |y_ref| + 1e-6 * scale, where
scale is the larger of the signal's range and its largest magnitude (a signal that is zero
throughout must stay zero to 1e-12).  On the machine that wrote them the runs agree bit for
bit; the bound leaves room for another compiler or libm, and is far below any change of the
model (regenerate with ``make references`` when the library changes on purpose).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy.util import read_csv, read_ref_opt_file

from fmuexport.build import read_exports_all
from tests.make_references import REFERENCES, real_inputs, reference_signals, run_reference

ROOT = Path(__file__).resolve().parents[1]
RTOL, SCALED_ATOL, ZERO_ATOL = 1e-6, 1e-6, 1e-12
NAMES = [d.name for d in read_exports_all(ROOT / "exports.toml")[1]]
REGENERATE = "regenerate with `make references` if the change is intended"


@pytest.mark.parametrize("name", NAMES)
def test_fresh_run_matches_the_reference(name, hexlow_fmus):
    fmu = hexlow_fmus[name]
    csv, opt, inputs = (REFERENCES / f"{name}{suffix}" for suffix in ("_ref.csv", "_ref.opt", "_in.csv"))
    assert csv.exists() and opt.exists(), f"{name}: no reference in {REFERENCES} ({REGENERATE})"
    if real_inputs(fmu):
        assert inputs.exists(), f"{name} has inputs but no {inputs.name}"
    options = read_ref_opt_file(str(opt))
    reference = read_csv(csv)
    signals = [n for n in reference.dtype.names if n != "time"]
    assert signals == reference_signals(fmu), f"{name}: the FMU's outputs changed ({REGENERATE})"
    result = run_reference(fmu, options, read_csv(inputs) if inputs.exists() else None, signals)
    assert np.array_equal(result["time"], reference["time"])
    for signal in signals:
        expected = reference[signal]
        scale = max(float(np.ptp(expected)), float(np.max(np.abs(expected))))
        atol = SCALED_ATOL * scale if scale > 0 else ZERO_ATOL
        np.testing.assert_allclose(result[signal], expected, rtol=RTOL, atol=atol,
                                   err_msg=f"{name}.{signal} ({REGENERATE})")


@pytest.mark.parametrize("name", NAMES)
def test_reference_copies_next_to_the_fmu(name):
    """make fmus copies the references into fmus/, cross-check style, next to <Name>.fmu."""
    sources = [p for p in (REFERENCES / f"{name}{s}" for s in ("_ref.csv", "_ref.opt", "_in.csv")) if p.exists()]
    copies = [ROOT / "fmus" / p.name for p in sources]
    if not sources or not all(c.exists() for c in copies):
        pytest.skip("no copies in fmus/ (make fmus puts them there)")
    for source, copy in zip(sources, copies):
        assert copy.read_bytes() == source.read_bytes(), f"{copy} is stale (make fmus)"
