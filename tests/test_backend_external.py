"""External functions (MLS 12.9) compiled by the back end: ``external "builtin"``, ``external
"C"`` with Include code that reports through ModelicaUtilities (messages, warnings, errors,
allocated strings), with a library prebuilt in a LibraryDirectory and its header in an
IncludeDirectory, without an Include (the MLS prototype), and the refusals."""

from __future__ import annotations

import math
import subprocess
import threading
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from fmuexport import flat
from fmuexport.errors import ExportError
from tests.fmu_calls import cs_instance, remove
from tests.flat_builders import (arr, assign, build_fmu, call, equal, flat_class, function, integer, parameter, real,
                                 size, string, unknown, v)

REPORTING = r"""
#include <math.h>
#include <string.h>
#include "ModelicaUtilities.h"
static double checked_log(double x) {
    if (x <= 0.0) ModelicaFormatError("checked_log: x = %.16g is not positive", x);
    if (x > 100.0) ModelicaFormatError("checked_log: x = %.16g is above 100", x);
    if (x < 0.5) ModelicaFormatWarning("checked_log: x = %.16g is small", x);
    ModelicaFormatMessage("checked_log(%.16g)", x);
    return log(x);
}
static const char *greeting(const char *name) {
    char *s = ModelicaAllocateString(strlen(name) + 6);
    memcpy(s, "Hello ", 6);
    memcpy(s + 6, name, strlen(name));
    return s;
}
static int text_length(const char *s) { return (int)strlen(s); }
static int hx_counter = 0;
static double next_count(void) { return ++hx_counter; }
"""


def _ext(name, output, args, include="", **annotations):
    return flat.External("C", name, output, tuple(a.node for a in args), (include,) if include else (),
                         tuple(annotations.get("libraries", ())), tuple(annotations.get("include_directories", ())),
                         tuple(annotations.get("library_directories", ())))


def _builtin(name, output, args):
    return flat.External("builtin", name, output, tuple(a.node for a in args))


@pytest.fixture(scope="module")
def reporting_fmu(tmp_path_factory):
    checked = function("F.checkedLog", [real("x")], [real("y")], line=5,
                       external=_ext("checked_log", "y", (v("x"),), REPORTING))
    greet = function("F.greeting", [string("name")], [string("s")], line=10,
                     external=_ext("greeting", "s", (v("name"),), REPORTING))
    length = function("F.length", [string("s")], [integer("n")], line=15,
                      external=_ext("text_length", "n", (v("s"),), REPORTING))
    greeted = function("F.greetedLength", [string("name")], [integer("n")], [string("g")], line=20, body=[
        assign(v("g"), call("F.greeting", v("name"))), assign(v("g"), v("g") + "!"),
        assign(v("n"), call("F.length", v("g")))])
    cube_root = function("F.cbrt", [real("x")], [real("y")], line=25, external=_builtin("cbrt", "y", (v("x"),)))
    count = function("F.count", [], [real("n")], line=30, impure=True,
                     external=_ext("next_count", "n", (), REPORTING))
    twice = function("F.twice", [], [real("a"), real("b")], line=35, impure=True,
                     body=[assign(v("a"), call("F.count")), assign(v("b"), v("a"))])
    variables = [parameter("p", 2.0), unknown("y"), unknown("n", "Integer"), unknown("r"), unknown("a"),
                 unknown("b")]
    equations = [equal(v("y"), call("F.checkedLog", v("p") + v("time"))),
                 equal(v("n"), call("F.greetedLength", "Modelica")),
                 equal(v("r"), call("F.cbrt", 27 * v("time") + 8)),
                 equal(v("a"), call("F.twice", **{"$output": 1})), equal(v("b"), call("F.twice", **{"$output": 2}))]
    fc = flat_class("Reporting", variables, equations, [checked, greet, length, greeted, cube_root, count, twice])
    return build_fmu(fc, tmp_path_factory.mktemp("reporting"))


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_include_code_and_builtin_functions_compute(reporting_fmu, fmi_type):
    result = simulate_fmu(str(reporting_fmu), fmi_type=fmi_type, stop_time=1.0, output_interval=0.25)
    for row in result:
        t = row["time"]
        assert row["y"] == pytest.approx(math.log(2.0 + t), rel=1e-15)
        assert row["n"] == len("Hello Modelica!")
        assert row["r"] == pytest.approx((27 * t + 8) ** (1 / 3), rel=1e-15)


def _cs_until(fmu_path, p, t_end=1.0):
    fmu = cs_instance(fmu_path)
    fmu.setupExperiment(startTime=0.0)
    fmu.setReal([fmu.vr["p"]], [p])
    error = None
    try:
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t = 0.0
        while t < t_end - 1e-12:
            fmu.doStep(t, 0.25)
            t += 0.25
    except Exception as e:   # noqa: BLE001 -- the FMI call's exception, looked at below
        error = e
    return fmu, error


def test_modelica_error_from_external_code_is_an_fmi_error_with_its_message(reporting_fmu):
    fmu, error = _cs_until(reporting_fmu, -1.0)
    try:
        assert error is not None and "status 3" in str(error)
        assert "F.checkedLog: checked_log: x = -1 is not positive" in fmu.messages, fmu.messages
    finally:
        remove(fmu)


def test_modelica_warnings_and_messages_are_logged_and_the_call_goes_on(reporting_fmu):
    fmu, error = _cs_until(reporting_fmu, 0.25, t_end=0.5)
    try:
        assert error is None
        assert "F.checkedLog: checked_log: x = 0.25 is small" in fmu.messages
        assert "checked_log(0.25)" in fmu.messages   # ModelicaFormatMessage (logAll: logging is on)
        assert not any("is small" in m and "x = 0.75" in m for m in fmu.messages)
    finally:
        remove(fmu)


def test_two_instances_keep_their_messages_apart(reporting_fmu):
    good, error_good = _cs_until(reporting_fmu, 3.0)
    bad, error_bad = _cs_until(reporting_fmu, -2.0)
    try:
        assert error_good is None and error_bad is not None
        assert not any("not positive" in m for m in good.messages)
        assert any("x = -2 is not positive" in m for m in bad.messages)
        assert good.getReal([good.vr["y"]])[0] == pytest.approx(math.log(4.0), rel=1e-15)
    finally:
        remove(good)
        remove(bad)


def test_an_impure_function_is_called_once_per_evaluation_for_all_its_outputs(reporting_fmu):
    result = simulate_fmu(str(reporting_fmu), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.1)
    assert all(row["a"] == row["b"] for row in result)   # one call gave both outputs
    assert all(np.diff(result["a"]) > 0)                  # and it is called again at each evaluation


def test_two_instances_on_two_threads_report_each_its_own_error(reporting_fmu):
    """ModelicaError finds the run-time of its own instance (the thread's), never another's."""
    instances = {"good": (cs_instance(reporting_fmu, "good"), 3.0), "bad": (cs_instance(reporting_fmu, "bad"), 99.5)}
    outcome: dict[str, object] = {}

    def run(name):
        fmu, p = instances[name]
        try:
            fmu.setupExperiment(startTime=0.0)
            fmu.setReal([fmu.vr["p"]], [p])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            for k in range(400):
                fmu.doStep(k * 0.0025, 0.0025)
            outcome[name] = fmu.getReal([fmu.vr["y"]])[0]
        except Exception as error:   # noqa: BLE001 -- kept and looked at below
            outcome[name] = error

    threads = [threading.Thread(target=run, args=(name,)) for name in instances]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    try:
        good, bad = instances["good"][0], instances["bad"][0]
        assert outcome["good"] == pytest.approx(math.log(4.0), rel=1e-12)
        assert isinstance(outcome["bad"], Exception)
        assert any("is above 100" in m for m in bad.messages)
        assert not any("is above 100" in m for m in good.messages)
    finally:
        for fmu, _ in instances.values():
            remove(fmu)


# -- a library prebuilt in a LibraryDirectory ---------------------------------------------------

USERLIB_H = "double userCubic(double x, double a);\n"
USERLIB_C = "double userCubic(double x, double a) { return a * x * x * x; }\n" \
            "#include <stddef.h>\n" \
            "double userSum(const double *x, size_t n) { double s = 0; size_t k; " \
            "for (k = 0; k < n; k++) s += x[k]; return s; }\n"


@pytest.fixture(scope="module")
def userlib(tmp_path_factory):
    """``Resources/Include/userlib.h`` and ``Resources/Library/linux64/libuserlib.a``."""
    root = tmp_path_factory.mktemp("userlib")
    include, library = root / "Resources" / "Include", root / "Resources" / "Library" / "linux64"
    include.mkdir(parents=True)
    library.mkdir(parents=True)
    (include / "userlib.h").write_text(USERLIB_H)
    (root / "userlib.c").write_text(USERLIB_C)
    subprocess.run(["cc", "-O2", "-fPIC", "-c", str(root / "userlib.c"), "-o", str(root / "userlib.o")], check=True)
    subprocess.run(["ar", "rcs", str(library / "libuserlib.a"), str(root / "userlib.o")], check=True)
    return str(include), str(library.parent)


def _library_class(include, library, name="userlib"):
    cubic = function("U.cubic", [real("x"), real("a")], [real("y")], line=3, external=_ext(
        "userCubic", "y", (v("x"), v("a")), '#include "userlib.h"', libraries=(name,),
        include_directories=(include,), library_directories=(library,)))
    total = function("U.total", [real("x", None)], [real("y")], line=8, external=_ext(
        "userSum", "y", (v("x"), size(v("x"), 1)), libraries=(name,), library_directories=(library,)))
    variables = [unknown("c"), unknown("s")]
    equations = [equal(v("c"), call("U.cubic", v("time") + 1, 2.0)),
                 equal(v("s"), call("U.total", arr(1.0, v("time"), 3.0)))]
    return flat_class("Library", variables, equations, [cubic, total])


def test_a_library_from_a_library_directory_is_linked_and_shipped(userlib, tmp_path):
    include, library = userlib
    fmu = build_fmu(_library_class(include, library), tmp_path)
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=1.0, output_interval=0.5)
        for row in result:
            assert row["c"] == pytest.approx(2.0 * (row["time"] + 1) ** 3, rel=1e-15)
            assert row["s"] == pytest.approx(4.0 + row["time"], rel=1e-15)
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        assert "sources/extern/Include/userlib.h" in names   # the header the Include code reads
        assert "sources/libraries/linux64/libuserlib.a" in names
        cmake = z.read("sources/CMakeLists.txt").decode()
        assert "libraries/linux64/libuserlib.a" in cmake
        model_c = z.read("sources/model.c").decode()
    assert '#include "extern/Include/userlib.h"' in model_c   # the Include code reads the copy
    # without an Include, the prototype is the MLS's: arrays as const pointers, sizes as size_t
    assert "double userSum(const double *, size_t);" in model_c
    sources = read_model_description(str(fmu)).buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert {"model.c", "functions.c", "ModelicaUtilities.c"} <= set(sources), sources


def test_a_library_found_nowhere_is_refused_naming_it_and_where_it_was_looked_for(userlib, tmp_path):
    include, library = userlib
    with pytest.raises(ExportError) as error:
        build_fmu(_library_class(include, library, name="nolib"), tmp_path)
    text = str(error.value)
    assert "library 'nolib'" in text and "function U.cubic" in text, text
    assert f"{library}/linux64/libnolib.a" in text, text


def test_a_fortran_function_is_refused_naming_the_function_and_its_line(tmp_path):
    fn = function("L.dgesv", [real("A", None, None)], [real("x", None)], line=42,
                  external=flat.External("FORTRAN 77", "dgesv", None, ()))
    fc = flat_class("Fortran", [unknown("y")], [equal(v("y"), call("L.dgesv", arr(arr(1.0)),
                                                                   **{"$element": 1}))], [fn])
    with pytest.raises(ExportError, match=r'function L\.dgesv \(Funcs\.mo:42\): external "FORTRAN 77" is not '
                                          r"supported by the exporter"):
        build_fmu(fc, tmp_path)
