"""The MSL regression run (``python -m regression``, issue 28): its machinery and its verdicts.

Without the library: the reading of the references (``creation.txt`` in both of its styles, a
malformed one), csv-compare's tube (its size, its shape against a brute-force Minkowski sum,
hand-made cases: a shifted jump, a drift, an early end, a missing signal, a constant signal,
Booleans, values not finite), what an export came to (a refusal with its message and place, a
crash, a hang, a rejected command line), and an end-to-end run of the real exporter on a small
stand-in library with analytic references (a pass, a wrong answer, a signal missing, a value not
finite, no reference CSV, a refusal), ``results.json`` and the table merged by example name, the
command line's messages on bad input.

With ``../shared/msl`` (skipped, saying why, where it is absent): the references as its README
describes them, and a sample of one example per package that must export and pass, never with a
wrong answer.  The slow tier runs all of them against the issue's bar.
"""

from __future__ import annotations

import ast
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from regression.__main__ import main
from regression.errors import EXIT_BAD_INPUT, EXIT_WRONG_ANSWER, RegressionError
from regression.exporter import Exporter, export_command, export_example, exporter_interface, interpret
from regression.process import Completed
from regression.references import Experiment, find_examples, read_creation, read_reference, select
from regression.report import BEGIN, END, render, row
from regression.run import Settings, default_library, run
from regression.simulate import judge_report
from regression.tube import TubeSize, compare, tube_bounds, tube_size

ROOT = Path(__file__).resolve().parents[1]
MSL = default_library()
needs_msl = pytest.mark.skipif(not (MSL / "Modelica" / "package.mo").is_file() or not (MSL / "reference").is_dir(),
                               reason=f"the MSL and its references are not at {MSL} (../shared/msl beside the "
                                      "repository)")

# --------------------------------------------------------------------------------------------------
# the references

DYMOLA_2020X = """[ResultCreationLog]
modelName="Modelica.Blocks.Examples.PID_Controller"

// Experiment settings (standardized annotation)
StartTime=0
StopTime=4 // from model
Interval=0.0008 // (stopTime-startTime)/5000
Tolerance=1e-06 // used default, because no tolerance annotation in model

// The following lines can be used as mos-script in Dymola
simulateModel(
  startTime=0,
  stopTime=4,
  tolerance=1e-06);
"""

DYMOLA_2023X = """[ResultCreationLog]
modelName = "Modelica.Mechanics.Translational.Examples.EddyCurrentBrake"
gitStatus =
StartTime = 0.0    // set by user or program default value
StopTime = 1.0    // from experiment annotation
Interval = 0.0005    // set by user or program default value
Tolerance = 1e-06    // set by user or program default value
"""


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_creation_txt_in_both_styles_of_the_references(tmp_path):
    assert read_creation(_write(tmp_path / "a" / "creation.txt", DYMOLA_2020X)) == Experiment(0.0, 4.0, 0.0008, 1e-6)
    assert read_creation(_write(tmp_path / "b" / "creation.txt", DYMOLA_2023X)) == Experiment(0.0, 1.0, 0.0005, 1e-6)
    assert Experiment(0.0, 4.0, 0.0008, 1e-6).points == 5001


@pytest.mark.parametrize("text, message", [
    (DYMOLA_2020X.replace("Tolerance=1e-06", "Tol=1e-06"), "no Tolerance line"),
    (DYMOLA_2020X.replace("StopTime=4", "StopTime=four"), "creation.txt:6: StopTime: 'four' is not a number"),
    (DYMOLA_2020X.replace("StopTime=4", "StopTime=nan"), "creation.txt:6: StopTime: 'nan' is not a finite number"),
    (DYMOLA_2020X + "Interval=0.1\n", "Interval is given twice"),
    (DYMOLA_2020X.replace("StopTime=4", "StopTime=0"), "StopTime 0 is not after StartTime 0"),
    (DYMOLA_2020X.replace("Interval=0.0008", "Interval=-1"), "Interval and Tolerance must be > 0"),
])
def test_a_malformed_creation_txt_is_an_error_that_names_it(tmp_path, text, message):
    path = _write(tmp_path / "creation.txt", text)
    with pytest.raises(RegressionError, match=r"creation\.txt") as caught:
        read_creation(path)
    assert message in str(caught.value)
    assert str(path) in str(caught.value)


def _reference(root: Path, name: str, frame: pd.DataFrame | None, signals: list[str],
               experiment: str = "StartTime=0\nStopTime=1 // from model\nInterval=0.0005\nTolerance=1e-06\n",
               time_header: str = "time") -> Path:
    """A reference directory as the Modelica Association's: creation.txt, comparisonSignals.txt, the CSV."""
    directory = root.joinpath(*name.split("."))
    _write(directory / "creation.txt", f'[ResultCreationLog]\nmodelName="{name}"\n\n{experiment}')
    _write(directory / "comparisonSignals.txt", "\n".join(["time", *signals]) + "\n")
    if frame is not None:
        frame.rename(columns={"time": time_header}).to_csv(directory / f"{directory.name}.csv", index=False,
                                                          float_format="%.17g")
    return directory


def test_examples_are_found_with_their_package_nested_packages_included(tmp_path):
    frame = pd.DataFrame({"time": [0.0, 1.0], "a": [1.0, 2.0]})
    _reference(tmp_path, "Modelica.Blocks.Examples.Noise.UniformNoise", frame, ["a"], time_header="Time")
    _reference(tmp_path, "Modelica.Mechanics.Rotational.Examples.First", frame, ["a"])
    _reference(tmp_path, "Modelica.Mechanics.Translational.Examples.First", None, ["a"])
    examples = find_examples(tmp_path)
    assert [(e.name, e.package, e.csv is not None) for e in examples] == [
        ("Modelica.Blocks.Examples.Noise.UniformNoise", "Blocks", True),
        ("Modelica.Mechanics.Rotational.Examples.First", "Mechanics.Rotational", True),
        ("Modelica.Mechanics.Translational.Examples.First", "Mechanics.Translational", False)]
    assert examples[0].short_name == "Noise.UniformNoise"
    assert list(read_reference(examples[0]).columns) == ["time", "a"]  # "Time" read as time
    assert find_examples(tmp_path / "Modelica")[0].name == examples[0].name  # Modelica/ itself
    # --only: full names, without Modelica., last names, globs; each pattern must match
    assert [e.name for e in select(examples, ["UniformNoise"])] == [examples[0].name]
    assert len(select(examples, ["Mechanics.*"])) == 2
    assert len(select(examples, ["*.First"])) == 2
    assert select(examples, None) == examples
    with pytest.raises(RegressionError, match=r"--only Frist: no such example .*did you mean .*First"):
        select(examples, ["Frist"])


def test_a_reference_that_lacks_a_compared_signal_or_its_time_is_an_error_that_names_the_csv(tmp_path):
    frame = pd.DataFrame({"time": [0.0, 1.0], "a": [1.0, 2.0]})
    _reference(tmp_path, "Modelica.Blocks.Examples.A", frame, ["a", "b"])
    _reference(tmp_path, "Modelica.Blocks.Examples.B", frame.rename(columns={"time": "tau"}), ["a"])
    a, b = find_examples(tmp_path)
    with pytest.raises(RegressionError, match=r"A\.csv: no column b"):
        read_reference(a)
    with pytest.raises(RegressionError, match=r"B\.csv: the first column is 'tau', not time"):
        read_reference(b)
    with pytest.raises(RegressionError, match="no such directory"):
        find_examples(tmp_path / "nowhere")
    _write(tmp_path / "C" / "Modelica" / "Blocks" / "Examples" / "C" / "creation.txt",
           '[ResultCreationLog]\nmodelName="Modelica.Blocks.Examples.Other"\n' + DYMOLA_2023X.split("\n", 2)[2])
    _write(tmp_path / "C" / "Modelica" / "Blocks" / "Examples" / "C" / "comparisonSignals.txt", "time\na\n")
    with pytest.raises(RegressionError, match="modelName is 'Modelica.Blocks.Examples.Other'"):
        find_examples(tmp_path / "C")


# --------------------------------------------------------------------------------------------------
# csv-compare's tube


def test_the_tube_size_is_csv_compares():
    """``X = 0.002 * max(span, |t0|)``, ``Y = 0.002 * max(range, |min|, 0.001)`` (its legacy base)."""
    t = np.array([0.0, 2.0, 4.0])
    assert tube_size(t, np.array([-1.0, 0.0, 1.0])) == TubeSize(0.008, 0.004)
    assert tube_size(t, np.array([10.0, 11.0, 12.0])).height == pytest.approx(0.02)  # |min| 10, not the range 2
    assert tube_size(t, np.array([-12.0, -11.0, -10.0])).height == pytest.approx(0.024)  # |min| 12
    assert tube_size(t, np.zeros(3)).height == pytest.approx(2e-6)  # the nominal 0.001
    assert tube_size(t, np.full(3, 5.0)).height == pytest.approx(0.01)  # a constant: |min|
    assert tube_size(np.array([10.0, 11.0]), np.array([0.0, 1.0])).width == pytest.approx(0.02)  # |t0| 10 > span 1
    assert tube_size(t, np.array([0.0, 1.0, 0.0]), tolerance=0.01).width == pytest.approx(0.04)


def _minkowski(t_ref, y_ref, t, size):
    """The tube by its definition, segment by segment: the lowest and highest point of the
    piecewise-linear reference within the closed window [t - X, t + X], minus and plus Y."""
    lower, upper = [], []
    for x in t:
        a, b = x - size.width * (1 + 1e-9), x + size.width * (1 + 1e-9)
        values = []
        for t0, t1, y0, y1 in zip(t_ref[:-1], t_ref[1:], y_ref[:-1], y_ref[1:]):
            if t1 < a or t0 > b:
                continue
            if t1 == t0:
                values += [y0, y1]
            else:
                values += [y0 + (y1 - y0) * (c - t0) / (t1 - t0) for c in (max(t0, a), min(t1, b))]
        lower.append(min(values) - size.height)
        upper.append(max(values) + size.height)
    return np.array(lower), np.array(upper)


def test_the_tube_is_the_minkowski_sum_of_the_reference_and_the_rectangle():
    """csv-compare's Rectangle algorithm: the envelope of a rectangle on every reference point along
    its polyline; with two rows at one time (an event), at the ends of the span too."""
    rng = np.random.default_rng(28)
    for _ in range(60):
        n = int(rng.integers(3, 25))
        t_ref = np.sort(rng.uniform(0.0, 1.0, n))
        t_ref[1], t_ref[-2] = t_ref[0], t_ref[-1]  # events at the start and at the end
        t_ref[n // 2] = t_ref[n // 2 - 1]
        y_ref = rng.normal(size=n)
        size = TubeSize(float(rng.uniform(0.002, 0.2)), float(rng.uniform(0.0, 0.1)))
        t = np.clip(np.concatenate([rng.uniform(0, 1, 30), t_ref, t_ref + size.width, t_ref - size.width]),
                    t_ref[0], t_ref[-1])
        lower, upper = tube_bounds(t_ref, y_ref, t, size)
        expected_lower, expected_upper = _minkowski(t_ref, y_ref, t, size)
        np.testing.assert_allclose(lower, expected_lower, rtol=0, atol=1e-12)
        np.testing.assert_allclose(upper, expected_upper, rtol=0, atol=1e-12)


T = np.linspace(0.0, 1.0, 2001)  # 1 s at 0.5 ms: X = 2 ms, four output intervals


def _frame(t, **signals):
    return pd.DataFrame({"time": t, **signals})


def _step(t, at):
    return np.where(t < at, 0.0, 1.0)


def test_a_jump_shifted_within_the_tubes_width_passes_and_one_shifted_beyond_it_fails():
    """csv-compare's README: the tolerance sets "the width of the tube at discontinuity in
    x-direction" (0.002 of the span: 2 ms here)."""
    t_ref = np.sort(np.concatenate([T, [0.5]]))  # two rows at the event, as Dymola writes them
    y_ref = _step(t_ref, 0.5)
    y_ref[np.flatnonzero(t_ref == 0.5)[0]] = 0.0
    reference = _frame(t_ref, y=y_ref)
    fine = np.linspace(0.0, 1.0, 100001)  # a result sampled finely enough to see the tube's edge
    assert compare(_frame(fine, y=_step(fine, 0.5019)), reference, ["y"]).passed
    assert compare(_frame(fine, y=_step(fine, 0.4981)), reference, ["y"]).passed
    late = compare(_frame(fine, y=_step(fine, 0.5021)), reference, ["y"])
    assert not late.passed
    assert late.worst.first_outside == pytest.approx(0.50201, abs=2e-5)
    assert late.worst.relative == pytest.approx(1.0 / 0.002 - 1.0)  # at the jump: all of it, in tube heights
    assert not compare(_frame(fine, y=_step(fine, 0.4979)), reference, ["y"]).passed


def test_a_drift_leaves_the_tube_where_a_small_offset_does_not():
    """On a ramp of slope 1 the tube reaches ``Y + 1 * X`` = 0.002 + 0.002 above and below it (the
    width counts where the reference is steep, the height where it is flat), but only ``Y``
    within ``X`` of the span's end, where the window is clipped (csv-compare's FixBoundaries)."""
    reference = _frame(T, x=T)
    offset = compare(_frame(T, x=T + 0.0039), reference, ["x"])
    assert (offset.worst.outside, offset.worst.first_outside) == (4, pytest.approx(0.9985))
    assert compare(_frame(T, x=T + 0.0019), reference, ["x"]).passed
    drift = compare(_frame(T, x=T + 0.01 * T), reference, ["x"])
    assert not drift.passed
    worst = drift.worst
    assert worst.first_outside == pytest.approx(0.4, abs=1e-3)  # where 0.01 t exceeds 0.004
    assert worst.worst_time == pytest.approx(1.0)
    assert worst.excess == pytest.approx(0.01 - 0.002, abs=1e-9)  # at the end: Y only
    assert worst.relative == pytest.approx(4.0)  # in half-heights of 0.002
    assert drift.summary().startswith("x: 0.008 outside the tube (4 x its half-height 0.002) at t = 1 s")


def test_a_run_that_ends_early_fails_on_every_signal():
    reference = _frame(T, x=T, y=2 * T)
    early = compare(_frame(T[T <= 0.9], x=T[T <= 0.9], y=2 * T[T <= 0.9]), reference, ["x", "y"])
    assert not early.passed
    assert early.reason.startswith("the run ended early: it covers 0 to 0.9 s, the reference 0 to 1 s")
    assert all(not s.passed for s in early.signals)
    late_start = compare(_frame(T[T >= 0.1], x=T[T >= 0.1], y=2 * T[T >= 0.1]), reference, ["x", "y"])
    assert "does not cover the reference" in late_start.reason
    # points beyond the reference's end are not judged (csv-compare does not extrapolate it)
    longer = np.linspace(0.0, 2.0, 4001)
    assert compare(_frame(longer, x=np.where(longer <= 1, longer, 99.0), y=2 * longer), reference, ["x", "y"]).passed


def test_a_missing_signal_fails_and_is_told_apart_from_a_wrong_one():
    reference = _frame(T, x=T, y=2 * T)
    result = compare(_frame(T, x=T), reference, ["x", "y"])
    assert not result.passed
    assert result.missing == ["y"]
    assert [s.signal for s in result.failed] == ["y"]
    assert result.summary() == "y: not in the result"


def test_a_constant_signal_has_a_tube_from_its_value_or_the_nominal():
    reference = _frame(T, c=np.full(T.size, 5.0), z=np.zeros(T.size))  # Y = 0.01 and 2e-6
    assert compare(_frame(T, c=np.full(T.size, 5.009), z=np.full(T.size, 1.9e-6)), reference, ["c", "z"]).passed
    assert not compare(_frame(T, c=np.full(T.size, 5.02), z=np.zeros(T.size)), reference, ["c", "z"]).passed
    outside = compare(_frame(T, c=np.full(T.size, 5.0), z=np.full(T.size, 1e-5)), reference, ["c", "z"])
    assert [s.signal for s in outside.failed] == ["z"]


def test_booleans_and_integers_are_compared_as_numbers():
    reference = _frame(T, on=_step(T, 0.5), mode=np.where(T < 0.3, -1.0, np.where(T < 0.6, 0.0, 2.0)))
    result = _frame(T, on=T >= 0.501, mode=np.where(T < 0.3, -1, np.where(T < 0.6, 0, 2)))  # bool, int
    assert compare(result, reference, ["on", "mode"]).passed
    wrong_mode = _frame(T, on=T >= 0.5, mode=np.where(T < 0.3, -1, np.where(T < 0.6, 1, 2)))
    assert [s.signal for s in compare(wrong_mode, reference, ["on", "mode"]).failed] == ["mode"]


def test_a_value_that_is_not_finite_is_outside_the_tube():
    reference = _frame(T, x=T)
    x = T.copy()
    x[1500:] = np.nan
    result = compare(_frame(T, x=x), reference, ["x"])
    assert not result.passed
    assert result.worst.reason == "not finite from t = 0.75 s (501 points)"
    assert result.worst.severity() == math.inf


def test_a_simulation_that_ends_early_or_is_not_finite_has_failed():
    experiment = Experiment(0.0, 1.0, 0.001, 1e-6)
    ok = {"status": "ok", "message": "", "end_time": 1.0}
    assert judge_report(ok, experiment) == ("ok", "")
    assert judge_report({**ok, "end_time": 1.0 - 1e-7}, experiment) == ("ok", "")
    assert judge_report({**ok, "end_time": 0.999}, experiment) == (
        "failed", "ended at t = 0.999 s, before the stop time 1 s")
    assert judge_report({**ok, "nonfinite": ["x", 0.25]}, experiment) == ("failed", "x is not finite at t = 0.25 s")
    assert judge_report({"status": "failed", "message": "FMICallException: fmi2DoStep failed"}, experiment) == (
        "failed", "FMICallException: fmi2DoStep failed")


# --------------------------------------------------------------------------------------------------
# what an export came to

LIBRARY = Path("/lib/msl")


def _done(returncode, stderr="", stdout="", timed_out=False):
    return Completed(["fmuexport"], returncode, stdout, stderr, 1.5, timed_out)


def test_a_refusal_is_recorded_with_its_first_line_and_its_place(tmp_path):
    stderr = ("warning: something to say first\n"
              "error: /lib/msl/Modelica/Blocks/Continuous.mo:767:12: a name with a leading dot "
              "(.Modelica.Blocks.Types.Init) is not supported\n  more detail\n")
    export = interpret(_done(2, stderr), LIBRARY, tmp_path, 60)
    assert export.status == "refused"
    assert export.message == ("Modelica/Blocks/Continuous.mo:767:12: a name with a leading dot "
                              "(.Modelica.Blocks.Types.Init) is not supported")
    assert export.where == "Modelica/Blocks/Continuous.mo:767:12"
    assert "more detail" in export.log


def test_the_warnings_of_an_export_are_kept_with_it(tmp_path):
    fmu = tmp_path / "M.fmu"
    fmu.write_bytes(b"")
    stderr = ("warning: M: the algebraic loop for y (/lib/msl/Modelica/M.mo:3) switches a limiter "
              "without an event: the result may be wrong\n")
    export = interpret(_done(0, stderr, stdout=f"{fmu}\n"), LIBRARY, tmp_path, 60)
    assert export.exported
    assert export.warnings == ["M: the algebraic loop for y (Modelica/M.mo:3) switches a limiter without an "
                               "event: the result may be wrong"]
    assert interpret(_done(0, "", stdout=f"{fmu}\n"), LIBRARY, tmp_path, 60).warnings == []


@pytest.mark.parametrize("done, status, message", [
    (_done(1, 'Traceback (most recent call last):\n  File "/r/fmuexport/codegen.py", line 42, in emit\n'
              "KeyError: 'x'\n"), "crashed", "traceback: KeyError: 'x'"),
    (_done(-11), "crashed", "killed by SIGSEGV"),
    (_done(None, timed_out=True), "timeout", "no answer within 60 s (killed)"),
    (_done(2, "usage: python -m fmuexport [-h] {build,export,check} ...\n"
              "python -m fmuexport: error: unrecognized arguments: --modelica-path\n"),
     "error", "the exporter rejected its command line: python -m fmuexport: error: unrecognized arguments: "
              "--modelica-path"),
    (_done(0, stdout="done\n"), "error", "exit 0 but no FMU in"),
    (_done(2), "error", "exit 2 and no message"),
])
def test_a_crash_a_hang_or_a_rejected_command_line_is_not_a_refusal(tmp_path, done, status, message):
    export = interpret(done, LIBRARY, tmp_path, 60)
    assert (export.status, export.exported) == (status, False)
    assert export.message.startswith(message)
    if status == "crashed" and "Traceback" in done.stderr:
        assert export.where == "/r/fmuexport/codegen.py:42"


def test_an_exporter_that_hangs_is_stopped_at_the_time_limit(tmp_path):
    hangs = Exporter(command=(sys.executable, "-c", "import time; time.sleep(60)"))
    began = time.monotonic()
    export = export_example(hangs, tmp_path, "Modelica.Blocks.Examples.X", tmp_path / "out", timeout=1.0)
    assert export.status == "timeout"
    assert time.monotonic() - began < 15


def test_an_exporter_that_raises_is_a_crash_with_its_exception(tmp_path):
    raises = Exporter(command=(sys.executable, "-c", "raise RuntimeError('the back end fell over')"))
    export = export_example(raises, tmp_path, "Modelica.Blocks.Examples.X", tmp_path / "out", timeout=30)
    assert (export.status, export.message) == ("crashed", "traceback: RuntimeError: the back end fell over")


def test_the_library_is_given_as_the_exporter_takes_it(tmp_path):
    """``--modelica-path`` where ``export --help`` offers it, else the library's paths."""
    offers = Exporter(command=(sys.executable, "-c", "print('usage: export [--modelica-path DIR] --class C')"))
    lacks = Exporter(command=(sys.executable, "-c", "print('usage: export paths [paths ...] --class C')"))
    assert (exporter_interface(offers), exporter_interface(lacks)) == ("modelica-path", "paths")
    library = _write(tmp_path / "msl" / "Modelica" / "package.mo", "package Modelica end Modelica;").parents[1]
    (library / "Complex.mo").write_text("")
    new = export_command(Exporter(command=("fmuexport",)), library, "Modelica.A", tmp_path / "out")
    assert new == ["fmuexport", "export", "--modelica-path", str(library), "--class", "Modelica.A", "--out",
                   str(tmp_path / "out"), "--platforms", "linux64"]
    old = export_command(Exporter(command=("fmuexport",), interface="paths"), library, "Modelica.A", tmp_path)
    assert old[2:4] == [str(library / "Modelica"), str(library / "Complex.mo")]  # no ModelicaServices here


def test_the_regression_calls_the_compiler_only_through_its_command_line():
    imports = [(path.name, node.lineno) for path in sorted((ROOT / "regression").glob("*.py"))
               for node in ast.walk(ast.parse(path.read_text()))
               if isinstance(node, ast.Import | ast.ImportFrom)
               for name in ([a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""])
               if name.split(".")[0] == "fmuexport"]
    assert imports == []


# --------------------------------------------------------------------------------------------------
# end to end, the real exporter on a small stand-in library with analytic references

DECAY = """
      model {name} "x' = -x from 1, y a step at 0.5, low = x < 0.5"
        Real x(start = 1, fixed = true);
        Real y;
        Boolean low;
      equation
        der(x) = -x;
        y = if time < 0.5 then 0 else 1;
        low = x < 0.5;
      end {name};
"""
NOT_FINITE = """
      model NotFinite "x = time, y = sqrt(0.5 - x): not a number after t = 0.5"
        Real x(start = 0, fixed = true);
        Real y;
      equation
        der(x) = 1;
        y = sqrt(0.5 - x);
      end NotFinite;
"""
REFUSED = """package Modelica "a library with a model the exporter must refuse"
  package Blocks
    package Examples
      model Broken
        Real x;
      equation
        x = ;
      end Broken;
    end Examples;
  end Blocks;
end Modelica;
"""
REFUSED_LINE = 7


def _library(directory: Path, models: str) -> Path:
    _write(directory / "Modelica" / "package.mo",
           'package Modelica "a stand-in for the MSL: examples with analytic answers"\n  package Blocks\n'
           f"    package Examples{models}    end Examples;\n  end Blocks;\n"
           '  annotation(version = "4.1.0");\nend Modelica;\n')
    return directory


def _decay_reference(k: float = 1.0) -> pd.DataFrame:
    t = np.sort(np.concatenate([T, [0.5]]))
    y = _step(t, 0.5)
    y[np.flatnonzero(t == 0.5)[0]] = 0.0
    x = np.exp(-k * t)
    return _frame(t, x=x, y=y, low=(np.exp(-t) < 0.5).astype(float))


@pytest.fixture(scope="module")
def stand_in(tmp_path_factory):
    """The stand-in library, its references, and one run of all its examples."""
    base = tmp_path_factory.mktemp("stand-in")
    models = "".join(DECAY.format(name=n) for n in ("Decay", "Drift", "Incomplete", "NoResult")) + NOT_FINITE
    library = _library(base / "msl", models)
    references = base / "reference"
    name = "Modelica.Blocks.Examples.{}".format
    _reference(references, name("Decay"), _decay_reference(), ["x", "y", "low"])
    _reference(references, name("Drift"), _decay_reference(1.05), ["x", "y", "low"])  # a 5 % faster decay
    _reference(references, name("Incomplete"), _decay_reference().assign(z=0.0), ["x", "z"])
    _reference(references, name("NoResult"), None, ["x"])
    _reference(references, name("NotFinite"), _frame(T, y=np.sqrt(np.abs(0.5 - T))), ["y"])
    docs = _write(base / "docs" / "msl.md", f"# Introduction, kept\n\n{BEGIN}\nold\n{END}\n\nAfter, kept.\n")
    settings = Settings(library=library, references=references, out=base / "out", jobs=2, timeout=120,
                        docs=docs)
    outcome = run(settings, progress=lambda line: None)
    return {"base": base, "library": library, "references": references, "docs": docs, "settings": settings,
            "outcome": outcome, "records": outcome.records}


def test_an_example_that_exports_and_matches_its_reference_passes_in_me_and_cs(stand_in):
    record = stand_in["records"]["Modelica.Blocks.Examples.Decay"]
    assert record["export"]["status"] == "exported", record["export"]
    assert (record["verdict"], record["cs_verdict"]) == ("pass", "pass"), (record["me"], record["cs"])
    assert record["me"]["summary"] == "pass (3 signals)"
    assert set(record["me"]["signals"]) == {"x", "y", "low"}
    assert record["export"]["seconds"] > 0 and record["me"]["seconds"] > 0 and record["cs"]["seconds"] > 0
    assert record["measured"]["commit"] and record["measured"]["date"].endswith("Z")
    assert not (stand_in["settings"].out / "work" / record["name"]).exists()  # not kept without -v


def test_a_wrong_answer_is_a_wrong_answer_everywhere(stand_in):
    record = stand_in["records"]["Modelica.Blocks.Examples.Drift"]
    assert (record["verdict"], record["cs_verdict"]) == ("wrong answer", "wrong answer")
    worst = record["me"]["worst"]
    assert worst["signal"] == "x" and worst["relative"] > 5  # exp(-t) against exp(-1.05 t): 12 tube heights
    assert record["me"]["summary"].startswith("x: ") and "outside the tube" in record["me"]["summary"]
    assert stand_in["outcome"].exit_code == EXIT_WRONG_ANSWER
    table = stand_in["docs"].read_text()
    assert "| Drift | **WRONG ANSWER** | exported | **WRONG ANSWER**: x:" in table
    assert "| **Total** | 5 | 4 | 5 | 1 | **1** | 2 | 0 | 0 | 1 | 1 | **1** |" in table


def test_a_missing_signal_a_value_not_finite_and_no_reference_are_failures_not_wrong_answers(stand_in):
    records = stand_in["records"]
    incomplete = records["Modelica.Blocks.Examples.Incomplete"]
    assert incomplete["verdict"] == "missing signals"
    assert incomplete["me"]["missing"] == ["z"] and incomplete["me"]["summary"] == "z: not in the result"
    not_finite = records["Modelica.Blocks.Examples.NotFinite"]
    assert (not_finite["verdict"], not_finite["cs_verdict"]) == ("simulation failed", "simulation failed")
    assert "finite" in not_finite["me"]["message"] and "finite" in not_finite["cs"]["message"]
    no_result = records["Modelica.Blocks.Examples.NoResult"]
    assert (no_result["export"]["status"], no_result["verdict"]) == ("exported", "not compared")


def test_results_json_and_the_table_hold_every_example_with_when_it_was_measured(stand_in):
    data = json.loads((stand_in["settings"].out / "results.json").read_text())
    assert [r["name"].rsplit(".", 1)[1] for r in data["examples"]] == [
        "Decay", "Drift", "Incomplete", "NoResult", "NotFinite"]
    text = stand_in["docs"].read_text()
    assert text.startswith("# Introduction, kept\n\n" + BEGIN) and text.endswith(END + "\n\nAfter, kept.\n")
    assert "\nold\n" not in text
    commit = stand_in["records"]["Modelica.Blocks.Examples.Decay"]["measured"]["commit"]
    assert "| Decay | pass | exported | pass (3 signals) | pass (3 signals) |" in text
    assert text.count(f"`{commit}` |") == 5
    assert "5 of the 5 rows with that commit." in text


def test_a_run_of_one_example_keeps_the_other_rows_and_plots_with_verbose(stand_in):
    settings = stand_in["settings"]
    before = json.loads(settings.docs.with_suffix(".json").read_text())["rows"]
    older = {**before[0], "measured": {"date": "2000-01-01T00:00:00Z", "commit": "0123456789"}}
    settings.docs.with_suffix(".json").write_text(json.dumps({"rows": [older, *before[1:]]}))
    again = run(Settings(**{**settings.__dict__, "only": ("Drift",), "keep": True, "plots": True}),
                progress=lambda line: None)
    assert list(again.records) == ["Modelica.Blocks.Examples.Drift"]
    record = again.records["Modelica.Blocks.Examples.Drift"]
    work = Path(record["work"])
    assert (work / "me.csv").is_file() and list(work.glob("*.fmu"))
    assert Path(record["me"]["signals"]["x"]["plot"]).is_file()
    assert Path(record["cs"]["signals"]["x"]["plot"]).is_file()
    assert "plot" not in record["me"]["signals"]["y"]  # only the failing signals are plotted
    assert len(again.results) == 5  # results.json: merged by name
    rows = json.loads(settings.docs.with_suffix(".json").read_text())["rows"]
    assert [r["name"].rsplit(".", 1)[1] for r in rows] == ["Decay", "Drift", "Incomplete", "NoResult", "NotFinite"]
    text = settings.docs.read_text()
    assert "| Decay | pass | exported | pass (3 signals) | pass (3 signals) |" in text
    assert "2000-01-01 `0123456789` (older) |" in text  # the row this run did not measure says so
    assert "4 of the 5 rows with that commit (the other rows are older" in text


def test_a_refusal_of_the_real_exporter_is_recorded_with_its_message_and_place(tmp_path):
    library = tmp_path / "msl"
    _write(library / "Modelica" / "package.mo", REFUSED)
    _reference(tmp_path / "reference", "Modelica.Blocks.Examples.Broken", _frame(T, x=np.ones(T.size)), ["x"])
    outcome = run(Settings(library=library, references=tmp_path / "reference", out=tmp_path / "out", jobs=1,
                           docs=None), progress=lambda line: None)
    record = outcome.records["Modelica.Blocks.Examples.Broken"]
    assert (record["verdict"], record["export"]["status"]) == ("refused", "refused"), record["export"]
    assert record["export"]["message"] and "\n" not in record["export"]["message"]
    where = record["export"]["where"]
    assert where and where.split(":")[:2] == ["Modelica/package.mo", str(REFUSED_LINE)]
    assert record["me"] is None and record["cs"] is None
    assert outcome.exit_code == 3


# --------------------------------------------------------------------------------------------------
# the command line


def test_bad_input_is_a_message_that_names_it_and_nothing_runs(tmp_path, capsys):
    library = _library(tmp_path / "msl", DECAY.format(name="Decay"))
    references = tmp_path / "reference"
    _reference(references, "Modelica.Blocks.Examples.Decay", _decay_reference(), ["x"])
    common = ["--out", str(tmp_path / "out"), "--no-docs"]
    assert main(["--msl", str(tmp_path / "nowhere"), *common]) == EXIT_BAD_INPUT
    assert f"{tmp_path / 'nowhere'}: no such directory" in capsys.readouterr().err
    assert main(["--msl", str(tmp_path), "--references", str(references), *common]) == EXIT_BAD_INPUT
    assert "no Modelica/package.mo" in capsys.readouterr().err
    assert main(["--msl", str(library), "--references", str(tmp_path / "none"), *common]) == EXIT_BAD_INPUT
    assert f"{tmp_path / 'none'}: no such directory" in capsys.readouterr().err
    assert main(["--msl", str(library), "--references", str(references), "--only", "Decoy", *common]) == 2
    assert "--only Decoy: no such example" in capsys.readouterr().err
    creation = references / "Modelica" / "Blocks" / "Examples" / "Decay" / "creation.txt"
    creation.write_text(creation.read_text().replace("Interval=0.0005", "Interval=0,0005"))
    assert main(["--msl", str(library), "--references", str(references), *common]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith(f"error: {creation}:") and "Interval: '0,0005' is not a number" in err
    assert "Traceback" not in err
    with pytest.raises(SystemExit):
        main(["--jobs", "0"])
    assert "--jobs: must be at least 1" in capsys.readouterr().err


def test_a_results_file_that_is_not_ours_is_not_overwritten(tmp_path, capsys):
    library = _library(tmp_path / "msl", DECAY.format(name="Decay"))
    _reference(tmp_path / "reference", "Modelica.Blocks.Examples.Decay", _decay_reference(), ["x"])
    results = _write(tmp_path / "out" / "results.json", "{ not json")
    assert main(["--msl", str(library), "--references", str(tmp_path / "reference"), "--out", str(tmp_path / "out"),
                 "--no-docs"]) == EXIT_BAD_INPUT
    assert f"{results}: not a results file of python -m regression" in capsys.readouterr().err
    assert results.read_text() == "{ not json"


def test_the_table_shows_an_empty_run_and_a_row_without_simulation():
    assert "No example has been run yet." in render([])
    record = {"name": "Modelica.Blocks.Examples.A", "package": "Blocks", "compared": True, "verdict": "refused",
              "cs_verdict": None, "me": None, "cs": None,
              "export": {"status": "refused", "message": "Modelica/Blocks/A.mo:3:1: x | y not supported",
                         "where": "Modelica/Blocks/A.mo:3:1", "seconds": 1.25},
              "measured": {"date": "2026-01-01T00:00:00Z", "commit": "abc"}}
    text = render([row(record)])
    assert "| A | refused | refused: Modelica/Blocks/A.mo:3:1: x \\| y not supported | — | — | 1.2 | — | — |" in text


# --------------------------------------------------------------------------------------------------
# the Modelica Standard Library

#: one example per package: small, yet each what its package is made of (the Analog one is the
#: example issue 28 found exported with a wrong answer), and two with the MSL's tables inside
#: components (a brake's friction table, a Boolean table: external objects and C sources), and
#: a limiter in a loop with positive feedback (SignalGenerator: the events of smooth(0, ...)), and
#: MOS transistors (their smooth(0, ...) events: an indicator that ended one event at zero, the
#: one it caused, must count as crossed when the importer locates its next crossing just before)
SAMPLE = ("Modelica.Blocks.Examples.PID_Controller", "Modelica.Mechanics.Rotational.Examples.First",
          "Modelica.Mechanics.Translational.Examples.Oscillator", "Modelica.Mechanics.Translational.Examples.Brake",
          "Modelica.Blocks.Examples.BooleanNetwork1",
          "Modelica.Electrical.Analog.Examples.CauerLowPassAnalog", "Modelica.Thermal.HeatTransfer.Examples.TwoMasses",
          "Modelica.Electrical.Analog.Examples.OpAmps.SignalGenerator",
          "Modelica.Electrical.Analog.Examples.HeatingMOSInverter")


@needs_msl
def test_the_references_are_as_the_readme_says():
    examples = find_examples(MSL / "reference")
    by_package = {p: sum(e.package == p for e in examples) for p in {e.package for e in examples}}
    assert by_package == {"Blocks": 28, "Mechanics.Rotational": 16, "Mechanics.Translational": 15,
                          "Electrical.Analog": 47, "Thermal.HeatTransfer": 4}
    without = sorted(e.name.rsplit(".", 1)[1] for e in examples if e.csv is None)
    assert without == ["ChuaCircuit", "CompareTransformers", "HeatLosses", "Motor", "SinCosEncoder"]
    for example in examples:
        if example.csv is not None:
            frame = read_reference(example)
            assert frame["time"].iloc[0] == pytest.approx(example.experiment.start_time)
            assert frame["time"].iloc[-1] == pytest.approx(example.experiment.stop_time)
    assert {e.name for e in select(examples, list(SAMPLE))} == set(SAMPLE)


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    out = tmp_path_factory.mktemp("msl-sample")
    return run(Settings(library=MSL, out=out, only=SAMPLE, jobs=os.cpu_count() or 1, docs=None),
               progress=lambda line: None).records


@needs_msl
def test_the_sample_never_gives_a_wrong_answer(sample):
    assert set(sample) == set(SAMPLE)
    wrong = {n: r["me"]["summary"] for n, r in sample.items() if r["verdict"] == "wrong answer"}
    assert not wrong, wrong


@needs_msl
def test_the_sample_says_why_when_it_is_not_exported(sample):
    for name, record in sample.items():
        export = record["export"]
        if export["status"] != "exported":
            assert export["message"], (name, export)
        if export["status"] == "refused":
            assert export["where"], (name, export["message"])  # a refusal names its file and line


@needs_msl
@pytest.mark.parametrize("name", SAMPLE)
def test_the_sample_exports_and_lies_in_the_tube(sample, name):
    record = sample[name]
    assert record["export"]["status"] == "exported", record["export"]["message"]
    assert record["verdict"] == "pass", record["me"]["summary"]


@pytest.fixture(scope="module")
def every_example(tmp_path_factory):
    out = tmp_path_factory.mktemp("msl-all")
    return run(Settings(library=MSL, out=out, jobs=os.cpu_count() or 1, docs=None),
               progress=lambda line: None).records


@pytest.mark.slow
@needs_msl
def test_no_example_of_the_library_gives_a_wrong_answer(every_example):
    assert len(every_example) == 110
    wrong = {n: r["me"]["summary"] for n, r in every_example.items() if r["verdict"] == "wrong answer"}
    assert not wrong, wrong


@pytest.mark.slow
@needs_msl
def test_at_least_95_of_the_105_examples_with_a_reference_pass(every_example):
    compared = [r for r in every_example.values() if r["compared"]]
    assert len(compared) == 105
    passed = [r["name"] for r in compared if r["verdict"] == "pass"]
    assert len(passed) >= 95, f"{len(passed)} of 105 pass"
