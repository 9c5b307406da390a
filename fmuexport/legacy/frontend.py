"""The front end on the ``modelica`` package (0.0.205): a class flattened by its ``flatten``.

The ``modelica`` package does the language work here: it flattens the class (``extends``,
modifiers, records, arrays and ``for`` loops, inlined functions), with the corrections of
:mod:`fmuexport.legacy.frontend_fixes`; :mod:`fmuexport.legacy.arrays` scalarizes what it left
whole, and the middle (:mod:`fmuexport.middle.causalization`) causalizes the result.  Kept while
the compiler's own front end (:mod:`fmuexport.legacy.frontend`) takes over what it compiles.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

from modelica import ir
from modelica.ir.derive import DerivativeError
from modelica.ir.evaluate import EvaluationError
from modelica.ir.flatten import FlattenError, flatten

from fmuexport.errors import ExportError
from fmuexport.legacy import frontend_fixes
from fmuexport.legacy.arrays import ArrayError, scalarize
from fmuexport.legacy.functions import FunctionError, Functions
from fmuexport.legacy.library import LibraryError, SourceFile, load_files
from fmuexport.middle.causalization import (CausalizationError, ClassInfo, causalize, discrete_when_targets,
                                            literal_value, parameter_values, read_system)
from fmuexport.middle.model import FIXED_STEP, Assignment, Experiment, Loop, Model

frontend_fixes.install()

__all__ = ["class_of", "experiment_of", "read_model"]


def _class_chain(program: ir.Program, qualified: str) -> tuple[ir.Class, ...]:
    """The class and its enclosing classes outward (how the front end resolves names)."""
    classes = program.classes
    chain: list[ir.Class] = []
    for part in qualified.split("."):
        found = next((c for c in classes if c.name == part), None)
        if found is None:
            raise ExportError(f"class {qualified!r} not found in the library (no {part!r})")
        chain.insert(0, found)
        classes = found.classes
    return tuple(chain)


def class_of(program: ir.Program, qualified: str) -> ir.Class:
    """The class named ``qualified`` (dotted) in ``program``."""
    return _class_chain(program, qualified)[0]


def _file_of(files: list[SourceFile], qualified: str) -> str:
    """The file that defines ``qualified`` (or the package file that holds it)."""
    best = ""
    for f in files:
        name = f.qualified_name
        if (qualified == name or qualified.startswith(name + ".")) and len(name) > len(best):
            best, path = name, f.path
    return str(path) if best else "<library>"


def experiment_of(cls: ir.Class) -> Experiment:
    entries = cls.annotation.entries
    values: dict[str, float] = {}
    exp = entries.get("experiment")
    if exp is not None:
        for key, mod in exp.entries.items():
            v = literal_value(mod.value)
            if v is not None:
                values[key] = v
    vendor = entries.get("__HexLow")
    step = None
    if vendor is not None and "internalStepSize" in vendor.entries:
        step = literal_value(vendor.entries["internalStepSize"].value)
    interval = values.get("Interval")
    if step is None:
        step = min(interval, 1e-3) if interval else 1e-3
    return Experiment(
        start_time=values.get("StartTime", 0.0),
        stop_time=values.get("StopTime", 1.0),
        tolerance=values.get("Tolerance", 1e-6),
        interval=interval,
        internal_step=step,
    )




def _vendor(cls: ir.Class, key: str) -> float | None:
    """A value of the class's ``__HexLow(...)`` vendor annotation."""
    vendor = cls.annotation.entries.get("__HexLow")
    if vendor is None or key not in vendor.entries:
        return None
    mod = vendor.entries[key].value
    if isinstance(mod, ir.BoolLiteral):
        return 1.0 if mod.value else 0.0
    return literal_value(mod)




_OPERATORS = {"der", "pre", "edge", "change", "initial", "terminal", "sample", "noEvent", "smooth",
              "homotopy", "size"}


def _map_calls(node: ir.Expr, fn) -> ir.Expr:
    """``node`` with every call (innermost first) replaced by ``fn(call)``."""
    match node:
        case ir.Call(name=name, args=args, named=named):
            return fn(ir.Call(name, tuple(_map_calls(a, fn) for a in args),
                              tuple((k, _map_calls(v, fn)) for k, v in named)))
        case ir.Unary(op=op, operand=o):
            return ir.Unary(op, _map_calls(o, fn))
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            return ir.Binary(op, _map_calls(lhs, fn), _map_calls(rhs, fn))
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            return ir.IfExpr(_map_calls(c, fn), _map_calls(t, fn), _map_calls(o, fn))
        case ir.Array(elements=elements):
            return ir.Array(tuple(_map_calls(e, fn) for e in elements))
    return node


def _compile_functions(model: Model, functions: Functions) -> None:
    """Compile every user function the model calls to C, and pass vector arguments element
    by element (the front end hands ``poly(a, time)`` a reference to the array ``a``, of
    which only the elements ``a[1]``... are variables)."""
    from fmuexport.backend.cexpr import C_FUNCTIONS as _FUNCTIONS

    def call(node: ir.Call, element: int | None = None) -> ir.Call:
        if node.name in _FUNCTIONS or node.name in _OPERATORS:
            return node
        try:
            function = functions.function(node.name)
        except FunctionError as error:
            raise ExportError(str(error)) from None
        if function is None:
            return node  # refused by the code generator, with the name
        if function.element and element is None:
            raise ExportError(f"{model.origin}: {node.name}() returns a vector; the exporter "
                              "supports it only as the whole binding or right-hand side of a "
                              "vector, v = f(...)")
        if node.named or len(node.args) != len(function.arrays) - function.element:
            raise ExportError(f"{model.origin}: {node.name}() is called with named or missing "
                              "arguments, which the exporter does not support")
        model.functions[node.name] = function
        args = []
        for arg, array in zip(node.args, function.arrays):
            if array and isinstance(arg, ir.Ref) and arg.name not in model.by_name:
                elements = []
                while f"{arg.name}[{len(elements) + 1}]" in model.by_name:
                    elements.append(ir.Ref((f"{arg.name}[{len(elements) + 1}]",)))
                if not elements:
                    raise ExportError(f"{model.origin}: the argument {arg.name!r} of {node.name}() "
                                      "is not a vector of variables")
                arg = ir.Array(tuple(elements))
            elif array and not isinstance(arg, ir.Array):
                raise ExportError(f"{model.origin}: the vector argument of {node.name}() must be "
                                  "a vector variable or a literal {...}")
            args.append(arg)
        if function.element:
            args.append(ir.IntLiteral(element))
        return ir.Call(node.name, tuple(args), ())

    def rewrite(expression: ir.Expr) -> ir.Expr:
        return _map_calls(expression, call)

    def equation(a: Assignment) -> Assignment:
        # v[k] = f(...) with f returning a vector: the front end gave element k the whole call
        e = a.expression
        if isinstance(a, Loop):
            return dataclasses.replace(
                a, residuals=tuple(rewrite(r) for r in a.residuals),
                torn=tuple((n, rewrite(x)) for n, x in a.torn))
        match = re.fullmatch(r".*\[(\d+)\]", a.target)
        if isinstance(e, ir.Call) and match and e.name not in _FUNCTIONS and e.name not in _OPERATORS:
            try:
                function = functions.function(e.name)
            except FunctionError as error:
                raise ExportError(str(error)) from None
            if function is not None and function.element:
                inner = ir.Call(e.name, tuple(rewrite(x) for x in e.args), e.named)
                return dataclasses.replace(a, expression=call(inner, int(match.group(1))))
        return dataclasses.replace(a, expression=rewrite(a.expression))

    model.equations = [equation(a) for a in model.equations]
    model.parameter_code = [dataclasses.replace(a, expression=rewrite(a.expression))
                            for a in model.parameter_code]
    model.assertions = [dataclasses.replace(a, condition=rewrite(a.condition)) for a in model.assertions]
    model.whens = [dataclasses.replace(w, branches=tuple(
        dataclasses.replace(b, condition=rewrite(b.condition),
                            statements=tuple((k, t, rewrite(v)) for k, t, v in b.statements))
        for b in w.branches)) for w in model.whens]


def read_model(paths: list[Path], class_name: str) -> Model:
    """Flatten and causalize ``class_name`` from the library files or directories ``paths``."""
    try:
        program, files = load_files([Path(p) for p in paths])
    except LibraryError as error:
        raise ExportError(str(error)) from None
    chain = _class_chain(program, class_name)
    cls = chain[0]
    where = _file_of(files, class_name)
    if cls.partial:
        raise ExportError(f"{where}: {class_name} is partial and cannot be exported")
    try:
        frontend_fixes.KEPT_FUNCTIONS.clear()  # they belong to this program only
        frontend_fixes.forget_flattening()
        with frontend_fixes.structural_names() as structural:
            flat = discrete_when_targets(flatten(program, class_name), where)
        try:
            values = parameter_values(flat, where)
        except ExportError:
            values = {}  # sizes then have to be literals
        try:
            flat = scalarize(flat, values)
        except ArrayError as error:
            raise ExportError(f"{where}: {class_name}: {error} is not supported by the exporter") from None
        system = causalize(flat)
    except (FlattenError, CausalizationError, EvaluationError, DerivativeError) as error:
        raise ExportError(f"{where}: {class_name}: {error}") from None
    except SyntaxError as error:  # the parser's errors carry file and line already
        raise ExportError(str(error)) from None
    parameters = {v.name for v in flat.variables if v.is_constant and v.variability != "constant"}
    info = ClassInfo(cls.comment, experiment_of(cls), bool(_vendor(cls, FIXED_STEP)),
                     dict(frontend_fixes.DISPLAY_UNITS))
    model = read_system(flat, system, class_name, info, where, structural & parameters)
    enumerations = {v.name: e for v in flat.variables if (e := frontend_fixes.enumeration_of(v)) is not None}
    for v in model.variables:
        if v.type == "Integer" and v.name in enumerations:
            v.enumeration = enumerations[v.name]
    model.source_files = sorted({f.path for f in files})
    model.where = where
    functions = Functions(program, chain, frontend_fixes.KEPT_FUNCTIONS, [Path(f.path) for f in files])
    _compile_functions(model, functions)
    model.function_table = list(functions.compiled.values())
    for v in model.variables:
        if v.start is not None and not math.isfinite(v.start):
            raise ExportError(f"{where}: start value of {v.name!r} is not finite")
    return model
