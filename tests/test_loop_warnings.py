"""The exporter warns where an algebraic loop switches a limiter without an event (a wrong answer
is possible there: several solutions, the importer's trial evaluations pick one), and solves
homotopy() in the initialization by continuation from the simplified expression."""

from __future__ import annotations

from pathlib import Path

from fmuexport.backend.codegen import generate_model, loop_warnings
from fmuexport.export import read_model

USER_MODELS = Path(__file__).resolve().parent / "models" / "UserModels"


def test_limiter_in_a_loop_without_events_is_warned_about():
    model = read_model([USER_MODELS], "UserModels.HomotopyInitialization", frontend="new")
    warnings = loop_warnings(model)
    assert len(warnings) == 1
    assert "the algebraic loop for y" in warnings[0] and "noEvent()/smooth()" in warnings[0]
    assert "UserModels.HomotopyInitialization" in warnings[0]


def test_a_loop_without_a_limiter_is_not_warned_about():
    model = read_model([USER_MODELS], "UserModels.NonlinearLoop", frontend="new")
    assert loop_warnings(model) == []


def test_homotopy_is_continued_in_the_initialization():
    text = generate_model(read_model([USER_MODELS], "UserModels.HomotopyInitialization", frontend="new"))
    assert "hx_homotopy(d, " in text and "static void hx_parameters(ModelData *d)" in text
    plain = generate_model(read_model([USER_MODELS], "UserModels.NonlinearLoop", frontend="new"))
    assert "hx_parameters" not in plain


def test_a_limiter_with_events_is_not_warned_about(tmp_path):
    """``smooth(0, ...)`` generates events, so its limiter switches with them; ``noEvent`` and
    ``smooth(1, ...)`` do not."""
    limiter = "if V0*vin > 15 then 15 else if V0*vin < -15 then -15 else V0*vin"
    models = [(name, f"""model {name}
  parameter Real V0 = 15000;
  Real c = -10*cos(6.28*time);
  Real vin;
  Real vout(start = -15);
equation
  vin = 0.5*vout + c;
  vout = {wrapped};
end {name};
""") for name, wrapped in [("Events", f"smooth(0, {limiter})"), ("NoEvents", f"smooth(0, noEvent({limiter}))"),
                           ("Smooth1", f"smooth(1, {limiter})")]]
    warned = {}
    for name, text in models:
        (tmp_path / f"{name}.mo").write_text(text)
        warned[name] = len(loop_warnings(read_model([tmp_path / f"{name}.mo"], name, frontend="new")))
    assert warned == {"Events": 0, "NoEvents": 1, "Smooth1": 1}
