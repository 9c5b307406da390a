"""Further FMI 3.0 FMUs from other tools, kept apart from the project: each runs in the harness
without a traceback and agrees with fmpy's FMI 3.0 Co-Simulation (slow tier, opt-in).

Point ``HEXLOW_FMI3_FMUS`` at a directory of ``.fmu`` files (none is part of the project; the tests
skip, saying why, without it).  Each FMU is run alone, as ``pyharness run X.fmu`` does, over its
DefaultExperiment (else 0 .. 1 s) at its ``stepSize`` (else 1/100 of the span), in a child
process (a crashing FMU is a failed test, not a dead session); then by fmpy's ``simulate_fmu``
at the same output interval.  The harness must exit 0, or 2 with a message (an FMU it refuses, by
name); when it runs, every numeric output fmpy records must agree within 1e-9 relative (fmpy
steps from its accumulated time, the harness from t_0 + n h: the last bits of each step differ).

Made with PythonFMU3 0.3.4 (PyPI ``pythonfmu3``, in a venv of its own), e.g. a class with Float64,
Int32, Boolean and a Float64 array output: ``python -m pythonfmu3 build -f Oscillator.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

DIRECTORY = os.environ.get("HEXLOW_FMI3_FMUS")
FMUS = sorted(Path(DIRECTORY).glob("*.fmu")) if DIRECTORY else []
ROOT = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not FMUS, reason="HEXLOW_FMI3_FMUS names no directory of FMI 3.0 FMUs "
                                                  "(further FMUs from other tools, kept apart from the project)")]


def _experiment(fmu: Path) -> tuple[float, float, float]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu), validate=False)
    d = md.defaultExperiment
    start = float(d.startTime) if d is not None and d.startTime is not None else 0.0
    stop = float(d.stopTime) if d is not None and d.stopTime is not None else start + 1.0
    step = float(d.stepSize) if d is not None and d.stepSize is not None else (stop - start) / 100
    return start, stop, step


@pytest.mark.parametrize("fmu", FMUS, ids=[f.stem for f in FMUS])
def test_a_further_fmi_3_fmu_runs_as_fmpy_runs_it(fmu, tmp_path):
    start, stop, step = _experiment(fmu)
    out = tmp_path / "o"
    done = subprocess.run([sys.executable, "-m", "pyharness", "run", str(fmu), "--out", str(out), "--quiet",
                           "--set", f"run.start_time={start!r}", "--set", f"run.stop_time={stop!r}",
                           "--set", f"run.step={step!r}"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert "Traceback" not in done.stderr, done.stderr
    assert done.returncode in (0, 2), done.stderr
    if done.returncode == 2:
        assert fmu.name in done.stderr or str(fmu) in done.stderr  # refused by name
        pytest.skip(f"refused: {done.stderr.strip().splitlines()[-1]}")
    from fmpy import simulate_fmu

    ours = pd.read_csv(out / "results.csv")
    name = ours.columns[1].split(".", 1)[0]
    theirs = simulate_fmu(str(fmu), start_time=start, stop_time=stop, output_interval=step)
    rows = min(len(ours), len(theirs))
    assert abs(len(ours) - len(theirs)) <= 1
    compared = 0
    for column in theirs.dtype.names[1:]:
        values = np.asarray(theirs[column][:rows])
        if values.dtype.kind not in "fiub":
            continue
        values = values.reshape(rows, -1).astype(float)
        ours_columns = ([f"{name}.{column}"] if values.shape[1] == 1 else
                        [c for c in ours.columns if c.startswith(f"{name}.{column}[")])
        mine = ours[ours_columns].to_numpy(dtype=float)[:rows]
        np.testing.assert_allclose(mine, values, rtol=1e-9, atol=1e-12, err_msg=column)
        compared += 1
    assert compared
