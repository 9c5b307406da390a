"""The MSL's C libraries compiled into the FMU from ``Modelica/Resources/C-Sources``: the
CombiTimeTable's external object (ModelicaStandardTables_CombiTimeTable_init3, getValue,
nextTimeEvent) against interpolation computed here (linear, Akima 1970), with its extrapolation
modes and time events; FMU states, fmi2Reset and two instances with external objects; and the
xorshift64* generator of Modelica.Math.Random against the algorithm written here in Python.

Needs ``../shared/msl`` (MSL 4.1.0); skips, saying so, where it is absent."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from tests.fmu_calls import cs_instance, me_instance, remove
from tests.flat_builders import build_fmu, call, equal, flat_class, unknown, v
from tests.msl_functions import C_SOURCES, Extrapolation, Smoothness, table_class, xorshift64star_functions

pytestmark = pytest.mark.skipif(not (C_SOURCES / "ModelicaStandardTables.c").is_file(),
                                reason=f"the MSL's C sources are not here ({C_SOURCES}): they come with ../shared/msl")

ROWS = [(0.0, 0.0), (0.5, 1.5), (1.0, 1.0), (1.5, 3.0), (2.0, 2.0), (3.0, 2.5)]


# -- independent interpolation --------------------------------------------------------------

def akima_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Akima's (1970) slopes, the secants extended by two on each side as in his paper."""
    m = np.diff(y) / np.diff(x)
    e = np.concatenate([[3 * m[0] - 2 * m[1], 2 * m[0] - m[1]], m, [2 * m[-1] - m[-2], 3 * m[-1] - 2 * m[-2]]])
    slopes = np.empty(len(x))
    for i in range(len(x)):
        w1, w2 = abs(e[i + 3] - e[i + 2]), abs(e[i + 1] - e[i])
        slopes[i] = (w1 * e[i + 1] + w2 * e[i + 2]) / (w1 + w2) if w1 + w2 > 0 else 0.5 * (e[i + 1] + e[i + 2])
    return slopes


def reference(t: float, rows, smoothness: int, extrapolation: int) -> float:
    x, y = np.array(rows).T
    if extrapolation == Extrapolation.Periodic:
        t = x[0] + (t - x[0]) % (x[-1] - x[0])
    slopes = akima_slopes(x, y) if smoothness == Smoothness.ContinuousDerivative else None
    if t < x[0] or t > x[-1]:
        if extrapolation == Extrapolation.HoldLastPoint:
            return y[0] if t < x[0] else y[-1]
        if smoothness == Smoothness.LinearSegments:
            i = 0 if t < x[0] else len(x) - 2
            return y[i] + (y[i + 1] - y[i]) * (t - x[i]) / (x[i + 1] - x[i])
        end = 0 if t < x[0] else -1
        return y[end] + slopes[end] * (t - x[end])
    i = min(np.searchsorted(x, t, side="right") - 1, len(x) - 2)
    h, s = x[i + 1] - x[i], (t - x[i]) / (x[i + 1] - x[i])
    if smoothness == Smoothness.LinearSegments:
        return y[i] + (y[i + 1] - y[i]) * s
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * y[i] + h10 * h * slopes[i] + h01 * y[i + 1] + h11 * h * slopes[i + 1]


CASES = [(Smoothness.LinearSegments, Extrapolation.LastTwoPoints),
         (Smoothness.LinearSegments, Extrapolation.HoldLastPoint),
         (Smoothness.LinearSegments, Extrapolation.Periodic),
         (Smoothness.ContinuousDerivative, Extrapolation.LastTwoPoints),
         (Smoothness.ContinuousDerivative, Extrapolation.HoldLastPoint)]


@pytest.fixture(scope="module")
def table_fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("tables")
    return {case: build_fmu(table_class(f"Table{case[0]}{case[1]}", ROWS, *case), out) for case in CASES}


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"smoothness{c[0]}-extrapolation{c[1]}")
@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_combi_time_table_interpolates_and_extrapolates_as_computed_here(table_fmus, case, fmi_type):
    result = simulate_fmu(str(table_fmus[case]), fmi_type=fmi_type, stop_time=4.0, output_interval=0.05,
                          output=["y[1]", "t_min", "t_max"])
    assert result["t_min"][0] == 0.0 and result["t_max"][0] == 3.0
    for row in result:
        if case[1] == Extrapolation.Periodic and row["time"] > 0 and abs(row["time"] % 3.0) < 1e-9:
            continue   # where the period wraps from 2.5 to 0: the event instant has either value
        want = reference(row["time"], ROWS, *case)
        assert row["y[1]"] == pytest.approx(want, rel=1e-12, abs=1e-12), row["time"]


def test_no_extrapolation_is_an_fmi_error_with_the_tables_message(tmp_path):
    fmu = build_fmu(table_class("TableNoExtrapolation", ROWS, Smoothness.LinearSegments,
                                Extrapolation.NoExtrapolation), tmp_path)
    slave = cs_instance(fmu)
    try:
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        t = 0.0
        with pytest.raises(Exception, match="status 3"):
            while t < 4.0:
                slave.doStep(t, 0.25)
                t += 0.25
        # the step that reaches t_max = 3 fails: after the time event there the table is left
        # (the MSL's getValue refuses t >= t_max once the event is handled)
        assert t == pytest.approx(2.75)
        assert slave.getReal([slave.vr["y[1]"]])[0] == pytest.approx(reference(2.75, ROWS, 1, 4), rel=1e-14)
        text = "\n".join(slave.messages)
        assert ("Modelica.Blocks.Tables.Internal.getTimeTableValueNoDer2: Extrapolation error: Time must be "
                "less or equal") in text, text
    finally:
        remove(slave)


def test_a_jump_in_the_table_is_a_time_event(tmp_path):
    rows = [(0.0, 0.0), (1.0, 1.0), (1.0, 3.0), (2.0, 2.0)]
    fmu = build_fmu(table_class("TableJump", rows, Smoothness.LinearSegments, Extrapolation.HoldLastPoint), tmp_path)
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=3.0, output_interval=0.01, output=["y[1]"])
        for row in result:
            t = row["time"]
            if abs(t - 1.0) < 1e-9:
                continue   # the instant itself: either side
            want = t if t < 1 else (3 - (t - 1) if t < 2 else 2.0)
            assert row["y[1]"] == pytest.approx(want, abs=1e-9), (fmi_type, t)


def test_the_msl_sources_are_shipped_and_listed(table_fmus):
    fmu = table_fmus[CASES[0]]
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        description = z.read("modelDescription.xml").decode()
        cmake = z.read("sources/CMakeLists.txt").decode()
        wrapper = z.read("sources/extern/build/ModelicaStandardTables-ModelicaStandardTables.c").decode()
        model_c = z.read("sources/model.c").decode()
    for f in ("ModelicaStandardTables.c", "ModelicaStandardTablesUsertab.c", "ModelicaIO.c", "ModelicaMatIO.c",
              "snprintf.c", "zlib/inflate.c", "ModelicaStandardTables.h", "ModelicaUtilities.h", "zlib/zlib.h"):
        assert f"sources/extern/C-Sources/{f}" in names, f
    # ModelicaMatIO.c includes <zlib.h>: it is on the include path of every build, sources/
    assert {"sources/zlib.h", "sources/zconf.h"} <= names
    for library, f in (("ModelicaStandardTables", "ModelicaStandardTables.c"), ("ModelicaMatIO", "ModelicaMatIO.c"),
                       ("zlib", "inflate.c")):
        wrapped = f"extern/build/{library}-{f}"
        assert f'name="{wrapped}"' in description and wrapped in cmake, wrapped
    assert "#define TABLE_SHARE 1" in wrapper and '#include "../C-Sources/ModelicaStandardTables.c"' in wrapper
    assert '#include "extern/C-Sources/ModelicaStandardTables.h"' in model_c


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")
@pytest.mark.parametrize("how", ["fmpy", "cmakelists"])
@pytest.mark.slow   # compiles the MSL's libraries afresh, with the importer's flags (about a minute each)
def test_the_source_fmu_rebuilds_without_the_exporter(table_fmus, how, tmp_path):
    """The FMU's sources rebuild it, by fmpy (its SourceFiles, sources/ the only include
    directory) and by its CMakeLists.txt, into a binary that simulates to the bit the same."""
    from fmpy import extract
    from fmpy.util import create_zip_archive

    from fmuexport.backend.compiler import fmi_headers

    fmu = table_fmus[(Smoothness.ContinuousDerivative, Extrapolation.LastTwoPoints)]
    unzipped = Path(extract(str(fmu), unzipdir=str(tmp_path / "fmu")))
    shutil.rmtree(unzipped / "binaries")
    (tmp_path / "build").mkdir()
    if how == "fmpy":
        from fmpy.build import build_platform_binary
        build_platform_binary(unzipped, build_dir=tmp_path / "build")
    else:
        for command in (["cmake", "-S", str(unzipped / "sources"), "-B", str(tmp_path / "build"),
                         f"-DFMI_HEADERS={fmi_headers()}"], ["cmake", "--build", str(tmp_path / "build"),
                                                             "--target", "install"]):
            done = subprocess.run(command, capture_output=True, text=True, check=False)
            assert done.returncode == 0, done.stdout + done.stderr
    rebuilt = tmp_path / fmu.name
    create_zip_archive(rebuilt, str(unzipped))
    a = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=4.0, output_interval=0.1, output=["y[1]"])
    b = simulate_fmu(str(rebuilt), fmi_type="CoSimulation", stop_time=4.0, output_interval=0.1, output=["y[1]"])
    assert np.allclose(a["y[1]"], b["y[1]"], rtol=1e-13, atol=0)


# -- FMU states, reset and two instances, with external objects --------------------------------

def _start(fmu_path, kind, table=None):
    inst = me_instance(fmu_path) if kind == "me" else cs_instance(fmu_path)
    inst.setupExperiment(startTime=0.0)
    for (i, j), value in (table or {}).items():
        inst.setReal([inst.vr[f"table[{i},{j}]"]], [value])
    inst.enterInitializationMode()
    inst.exitInitializationMode()
    if kind == "me":
        inst.enterContinuousTimeMode()
    return inst


def _step_cs(inst, t0, t1, h=0.1):
    values, t = [], t0
    while t < t1 - 1e-12:
        inst.doStep(t, h)
        t = round(t + h, 12)
        values.append(inst.getReal([inst.vr["y[1]"]])[0])
    return values


def test_fmu_states_with_an_external_object_restore_the_trajectory(table_fmus):
    fmu = table_fmus[(Smoothness.ContinuousDerivative, Extrapolation.LastTwoPoints)]
    inst = _start(fmu, "cs")
    try:
        _step_cs(inst, 0.0, 0.5)
        state = inst.getFMUstate()
        first = _step_cs(inst, 0.5, 2.5)
        inst.setFMUstate(state)
        again = _step_cs(inst, 0.5, 2.5)
        assert again == first   # to the bit: the object is shared, its search cache changes no value
        # the state serialized, and set into a second instance that made its own object
        other = _start(fmu, "cs")
        try:
            blob = inst.serializeFMUstate(state)
            restored = other.deSerializeFMUstate(blob)
            other.setFMUstate(restored)
            assert _step_cs(other, 0.5, 2.5) == first
        finally:
            remove(other)
        inst.freeFMUstate(state)
    finally:
        remove(inst)


def test_reset_destroys_the_object_and_the_next_initialization_makes_it_from_the_new_parameters(table_fmus):
    fmu = table_fmus[(Smoothness.LinearSegments, Extrapolation.LastTwoPoints)]
    inst = _start(fmu, "cs")
    try:
        before = _step_cs(inst, 0.0, 0.5)
        inst.reset()
        inst.setupExperiment(startTime=0.0)
        inst.setReal([inst.vr["table[2,2]"]], [4.0])   # y(0.5) = 1.5 -> 4
        inst.enterInitializationMode()
        inst.exitInitializationMode()
        after = _step_cs(inst, 0.0, 0.5)
        changed = [(0.0, 0.0), (0.5, 4.0), *ROWS[2:]]
        assert before[-1] == pytest.approx(1.5, rel=1e-14)
        assert after[-1] == pytest.approx(reference(0.5, changed, Smoothness.LinearSegments, 2), rel=1e-14)
        assert after[2] == pytest.approx(reference(0.3, changed, Smoothness.LinearSegments, 2), rel=1e-14)
    finally:
        remove(inst)


def test_a_parameter_set_during_initialization_makes_the_object_again(table_fmus):
    fmu = table_fmus[(Smoothness.LinearSegments, Extrapolation.LastTwoPoints)]
    inst = cs_instance(fmu)
    try:
        inst.setupExperiment(startTime=0.0)
        inst.enterInitializationMode()   # the object is made here from the defaults
        assert inst.getReal([inst.vr["t_max"]])[0] == 3.0
        inst.setReal([inst.vr["table[6,1]"]], [5.0])   # the last abscissa: 3 -> 5
        assert inst.getReal([inst.vr["t_max"]])[0] == 5.0
        inst.exitInitializationMode()
        _step_cs(inst, 0.0, 4.0, h=0.5)
        assert inst.getReal([inst.vr["y[1]"]])[0] == pytest.approx(2.0 + 0.5 * (4.0 - 2.0) / 3.0, rel=1e-14)
    finally:
        remove(inst)


def test_two_instances_with_different_tables_at_once(table_fmus):
    fmu = table_fmus[(Smoothness.LinearSegments, Extrapolation.LastTwoPoints)]
    a = _start(fmu, "cs")
    b = _start(fmu, "cs", table={(2, 2): -1.5})
    try:
        for t0 in np.arange(0.0, 1.0, 0.1):
            a.doStep(t0, 0.1)
            b.doStep(t0, 0.1)
        assert a.getReal([a.vr["y[1]"]])[0] == pytest.approx(reference(1.0, ROWS, 1, 2), rel=1e-14)
        assert b.getReal([b.vr["y[1]"]])[0] == pytest.approx(1.0, rel=1e-14)
        a.doStep(1.0, 0.2)
        b.doStep(1.0, 0.2)
        rows_b = [(0.0, 0.0), (0.5, -1.5), *ROWS[2:]]
        assert a.getReal([a.vr["y[1]"]])[0] == pytest.approx(reference(1.2, ROWS, 1, 2), rel=1e-14)
        assert b.getReal([b.vr["y[1]"]])[0] == pytest.approx(reference(1.2, rows_b, 1, 2), rel=1e-14)
    finally:
        remove(a)
        remove(b)


def test_freeing_instances_returns_every_allocation_of_the_environment(table_fmus):
    """Allocations through the environment's allocateMemory are all freed by fmi2FreeInstance
    (the arena, slots, object table; a reset between)."""
    from tests.counting_allocator import counted_slave

    slave, live, _ = counted_slave(table_fmus[(Smoothness.ContinuousDerivative, Extrapolation.LastTwoPoints)])
    for _ in range(2):
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        state = slave.getFMUstate()
        for k in range(20):
            slave.doStep(0.1 * k, 0.1)
        slave.freeFMUstate(state)
        slave.reset()
    assert live   # the instance holds memory while it lives
    slave.freeInstance()
    assert not live, f"{len(live)} allocations not freed"


# -- Modelica.Math.Random ---------------------------------------------------------------------

def xorshift64star(state: list[int]) -> tuple[float, list[int]]:
    """One draw of ModelicaRandom_xorshift64star: the state two 32-bit Integers (low word first)."""
    x = (state[0] & 0xFFFFFFFF) | ((state[1] & 0xFFFFFFFF) << 32)
    mask = (1 << 64) - 1
    x ^= x >> 12
    x = (x ^ (x << 25)) & mask
    x ^= x >> 27
    x = (x * 2685821657736338717) & mask
    signed = x - (1 << 64) if x >> 63 else x
    words = [x & 0xFFFFFFFF, x >> 32]
    return signed * 2.0**-64 + 0.5, [w - (1 << 32) if w >> 31 else w for w in words]


def draws(local_seed: int, global_seed: int, n: int) -> list[float]:
    state = [126247697, global_seed] if local_seed == 0 and global_seed == 0 else [local_seed, global_seed]
    for _ in range(10):
        _, state = xorshift64star(state)
    out = []
    for _ in range(n):
        r, state = xorshift64star(state)
        out.append(r)
    return out


def test_xorshift64star_draws_what_the_algorithm_gives(tmp_path):
    seeds = [(0, 0), (7, 11), (-123456789, 987654321)]
    variables, equations = [], []
    for s, (local, global_) in enumerate(seeds):
        for k in range(1, 6):
            name = f"r{s}[{k}]"
            variables.append(unknown(name))
            equations.append(equal(v(name), call("Test.draws", local, global_, 5, **{"$element": k})))
    fmu = build_fmu(flat_class("Random", variables, equations, xorshift64star_functions()), tmp_path)
    result = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=0.1, output_interval=0.1)
    for s, (local, global_) in enumerate(seeds):
        want = draws(local, global_, 5)
        got = [result[f"r{s}[{k}]"][-1] for k in range(1, 6)]
        assert got == want, (local, global_)   # to the bit
        assert all(0.0 < r <= 1.0 for r in got)


# -- CombiTable1Ds and CombiTable2Ds -----------------------------------------------------------

ROWS_1D = [(0.0, 0.0, 1.0), (1.0, 2.0, -1.0), (2.0, 1.0, 0.0), (3.0, 5.0, 2.0)]
GRID_2D = [(0.0, 0.0, 1.0, 2.0), (0.0, 0.0, 1.0, 4.0), (1.0, 2.0, 3.0, 1.0), (2.0, 0.0, 5.0, 2.0)]


def linear_1d(u, rows, column):
    x = np.array([r[0] for r in rows])
    y = np.array([r[column] for r in rows])
    i = 0 if u < x[0] else len(x) - 2 if u >= x[-1] else np.searchsorted(x, u, side="right") - 1
    return y[i] + (y[i + 1] - y[i]) * (u - x[i]) / (x[i + 1] - x[i])


def bilinear(u1, u2, grid):
    g = np.array(grid)
    x1, x2, z = g[1:, 0], g[0, 1:], g[1:, 1:]
    i = int(np.clip(np.searchsorted(x1, u1, side="right") - 1, 0, len(x1) - 2))
    j = int(np.clip(np.searchsorted(x2, u2, side="right") - 1, 0, len(x2) - 2))
    s, t = (u1 - x1[i]) / (x1[i + 1] - x1[i]), (u2 - x2[j]) / (x2[j + 1] - x2[j])
    return ((1 - s) * (1 - t) * z[i, j] + s * (1 - t) * z[i + 1, j] + (1 - s) * t * z[i, j + 1]
            + s * t * z[i + 1, j + 1])


def test_combi_table_1d_and_2d_interpolate_as_computed_here(tmp_path):
    from tests.msl_functions import matrix_tables_class
    fmu = build_fmu(matrix_tables_class("MatrixTables", ROWS_1D, GRID_2D), tmp_path)
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=4.0, output_interval=0.125)
        for row in result:
            t = row["time"]
            assert row["y1[1]"] == pytest.approx(linear_1d(t, ROWS_1D, 1), rel=1e-13, abs=1e-13), t
            assert row["y1[2]"] == pytest.approx(linear_1d(t, ROWS_1D, 2), rel=1e-13, abs=1e-13), t
            assert row["y2"] == pytest.approx(bilinear(t / 2, 2 - t / 2, GRID_2D), rel=1e-13, abs=1e-13), t


def test_a_failing_constructor_fails_fmi2_enter_initialization_mode(tmp_path):
    # a table whose abscissa decreases: ModelicaStandardTables refuses it when the object is made
    rows = [(0.0, 0.0), (2.0, 1.0), (1.0, 2.0)]
    fmu = build_fmu(table_class("TableBad", rows, Smoothness.LinearSegments, Extrapolation.HoldLastPoint), tmp_path)
    slave = cs_instance(fmu)
    try:
        slave.setupExperiment(startTime=0.0)
        with pytest.raises(Exception, match="status 3"):
            slave.enterInitializationMode()
        text = "\n".join(slave.messages)
        assert "Modelica.Blocks.Types.ExternalCombiTimeTable.constructor: " in text, text
        assert "fmi2EnterInitializationMode: model check failed" in text
    finally:
        remove(slave)
