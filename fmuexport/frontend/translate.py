"""The front end's driver: a class of the loaded libraries to a :class:`~fmuexport.flat.FlatClass`.

:class:`Translator` instantiates the class (its components, recursively, as
:class:`~fmuexport.frontend.instance.Component` s of instance nodes), writes every scalar of a
predefined type as a flat variable with its attributes, every equation, algorithm and
``connect`` of every instance as flat equations (:mod:`~fmuexport.frontend.equations`,
:mod:`~fmuexport.frontend.connections`), and every function called as a
:class:`~fmuexport.flat.Function` (:mod:`~fmuexport.frontend.functions`).  Parameters that
decide structure are evaluated at translation and recorded as structural.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from modelica import ir
from modelica.ir.flat import FlatModel, FlatVariable

from fmuexport import flat
from fmuexport.frontend import annotations as annotations_
from fmuexport.frontend import connections, equations, events, expandable, functions
from fmuexport.frontend.context import Context
from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.evaluate import EvaluationFailed, NotConstant, evaluate
from fmuexport.frontend.expand import Env, Expander, ir_span
from fmuexport.frontend.instance import Component
from fmuexport.frontend.mods import EMPTY, Binding
from fmuexport.frontend.scope import Node
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.frontend.values import REAL, RecordValue, Val, from_python, is_literal, literal_value, scalar
from fmuexport.syntax import ast

__all__ = ["Translator", "translate"]

_BASE_TYPES = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String"}


class Translator:
    """One translation (see the module docstring)."""

    def __init__(self, loader) -> None:
        self.ctx = Context(loader)
        self.expander = Expander(self)
        self.root: Node | None = None
        self.root_name = ""
        self._refs: dict[str, tuple[Component, tuple[int, ...]]] = {}
        self._ref_values: dict[int, Val] = {}
        self._values: dict[str, object] = {}
        self._evaluating: set[str] = set()
        self._structural_depth = 0
        self._touched: set[str] = set()
        self.functions: dict[str, flat.Function] = {}
        self.function_nodes: dict[str, Node] = {}
        self._function_busy: set[str] = set()
        self.aux: list[tuple[FlatVariable, ir.Equal]] = []
        self.connects: list = []

    # ---------------------------------------------------------------------------------------
    # components

    def component(self, root: Node, name: str) -> Component:
        """The component ``name`` of the instance ``root`` (made once)."""
        root = root.root
        component = root.components.get(name)
        if component is None:
            element = root.table().get(name)
            if element is None or element.is_class:
                raise FrontEndError(f"{at(root.span)}{root.qualified} has no component {name!r}")
            component = Component(self, root, element)
            root.components[name] = component
        return component  # type: ignore[return-value]

    def components(self, node: Node) -> list[Component]:
        """The enabled components of an instance, in declaration order."""
        out = []
        for name, element in node.root.table().items():
            if element.is_class:
                continue
            c = self.component(node.root, name)
            if c.enabled:
                out.append(c)
        return out

    def variable_refs(self, component: Component) -> Val:
        """The flat variables of a component of a predefined type, as a value."""
        cached = self._ref_values.get(id(component))
        if cached is not None:
            return cached
        t = component.type
        type_ = t.type_name if isinstance(t, (Builtin, Enumeration)) else REAL
        data = np.empty(component.dims, dtype=object)
        for index in component.indices():
            parts = component.element_parts(index)
            name = ".".join(parts)
            self._refs[name] = (component, index)
            data[tuple(i - 1 for i in index)] = ir.Ref(parts)
        value = Val(data, type_)
        self._ref_values[id(component)] = value
        return value

    def string_value(self, component: Component, span) -> Val:
        """A String component's value: Strings are parameters or constants whose values the
        translation uses (file and table names, messages, switches like ``terminalConnection``)."""
        if component.variability not in ("parameter", "constant"):
            raise FrontEndError(f"{at(span)}the String variable {component.qualified_name} is not supported (only "
                                "String parameters and constants)")
        value = self.component_binding_value(component, span)
        if value is None:
            start = self.attribute(component, (), "start")
            value = scalar(start if start is not None else ir.StringLiteral(""), "String")
        def literal(x: object) -> ir.StringLiteral:
            if isinstance(x, ir.StringLiteral):
                return x
            try:
                result = self.evaluate_ir(x, structural=True)  # type: ignore[arg-type]
            except (NotConstant, EvaluationFailed) as error:
                raise FrontEndError(f"{at(span)}the String parameter {component.qualified_name} must have a value "
                                    f"known at translation ({error})") from None
            if not isinstance(result, str):
                raise FrontEndError(f"{at(span)}the String parameter {component.qualified_name} is not a String")
            return ir.StringLiteral(result)

        return value.map(literal)

    def external_object_refs(self, component: Component) -> Val:
        """An external object (``tableID``), as the reference the functions taking it are passed."""
        value = self._ref_values.get(id(component))
        if value is None:
            data = np.empty(component.dims, dtype=object)
            for index in component.indices():
                parts = component.element_parts(index)
                self._refs[".".join(parts)] = (component, index)
                data[tuple(i - 1 for i in index)] = ir.Ref(parts)
            value = Val(data, "extobj:" + component.type.qualified)  # type: ignore[union-attr]
            self._ref_values[id(component)] = value
            if component not in self._external_objects:
                self._external_objects.append(component)
        return value

    def external_objects(self) -> list[flat.ExternalObject]:
        """Each external object with the call of its class's constructor that makes it."""
        out = []
        for component in self._external_objects:
            t = component.type
            assert isinstance(t, Node)
            constructor, destructor = t.find("constructor"), t.find("destructor")
            if constructor is None or destructor is None or not constructor.is_class or not destructor.is_class:
                raise FrontEndError(f"{at(t.span)}the external object class {t.qualified} needs a constructor and a "
                                    "destructor function")
            make = t.class_node(constructor)
            free = t.class_node(destructor)
            assert isinstance(make, Node) and isinstance(free, Node)
            make_function = self.function(make, component.span)
            self.function(free, component.span)
            binding = component.mod.binding
            if component.dims:
                raise FrontEndError(f"{at(component.span)}arrays of external objects are not supported")
            if not isinstance(binding, Binding) or not isinstance(binding.expr, ast.Call):
                raise FrontEndError(f"{at(component.span)}the external object {component.qualified_name} must be "
                                    f"bound to a call of {t.qualified}(...)")
            args = self.expander.arguments(make_function, make, binding.expr, binding.scope, {})
            passed = [functions.flat_argument(a, binding.span, make_function.name) for a in args]
            # a String argument (a table's name, a file name) reaches the back end as its value,
            # made once at translation: it may only depend on parameters
            formals = [v for v in make_function.variables if v.role == "input"]
            for k, (formal, arg) in enumerate(zip(formals, passed)):
                if formal.type == "String" and not formal.dims and not isinstance(arg, ir.StringLiteral):
                    value = self.evaluate_ir(arg, structural=True)
                    if not isinstance(value, str):
                        raise FrontEndError(f"{at(component.span)}argument {formal.name} of {make_function.name}() "
                                            f"for {component.qualified_name} is not a String known at translation")
                    passed[k] = ir.StringLiteral(value)
            call = ir.Call(make_function.name, tuple(passed))
            out.append(flat.ExternalObject(component.qualified_name, t.qualified, call, free.qualified,
                                           ir_span(component.span)))
        return out

    def inner_of(self, component: Component) -> Component | None:
        """The ``inner`` component an ``outer`` one stands for: the nearest instance up the tree
        that declares an inner element of that name; else one made at the top, with a warning."""
        node = getattr(component.owner, "up", None)
        while node is not None:
            element = node.root.table().get(component.name)
            if element is not None and not element.is_class and element.decl.inner:
                return self.component(node.root, component.name)
            node = getattr(node, "up", None)
        assert self.root is not None
        key = "$inner." + component.name
        made = self.root.components.get(key)
        if made is None:
            self.ctx.warn(f"{at(component.span)}no inner declaration for 'outer {component.decl.type_name} "
                          f"{component.name}': one is made at the top level with the default modifications")
            decl = component.decl
            element = type(component.element)(component.name, ast.Component(
                name=component.name, type_name=decl.type_name, subscripts=decl.subscripts,
                type_subscripts=decl.type_subscripts, inner=True, span=decl.span), component.scope)
            made = Component(self, self.root, element)
            self.root.components[key] = made
            self._auto_inner.append(made)
        return made  # type: ignore[return-value]

    # ---------------------------------------------------------------------------------------
    # evaluation

    def evaluate_ir(self, x: ir.Expr, structural: bool = False) -> object:
        """The value of a flat expression at translation (parameters by their bindings)."""
        if structural:
            self._structural_depth += 1
        try:
            return evaluate(x, self._lookup_value, self._call_value)
        finally:
            if structural:
                self._structural_depth -= 1

    def evaluate_structural(self, e: ast.Expr, scope: Node, what: str, env: Env | None = None) -> object:
        """The value of an expression that decides structure; the parameters it reads become
        structural.  An error, naming ``what``, where it has no value at translation."""
        v = self.expander.expand(e, scope, env)
        try:
            self._structural_depth += 1
            try:
                values = [evaluate(x, self._lookup_value, self._call_value) for x in v.data.flat]
            finally:
                self._structural_depth -= 1
        except NotConstant as error:
            raise FrontEndError(f"{at(getattr(e, 'span', None))}{what} must be known at translation, but it "
                                f"depends on {error}") from None
        except EvaluationFailed as error:
            raise FrontEndError(f"{at(getattr(e, 'span', None))}{what} cannot be evaluated: {error}") from None
        if v.is_scalar:
            return values[0]
        return np.array(values, dtype=object).reshape(v.shape)

    def _lookup_value(self, name: str) -> object:
        if name in self._values:
            if self._structural_depth:
                self._mark_structural(name)
            return self._values[name]
        info = self._refs.get(name)
        if info is None:
            raise NotConstant(name)
        component, index = info
        if component.variability not in ("parameter", "constant"):
            raise NotConstant(name)
        if name in self._evaluating:
            raise EvaluationFailed(f"the binding of {name} depends on itself")
        self._evaluating.add(name)
        try:
            value = self.element_binding(component, index)
            if value is None:
                start = self.attribute(component, index, "start")
                fixed = self.attribute(component, index, "fixed")
                if fixed is not None and is_literal(fixed) and literal_value(fixed) is False:
                    raise NotConstant(name)
                value = start if start is not None else _zero(component)
            result = evaluate(value, self._lookup_value, self._call_value)
        finally:
            self._evaluating.discard(name)
        if component.variability == "parameter" and self._structural_depth:
            self._mark_structural(name)
        self._values[name] = result
        return result

    def _mark_structural(self, name: str) -> None:
        info = self._refs.get(name)
        if info is not None and info[0].variability == "parameter":
            self.ctx.structural.add(name)

    def _call_value(self, name: str, args: list, named: dict | None = None) -> object:
        function = self.functions.get(name)
        if function is None:
            raise NotConstant(name)
        from fmuexport.frontend.interpreter import NATIVE, InterpreterError, call_function

        # what the tool's ModelicaServices does: a modelica:// URI as the file it names
        def load_resource(uri: str) -> str:
            return functions.resolve_uri(self, uri, None, must_exist=False) or uri

        NATIVE["ModelicaServices.ExternalReferences.loadResource"] = load_resource
        NATIVE["Modelica.Utilities.Files.loadResource"] = load_resource

        try:
            return call_function(function, args, self.functions, named or {})
        except InterpreterError as error:
            raise NotConstant(f"{name}(): {error}") from None

    # ---------------------------------------------------------------------------------------
    # bindings and attributes

    def _binding_value(self, binding: Binding, span) -> Val:
        value = self.expander.expand(binding.expr, binding.scope)
        for name in binding.fields:  # a field of a record's binding
            value = self.expander.fields(value, (ast.RefPart(name),), binding.scope, {},
                                         ast.ComponentRef((ast.RefPart(name),), span=binding.span))
        if binding.pick:
            pick = binding.pick[:len(value.shape)]
            if len(pick) < len(binding.pick) and not value.is_scalar:
                raise FrontEndError(f"{at(binding.span or span)}the modification has fewer dimensions than the array "
                                    "it modifies")
            if pick and value.shape:
                value = Val(_as_array(value.data[tuple(i - 1 for i in pick)]), value.type)
        return value

    def component_binding_value(self, component: Component, span=None) -> Val | None:
        """The whole value a component's binding gives it (None: no binding)."""
        b = component.mod.binding
        if not isinstance(b, Binding):
            return None
        return self._binding_value(b, span or component.span)

    def binding_shape(self, component: Component) -> tuple[int, ...] | None:
        value = self.component_binding_value(component)
        return None if value is None else value.shape

    def element_binding(self, component: Component, index: tuple[int, ...]) -> ir.Expr | None:
        """The binding of one scalar of a component: its declaration equation or value."""
        key = (id(component), "binding")
        whole = self._ref_values.get(key)  # type: ignore[call-overload]
        if whole is None:
            whole = self.component_binding_value(component)
            if whole is None:
                return None
            dims = component.dims
            if whole.shape != dims and not (whole.is_scalar and dims and component.mod.each):
                if whole.is_scalar and dims:
                    raise FrontEndError(f"{at(component.mod.span or component.span)}{component.qualified_name} is "
                                        f"an array of size {list(dims)} bound to a scalar")
                else:
                    raise FrontEndError(f"{at(component.mod.span or component.span)}{component.qualified_name} of "
                                        f"size {list(dims)} is bound to a value of size {list(whole.shape)}")
            self._ref_values[key] = whole  # type: ignore[index]
        if whole.is_scalar:
            return whole.item()  # type: ignore[return-value]
        return whole.data[tuple(i - 1 for i in index)]

    def attribute(self, component: Component, index: tuple[int, ...], name: str) -> ir.Expr | None:
        """The value of attribute ``name`` (``start``, ``unit``...) of one scalar, or None."""
        t = component.type
        mod = component.mod.get(name)
        if isinstance(t, (Builtin, Enumeration)):
            mod = mod.merged(t.mod.get(name)) if mod else t.mod.get(name)
        b = mod.binding
        if not isinstance(b, Binding):
            return None
        value = self.expander.expand(b.expr, b.scope)
        if value.is_scalar:
            return value.item()  # type: ignore[return-value]
        if b.each or mod.each:
            return value.item() if value.is_scalar else None
        dims = component.dims
        pick = b.pick
        rest = index[len(pick):] if pick else index
        data = value.data
        if pick and len(data.shape) >= len(pick) + len(rest) and len(pick) + len(rest) <= len(data.shape):
            data = _as_array(data[tuple(i - 1 for i in pick)])
        if len(data.shape) != len(rest) or (rest and data.shape != dims[len(dims) - len(rest):]):
            raise FrontEndError(f"{at(b.span)}the {name} of {component.qualified_name} has size "
                                f"{list(value.shape)}, the component {list(dims)}")
        return data[tuple(i - 1 for i in rest)] if rest else data[()]

    # ---------------------------------------------------------------------------------------
    # records

    def record_of_instance(self, node: Node) -> RecordValue:
        fields = {}
        for component in self.components(node):
            fields[component.name] = self.expander.component_value(
                component, (), (), node, {}, ast.ComponentRef((ast.RefPart(component.name),)))
        return RecordValue(node.class_name, fields)

    def record_constructor(self, target: Node, e: ast.Call, scope: Node, env: Env) -> Val:
        """``R(a = 1, b = x)``: the record's fields, the others from their declarations."""
        given: dict[str, Val] = {}
        inputs = [(name, el) for name, el in target.table().items()
                  if not el.is_class and el.decl.variability != "constant" and el.decl.visibility == "public"]
        for value, (name, _) in zip(e.args, inputs):
            given[name] = self.expander.expand(value, scope, env)
        for name, value in e.named:
            if name not in dict(inputs):
                raise FrontEndError(f"{at(e.span)}the record {target.qualified} has no field {name!r}")
            given[name] = self.expander.expand(value, scope, env)
        fields: dict[str, Val] = {}
        for name, element in target.table().items():
            if element.is_class:
                continue
            if name in given:
                fields[name] = given[name]
                continue
            component = Component(self, target, element)
            value = self.component_binding_value(component, e.span)
            if value is None:
                raise FrontEndError(f"{at(e.span)}the field {name!r} of the record {target.qualified} is not given and "
                                    "has no default")
            fields[name] = value
        return scalar(RecordValue(target.class_name, fields), "record:" + target.class_name)

    # ---------------------------------------------------------------------------------------
    # functions

    def function(self, target: Node, span) -> flat.Function:
        return functions.translate_function(self, target, span)

    def input_default(self, target: Node, name: str):
        return functions.input_default(self, target, name)

    def call_value(self, function: flat.Function, target: Node, args: list[Val], span) -> Val:
        return functions.call_value(self, function, target, args, span)

    def output_values(self, call: ast.Call, scope: Node, env: Env, count: int) -> list[Val]:
        """The values of the first ``count`` outputs of ``call``, a call of a user function."""
        target = self.expander.function_target(call.function, scope)
        if not isinstance(target, Node) or target.restriction not in ("function", "operator function"):
            raise FrontEndError(f"{at(call.span)}{call.function} is not a function with outputs")
        function = self.function(target, call.span)
        args = self.expander.arguments(function, target, call, scope, env)
        return functions.output_values(self, function, target, args, call.span, count)

    # ---------------------------------------------------------------------------------------
    # operators that need the model

    def derivative_of(self, x: ir.Expr, span) -> ir.Expr:
        """``der(x)`` of one element; ``der`` of an expression gets a variable of its own."""
        if isinstance(x, ir.Ref):
            return ir.Call("der", (x,))
        if is_literal(x):
            return ir.IntLiteral(0)
        name = f"$aux{len(self.aux) + 1}"
        variable = FlatVariable(name, comment="an expression under der()")
        self.aux.append((variable, ir.Equal(ir.Ref((name,)), x, ir_span(span))))
        return ir.Call("der", (ir.Ref((name,)),))

    def event_operator(self, name: str, x: ir.Expr, span) -> ir.Expr:
        if is_literal(x):
            return x if name == "pre" else ir.BoolLiteral(False)
        if not isinstance(x, ir.Ref):
            raise FrontEndError(f"{at(span)}{name}() of an expression that is not a variable is not supported")
        return ir.Call(name, (x,))

    def cardinality(self, e: ast.Expr, scope: Node, env: Env, span) -> int:
        return connections.cardinality(self, e, scope, env, span)

    # ---------------------------------------------------------------------------------------
    # the translation

    def translate(self, class_name: str) -> flat.FlatClass:
        parts = tuple(class_name.split("."))
        found = self.ctx.resolve_global(parts, None)
        top = self.ctx.as_class(found, None, class_name)
        if not isinstance(top, Node):
            raise FrontEndError(f"{class_name} is a predefined type, not a model")
        if top.definition.partial:
            raise FrontEndError(f"{at(top.span)}{class_name} is partial and cannot be translated")
        if top.restriction in ("package", "function", "type", "record", "connector", "operator", "operator record",
                               "expandable connector"):
            raise FrontEndError(f"{at(top.span)}{class_name} is a {top.restriction}; a model or a block is translated")
        self.root_name = class_name.rsplit(".", 1)[-1]
        root = top.instantiate((), EMPTY)
        root.up = None  # type: ignore[attr-defined]
        root.component_of = None  # type: ignore[attr-defined]
        self.root = root
        self._auto_inner: list[Component] = []
        self._external_objects: list[Component] = []
        instances = self._instances(root)
        flattener = equations.Flattener(self)
        for node in instances:
            flattener.instance(node)
        expandable.resolve(self, flattener)
        instances = self._instances(root)  # with what the connects added to expandable connectors
        variables = self._variables(instances)
        flattener.connections(connections.generate(self, instances, flattener.connects))
        for variable, equation in self.aux:
            variables.append(variable)
            flattener.equations.append(equation)
        variables = [self._structural_value(v) for v in variables if v is not None]
        equations_ = flattener.binding_equations(variables) + flattener.equations
        model = FlatModel(class_name, tuple(variables), tuple(equations_), tuple(flattener.whens),
                          tuple(flattener.asserts), tuple(flattener.initial_equations))
        assigned = {s.target.name for w in model.whens for b in w.branches for s in b.body
                    if isinstance(s, ir.Assign) and isinstance(s.target, ir.Ref)}
        by_name = {v.name: v for v in model.variables}

        def continuous(name: str) -> bool:
            v = by_name.get(name)
            return v is None or (v.base_type == "Real" and v.variability == "continuous" and name not in assigned)

        model = events.event_functions(model, continuous)
        annotation = annotations_.class_annotation(top)
        objects = tuple(self.external_objects())
        return flat.FlatClass(
            name=class_name, model=model, functions=functions.called(model, objects, self.functions),
            external_objects=objects,
            structural=frozenset(self.ctx.structural), display_units=dict(self._display_units),
            enumerations=dict(self._enumerations),
            state_select=dict(self._state_select),
            description=top.definition.description, experiment=annotations_.experiment(annotation),
            vendor=annotations_.vendor(annotation), files=tuple(self.ctx.loader.files_read),
            where=top.file)

    def _structural_value(self, v: FlatVariable) -> FlatVariable:
        """A parameter that decided structure is bound to the value it decided it with (a function
        call's result, ``ns = realFFTsamplePoints(...)``, becomes that number): the FMU keeps it
        constant, and what it computes from it agrees with the structure."""
        if v.name not in self.ctx.structural or v.binding is None or is_literal(v.binding):
            return v
        value = self._values.get(v.name)
        if value is None:
            try:
                value = self.evaluate_ir(v.binding)
            except (NotConstant, EvaluationFailed):
                return v
        try:
            return replace(v, binding=from_python(value))
        except TypeError:
            return v

    def _instances(self, root: Node) -> list[Node]:
        """Every instance of the tree that has equations: the root and, depth first, each
        enabled element of every class-typed component (outer ones excluded: they are their
        inner's)."""
        out: list[Node] = []

        def walk(node: Node) -> None:
            out.append(node)
            for component in self.components(node):
                if component.decl.outer:
                    _ = component.inner  # an inner made at the top, where none is declared, joins the walk
                    if not component.decl.inner:
                        continue  # `inner outer`: its inner part is an instance of its own, for those below
                if component.is_builtin:
                    continue
                t = component.type
                if isinstance(t, Node) and t.is_external_object:
                    self.external_object_refs(component)
                    continue
                for index in component.indices():
                    walk(component.node(index))

        walk(root)
        walked = 0
        while walked < len(self._auto_inner):  # an inner made may hold outer components itself
            component = self._auto_inner[walked]
            walked += 1
            if not component.is_builtin:
                for index in component.indices():
                    walk(component.node(index))
        return out

    def _variables(self, instances: list[Node]) -> list[FlatVariable]:
        self._display_units: dict[str, str] = {}
        self._enumerations: dict[str, tuple[str, tuple[str, ...]]] = {}
        self._state_select: dict[str, str] = {}
        out: list[FlatVariable] = []
        builtin_components = []
        for node in instances:
            for component in self.components(node):
                if component.is_builtin and (not component.decl.outer or component.decl.inner):
                    builtin_components.append(component)
        builtin_components += [c for c in self._auto_inner if c.is_builtin]
        for component in builtin_components:
            self.variable_refs(component)
        for component in builtin_components:
            for index in component.indices():
                out.append(self._variable(component, index))
        return out

    def _variable(self, component: Component, index: tuple[int, ...]) -> FlatVariable | None:
        t = component.type
        name = component.element_name(index)
        if isinstance(t, Enumeration):
            base = "Integer"
        else:
            assert isinstance(t, Builtin)
            base = _BASE_TYPES[t.name]
        # as declared: an Integer or Boolean without a prefix is "continuous" here, as the
        # modelica package's flat model has it (an unknown of its equation; the middle knows
        # that its value changes only at events); what a when-clause assigns is made discrete there
        variability = component.variability
        causality = component.top_causality or "none"
        binding = self.element_binding(component, index) if variability in ("parameter", "constant") else None
        if base == "String":
            if variability in ("parameter", "constant"):
                return None  # String parameters are used as their values (external objects, messages)
            raise FrontEndError(f"{at(component.span)}the String variable {name} is not supported (only String "
                                "parameters and constants)")
        if isinstance(binding, RecordValue):
            raise FrontEndError(f"{at(component.span)}{name}: a record where a {base} is expected")

        def attr(n: str) -> ir.Expr | None:
            return self.attribute(component, index, n)

        unit = _string_attribute(attr("unit"), component, "unit")
        display = _string_attribute(attr("displayUnit"), component, "displayUnit")
        if display:
            self._display_units[name] = display
        if isinstance(t, Enumeration):
            self._enumerations[name] = (t.qualified, t.literals)
        state_select = attr("stateSelect") if base == "Real" else None
        if state_select is not None:
            try:  # StateSelect.never ... always are 1 ... 5
                choice = ("never", "avoid", "default", "prefer", "always")[int(self.evaluate_ir(state_select)) - 1]
            except (NotConstant, EvaluationFailed, TypeError, ValueError, IndexError):
                raise FrontEndError(f"{at(component.span)}the stateSelect of {name} must be known at "
                                    "translation") from None
            if choice != "default":
                self._state_select[name] = choice
        fixed = attr("fixed")
        fixed_value = None
        if fixed is not None:
            try:
                fixed_value = bool(self.evaluate_ir(fixed, structural=True))
            except (NotConstant, EvaluationFailed):
                raise FrontEndError(f"{at(component.span)}the fixed attribute of {name} must be known at "
                                    "translation") from None
        comment = component.decl.description
        if variability == "parameter" and fixed_value is not False \
                and annotations_.flag(component.decl.annotation, "Evaluate"):
            # Evaluate = true (MLS 18.3): its value is used, the parameter is not tunable; the
            # middle substitutes it (a capacitance of 0 makes C*der(v) vanish, and v no state)
            self.ctx.structural.add(name)
        return FlatVariable(name=name, base_type=base, variability=variability, causality=causality,
                            binding=binding, start=attr("start"), fixed=fixed_value, unit=unit,
                            nominal=attr("nominal"), minimum=attr("min"), maximum=attr("max"), comment=comment)


def _string_attribute(value: ir.Expr | None, component: Component, name: str) -> str:
    if value is None:
        return ""
    if isinstance(value, ir.StringLiteral):
        return value.value
    raise FrontEndError(f"{at(component.span)}the {name} of {component.qualified_name} must be a String literal")


def _zero(component: Component) -> ir.Expr:
    t = component.type
    if isinstance(t, Builtin) and t.name == "Boolean":
        return ir.BoolLiteral(False)
    if isinstance(t, Enumeration) or (isinstance(t, Builtin) and t.name == "Integer"):
        return ir.IntLiteral(1 if isinstance(t, Enumeration) else 0)
    return ir.RealLiteral(0.0)


def _as_array(x: object) -> np.ndarray:
    if isinstance(x, np.ndarray):
        return x
    data = np.empty((), dtype=object)
    data[()] = x
    return data


def translate(loader, class_name: str) -> flat.FlatClass:
    """The :class:`~fmuexport.flat.FlatClass` of ``class_name`` found by ``loader``."""
    return Translator(loader).translate(class_name)
