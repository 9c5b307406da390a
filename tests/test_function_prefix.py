"""FMI2_FUNCTION_PREFIX: two source FMUs compiled with their own prefixes link into one binary.

The sources of two exported FMUs (FirstOrder and HarmonicOscillator, each with its own framework
copy and generated model.c) are compiled with ``-DFMI2_FUNCTION_PREFIX=A_`` and ``B_`` and linked,
with a small C driver, into one executable: it would not link if any external name were shared.
The driver runs both in Co-Simulation to t = 2 through the prefixed functions; the values are
their analytic solutions and what the FMUs' own binaries compute.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description, simulate_fmu

CCODE = Path(fmpy.__file__).parent / "c-code"
CC = os.environ.get("CC", "cc")

_DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include "fmi2FunctionTypes.h"

#define DECLARE(P) \
    extern fmi2InstantiateTYPE P##fmi2Instantiate; \
    extern fmi2SetupExperimentTYPE P##fmi2SetupExperiment; \
    extern fmi2EnterInitializationModeTYPE P##fmi2EnterInitializationMode; \
    extern fmi2ExitInitializationModeTYPE P##fmi2ExitInitializationMode; \
    extern fmi2DoStepTYPE P##fmi2DoStep; \
    extern fmi2GetRealTYPE P##fmi2GetReal; \
    extern fmi2TerminateTYPE P##fmi2Terminate; \
    extern fmi2FreeInstanceTYPE P##fmi2FreeInstance;
DECLARE(A_)
DECLARE(B_)

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)category;
    fprintf(stderr, "%s [%d]: %s\n", name, (int)status, message);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

#define RUN(P, GUID, VR, OUT) do { \
    fmi2ValueReference vr = (VR); \
    fmi2Component c = P##fmi2Instantiate(#P, fmi2CoSimulation, GUID, "", &callbacks, fmi2False, fmi2False); \
    if (!c || P##fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 2.0) > fmi2Warning \
        || P##fmi2EnterInitializationMode(c) > fmi2Warning || P##fmi2ExitInitializationMode(c) > fmi2Warning) \
        return 2; \
    for (int n = 0; n < 200; n++) \
        if (P##fmi2DoStep(c, n * 0.01, 0.01, fmi2True) > fmi2Warning) return 3; \
    if (P##fmi2GetReal(c, &vr, 1, &(OUT)) > fmi2Warning || P##fmi2Terminate(c) > fmi2Warning) return 4; \
    P##fmi2FreeInstance(c); \
} while (0)

int main(int argc, char **argv) {
    double a = 0.0, b = 0.0;
    if (argc != 5) return 1;
    RUN(A_, argv[1], (fmi2ValueReference)atoi(argv[2]), a);
    RUN(B_, argv[3], (fmi2ValueReference)atoi(argv[4]), b);
    printf("%.17g %.17g\n", a, b);
    return 0;
}
"""


def _objects(fmu: Path, prefix: str, work: Path) -> list[Path]:
    """The FMU's C sources compiled with FMI2_FUNCTION_PREFIX=prefix."""
    sources = work / prefix / "sources"
    with zipfile.ZipFile(fmu) as z:
        for name in z.namelist():
            if name.startswith("sources/") and name.endswith((".c", ".h")):
                z.extract(name, work / prefix)
    objects = []
    for c in sorted(sources.glob("*.c")):
        obj = sources / f"{c.stem}.o"
        subprocess.run([CC, "-std=c99", "-O2", "-c", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                        f"-DFMI2_FUNCTION_PREFIX={prefix}", f"-I{CCODE}", f"-I{sources}", str(c), "-o", str(obj)],
                       check=True, capture_output=True, text=True)
        objects.append(obj)
    return objects


def _real(md, name: str) -> int:
    return next(v.valueReference for v in md.modelVariables if v.name == name)


def test_two_prefixed_source_fmus_link_into_one_binary(test_fmus, tmp_path):
    if shutil.which(CC) is None:
        pytest.skip(f"no C compiler {CC!r}")
    first, oscillator = test_fmus["FirstOrder"], test_fmus["HarmonicOscillator"]
    objects = _objects(first, "A_", tmp_path) + _objects(oscillator, "B_", tmp_path)
    symbols = subprocess.run(["nm", "-g", "--defined-only", *map(str, objects)], check=True,
                             capture_output=True, text=True).stdout.split()
    assert "A_fmi2DoStep" in symbols and "B_fmi2DoStep" in symbols and "fmi2DoStep" not in symbols
    assert "A_hexlowDoStep" in symbols and "B_modelEvaluate" in symbols  # the framework's and model's too

    (tmp_path / "driver.c").write_text(_DRIVER)
    driver = tmp_path / "driver"
    link = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", f"-I{CCODE}", str(tmp_path / "driver.c"),
                           *map(str, objects), "-lm", "-o", str(driver)], capture_output=True, text=True)
    assert link.returncode == 0, link.stderr  # a shared external name would be a duplicate symbol here

    md_a, md_b = read_model_description(str(first)), read_model_description(str(oscillator))
    run = subprocess.run([str(driver), md_a.guid, str(_real(md_a, "y")), md_b.guid, str(_real(md_b, "x"))],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    y, x = map(float, run.stdout.split())
    # FirstOrder: y = k u (1 - exp(-t/T)), k = 1.5, u = 2, T = 0.4; the oscillator: x = cos(2 pi 0.25 t)
    assert y == pytest.approx(3.0 * (1.0 - 2.718281828459045 ** -5.0), abs=1e-6)
    assert x == pytest.approx(-1.0, abs=1e-6)
    # and what each FMU's own binary gives, unprefixed, through fmpy
    own_y = simulate_fmu(str(first), fmi_type="CoSimulation", stop_time=2.0, output_interval=0.01,
                         output=["y"])["y"][-1]
    own_x = simulate_fmu(str(oscillator), fmi_type="CoSimulation", stop_time=2.0, output_interval=0.01,
                         output=["x"])["x"][-1]
    assert y == pytest.approx(own_y, rel=1e-9, abs=1e-12) and x == pytest.approx(own_x, rel=1e-9, abs=1e-12)
