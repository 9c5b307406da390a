"""MSL 4.1.0 functions in the flat form the front end gives them (fmuexport.flat), written by
hand from ``Modelica/Blocks/Types.mo``, ``Blocks/Tables.mo`` and ``Math/Random.mo``, and the
flat classes of a CombiTimeTable-like model, for the back end's tests.  The MSL comes from
``../shared/msl`` (:data:`MSL`); tests skip where it is absent."""

from __future__ import annotations

from pathlib import Path

from fmuexport import flat
from tests.flat_builders import (arr, assign, call, equal, flat_class, for_, function, if_, integer, lit, parameter,
                                 real, rng, size, string, unknown, v, variable, when)

__all__ = ["C_SOURCES", "MSL", "RANDOM", "TABLES", "Extrapolation", "Smoothness", "matrix_table_functions",
           "matrix_tables_class", "table_class", "time_table_functions",
           "xorshift64star_functions"]

MSL = Path(__file__).resolve().parents[2] / "shared" / "msl" / "Modelica"
C_SOURCES = MSL / "Resources" / "C-Sources"
TABLES = ("ModelicaStandardTables", "ModelicaIO", "ModelicaMatIO", "zlib")
RANDOM = ("ModelicaExternalC",)
TIME_TABLE = "Modelica.Blocks.Types.ExternalCombiTimeTable"
INTERNAL = "Modelica.Blocks.Tables.Internal"


class Smoothness:
    LinearSegments, ContinuousDerivative, ConstantSegments = 1, 2, 3


class Extrapolation:
    HoldLastPoint, LastTwoPoints, Periodic, NoExtrapolation = 1, 2, 3, 4


def _external(name, output, args, header, libraries):
    return flat.External("C", name, output, tuple(lit(a) for a in args), (f'#include "{header}"',),
                         libraries, (str(C_SOURCES),), ())


def time_table_functions() -> list[flat.Function]:
    """ExternalCombiTimeTable's constructor and destructor, and the Internal functions the
    CombiTimeTable block calls."""
    table = v("table")
    tid = variable("tableID", TIME_TABLE)
    constructor = function(f"{TIME_TABLE}.constructor", line=105, inputs=[
        string("tableName"), string("fileName"), real("table", None, None), real("startTime"),
        integer("columns", None), integer("smoothness"), integer("extrapolation"), real("shiftTime"),
        integer("timeEvents"), variable("verboseRead", "Boolean"), string("delimiter"), integer("nHeaderLines")],
        outputs=[variable("externalCombiTimeTable", TIME_TABLE)],
        external=_external("ModelicaStandardTables_CombiTimeTable_init3", "externalCombiTimeTable", (
            v("fileName"), v("tableName"), table, size(table, 1), size(table, 2), v("startTime"), v("columns"),
            size(v("columns"), 1), v("smoothness"), v("extrapolation"), v("shiftTime"), v("timeEvents"),
            v("verboseRead"), v("delimiter"), v("nHeaderLines")), "ModelicaStandardTables.h", TABLES))
    destructor = function(f"{TIME_TABLE}.destructor", line=138, inputs=[variable("externalCombiTimeTable",
                                                                                  TIME_TABLE)],
                          external=_external("ModelicaStandardTables_CombiTimeTable_close", None,
                                             (v("externalCombiTimeTable"),), "ModelicaStandardTables.h", TABLES))
    value = function(f"{INTERNAL}.getTimeTableValueNoDer2", line=1057, inputs=[
        tid, integer("icol"), real("timeIn"), real("nextTimeEvent"), real("pre_nextTimeEvent")],
        outputs=[real("y")], external=_external("ModelicaStandardTables_CombiTimeTable_getValue", "y", (
            v("tableID"), v("icol"), v("timeIn"), v("nextTimeEvent"), v("pre_nextTimeEvent")),
            "ModelicaStandardTables.h", TABLES))
    next_event = function(f"{INTERNAL}.getNextTimeEvent", line=1138, inputs=[tid, real("timeIn")],
                          outputs=[real("nextTimeEvent")], external=_external(
                              "ModelicaStandardTables_CombiTimeTable_nextTimeEvent", "nextTimeEvent",
                              (v("tableID"), v("timeIn")), "ModelicaStandardTables.h", TABLES))
    t_min = function(f"{INTERNAL}.getTimeTableTmin", line=1120, inputs=[tid], outputs=[real("timeMin")],
                     external=_external("ModelicaStandardTables_CombiTimeTable_minimumTime", "timeMin",
                                        (v("tableID"),), "ModelicaStandardTables.h", TABLES))
    t_max = function(f"{INTERNAL}.getTimeTableTmax", line=1129, inputs=[tid], outputs=[real("timeMax")],
                     external=_external("ModelicaStandardTables_CombiTimeTable_maximumTime", "timeMax",
                                        (v("tableID"),), "ModelicaStandardTables.h", TABLES))
    return [constructor, destructor, value, next_event, t_min, t_max]


def table_class(name: str, rows: list[tuple[float, ...]], smoothness: int, extrapolation: int,
                columns: tuple[int, ...] = (2,)):
    """A CombiTimeTable as the front end flattens the block (table on the model, not on file):
    the table a parameter matrix, ``tableID`` its external object, ``t_min``/``t_max`` calculated
    from it, ``nextTimeEvent`` by the block's when-clause, one output per column."""
    from modelica import ir
    from modelica.ir.flat import FlatVariable

    n, m = len(rows), len(rows[0])
    table = [[f"table[{i}, {j}]" for j in range(1, m + 1)] for i in range(1, n + 1)]
    variables = [parameter(table[i][j], float(rows[i][j])) for i in range(n) for j in range(m)]
    table_arg = arr(*[arr(*[v(x) for x in row]) for row in table])
    constructor = call(f"{TIME_TABLE}.constructor", "NoName", "NoName", table_arg, 0.0,
                       arr(*columns), smoothness, extrapolation, 0.0, 1, False, ",", 0)
    tid = v("tableID")
    objects = [flat.ExternalObject("tableID", TIME_TABLE, constructor.node, f"{TIME_TABLE}.destructor")]
    variables += [FlatVariable("t_min", variability="parameter", binding=call(f"{INTERNAL}.getTimeTableTmin",
                                                                              tid).node),
                  FlatVariable("t_max", variability="parameter", binding=call(f"{INTERNAL}.getTimeTableTmax",
                                                                              tid).node),
                  FlatVariable("nextTimeEvent", variability="discrete", start=ir.RealLiteral(0.0), fixed=True)]
    equations = []
    for k in range(len(columns)):
        variables.append(unknown(f"y[{k + 1}]"))
        equations.append(equal(v(f"y[{k + 1}]"), call(f"{INTERNAL}.getTimeTableValueNoDer2", tid, k + 1, v("time"),
                                                       v("nextTimeEvent"), call("pre", v("nextTimeEvent")))))
    whens = [when(arr(v("time") >= call("pre", v("nextTimeEvent")), call("initial")),
                  (v("nextTimeEvent"), call(f"{INTERNAL}.getNextTimeEvent", tid, v("time"))))]
    return flat_class(name, variables, equations, time_table_functions(), objects, whens,
                      experiment={"StopTime": 4.0})


def xorshift64star_functions() -> list[flat.Function]:
    """Random.Generators.Xorshift64star.initialState and random, and a test function drawing n
    numbers from a seed (what a model's when-clause does, in one call)."""
    package = "Modelica.Math.Random.Generators.Xorshift64star"
    state = v("state")
    random = function(f"{package}.random", line=215, inputs=[integer("stateIn", 2)],
                      outputs=[real("result"), integer("stateOut", 2)],
                      external=_external("ModelicaRandom_xorshift64star", None,
                                         (v("stateIn"), v("stateOut"), v("result")), "ModelicaRandom.h", RANDOM))
    initial = function(f"{package}.initialState", line=127, inputs=[integer("localSeed"), integer("globalSeed")],
                       outputs=[integer("state", 2)], locals=[real("r")], body=[
                           if_((v("localSeed").eq(0).and_(v("globalSeed").eq(0)),
                                assign(state, arr(126247697, v("globalSeed")))),
                               otherwise=[assign(state, arr(v("localSeed"), v("globalSeed")))]),
                           for_("i", rng(1, 10), assign((v("r"), state), call(f"{package}.random", state)))])
    draws = function("Test.draws", line=1, inputs=[integer("localSeed"), integer("globalSeed"), integer("n")],
                     outputs=[real("r", v("n"))], locals=[integer("state", 2)], body=[
                         assign(state, call(f"{package}.initialState", v("localSeed"), v("globalSeed"))),
                         for_("i", rng(1, v("n")), assign((v("r")[v("i")], state), call(f"{package}.random", state)))])
    return [random, initial, draws]


TABLE_1D = "Modelica.Blocks.Types.ExternalCombiTable1D"
TABLE_2D = "Modelica.Blocks.Types.ExternalCombiTable2D"


def matrix_table_functions() -> list[flat.Function]:
    """ExternalCombiTable1D and ExternalCombiTable2D (constructors, destructors) and the
    Internal functions CombiTable1Ds and CombiTable2Ds call."""
    table = v("table")
    h = "ModelicaStandardTables.h"
    c1 = function(f"{TABLE_1D}.constructor", line=151, inputs=[
        string("tableName"), string("fileName"), real("table", None, None), integer("columns", None),
        integer("smoothness"), integer("extrapolation"), variable("verboseRead", "Boolean"), string("delimiter"),
        integer("nHeaderLines")], outputs=[variable("externalCombiTable1D", TABLE_1D)],
        external=_external("ModelicaStandardTables_CombiTable1D_init3", "externalCombiTable1D", (
            v("fileName"), v("tableName"), table, size(table, 1), size(table, 2), v("columns"),
            size(v("columns"), 1), v("smoothness"), v("extrapolation"), v("verboseRead"), v("delimiter"),
            v("nHeaderLines")), h, TABLES))
    d1 = function(f"{TABLE_1D}.destructor", line=178, inputs=[variable("externalCombiTable1D", TABLE_1D)],
                  external=_external("ModelicaStandardTables_CombiTable1D_close", None,
                                     (v("externalCombiTable1D"),), h, TABLES))
    c2 = function(f"{TABLE_2D}.constructor", line=191, inputs=[
        string("tableName"), string("fileName"), real("table", None, None), integer("smoothness"),
        integer("extrapolation"), variable("verboseRead", "Boolean"), string("delimiter"), integer("nHeaderLines")],
        outputs=[variable("externalCombiTable2D", TABLE_2D)],
        external=_external("ModelicaStandardTables_CombiTable2D_init3", "externalCombiTable2D", (
            v("fileName"), v("tableName"), table, size(table, 1), size(table, 2), v("smoothness"),
            v("extrapolation"), v("verboseRead"), v("delimiter"), v("nHeaderLines")), h, TABLES))
    d2 = function(f"{TABLE_2D}.destructor", line=215, inputs=[variable("externalCombiTable2D", TABLE_2D)],
                  external=_external("ModelicaStandardTables_CombiTable2D_close", None,
                                     (v("externalCombiTable2D"),), h, TABLES))
    value1 = function(f"{INTERNAL}.getTable1DValueNoDer2", line=1170, inputs=[
        variable("tableID", TABLE_1D), integer("icol"), real("u")], outputs=[real("y")],
        external=_external("ModelicaStandardTables_CombiTable1D_getValue", "y", (v("tableID"), v("icol"), v("u")),
                           h, TABLES))
    value2 = function(f"{INTERNAL}.getTable2DValueNoDer2", line=1260, inputs=[
        variable("tableID", TABLE_2D), real("u1"), real("u2")], outputs=[real("y")],
        external=_external("ModelicaStandardTables_CombiTable2D_getValue", "y", (v("tableID"), v("u1"), v("u2")),
                           h, TABLES))
    return [c1, d1, c2, d2, value1, value2]


def matrix_tables_class(name: str, rows1, grid2):
    """A CombiTable1Ds (u = time, two columns) and a CombiTable2Ds (u1 = time/2, u2 = 2 - time/2),
    LinearSegments, extrapolation LastTwoPoints."""
    variables, objects = [], []
    for label, rows, kind in (("t1", rows1, TABLE_1D), ("t2", grid2, TABLE_2D)):
        names = [[f"{label}[{i}, {j}]" for j in range(1, len(rows[0]) + 1)] for i in range(1, len(rows) + 1)]
        variables += [parameter(names[i][j], float(rows[i][j])) for i in range(len(rows)) for j in range(len(rows[0]))]
        table = arr(*[arr(*[v(x) for x in row]) for row in names])
        if kind == TABLE_1D:
            ctor = call(f"{kind}.constructor", "NoName", "NoName", table, arr(2, 3), Smoothness.LinearSegments,
                        Extrapolation.LastTwoPoints, False, ",", 0)
        else:
            ctor = call(f"{kind}.constructor", "NoName", "NoName", table, Smoothness.LinearSegments,
                        Extrapolation.LastTwoPoints, False, ",", 0)
        objects.append(flat.ExternalObject(f"{label}.tableID", kind, ctor.node, f"{kind}.destructor"))
    t = v("time")
    variables += [unknown("y1[1]"), unknown("y1[2]"), unknown("y2")]
    equations = [equal(v("y1[1]"), call(f"{INTERNAL}.getTable1DValueNoDer2", v("t1.tableID"), 1, t)),
                 equal(v("y1[2]"), call(f"{INTERNAL}.getTable1DValueNoDer2", v("t1.tableID"), 2, t)),
                 equal(v("y2"), call(f"{INTERNAL}.getTable2DValueNoDer2", v("t2.tableID"), t / 2, 2 - t / 2))]
    return flat_class(name, variables, equations, matrix_table_functions(), objects, experiment={"StopTime": 4.0})
