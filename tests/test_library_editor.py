"""The HexLow library as a graphical Modelica editor shows it (issue 18, item 3).

Read from the parsed library, no FMU needed: every block and example has an icon, every
input and output is a connector of ``HexLow.Interfaces`` with a place on that icon, the
closed loop is wired with ``connect()`` and placed so that its diagram is the paper's Fig. 2,
angles are shown in degrees, derived parameters are final, structural switches
``Evaluate=true``, and the library carries its version.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from modelica import ir
from modelica.ir.evaluate import evaluate

import fmuexport.legacy.frontend  # noqa: F401 -- installs the front-end corrections (final, displayUnit)
from fmuexport.legacy.frontend_fixes import is_final
from fmuexport.legacy.library import load_library
from fmuexport.middle.model import variables_in

LIBRARY = Path(__file__).resolve().parents[1] / "modelica" / "HexLow"
CONNECTORS = {"HexLow.Interfaces.RealInput", "HexLow.Interfaces.RealOutput", "HexLow.Interfaces.BooleanOutput"}


def _classes():
    """(qualified name, class) of every class of the library."""
    out = []

    def walk(cls: ir.Class, prefix: str) -> None:
        name = f"{prefix}.{cls.name}" if prefix else cls.name
        out.append((name, cls))
        for c in cls.classes:
            walk(c, name)

    for c in load_library(LIBRARY).classes:
        walk(c, "")
    return out


CLASSES = dict(_classes())
SHOWN = list(CLASSES)  # packages and functions too: the library browser shows them all
BLOCKS = [n for n, c in CLASSES.items() if c.restriction == "block"]


def _has(mod: ir.Modification, *path: str) -> bool:
    for key in path:
        entry = mod.entries.get(key)
        if entry is None:
            return False
        mod = entry
    return True


def _string(mod: ir.Modification, key: str) -> str | None:
    entry = mod.entries.get(key)
    return entry.value.value if entry is not None and isinstance(entry.value, ir.StringLiteral) else None


def _base(name: str, cls: ir.Class) -> list[str]:
    """The library classes ``cls`` extends (names written fully qualified, as HexLow does)."""
    return [e.type_name for e in cls.extends if e.type_name in CLASSES]


def _icon(name: str) -> bool:
    cls = CLASSES[name]
    return _has(cls.annotation, "Icon", "graphics") or any(_icon(b) for b in _base(name, cls))


def _components(name: str) -> list[ir.Component]:
    cls = CLASSES[name]
    return [c for b in _base(name, cls) for c in _components(b)] + list(cls.components)


@pytest.mark.parametrize("name", SHOWN)
def test_every_class_has_an_icon(name):
    assert _icon(name), f"{name}: no Icon(graphics=...) annotation, in itself or a base class"


@pytest.mark.parametrize("name", BLOCKS)
def test_inputs_and_outputs_are_placed_connectors(name):
    signals = [c for c in CLASSES[name].components if c.causality != "none" or c.type_name in CONNECTORS]
    for c in signals:
        assert c.type_name in CONNECTORS, f"{name}.{c.name}: declared {c.causality} {c.type_name}, not a connector"
        assert _has(c.annotation, "Placement", "transformation"), f"{name}.{c.name}: no Placement"
    placed = [c for c in signals if c.type_name in CONNECTORS]
    origins = [str(c.annotation.entries["Placement"].entries["transformation"].entries["origin"].value)
               for c in placed]
    assert len(set(origins)) == len(origins), f"{name}: two connectors at one place"


def test_the_closed_loop_is_wired_with_connect_and_placed():
    loop = CLASSES["HexLow.Examples.BaseClasses.PartialClosedLoop"]
    blocks = {c.name for c in loop.components if c.type_name.startswith("HexLow.") and c.variability != "parameter"}
    assert blocks == {"ref", "dist", "planner", "ctrl", "plant"}
    for c in loop.components:
        if c.name in blocks:
            assert _has(c.annotation, "Placement", "transformation", "extent"), c.name
    connects = [e for e in loop.equations if isinstance(e, ir.Connect)]
    # 49 signals of Fig. 2 (docs/integrators.md, "Wiring the blocks"), each a connection
    assert len(connects) == 49
    for e in connects:
        assert _has(e.annotation, "Line", "points"), f"connect({e.lhs}, {e.rhs}) has no Line"
    # no block is wired by an equation any more: the equations left are the monitoring outputs
    wired = [e for e in loop.equations if isinstance(e, ir.Equal)
             and isinstance(e.lhs, ir.Ref) and isinstance(e.rhs, ir.Ref)
             and {str(e.lhs).partition(".")[0], str(e.rhs).partition(".")[0]} <= blocks]
    assert wired == []
    assert _has(loop.annotation, "Diagram", "coordinateSystem")


def test_the_diagram_follows_fig2():
    """Left to right: reference, planner (ACM, ATCGP, ALCGP), controller, plant; the
    disturbances above the plant."""
    loop = CLASSES["HexLow.Examples.BaseClasses.PartialClosedLoop"]

    def centre(name):
        c = next(c for c in loop.components if c.name == name)
        extent = c.annotation.entries["Placement"].entries["transformation"].entries["extent"].value
        (x1, y1), (x2, y2) = [[float(evaluate(v, {})) for v in point.elements] for point in extent.elements]
        return (x1 + x2) / 2, (y1 + y2) / 2

    xs = [centre(n)[0] for n in ("ref", "planner", "ctrl", "plant")]
    assert xs == sorted(xs)
    assert centre("dist")[1] > centre("plant")[1]


def test_angles_are_shown_in_degrees():
    missing = []
    for name, cls in CLASSES.items():
        for c in cls.components:
            if _string(c.modification, "unit") == "rad" and _string(c.modification, "displayUnit") != "deg":
                missing.append(f"{name}.{c.name}")
    assert missing == []


#: the constants of HexLow.Constants, as a class names them (imported, or qualified)
CONSTANTS = {form for c in CLASSES["HexLow.Constants"].components if c.variability == "constant"
             for form in (c.name, f"Constants.{c.name}", f"HexLow.Constants.{c.name}")}


def test_derived_parameters_are_final():
    """A parameter bound to an expression of other parameters is derived: a modifier on it
    would silently break the relation, so it is final (or protected). One bound to constants
    (``0.02*pi``) is not derived: it is a value, written as what it means."""
    assert {"pi", "D2R", "R2D"} <= CONSTANTS
    open_ = []
    for name, cls in CLASSES.items():
        if cls.restriction == "function":
            continue
        for c in cls.components:
            binding = c.modification.value
            if c.variability == "parameter" and binding is not None \
                    and set(variables_in(binding)) - CONSTANTS and not is_final(c):
                open_.append(f"{name}.{c.name}")
    assert open_ == []


def test_structural_switches_are_evaluated():
    switches = [(n, c) for n, cls in CLASSES.items() for c in cls.components
                if c.variability == "parameter" and c.type_name == "Boolean"]
    assert {c.name for _, c in switches} >= {"useATCGP", "useALCGP", "limitRotors", "enable"}
    for name, c in switches:
        entry = c.annotation.entries.get("Evaluate")
        assert entry is not None and isinstance(entry.value, ir.BoolLiteral) and entry.value.value, \
            f"{name}.{c.name}: no Evaluate=true"


def test_the_fuzzy_pd_scalings_take_the_units_of_their_channel():
    fuzzy = {c.name: c for c in CLASSES["HexLow.Controllers.Internal.FuzzyPD"].components}
    for n in ("eN", "deN", "uN", "e", "de", "u"):
        assert "unit" not in fuzzy[n].modification.entries, f"FuzzyPD.{n} has a fixed unit"
    flc = {c.name: c for c in CLASSES["HexLow.Controllers.FLC"].components}
    units = {k: _string(flc["fz"].modification.entries[k], "unit") for k in ("e", "de", "u", "eN", "deN", "uN")}
    assert units == {"e": "m", "de": "m/s", "u": "m/s2", "eN": "m", "deN": "m/s", "uN": "m/s2"}
    for channel in ("fphi", "ftheta", "fpsi"):
        mod = flc[channel].modification.entries
        assert [_string(mod[k], "unit") for k in ("e", "de", "u")] == ["rad", "rad/s", "N.m"]


def test_the_library_carries_its_version_and_revisions():
    top = CLASSES["HexLow"].annotation
    assert _string(top, "version") and _string(top, "versionDate")
    revisions = _string(top.entries["Documentation"], "revisions")
    assert revisions and _string(top, "version") in revisions
