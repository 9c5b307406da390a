"""No needless recomputation in modelEvaluate, and not one bit of difference for it.

Two rewrites of the generated equations (``fmuexport/codegen.py``): an equation
reads back a variable computed before it wherever that variable's expression
occurs in it (``CodegenOptions.reuse_computed_variables``), and parameter-only subexpressions
are computed once in ``modelCalculateParameters`` (``hoist_parameter_expressions``).
Each FMU built with them must give exactly the numbers of the one built without.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.backend.codegen import CodegenOptions, generate_model, hoisted_expressions
from fmuexport.export import export_fmu
from fmuexport.export import read_model
from tests.conftest import ROOT, TEST_MODELS


def _model(name: str):
    return read_model([TEST_MODELS], f"ExporterTests.{name}")


def _evaluate(code: str) -> str:
    return code[code.index("void modelEvaluate"):code.index("const char *modelCheck")]


#: the equations exactly as the front end wrote them
PLAIN = CodegenOptions(reuse_computed_variables=False, hoist_parameter_expressions=False)


def test_parameter_expression_moves_to_calculate_parameters():
    model = _model("HarmonicOscillator")  # der(v) = -w^2 * x, w a calculated parameter
    assert hoisted_expressions(model) == ["(-hx_sq(R(vr_w)))"]
    code = generate_model(model)
    calculate = code[code.index("void modelCalculateParameters"):code.index("void modelEvaluate")]
    # after w itself, which it reads
    assert calculate.index("R(vr_w) =") < calculate.index("H(0) = (-hx_sq(R(vr_w)));")
    assert "hx_sq" not in _evaluate(code) and "R(vr_der_v) = (H(0) * R(vr_x));" in _evaluate(code)


def test_nothing_that_varies_is_hoisted():
    for name in ("FirstOrder", "StiffDecay", "Saturation", "Integrator", "Gain", "HarmonicOscillator"):
        for text in hoisted_expressions(_model(name)):
            assert "time" not in text and "R(vr_x)" not in text and "R(vr_u)" not in text


def test_an_equation_reads_the_variable_instead_of_its_inlined_expression():
    model = _model("FirstOrder")  # e = -x + k u; der(x) = e / T, inlined by the front end
    evaluate = _evaluate(generate_model(model))
    assert "R(vr_der_x) = (R(vr_e) / R(vr_T));" in evaluate
    assert evaluate.index("R(vr_e) =") < evaluate.index("R(vr_der_x) =")  # moved before its reader
    assert "R(vr_der_x) = (((-R(vr_x)) + (R(vr_k) * R(vr_u))) / R(vr_T));" in _evaluate(
        generate_model(model, PLAIN))


@pytest.mark.parametrize("name", ["HarmonicOscillator", "Coverage", "ArrayModel", "FirstOrder", "Saturation"])
def test_rewrites_change_no_bit(tmp_path, name):
    rewritten = export_fmu([TEST_MODELS], f"ExporterTests.{name}", tmp_path / "rewritten")
    plain = export_fmu([TEST_MODELS], f"ExporterTests.{name}", tmp_path / "plain", options=PLAIN)
    evaluate = _evaluate(generate_model(_model(name), PLAIN))
    assert "H(" not in evaluate
    for fmi_type in ("CoSimulation", "ModelExchange"):
        runs = [simulate_fmu(str(p), fmi_type=fmi_type, stop_time=1.0, output_interval=0.01,
                             solver="Euler", step_size=1e-3) for p in (rewritten, plain)]
        assert runs[0].dtype == runs[1].dtype
        for field in runs[0].dtype.names:
            assert np.array_equal(runs[0][field], runs[1][field]), (fmi_type, field)


@pytest.mark.slow
def test_closed_loops_are_bit_for_bit_with_and_without_the_rewrites(tmp_path):
    """Every block FMU built both ways; case 1 (SMC) and case 2 with the FLC, 1 s each."""
    from dataclasses import replace

    from fmuexport.build import build_system, read_exports_all
    from pyharness.runner import run_scenario
    from pyharness.scenario import load_scenario

    paths, declarations, systems = read_exports_all(ROOT / "exports.toml")
    blocks = [d for d in declarations if ".Examples." not in d.class_name]
    directories = {}
    for label, options in (("rewritten", CodegenOptions()), ("plain", PLAIN)):
        out = tmp_path / label
        fmus = {d.name: export_fmu(paths, d.class_name, out, d.name, options=options) for d in blocks}
        for s in systems:
            if s.name in ("case1_takeoff", "case2_landing"):
                build_system(paths, s, fmus, out)
        directories[label] = out
    for path, variant in (("case1_takeoff", None), ("case2_landing", "flc")):
        base = load_scenario(ROOT / "scenarios" / f"{path}.toml")
        base = base.variant(variant) if variant else base
        frames = []
        for out in directories.values():
            controller = replace(base.controller, fmus={k: out / v.name for k, v in base.controller.fmus.items()})
            scenario = replace(base, system=out / f"{path}.ssd", controller=controller,
                               run=replace(base.run, stop_time=1.0))
            result = run_scenario(scenario)
            assert result.ok, result.error
            frames.append(result.frame.to_numpy())
        assert np.array_equal(frames[0], frames[1]), path


def test_the_code_is_generated_once_per_export(monkeypatch):
    """config.h, model.c and modelDescription.xml share one generation (issue 17)."""
    import fmuexport.backend.codegen as codegen
    from fmuexport.backend.fmu import generate

    calls = []
    original = codegen._evaluate_code
    monkeypatch.setattr(codegen, "_evaluate_code", lambda *a, **k: calls.append(1) or original(*a, **k))
    generate(_model("Coverage"), "Coverage")
    assert len(calls) == 1
    generate(_model("Coverage"), "Coverage", PLAIN)  # other options, another model: once more
    assert len(calls) == 2
