"""Every FMI 2.0 interface combination runs (issue 29): an FMU with Co-Simulation only, with Model
Exchange only, and with both.

An FMU with Model Exchange only ended in a traceback once (``_validation`` read the CoSimulation
element's model identifier).  The combinations are made from one FMU, HarnessTests.Ball (exported
here with both interfaces), by deleting one interface element from its ``modelDescription.xml``:
the binary is the same, so each one-interface FMU must fly as the two-interface FMU does through
that interface, bit for bit.  The Reference FMUs' BouncingBall with its ``<CoSimulation>`` removed
(the issue's case) is run too where ``../shared`` has it, against fmpy's Model Exchange run.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fmuexport.export import export_fmu
from pyharness.cli import main

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "tests" / "models" / "HarnessTests"
REFERENCE_FMUS = ROOT.parent / "shared" / "tools" / "reference-fmus"


def without(fmu: Path, interface: str, out: Path) -> Path:
    """A copy of ``fmu`` whose modelDescription.xml has no ``interface`` element."""
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            data = source.read(info)
            if info.filename == "modelDescription.xml":
                text, n = re.subn(rf"\s*<{interface}\b[^>]*?(/>|>.*?</{interface}>)", "", data.decode("utf-8"),
                                  flags=re.S)
                assert n == 1, f"{fmu} has no single <{interface}> element"
                data = text.encode("utf-8")
            target.writestr(info, data)
    return out


def ssd(path: Path, source: str, implementation: str = "any") -> Path:
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        'version="1.0" name="One"><ssd:System name="One"><ssd:Elements>'
        f'<ssd:Component name="ball" source="{source}" implementation="{implementation}"/>'
        '</ssd:Elements></ssd:System></ssd:SystemStructureDescription>\n')
    return path


def run(system: Path, out: Path, *options: str) -> tuple[int, pd.DataFrame | None, dict | None]:
    code = main(["run", str(system), "--out", str(out), "--quiet", "--set", "run.stop_time=1.5",
                 "--set", "run.step=0.01", *options])
    if not (out / "run.json").exists():
        return code, None, None
    return code, pd.read_csv(out / "results.csv"), json.loads((out / "run.json").read_text())


@pytest.fixture(scope="module")
def balls(tmp_path_factory) -> dict[str, Path]:
    """The Ball with both interfaces, Co-Simulation only and Model Exchange only."""
    out = tmp_path_factory.mktemp("interfaces")
    both = export_fmu([MODELS], "HarnessTests.Ball", out)
    return {"both": both,
            "cs_only": without(both, "ModelExchange", out / "BallCS.fmu"),
            "me_only": without(both, "CoSimulation", out / "BallME.fmu")}


@pytest.mark.parametrize("which, implementation, interface", [
    ("cs_only", "CoSimulation", "CoSimulation"),
    ("me_only", "ModelExchange", "ModelExchange"),
    ("both", "CoSimulation", "CoSimulation"),     # `any` takes Co-Simulation where there is one
])
def test_every_interface_combination_runs(balls, tmp_path, which, implementation, interface):
    code, ours, info = run(ssd(tmp_path / "a.ssd", str(balls[which])), tmp_path / "a")
    assert code == 0 and info["status"] == "completed"
    assert info["fmus"]["ball"]["interface"] == interface
    _, reference, _ = run(ssd(tmp_path / "b.ssd", str(balls["both"]), implementation), tmp_path / "b")
    assert ours["time"].iloc[-1] == 1.5 and ours["ball.bounces"].iloc[-1] >= 2
    pd.testing.assert_frame_equal(ours, reference)


@pytest.mark.parametrize("which, missing", [("cs_only", "ModelExchange"), ("me_only", "CoSimulation")])
def test_asking_for_the_interface_an_fmu_lacks_is_bad_input(balls, tmp_path, capsys, which, missing):
    code, _, _ = run(ssd(tmp_path / "a.ssd", str(balls[which]), missing), tmp_path / "a")
    assert code == 2
    err = capsys.readouterr().err
    assert f"asks for implementation '{missing}', which the FMU does not have" in err
    assert "Traceback" not in err


@pytest.mark.skipif(not REFERENCE_FMUS.is_dir(), reason=f"the FMI 2.0 Reference FMUs are not in {REFERENCE_FMUS}")
def test_the_reference_bouncing_ball_with_model_exchange_only_runs_as_fmpy_runs_it(tmp_path):
    from fmpy import simulate_fmu

    ball = without(REFERENCE_FMUS / "BouncingBall.fmu", "CoSimulation", tmp_path / "BouncingBall.fmu")
    code, ours, info = run(ssd(tmp_path / "bb.ssd", ball.name), tmp_path / "o", "--set", "run.tolerance=1e-10")
    assert code == 0 and info["fmus"]["ball"]["interface"] == "ModelExchange"
    theirs = simulate_fmu(str(ball), fmi_type="ModelExchange", stop_time=1.5, output_interval=0.01,
                          relative_tolerance=1e-10, record_events=False)
    assert len(ours) == len(theirs) == 151
    # two CVODE runs at the same tolerance, with the bounce located by each: to 1e-6 m
    assert np.max(np.abs(ours["ball.h"].to_numpy() - theirs["h"])) < 1e-6
