"""Functions: their classes as :class:`~fmuexport.flat.Function`, and their calls in the model.

A function class is translated once (:func:`translate_function`): its inputs, outputs and
protected variables with their types, dimensions (``None`` for ``:``) and bindings; its
algorithm; its external declaration with the annotations resolved.  Expressions inside are not
written element by element (sizes may be known only when the function runs): names of the
function's variables stay names (``ir.Ref(("u",))``, ``ir.Subscript``), ``end`` becomes
``size(u, k)``, package constants become their values, calls name functions by their qualified
names.

A call in the model (:func:`call_value`) is written, where the function is a straight line of
scalar assignments, as the expression it computes (so that it can be differentiated and
simplified like any other); an ``external "builtin"`` function as the built-in; otherwise as a
call of the function, one per scalar of its outputs where they are not one scalar.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from modelica import ir

from fmuexport import flat
from fmuexport.frontend import annotations
from fmuexport.frontend.builtins import FUNCTIONS as BUILTIN_FUNCTIONS
from fmuexport.frontend.builtins import OPERATORS
from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.evaluate import BUILTIN_MATH
from fmuexport.frontend.expand import ir_span
from fmuexport.frontend.instance import Component
from fmuexport.frontend.mods import Binding
from fmuexport.frontend.scope import Node
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.frontend.values import (REAL, RecordValue, Val, binary, if_expr, is_literal, scalar, substitute,
                                       unary)
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["call_value", "called", "flat_argument", "function_of_algorithm", "input_default", "output_values",
           "flat_arguments", "translate_function"]

#: Built-ins that functions may call and the back end compiles (besides the math functions).
_FUNCTION_BUILTINS = BUILTIN_FUNCTIONS | {"size", "ndims", "String", "Integer", "noEvent", "smooth", "homotopy",
                                          "assert", "terminate", "pure", "fill", "zeros", "ones"}


class _Function:
    """What the translation of one function class keeps besides the flat function: the defaults
    of its inputs, and its inputs and outputs as declared, a record one with the names of the
    flat variables its fields are (``r`` -> ``r.a``, ``r.b``)."""

    def __init__(self, node: Node, function: flat.Function, defaults: dict[str, tuple[ast.Expr, Node]],
                 declared: list[tuple[str, str, list[str]]] | None = None,
                 record_types: dict[str, str] | None = None) -> None:
        self.node, self.function, self.defaults = node, function, defaults
        self.declared = declared or [(v.name, v.role, [v.name]) for v in function.variables]
        self.record_types = record_types or {}  # declared name -> its record class

    def declared_inputs(self) -> list[tuple[str, list[str]]]:
        return [(n, fields) for n, role, fields in self.declared if role == "input"]

    def declared_outputs(self) -> list[tuple[str, list[str]]]:
        return [(n, fields) for n, role, fields in self.declared if role == "output"]


def _types(tr: Translator, component: Component, where: str) -> str:
    t = component.type
    if isinstance(t, Enumeration):
        return "Integer"
    if isinstance(t, Builtin):
        if t.name not in ("Real", "Integer", "Boolean", "String"):
            raise FrontEndError(f"{at(component.span)}{where}: the type {t.name} of {component.name} is not supported")
        return t.name
    if t.is_external_object:
        return t.qualified
    raise FrontEndError(f"{at(component.span)}{where}: {component.name} is a {t.restriction} ({t.qualified}); "
                        "records and other classes as function variables are not supported")


def translate_function(tr: Translator, node: Node, span) -> flat.Function:
    """The :class:`~fmuexport.flat.Function` of a function class (translated once)."""
    name = node.qualified
    known = tr.function_nodes.get(name)
    if known is not None:
        return tr.functions[name]
    if node.definition.partial:
        raise FrontEndError(f"{at(span)}the function {name} is partial and cannot be called")
    variables: list[flat.FunctionVariable] = []
    defaults: dict[str, tuple[ast.Expr, Node]] = {}
    declared: list[tuple[str, str, list[str]]] = []
    local_names: set[str] = set()
    records: dict[str, Node] = {}
    components = []
    for element_name, element in node.table().items():
        if element.is_class:
            continue
        component = Component(tr, node, element)
        if component.variability == "constant" and component.causality is None and not _is_record(component.type):
            continue  # a constant of the function: its value where it is used (a size ``v[m]`` too)
        components.append(component)
        local_names.add(element_name)
        if _is_record(component.type):
            records[element_name] = component.type  # type: ignore[assignment]
    translator = _Expressions(tr, node, local_names, records=records)
    for component in components:
        decl = component.decl
        role = "input" if component.causality == "input" else "output" if component.causality == "output" else "local"
        if role != "local" and decl.visibility == "protected":
            raise FrontEndError(f"{at(decl.span)}{name}: a protected {role} {component.name}")
        if component.name in records:
            fields = _record_variables(tr, component, role, translator, name)
            variables += fields
            declared.append((component.name, role, [f.name for f in fields]))
            b = component.mod.binding
            if isinstance(b, Binding) and role == "input":
                defaults[component.name] = (b.expr, b.scope)
            continue
        declared.append((component.name, role, [component.name]))
        type_ = _types(tr, component, name)
        dims: list[ir.Expr | None] = []
        for s in tuple(decl.subscripts) + tuple(decl.type_subscripts):
            dims.append(None if isinstance(s, ast.Colon) else translator.expr(s))
        for td in getattr(component.type, "dims", ()):
            for s in td.subscripts:
                dims.append(None if isinstance(s, ast.Colon) else _Expressions(tr, td.scope, local_names).expr(s))
        binding = None
        b = component.mod.binding
        if isinstance(b, Binding):
            inside = b.scope.definition is node.definition or b.scope is node
            binding = (_Expressions(tr, b.scope, local_names if inside else set())).expr(b.expr)
            if role == "input":
                defaults[component.name] = (b.expr, b.scope)
        variables.append(flat.FunctionVariable(component.name, type_, role, tuple(dims), binding))  # type: ignore[arg-type]
    variables.sort(key=lambda v: {"input": 0, "output": 1, "local": 2}[v.role])
    function = flat.Function(name, tuple(variables), impure=node.definition.purity == "impure",
                             span=ir_span(node.span))
    tr.functions[name] = function
    tr.function_nodes[name] = node
    tr._function_info = getattr(tr, "_function_info", {})
    order = {"input": 0, "output": 1, "local": 2}
    declared.sort(key=lambda d: order[d[1]])
    record_types = {n: r.class_name for n, r in records.items()}
    tr._function_info[name] = _Function(node, function, defaults, declared, record_types)
    body: list[flat.Statement] = []
    algorithms = [(scope, a) for scope in _sections(node) for a in (scope.definition.composition.algorithms
                                                                    if scope.definition.composition else ())]
    for scope, algorithm in algorithms:
        if algorithm.initial:
            raise FrontEndError(f"{at(algorithm.span)}{name}: an initial algorithm in a function")
        statements = _Expressions(tr, scope, local_names, records=records)
        statements.constants = translator.constants  # one set of constant arrays for the function
        body += statements.statements(algorithm.statements)
    external = _external(tr, node, translator, variables)
    if external is not None and body:
        raise FrontEndError(f"{at(node.span)}{name} has both an algorithm and an external declaration")
    for scope in _sections(node):
        if scope.definition.composition is not None and scope.definition.composition.equations:
            raise FrontEndError(f"{at(node.span)}{name}: a function cannot have equations")
    variables += translator.constant_variables()
    result = flat.Function(name, tuple(variables), tuple(body), external, function.impure,
                           _function_annotations(tr, node), function.span)
    tr.functions[name] = result
    tr._function_info[name] = _Function(node, result, defaults, declared, record_types)
    return result


def _is_record(t: object) -> bool:
    return isinstance(t, Node) and t.restriction in ("record", "operator record")


def declared_input_types(tr: Translator, node: Node) -> list[tuple[str, bool]]:
    """Of each declared input of a function: ``record:<class>``, ``array`` or its scalar type,
    and whether it has a default (what choosing among overloaded operators looks at)."""
    translate_function(tr, node, None)
    info = tr._function_info[node.qualified]
    out = []
    for name, fields in info.declared_inputs():
        if name in info.record_types:
            kind = "record:" + info.record_types[name]
        else:
            variable = next(v for v in info.function.inputs if v.name == fields[0])
            kind = "array" if variable.dims else variable.type
        out.append((kind, name in info.defaults))
    return out


def default_arguments(tr: Translator, node: Node, args: list[Val], span) -> list[Val]:
    """``args`` given positionally for the first declared inputs, the others' defaults added."""
    info = tr._function_info[node.qualified]
    given = {name: a for (name, _), a in zip(info.declared_inputs(), args)}
    out = []
    for name, _ in info.declared_inputs():
        if name not in given:
            default = info.defaults.get(name)
            if default is None:
                raise FrontEndError(f"{at(span)}the input {name!r} of {node.qualified} is not given and has no default")
            given[name] = tr.expander.expand(default[0], default[1], dict(given))
        out.append(given[name])
    return out


def _leaf_fields(tr: Translator, record: Node, where: str, span) -> list[tuple[str, Component]]:
    """The fields of a record, nested records' fields by their dotted names, in order."""
    out: list[tuple[str, Component]] = []
    for name, element in record.table().items():
        if element.is_class:
            continue
        field = Component(tr, record, element)
        if _is_record(field.type):
            if field.dims:
                raise FrontEndError(f"{at(span)}{where}: an array of records ({name}) in a function is not supported")
            out += [(f"{name}.{sub}", c) for sub, c in _leaf_fields(tr, field.type, where, span)]  # type: ignore[arg-type]
        elif isinstance(field.type, (Builtin, Enumeration)):
            out.append((name, field))
        else:
            raise FrontEndError(f"{at(span)}{where}: the record field {name} of {record.qualified} is a "
                                f"{field.type.restriction}")  # type: ignore[union-attr]
    return out


def _record_variables(tr: Translator, component: Component, role: str, translator: _Expressions,
                      where: str) -> list[flat.FunctionVariable]:
    """A record variable of a function as one flat variable per field (``r.a``, ``r.b``), each
    with the field's default where the record has no binding of its own."""
    if component.decl.subscripts or component.decl.type_subscripts or component.dims:
        raise FrontEndError(f"{at(component.span)}{where}: an array of records ({component.name}) is not supported")
    record = component.type
    assert isinstance(record, Node)
    bound: dict[str, ir.Expr] = {}
    b = component.mod.binding
    if isinstance(b, Binding) and role != "input":
        inside = b.scope.definition is translator.scope.definition or b.scope is translator.scope
        values = _Expressions(tr, b.scope, translator.locals if inside else set(), records=translator.records
                              if inside else {}).record_value(b.expr, record)
        bound = dict(values)
    out = []
    for field_name, field in _leaf_fields(tr, record, where, component.span):
        dims = tuple(ir.IntLiteral(d) for d in field.dims)
        binding = bound.get(field_name)
        mod = component.mod
        for part in field_name.split("."):  # output Complex result(re = re, im = im)
            mod = mod.get(part)
        fb = mod.binding
        if binding is None and isinstance(fb, Binding) and role != "input":
            inside = fb.scope.definition is translator.scope.definition or fb.scope is translator.scope
            binding = _Expressions(tr, fb.scope, translator.locals if inside else set(),
                                   records=translator.records if inside else {}).expr(fb.expr)
        if binding is None and role != "input":
            fb = field.mod.binding
            if isinstance(fb, Binding):
                binding = _Expressions(tr, fb.scope, set()).expr(fb.expr)
        out.append(flat.FunctionVariable(f"{component.name}.{field_name}", _types(tr, field, where), role, dims,
                                         binding))
    return out


def _sections(node: Node):
    yield node
    for base in node.bases:
        yield from _sections(base)


def _function_annotations(tr: Translator, node: Node) -> dict[str, object]:
    out: dict[str, object] = {}
    found = annotations.entries(node.annotation())
    for key in ("Inline", "LateInline", "InlineAfterIndexReduction", "smoothOrder"):
        if key in found and found[key] is not None:
            out[key] = annotations.value(found[key].binding)
    derivatives = [_derivative(tr, node, m) for m in _derivative_annotations(node)]
    if derivatives:
        out["derivative"] = derivatives
    return out


def _derivative_annotations(node: Node) -> list[ast.Modification]:
    """Every ``derivative(...) = f_der`` annotation of a function (there may be several)."""
    annotation = node.annotation()
    if annotation is None:
        return []
    annotations.entries(annotation)  # a syntax error as a FrontEndError
    from fmuexport.syntax import parse_annotation  # noqa: PLC0415

    return [arg.modification for arg in parse_annotation(annotation).arguments
            if isinstance(arg, ast.ElementModification) and ".".join(arg.name.parts) == "derivative"
            and arg.modification is not None and arg.modification.binding is not None]


def _derivative(tr: Translator, node: Node, modification: ast.Modification) -> dict[str, object]:
    """One ``derivative`` annotation (MLS 12.7.1): the derivative function, translated here (index
    reduction may call it), its ``order`` and the inputs it takes no derivatives of.  A derivative
    function that cannot be translated is kept as ``error``: index reduction refuses with it only
    where it needs this derivative."""
    entry: dict[str, object] = {"name": str(modification.binding), "order": 1, "noDerivative": [],
                                "zeroDerivative": []}
    for arg in modification.arguments.arguments if modification.arguments is not None else ():
        if not isinstance(arg, ast.ElementModification) or arg.modification is None:
            continue
        key = ".".join(arg.name.parts)
        value = annotations.value(arg.modification.binding)
        if key == "order" and isinstance(value, int) and not isinstance(value, bool):
            entry["order"] = value
        elif key in ("noDerivative", "zeroDerivative") and isinstance(value, str):
            entry[key].append(value)  # type: ignore[attr-defined]
        else:
            entry.setdefault("unknown", []).append(key)  # type: ignore[attr-defined]
    target = node.lookup_type(ast.Name(tuple(str(modification.binding).split(".")), span=node.span))
    if not isinstance(target, Node) or target.restriction != "function":
        entry["error"] = f"{modification.binding} is not a function"
        return entry
    entry["name"] = target.qualified
    keys = (set(tr.functions), set(tr.function_nodes), set(getattr(tr, "_function_info", {})))
    try:
        translate_function(tr, target, node.span)
    except FrontEndError as error:  # forget what the failed translation left half done
        for table, before in zip((tr.functions, tr.function_nodes, tr._function_info), keys):
            for k in set(table) - before:
                del table[k]
        entry["error"] = str(error)
    return entry


def _external(tr: Translator, node: Node, translator: _Expressions,
              variables: list[flat.FunctionVariable]) -> flat.External | None:
    composition = node.definition.composition
    decl = composition.external if composition is not None else None
    if decl is None:
        for base in node.bases:
            c = base.definition.composition
            if c is not None and c.external is not None:
                decl = c.external
        if decl is None:
            return None
    language = decl.language or "C"
    if language not in ("C", "builtin"):
        raise FrontEndError(f"{at(decl.span)}{node.qualified}: external \"{language}\" functions are not supported "
                            "(only \"C\" and \"builtin\")")
    if decl.function is None:
        # the default call (Modelica 3.6, 12.9.1.1): the function's own name, a single scalar
        # output as its value, every other formal parameter in declaration order, an array
        # followed by its sizes (12.9.1.3)
        function = node.name
        outputs = [v for v in variables if v.role == "output"]
        output = outputs[0].name if len(outputs) == 1 and not outputs[0].dims else None
        passed = []
        for v in variables:
            if v.role not in ("input", "output") or v.name == output:
                continue
            passed.append(ir.Ref((v.name,)))
            passed += [ir.Call("size", (ir.Ref((v.name,)), ir.IntLiteral(k + 1))) for k in range(len(v.dims))]
        args = tuple(passed)
    else:
        function = decl.function
        output = str(decl.output) if decl.output is not None else None
        args = tuple(translator.expr(a) for a in decl.args)
    found = annotations.entries(decl.annotation)

    def strings(key: str) -> tuple[str, ...]:
        m = found.get(key)
        if m is None or m.binding is None:
            return ()
        v = annotations.value(m.binding)
        return tuple(x for x in (v if isinstance(v, list) else [v]) if isinstance(x, str))

    def directories(key: str, default: str) -> tuple[str, ...]:
        given = strings(key)
        resolved = tuple(resolve_uri(tr, u, decl.span) for u in given)
        if not given:
            guess = resolve_uri(tr, f"modelica://{node.qualified.split('.')[0]}/Resources/{default}", decl.span,
                                must_exist=False)
            resolved = (guess,) if guess and Path(guess).is_dir() else ()
        return resolved

    return flat.External(language, function, output, args, strings("Include"), strings("Library"),
                         directories("IncludeDirectory", "Include"), directories("LibraryDirectory", "Library"))


def resolve_uri(tr: Translator, uri: str, span, must_exist: bool = True) -> str:
    """``modelica://Package.Sub/path`` as a path of the file system (Modelica 3.6, 13.5)."""
    if uri.startswith("file://"):
        return uri[len("file://"):]
    if not uri.startswith("modelica://"):
        return uri
    rest = uri[len("modelica://"):]
    name, _, path = rest.partition("/")
    parts = name.split(".")
    top = tr.ctx.top(parts[0])
    if top is None or top.entry is None:
        if must_exist:
            raise FrontEndError(f"{at(span)}{uri}: the library {parts[0]} is not loaded")
        return ""
    root = Path(top.entry.file)
    directory = root.parent
    for p in parts[1:]:
        directory = directory / p
    return str(directory / path)


def function_of_algorithm(tr: Translator, scope: Node, section: ast.Algorithm, components: dict,
                          assigned: list[str], reads_time: bool = False) -> tuple[flat.Function, list[ast.Expr]]:
    """A function whose body is a model's algorithm section: an input per component it reads
    (those it assigns are inputs too where they are read, with their values before the section),
    one per event operator it applies (``change(clock)``, ``pre(x)``, ``initial()``: the model
    computes them and passes them in), an output per component it assigns.  Returns the function
    and the expressions, in the model's scope, its inputs are given."""
    prefix = f"{scope.qualified}$algorithm"
    name = f"{prefix}{sum(f.startswith(prefix) for f in tr.functions) + 1}"
    variables: list[flat.FunctionVariable] = []
    inputs = [n for n in components if n not in assigned] + [n for n in assigned if _reads(section, n)]
    if reads_time:
        variables.append(flat.FunctionVariable("time", "Real", "input"))
    for role, group in (("input", inputs), ("output", assigned)):
        for n in group:
            component = components[n]
            if not component.is_builtin:
                raise FrontEndError(f"{at(section.span)}{scope.qualified}: the algorithm uses {n}, a component of a "
                                    "class type; only variables of predefined types are supported here")
            dims = tuple(ir.IntLiteral(d) for d in component.dims)
            variables.append(flat.FunctionVariable(n if role == "output" or n not in assigned else f"{n}$pre",
                                                   _types(tr, component, name), role, dims))
    renames = {n: f"{n}$pre" for n in assigned if n in inputs}
    events: list[tuple[str, ast.Call]] = []
    translator = _Expressions(tr, scope, set(components) | ({"time"} if reads_time else set()), events)
    body = translator.statements(section.statements)
    if renames:  # the outputs start from the inputs that carry their values before the section
        body = [flat.Assign((ir.Ref((n,)),), ir.Ref((pre,)), None) for n, pre in renames.items()] + body
    arguments: list[ast.Expr] = [ast.ComponentRef((ast.RefPart(n),), span=section.span)
                                 for n in (["time"] if reads_time else []) + inputs]
    for event_name, call in events:  # pre(x), change(x), edge(b), initial(): evaluated by the model
        value = tr.expander.expand(call, scope, {})
        type_ = value.type if value.type in ("Real", "Integer", "Boolean") else "Integer"
        inputs_at = next(k for k, v in enumerate(variables) if v.role == "output") if any(
            v.role == "output" for v in variables) else len(variables)
        variables.insert(inputs_at, flat.FunctionVariable(event_name, type_, "input",
                                                          tuple(ir.IntLiteral(n) for n in value.shape)))
        arguments.append(call)
    variables += translator.constant_variables()
    function = flat.Function(name, tuple(variables), tuple(body), span=ir_span(section.span))
    tr.functions[name] = function
    return function, arguments


def _reads(section: ast.Algorithm, name: str) -> bool:
    """Whether the section may read ``name`` before assigning it (on some path)."""
    from fmuexport.frontend.algorithms import reference_names  # noqa: PLC0415

    def target_name(t) -> str | None:
        if isinstance(t, ast.ComponentRef) and not t.parts[0].subscripts and len(t.parts) == 1:
            return t.parts[0].name
        return None

    def walk(statements, definite: set[str]) -> tuple[bool, set[str]]:
        definite = set(definite)
        for s in statements:
            reads: list[str] = []
            match s:
                case ast.Assignment(target=ast.OutputList(items=items), value=value):
                    reference_names(value, reads)
                    assigned = [target_name(t) for t in items if t is not None]
                    for t in items:
                        if t is not None and target_name(t) is None:
                            reference_names(t, reads)
                case ast.Assignment(target=target, value=value):
                    reference_names(value, reads)
                    assigned = [target_name(target)]
                    if assigned[0] is None:
                        reference_names(target, reads)
                case ast.IfStatement(branches=branches, otherwise=otherwise):
                    reference_names(tuple(c for c, _ in branches), reads)
                    if name in reads and name not in definite:
                        return True, definite
                    results = [walk(b, definite) for _, b in branches] + [walk(otherwise, definite)]
                    if any(r for r, _ in results):
                        return True, definite
                    definite = set.intersection(*(d for _, d in results))
                    continue
                case ast.ForStatement(iterators=its, body=body) | ast.WhileStatement(body=body, condition=its):
                    reference_names(its, reads)
                    if name in reads and name not in definite:
                        return True, definite
                    if walk(body, definite)[0]:
                        return True, definite
                    continue
                case _:
                    reference_names(s, reads)
                    assigned = []
            if name in reads and name not in definite:
                return True, definite
            definite |= {a for a in assigned if a}
        return False, definite

    return walk(section.statements, set())[0]


def input_default(tr: Translator, target: Node, name: str) -> tuple[ast.Expr, Node] | None:
    translate_function(tr, target, None)
    return tr._function_info[target.qualified].defaults.get(name)


# ------------------------------------------------------------------------------------------
# expressions inside functions


class _Expressions:
    """AST expressions and statements inside a function, as ``modelica`` IR (not scalarized)."""

    def __init__(self, tr: Translator, scope: Node, local_names: set[str],
                 events: list[tuple[str, ast.Call]] | None = None, records: dict[str, Node] | None = None) -> None:
        self.tr, self.scope, self.locals = tr, scope, set(local_names)
        self.records = records or {}  # record variables of the function, flattened into their fields
        self._end: list[tuple[ir.Expr, int]] = []
        self.events = events  # for a model's algorithm: event operators become inputs
        self.constants: dict[str, tuple[Val, ir.Expr]] = {}  # constant arrays subscripted at run time

    def expr(self, e: ast.Expr) -> ir.Expr:
        match e:
            case ast.Real(value=v):
                return ir.RealLiteral(v)
            case ast.Integer(value=v):
                return ir.IntLiteral(v)
            case ast.Boolean(value=v):
                return ir.BoolLiteral(v)
            case ast.String(value=v):
                return ir.StringLiteral(v)
            case ast.ComponentRef():
                return self.reference(e)
            case ast.End():
                if not self._end:
                    raise FrontEndError(f"{at(e.span)}'end' outside a subscript")
                base, k = self._end[-1]
                return ir.Call("size", (base, ir.IntLiteral(k)))
            case ast.Colon():
                return ir.Colon()
            case ast.Unary(op=op, operand=o):
                return unary({"+": "+", "-": "-", ".+": "+", ".-": "-", "not": "not"}[op], self.expr(o))
            case ast.Binary(op=op, lhs=lhs, rhs=rhs):
                op = {".+": "+", ".-": "-"}.get(op, op)
                a, b = self.expr(lhs), self.expr(rhs)
                return binary(op, a, b) if op not in (".*", "./", ".^") else ir.Binary(op, a, b)
            case ast.IfExpression(branches=branches, otherwise=otherwise):
                result = self.expr(otherwise)
                for c, v in reversed(branches):
                    result = if_expr(self.expr(c), self.expr(v), result)
                return result
            case ast.Range(start=start, stop=stop, step=step):
                return ir.Range(self.expr(start), self.expr(stop), None if step is None else self.expr(step))
            case ast.ArrayConstructor(elements=elements):
                return ir.Array(tuple(self.expr(x) for x in elements))
            case ast.ArrayComprehension(body=body, iterators=iterators):
                return self.comprehension(body, iterators)
            case ast.Matrix(rows=rows):
                return ir.Matrix(tuple(tuple(self.expr(x) for x in row) for row in rows))
            case ast.Call():
                return self.call(e)
        raise FrontEndError(f"{at(getattr(e, 'span', None))}{self.scope.qualified}: the expression "
                            f"{type(e).__name__} is not supported in a function")

    def comprehension(self, body: ast.Expr, iterators: tuple[ast.Iterator, ...]) -> ir.Expr:
        its = []
        saved = set(self.locals)
        for it in iterators:
            if it.range is None:
                raise FrontEndError(f"{at(it.span)}an iterator without a range")
            its.append((it.name, self.expr(it.range)))
            self.locals.add(it.name)
        try:
            return ir.Comprehension(self.expr(body), tuple(its))
        finally:
            self.locals = saved

    def reference(self, cref: ast.ComponentRef) -> ir.Expr:
        head = cref.parts[0]
        if not cref.fully_qualified and head.name in self.records:
            if head.subscripts or any(p.subscripts for p in cref.parts[1:-1]):
                raise FrontEndError(f"{at(cref.span)}{self.scope.qualified}: {cref}: arrays of records in functions "
                                    "are not supported")
            if len(cref.parts) == 1:
                raise FrontEndError(f"{at(cref.span)}{self.scope.qualified}: the record {head.name} used whole where "
                                    "a value is expected (only in assignments and as a function's argument)")
            name = ".".join(p.name for p in cref.parts)
            last = cref.parts[-1]
            base = ir.Ref((name,))
            return base if not last.subscripts else ir.Subscript(base, tuple(self.expr(s) for s in last.subscripts))
        if not cref.fully_qualified and head.name in self.locals:
            if len(cref.parts) > 1:
                raise FrontEndError(f"{at(cref.span)}{self.scope.qualified}: {cref}: {head.name} is not a record")
            base = ir.Ref((head.name,))
            if not head.subscripts:
                return base
            indices = []
            for k, s in enumerate(head.subscripts, 1):
                self._end.append((base, k))
                try:
                    indices.append(self.expr(s))
                finally:
                    self._end.pop()
            return ir.Subscript(base, tuple(indices))
        # a constant of a package, an enumeration literal: its value; a constant array
        # subscripted by the function's variables becomes a constant of the function
        last = cref.parts[-1]
        if last.subscripts and self._reads_locals(last.subscripts):
            whole = ast.ComponentRef(cref.parts[:-1] + (ast.RefPart(last.name),), cref.fully_qualified, cref.span)
            value = self.tr.expander.expand(whole, self.scope, {})
            base = self.constant(value, cref)
            indices = []
            for k, s in enumerate(last.subscripts, 1):
                self._end.append((base, k))
                try:
                    indices.append(self.expr(s))
                finally:
                    self._end.pop()
            return ir.Subscript(base, tuple(indices))
        value = self.tr.expander.expand(cref, self.scope, {})
        return _literal_ir(value, cref.span, str(cref))

    def record_value(self, e: ast.Expr, record: Node) -> list[tuple[str, ir.Expr]]:
        """A record-valued expression as its fields' expressions, in the order of the fields: a
        record variable of the function, a constructor call ``R(a = 1)``, a record constant."""
        fields = _leaf_fields(self.tr, record, self.scope.qualified, getattr(e, "span", None))
        if isinstance(e, ast.ComponentRef) and not e.fully_qualified and e.parts[0].name in self.records:
            prefix = ".".join(p.name for p in e.parts)
            return [(f, ir.Ref((f"{prefix}.{f}",))) for f, _ in fields]
        if isinstance(e, ast.Call):
            target = self.tr.expander.function_target(e.function, self.scope)
            if isinstance(target, Node) and target.restriction == "operator record" and not e.named:
                from fmuexport.frontend.overloading import candidates  # noqa: PLC0415

                for function_node in candidates(target, "'constructor'"):
                    try:
                        declared = declared_input_types(self.tr, function_node)
                    except FrontEndError:
                        continue
                    if len(declared) < len(e.args) or not all(d for _, d in declared[len(e.args):]) or any(
                            k.startswith("record:") or k == "array" for k, _ in declared[:len(e.args)]):
                        continue
                    callee = translate_function(self.tr, function_node, e.span)
                    info = self.tr._function_info[callee.name]
                    args = {v.name: self.expr(a) for v, a in zip(callee.inputs, e.args)}
                    for v in callee.inputs:
                        if v.name not in args and v.binding is not None:
                            args[v.name] = substitute(v.binding, args)
                    outputs = _inline(callee, args)
                    if outputs is None:
                        break
                    (out_name, out_fields), = info.declared_outputs()[:1]
                    return [(f[len(out_name) + 1:], outputs[f]) for f in out_fields]
            if isinstance(target, Node) and _is_record(target):
                given: dict[str, ast.Expr] = {}
                top = [n for n, el in target.table().items() if not el.is_class and el.decl.variability != "constant"
                       and el.decl.visibility == "public"]
                for value, n in zip(e.args, top):
                    given[n] = value
                given.update(dict(e.named))
                out = []
                for f, component in fields:
                    head = f.split(".")[0]
                    if head in given:
                        if "." in f:
                            sub = self.record_value(given[head], component.owner)  # type: ignore[arg-type]
                            out += [(f"{head}.{k}", x) for k, x in sub if f"{head}.{k}" == f]
                        else:
                            out.append((f, self.expr(given[head])))
                    else:
                        fb = component.mod.binding
                        if not isinstance(fb, Binding):
                            raise FrontEndError(f"{at(e.span)}the field {f} of {target.qualified} is not given and has "
                                                "no default")
                        out.append((f, _Expressions(self.tr, fb.scope, set()).expr(fb.expr)))
                return out
            if isinstance(target, Node) and target.restriction == "function":
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: a function returning a record used as a "
                                    "value (assign it to a record variable)")
        if isinstance(e, ast.IfExpression):
            result = self.record_value(e.otherwise, record)
            for condition, branch in reversed(e.branches):
                c = self.expr(condition)
                then = dict(self.record_value(branch, record))
                result = [(f, if_expr(c, then[f], x)) for f, x in result]
            return result
        if isinstance(e, (ast.Unary, ast.Binary)):
            return self._operator(e, record)
        value = self.tr.expander.expand(e, self.scope, {})  # a record constant
        if value.is_scalar and isinstance(value.item(), RecordValue):
            rv = value.item()
            out = []
            for f, _ in fields:
                v = rv
                for part in f.split("."):
                    v = v.fields[part] if isinstance(v, RecordValue) else v.item().fields[part]  # type: ignore[union-attr]
                out.append((f, _literal_ir(v, getattr(e, "span", None), str(e))))  # type: ignore[arg-type]
            return out
        raise FrontEndError(f"{at(getattr(e, 'span', None))}{self.scope.qualified}: not a record value")

    def record_of(self, e: ast.Expr) -> Node | None:
        """The record class a function-mode expression's value is, or None for a number."""
        from fmuexport.frontend.overloading import record_class  # noqa: PLC0415

        if isinstance(e, ast.ComponentRef) and not e.fully_qualified and e.parts[0].name in self.records:
            return self.records[e.parts[0].name] if len(e.parts) == 1 else None
        if isinstance(e, ast.ComponentRef) and not (e.parts[0].name in self.locals and not e.fully_qualified):
            try:
                value = self.tr.expander.expand(e, self.scope, {})
            except FrontEndError:
                return None
            return record_class(self.tr, value.type, e.span)
        if isinstance(e, ast.Call):
            target = self.tr.expander.function_target(e.function, self.scope)
            if isinstance(target, Node) and _is_record(target):
                return target
            if isinstance(target, Node) and target.restriction in ("function", "operator function"):
                callee = translate_function(self.tr, target, e.span)
                info = self.tr._function_info[callee.name]
                outputs = info.declared_outputs()
                if outputs and outputs[0][0] in info.record_types:
                    return record_class(self.tr, "record:" + info.record_types[outputs[0][0]], e.span)
            return None
        if isinstance(e, ast.IfExpression):
            return self.record_of(e.otherwise)
        if isinstance(e, ast.Unary):
            return self.record_of(e.operand)
        if isinstance(e, ast.Binary):
            return self.record_of(e.lhs) or self.record_of(e.rhs)
        return None

    def _operator(self, e: ast.Unary | ast.Binary, record: Node) -> list[tuple[str, ir.Expr]]:
        """An operator on operator records inside a function: the operator's function, inlined."""
        from fmuexport.frontend.overloading import OPERATOR_NAMES, candidates  # noqa: PLC0415

        operands = [e.operand] if isinstance(e, ast.Unary) else [e.lhs, e.rhs]
        op = {".+": "+", ".-": "-", ".*": "*", "./": "/"}.get(e.op, e.op)
        kinds = [self.record_of(x) for x in operands]
        owner = next((k for k in kinds if k is not None), None)
        if owner is None:
            raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: not a record value")
        for function_node in candidates(owner, OPERATOR_NAMES.get(op, op)):
            try:
                declared = declared_input_types(self.tr, function_node)
            except FrontEndError:
                continue  # one this compiler cannot translate (arrays of records) is not the one
            if len(declared) < len(operands) or not all(d for _, d in declared[len(operands):]):
                continue
            wanted = [k for k, _ in declared[:len(operands)]]
            if any((w.startswith("record:")) != (k is not None) or (k is not None and w != "record:" + k.class_name)
                   for w, k in zip(wanted, kinds)):
                continue
            callee = translate_function(self.tr, function_node, e.span)
            info = self.tr._function_info[callee.name]
            args: dict[str, ir.Expr] = {}
            for (name, fields), operand, kind in zip(info.declared_inputs(), operands, kinds):
                if kind is None:
                    args[name] = self.expr(operand)
                else:
                    values = dict(self.record_value(operand, kind))
                    for f in fields:
                        args[f] = values[f[len(name) + 1:]]
            for v in callee.inputs:
                if v.name not in args and v.binding is not None:
                    args[v.name] = substitute(v.binding, args)
            outputs = _inline(callee, args)
            if outputs is None:
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: the operator {op} of {owner.qualified} "
                                    "inside a function is supported only where its function is a straight line")
            (out_name, out_fields), = info.declared_outputs()[:1]
            return [(f[len(out_name) + 1:], outputs[f]) for f in out_fields]
        raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: no function of the operator {op} of "
                            f"{owner.qualified} takes these operands")

    def _reads_locals(self, subscripts) -> bool:
        from fmuexport.frontend.algorithms import reference_names  # noqa: PLC0415

        found: list[str] = []
        reference_names(subscripts, found)
        return any(n in self.locals for n in found)

    def constant(self, value: Val, cref: ast.ComponentRef) -> ir.Ref:
        """A constant array as a protected variable of the function (once per array)."""
        literal = _literal_ir(value, cref.span, str(cref))
        for name, (_, known) in self.constants.items():
            if known == literal:
                return ir.Ref((name,))
        name = f"$constant{len(self.constants) + 1}"
        self.constants[name] = (value, literal)
        self.locals.add(name)
        return ir.Ref((name,))

    def constant_variables(self) -> list[flat.FunctionVariable]:
        out = []
        for name, (value, literal) in self.constants.items():
            type_ = value.type if value.type in ("Real", "Integer", "Boolean", "String") else "Integer"
            out.append(flat.FunctionVariable(name, type_, "local", tuple(ir.IntLiteral(n) for n in value.shape),
                                             literal))
        return out

    def call(self, e: ast.Call) -> ir.Expr:
        name = ".".join(p.name for p in e.function.parts)
        target = None
        if not (name in OPERATORS and "." not in name):
            target = self.tr.expander.function_target(e.function, self.scope)
        if target is None or isinstance(target, Enumeration):
            if name not in _FUNCTION_BUILTINS and name not in BUILTIN_MATH and name not in OPERATORS:
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: function {name} not found")
            if self.events is not None and name in ("pre", "edge", "change", "initial", "sample"):
                from fmuexport.syntax import unparse  # noqa: PLC0415

                text = unparse(e)
                for known, call in self.events:
                    if unparse(call) == text:
                        return ir.Ref((known,))
                self.events.append((f"$event{len(self.events) + 1}", e))
                return ir.Ref((self.events[-1][0],))
            if name in ("der", "pre", "edge", "change", "sample", "initial", "terminal", "reinit", "delay",
                        "cardinality", "inStream", "actualStream"):
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: {name}() inside a function")
            if e.iterators:
                return ir.Call(name, (self.comprehension(e.args[0], e.iterators),))
            return ir.Call(name, tuple(self.expr(a) for a in e.args),
                           tuple((k, self.expr(v)) for k, v in e.named))
        if target.restriction in ("record", "operator record"):
            raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: the record constructor {target.qualified}() in "
                                "a function is not supported")
        callee = translate_function(self.tr, target, e.span)
        builtin = _builtin_of(callee)
        args = self._arguments(callee, target, e)
        if builtin is not None:
            return ir.Call(builtin, tuple(args))
        return ir.Call(callee.name, tuple(args))

    def _arguments(self, callee: flat.Function, target: Node, e: ast.Call) -> list[ir.Expr]:
        info = self.tr._function_info[callee.name]
        declared = info.declared_inputs()
        if len(e.args) > len(declared):
            raise FrontEndError(f"{at(e.span)}{callee.name} takes {len(declared)} input(s), {len(e.args)} given")
        written: dict[str, ast.Expr] = {}
        for a, (n, _) in zip(e.args, declared):
            if isinstance(a, ast.FunctionArgument):
                raise FrontEndError(f"{at(e.span)}a function as an argument of {callee.name} is not supported")
            written[n] = a
        for k, a in e.named:
            if k not in {n for n, _ in declared}:
                raise FrontEndError(f"{at(e.span)}{callee.name} has no input {k!r}")
            written[k] = a
        given: dict[str, ir.Expr] = {}
        callee_node = info.node
        for n, fields in declared:
            if n not in written:
                continue
            if fields == [n]:
                given[n] = self.expr(written[n])
            else:
                record = Component(self.tr, callee_node, callee_node.table()[n]).type
                for f, x in self.record_value(written[n], record):  # type: ignore[arg-type]
                    given[f"{n}.{f}"] = x
        inputs = callee.inputs
        out = []
        for v in inputs:
            if v.name not in given:
                if v.binding is None:
                    raise FrontEndError(f"{at(e.span)}the input {v.name!r} of {callee.name} is not given and has no "
                                        "default")
                given[v.name] = substitute(v.binding, {n: x for n, x in given.items()})
            out.append(given[v.name])
        return out

    # ---------------------------------------------------------------------------------------
    # statements

    def statements(self, statements: tuple[ast.Statement, ...]) -> list[flat.Statement]:
        out: list[flat.Statement] = []
        for s in statements:
            result = self.statement(s)
            out += result if isinstance(result, list) else [result]
        return out

    def target(self, e: ast.Expr | None) -> ir.Expr | None:
        if e is None:
            return None
        if not isinstance(e, ast.ComponentRef) or e.fully_qualified or e.parts[0].name not in self.locals:
            raise FrontEndError(f"{at(getattr(e, 'span', None))}{self.scope.qualified}: the target of an assignment "
                                "must be a variable of the function")
        return self.reference(e)

    def statement(self, s: ast.Statement) -> flat.Statement:
        span = ir_span(s.span)
        match s:
            case ast.Assignment(target=ast.OutputList(items=items), value=value):
                return flat.Assign(tuple(self.target(t) for t in items), self.expr(value), span)
            case ast.Assignment(target=ast.ComponentRef() as target, value=value) if (
                    not target.fully_qualified and target.parts[0].name in self.records and len(target.parts) == 1):
                return self._record_assignment(target.parts[0].name, value, span)
            case ast.Assignment(target=target, value=value):
                return flat.Assign((self.target(target),), self.expr(value), span)
            case ast.CallStatement(call=call) if str(call.function) == "terminate":
                return flat.Terminate(self.expr(call.args[0]) if call.args else ir.StringLiteral(""), span)
            case ast.CallStatement(call=call) if str(call.function) == "assert":
                args = [self.expr(a) for a in call.args]
                named = dict((k, self.expr(v)) for k, v in call.named)
                for k, key in enumerate(("condition", "message", "level")):
                    if key in named:
                        while len(args) <= k:
                            args.append(ir.StringLiteral("") if key == "message" else ir.IntLiteral(1))
                        args[k] = named[key]
                return flat.CallStatement(ir.Call("assert", tuple(args)), span)
            case ast.CallStatement(call=call):
                return flat.CallStatement(self.call(call), span)  # type: ignore[arg-type]
            case ast.IfStatement(branches=branches, otherwise=otherwise):
                return flat.If(tuple((self.expr(c), tuple(self.statements(b))) for c, b in branches),
                               tuple(self.statements(otherwise)), span)
            case ast.ForStatement(iterators=iterators, body=body):
                return self._for(list(iterators), body, span)
            case ast.WhileStatement(condition=c, body=body):
                return flat.While(self.expr(c), tuple(self.statements(body)), span)
            case ast.Break():
                return flat.Break(span)
            case ast.Return():
                return flat.Return(span)
            case ast.WhenStatement():
                raise FrontEndError(f"{at(s.span)}{self.scope.qualified}: a when-statement inside a function")
        raise FrontEndError(f"{at(getattr(s, 'span', None))}{self.scope.qualified}: the statement "
                            f"{type(s).__name__} is not supported")

    def _record_assignment(self, name: str, value: ast.Expr, span) -> flat.Statement | list[flat.Statement]:
        """``r := R(...)``, ``r := s``, ``r := f(x)``: field by field (a function returning a
        record assigns all of its fields' outputs at once)."""
        record = self.records[name]
        if isinstance(value, ast.Call):
            target = self.tr.expander.function_target(value.function, self.scope)
            if isinstance(target, Node) and target.restriction == "function":
                callee = translate_function(self.tr, target, value.span)
                outputs = self.tr._function_info[callee.name].declared_outputs()
                if not outputs or outputs[0][1] == [outputs[0][0]]:
                    raise FrontEndError(f"{at(span)}{callee.name} does not return a record")
                fields = outputs[0][1]
                targets = tuple(ir.Ref((f"{name}.{f[len(outputs[0][0]) + 1:]}",)) for f in fields)
                return flat.Assign(targets, ir.Call(callee.name, tuple(self._arguments(callee, target, value))),
                                   span)
        return [flat.Assign((ir.Ref((f"{name}.{f}",)),), x, span) for f, x in self.record_value(value, record)]

    def _for(self, iterators: list[ast.Iterator], body, span) -> flat.For:
        it = iterators[0]
        if it.range is None:
            raise FrontEndError(f"{at(it.span)}a for-loop without a range")
        saved = set(self.locals)
        range_ = self.expr(it.range)
        self.locals.add(it.name)
        try:
            inner = (self._for(iterators[1:], body, span),) if len(iterators) > 1 else tuple(self.statements(body))
        finally:
            self.locals = saved
        return flat.For(it.name, range_, inner, span)


def _literal_ir(value: Val, span, text: str) -> ir.Expr:
    def one(x: object) -> ir.Expr:
        if isinstance(x, RecordValue):
            raise FrontEndError(f"{at(span)}{text}: a record constant in a function is not supported")
        if not is_literal(x):
            raise FrontEndError(f"{at(span)}{text} is not a constant (only the function's variables and constants "
                                "can be used in a function)")
        return x  # type: ignore[return-value]

    def nest(data: object) -> ir.Expr:
        if not isinstance(data, np.ndarray) or data.ndim == 0:
            return one(data[()] if isinstance(data, np.ndarray) else data)
        return ir.Array(tuple(nest(data[k]) for k in range(data.shape[0])))

    return nest(value.data)


def _builtin_of(function: flat.Function) -> str | None:
    """The built-in an ``external "builtin"`` function is (``Modelica.Math.sin`` is ``sin``)."""
    ext = function.external
    if ext is None or ext.language != "builtin":
        return None
    name = ext.function
    return name if name in BUILTIN_MATH else None


# ------------------------------------------------------------------------------------------
# calls in the model


def flat_argument(v: Val, span, function: str) -> ir.Expr:
    def nest(data: object) -> ir.Expr:
        if not isinstance(data, np.ndarray) or data.ndim == 0:
            x = data[()] if isinstance(data, np.ndarray) else data
            if isinstance(x, RecordValue):
                raise FrontEndError(f"{at(span)}a record argument of {function}() is not supported")
            return x  # type: ignore[return-value]
        return ir.Array(tuple(nest(data[k]) for k in range(data.shape[0])))

    return nest(v.data)


def _output_shape(tr: Translator, function: flat.Function, variable: flat.FunctionVariable,
                  args: dict[str, Val], span) -> tuple[int, ...]:
    shape = []
    for d in variable.dims:
        if d is None:
            raise FrontEndError(f"{at(span)}the size of the output {variable.name} of {function.name} is ':' (known "
                                "only when it runs), which is not supported in a call from the model")
        shape.append(_dim_value(tr, d, args, function, span))
    return tuple(shape)


def _dim_value(tr: Translator, d: ir.Expr, args: dict[str, Val], function: flat.Function, span) -> int:
    def go(n: ir.Expr) -> object:
        match n:
            case ir.IntLiteral(value=v) | ir.RealLiteral(value=v) | ir.BoolLiteral(value=v):
                return v
            case ir.Ref(name=name) if name in args:
                v = args[name]
                if not v.is_scalar:
                    raise ValueError(f"{name} is an array")
                return tr.evaluate_ir(v.item(), structural=True)
            case ir.Call(name="size", args=(ir.Ref(name=name), k)) if name in args:
                return args[name].shape[int(go(k)) - 1]
            case ir.Call(name="size", args=(ir.Ref(name=name),)) if name in args:
                return args[name].shape[0]
            case ir.Unary(op="-", operand=o):
                return -go(o)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                a, b = go(lhs), go(rhs)
                return {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b else 0}.get(op, None)
            case ir.Call(name=fn, args=fargs) if fn in ("integer", "div", "max", "min", "mod", "div"):
                return BUILTIN_MATH[fn](*(go(a) for a in fargs))
        raise ValueError(f"{type(n).__name__}")

    try:
        value = go(d)
    except Exception as error:  # noqa: BLE001 -- any failure is "cannot size the output"
        raise FrontEndError(f"{at(span)}the size of an output of {function.name} cannot be determined at "
                            f"translation ({error})") from None
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or isinstance(value, bool):
        raise FrontEndError(f"{at(span)}the size of an output of {function.name} is not an Integer ({value!r})")
    return value


def _inline(function: flat.Function, args: dict[str, ir.Expr]) -> dict[str, ir.Expr] | None:
    """The outputs of a function that is a straight line of scalar assignments (``if`` too), as
    expressions of its arguments; None where it is more than that."""
    if function.external is not None or function.impure:
        return None
    if any(v.dims for v in function.variables):
        return None
    values: dict[str, ir.Expr] = dict(args)
    for v in function.variables:
        if v.role != "input" and v.binding is not None:
            values[v.name] = substitute(v.binding, values)

    def run(statements, env: dict[str, ir.Expr]) -> dict[str, ir.Expr] | None:
        env = dict(env)
        for s in statements:
            if isinstance(s, flat.Assign):
                if len(s.targets) != 1 or not isinstance(s.targets[0], ir.Ref):
                    return None
                if isinstance(s.value, ir.Call) and s.value.name not in BUILTIN_MATH and s.value.name not in (
                        "noEvent", "smooth", "homotopy"):
                    return None
                env[s.targets[0].name] = substitute(s.value, env)
            elif isinstance(s, flat.If):
                results = []
                for _, body in s.branches:
                    r = run(body, env)
                    if r is None:
                        return None
                    results.append(r)
                other = run(s.otherwise, env)
                if other is None:
                    return None
                merged = dict(env)
                for name in set().union(*results, other):
                    if name not in env and not all(name in r for r in results + [other]):
                        return None
                    value = other.get(name, env.get(name))
                    for (condition, _), r in zip(reversed(s.branches), reversed(results)):
                        value = if_expr(substitute(condition, env), r.get(name, env.get(name)), value)
                    merged[name] = value
                env = merged
            else:
                return None
        return env

    if len(function.body) > 8:
        return None
    env = run(function.body, values)
    if env is None:
        return None
    outputs = {}
    for v in function.outputs:
        if v.name not in env:
            return None
        outputs[v.name] = env[v.name]
    own = {v.name for v in function.variables if v.role != "input"}
    if any(isinstance(n, ir.Ref) and n.name in own for n in _refs(outputs.values())):
        return None  # something the straight line left unassigned
    return outputs


def _refs(nodes):

    for n in nodes:
        for m in flat.expression_nodes(n):
            if isinstance(m, ir.Ref):
                yield m


def output_values(tr: Translator, function: flat.Function, target: Node, args: list[Val], span,
                  count: int | None = None) -> list[Val]:
    """The value of each output of the call ``function(args)`` (the first ``count`` of them)."""
    outputs = function.outputs
    declared_outputs = tr._function_info[function.name].declared_outputs()
    count = len(declared_outputs) if count is None else count
    if count > len(declared_outputs):
        raise FrontEndError(f"{at(span)}{function.name} has {len(declared_outputs)} output(s), {count} wanted")
    by_name = {v.name: a for v, a in zip(function.inputs, args)}
    builtin = _builtin_of(function)
    flat_args = tuple(flat_argument(a, span, function.name) for a in args)
    if builtin is not None and all(a.is_scalar for a in args):
        return [scalar(ir.Call(builtin, flat_args), REAL)]
    inlined = None
    if all(a.is_scalar for a in args):
        inlined = _inline(function, {v.name: x for v, x in zip(function.inputs, flat_args)})

    def selected(j: int, variable: flat.FunctionVariable) -> Val:
        if inlined is not None:
            return scalar(inlined[variable.name], _value_type(variable))
        shape = _output_shape(tr, function, variable, by_name, span)
        data = np.empty(shape, dtype=object)
        for k, index in enumerate(np.ndindex(*shape) if shape else [()], 1):
            if j == 1 and not shape:
                data[index] = ir.Call(function.name, flat_args)
            else:
                data[index] = ir.Call(function.name, flat_args,
                                      ((flat.OUTPUT, ir.IntLiteral(j)), (flat.ELEMENT, ir.IntLiteral(k))))
        return Val(data, _value_type(variable))

    position = {v.name: j for j, v in enumerate(outputs, 1)}
    values = []
    info = tr._function_info[function.name]
    for declared_name, fields in info.declared_outputs()[:count]:
        if fields == [declared_name]:
            values.append(selected(position[declared_name], outputs[position[declared_name] - 1]))
            continue
        record_type = info.record_types.get(declared_name, declared_name)
        record = RecordValue(record_type, {})
        for f in fields:  # r.a, r.s.b: nested records as nested RecordValues
            parts = f.split(".")[1:]
            holder = record
            for p in parts[:-1]:
                if p not in holder.fields:
                    holder.fields[p] = scalar(RecordValue(p, {}), "record:" + p)
                holder = holder.fields[p].item()  # type: ignore[assignment]
            holder.fields[parts[-1]] = selected(position[f], outputs[position[f] - 1])
        values.append(scalar(record, "record:" + record_type))
    return values


def _value_type(v: flat.FunctionVariable) -> str:
    if v.type in ("Real", "Integer", "Boolean", "String"):
        return v.type
    return "extobj:" + v.type


def called(model, objects, functions: dict[str, flat.Function]) -> dict[str, flat.Function]:
    """The functions the flat model calls, and those they call, in the order translated (an
    inlined or built-in one that nothing calls any more is left out)."""

    roots: list[ir.Expr] = []
    for e in model.equations + model.initial_equations:
        roots += [e.lhs, e.rhs]
    for v in model.variables:
        roots += [x for x in (v.binding, v.start, v.nominal, v.minimum, v.maximum) if x is not None]
    for a in model.asserts:
        roots += [a.condition]
    for w in model.whens:
        for b in w.branches:
            roots.append(b.condition)
            roots += [s.value for s in b.body if hasattr(s, "value")]
            roots += [s.condition for s in b.body if isinstance(s, ir.Assert)]
            roots += [s.call for s in b.body if isinstance(s, ir.CallStatement)]
    wanted: set[str] = set()
    pending = [o.constructor for o in objects] + [ir.Call(o.destructor, ()) for o in objects] + roots

    def visit(node: ir.Expr) -> None:
        for n in flat.expression_nodes(node):
            if isinstance(n, ir.Call) and n.name in functions and n.name not in wanted:
                wanted.add(n.name)
                for s in _statements(functions[n.name]):
                    pending.append(s)
                # index reduction may call its derivative functions (compiled only if it does)
                for d in functions[n.name].annotations.get("derivative", ()):
                    if isinstance(d, dict) and "error" not in d:
                        pending.append(ir.Call(str(d["name"]), ()))

    while pending:
        item = pending.pop()
        visit(item)
    return {name: f for name, f in functions.items() if name in wanted}


def _statements(function: flat.Function):
    """Every expression in a function's declarations and body."""
    out: list[ir.Expr] = []
    for v in function.variables:
        out += [d for d in v.dims if d is not None] + ([v.binding] if v.binding is not None else [])
    if function.external is not None:
        out += list(function.external.args)

    def walk(statements) -> None:
        for s in statements:
            if isinstance(s, flat.Assign):
                out.append(s.value)
                out.extend(t for t in s.targets if t is not None)
            elif isinstance(s, flat.If):
                for c, body in s.branches:
                    out.append(c)
                    walk(body)
                walk(s.otherwise)
            elif isinstance(s, flat.For):
                out.append(s.range)
                walk(s.body)
            elif isinstance(s, flat.While):
                out.append(s.condition)
                walk(s.body)
            elif isinstance(s, flat.CallStatement):
                out.append(s.call)
            elif isinstance(s, flat.Terminate):
                out.append(s.message)

    walk(function.body)
    return out


def flat_arguments(tr: Translator, function: flat.Function, args: list[Val], span) -> list[Val]:
    """The values of a call's declared inputs as those of the function's flat inputs: a record
    argument field by field."""
    out: list[Val] = []
    for (name, fields), value in zip(tr._function_info[function.name].declared_inputs(), args):
        if fields == [name]:
            out.append(value)
            continue
        if not value.is_scalar or not isinstance(value.item(), RecordValue):
            raise FrontEndError(f"{at(span)}the input {name} of {function.name} is a record; a {value.type} is given")
        for f in fields:
            v: object = value.item()
            for part in f.split(".")[1:]:
                v = v.fields[part] if isinstance(v, RecordValue) else v.item().fields[part]  # type: ignore[union-attr]
            out.append(v)  # type: ignore[arg-type]
    return out


def call_value(tr: Translator, function: flat.Function, target: Node, args: list[Val], span) -> Val:
    """The value of a call of ``function`` in an expression: its first output; a function of
    scalars called with arrays is applied element by element (Modelica 3.6, 12.4.6)."""
    if not function.outputs:
        raise FrontEndError(f"{at(span)}{function.name} has no output and cannot be used in an expression")
    vectorized = [k for k, (v, a) in enumerate(zip(function.inputs, args)) if not v.dims and a.shape
                  and a.type != "instance" and not a.type.startswith("record:")]
    if vectorized and len(function.outputs) == 1 and not function.outputs[0].dims:
        shape = args[vectorized[0]].shape
        if any(args[k].shape != shape for k in vectorized):
            raise FrontEndError(f"{at(span)}{function.name}() applied element-wise to arrays of different sizes")
        out = np.empty(shape, dtype=object)
        type_ = REAL
        for index in np.ndindex(*shape):
            element_args = [scalar(a.data[index], a.type) if k in vectorized else a for k, a in enumerate(args)]
            value = output_values(tr, function, target, element_args, span, 1)[0]
            out[index], type_ = value.item(), value.type
        return Val(out, type_)
    return output_values(tr, function, target, args, span, 1)[0]
