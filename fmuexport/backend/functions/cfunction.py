"""One Modelica function (:class:`fmuexport.flat.Function`) as one C function.

The C calling convention (``framework/functions.h`` has the types)::

    HX_FUNCTION <first output or void> hx_f_<name>(HxRuntime *rt, <inputs>, <other outputs>)

(``HX_FUNCTION`` is ``static``, marked unused for GCC.)

* ``rt`` first: the instance's run-time (arena, errors, objects).
* inputs in declaration order: a Real as ``double``, an Integer or Boolean as ``int``, a String
  as ``const char *``, an external object as ``void *``, an array as ``const HxRealArray *``
  (``HxIntegerArray`` for Integer and Boolean arrays), which the function only reads;
* the first output is the C return value when it is a scalar; every other output is a pointer
  (``double *``, ``HxRealArray *``, ``const char **``...) that may be NULL when the caller does
  not want it.
* The function allocates its array outputs and its locals in the arena at the caller's
  position: they live until the caller's statement (or the model callback) releases it.  A
  String or an array whose size only an assignment fixes lives in a slot (a heap buffer freed by
  the same release).  Each statement of the body releases what it allocated when it ends.

Variables are ``m_<name>``, temporaries ``hx_<...>``.  An external function becomes a wrapper
that marshals to the C function as MLS 12.9.1 says (arrays by their data, row-major; outputs by
address; ``size(a, k)`` as ``size_t``) and names itself to ModelicaError while it runs.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from modelica import ir

from fmuexport import flat
from fmuexport.backend.functions.builtins import user_call
from fmuexport.backend.functions.emitter import Emitter, Names
from fmuexport.backend.functions.expressions import Context, Expressions, FunctionError, Signature
from fmuexport.backend.functions.values import ARRAY_TYPES, C_TYPES, ELEMENT_TYPES, Value, c_string, common_type

__all__ = ["BASIC_TYPES", "LIBM", "CompiledFunction", "FunctionCompiler", "signature_of", "value_type"]

BASIC_TYPES = ("Real", "Integer", "Boolean", "String")

#: C99 libm functions an ``external "builtin"`` declaration may name (MLS 12.9.2), and their arity
LIBM = {"sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2, "sinh": 1, "cosh": 1,
        "tanh": 1, "asinh": 1, "acosh": 1, "atanh": 1, "exp": 1, "log": 1, "log10": 1, "sqrt": 1,
        "fabs": 1, "floor": 1, "ceil": 1, "pow": 2, "fmod": 2, "cbrt": 1, "hypot": 2, "expm1": 1,
        "log1p": 1, "erf": 1, "erfc": 1, "tgamma": 1, "lgamma": 1, "trunc": 1, "round": 1}


def value_type(variable: flat.FunctionVariable) -> str:
    """Real, Integer, Boolean, String, or Object (any other type names an external object class)."""
    return variable.type if variable.type in BASIC_TYPES else "Object"


def _where(fn: flat.Function, span: ir.Span | None = None) -> str:
    span = span or fn.span
    return f"function {fn.name} ({span.file}:{span.line})" if span else f"function {fn.name}"


def signature_of(fn: flat.Function, c_name: str, object_classes: frozenset[str] | None = None) -> Signature:
    """The signature of ``fn``; ``object_classes`` the external object classes (a variable of any
    other type that is not Real, Integer, Boolean or String is a record: refused)."""
    for v in fn.variables:
        t = value_type(v)
        if t == "Object" and object_classes is not None and v.type not in object_classes:
            raise FunctionError(f"{_where(fn)}: {v.role} {v.name} of type {v.type} (a record, or a class that "
                                "is no external object) is not supported by the exporter")
        if v.dims and t in ("String", "Object"):
            raise FunctionError(f"{_where(fn)}: {v.role} {v.name}, an array of {v.type}, is not supported by "
                                "the exporter")
        if len(v.dims) > 8:
            raise FunctionError(f"{_where(fn)}: {v.name} has {len(v.dims)} dimensions; the exporter supports "
                                "at most 8")
    return Signature(fn.name, c_name,
                     tuple((v.name, value_type(v), len(v.dims)) for v in fn.inputs),
                     tuple((v.name, value_type(v), len(v.dims)) for v in fn.outputs), fn.impure)


@dataclass
class CompiledFunction:
    signature: Signature
    prototype: str
    definition: list[str]
    calls: set[str] = field(default_factory=set)   # the functions it calls, by name
    external: flat.External | None = None


class _Variable:
    def __init__(self, v: flat.FunctionVariable) -> None:
        self.decl = v
        self.name = v.name
        self.type = value_type(v)
        self.ndims = len(v.dims)
        self.c = "m_" + re.sub(r"[^A-Za-z0-9_]", "_", v.name)
        self.resizable = False   # an array whose size an assignment fixes (a `:` without binding)

    @property
    def slot(self) -> str:
        return f"hx_slot_{self.c[2:]}"


class FunctionCompiler:
    """Compiles one function; ``signature`` finds the signature of a function it calls."""

    def __init__(self, fn: flat.Function, c_name: str, signature: Callable[[str], Signature | None],
                 object_classes: frozenset[str] | None = None) -> None:
        self.fn = fn
        self.c_name = c_name
        self.find = signature
        self.calls: set[str] = set()
        self.names = Names()
        self.variables = {v.name: _Variable(v) for v in fn.variables}
        taken: set[str] = set()
        for var in self.variables.values():   # C names unique even where sanitizing merges two
            base, n = var.c, 1
            while var.c in taken:
                n += 1
                var.c = f"{base}_{n}"
            taken.add(var.c)
        self.sig = signature_of(fn, c_name, object_classes)
        self.returns_used = False

    # -- helpers -------------------------------------------------------------------------

    def signature(self, name: str) -> Signature | None:
        found = self.find(name)
        if found is not None:
            self.calls.add(name)
        return found

    def refuse(self, what: str, span: ir.Span | None = None) -> FunctionError:
        return FunctionError(f"{_where(self.fn, span)}: {what} is not supported by the exporter")

    def value_of(self, var: _Variable) -> Value:
        if not var.ndims:
            return Value(var.type, var.c)
        dims = []
        for i, d in enumerate(var.decl.dims):
            literal = isinstance(d, ir.IntLiteral) and not var.resizable
            dims.append(str(d.value) if literal else f"{var.c}.dims[{i}]")
        return Value(var.type, var.c, tuple(dims))

    def context(self, scope: dict[str, Value], span: ir.Span | None = None) -> Context:
        return Context(scope, self.signature, "rt", _where(self.fn, span))

    def scope(self, names: list[str] | None = None) -> dict[str, Value]:
        chosen = self.variables.values() if names is None else (self.variables[n] for n in names)
        return {v.name: self.value_of(v) for v in chosen}

    # -- the function --------------------------------------------------------------------

    def prototype(self) -> str:
        params = ["HxRuntime *rt"]
        for v in self.fn.inputs:
            var = self.variables[v.name]
            if var.ndims:
                params.append(f"const {ARRAY_TYPES[var.type]} *hx_in_{var.c[2:]}")
            else:
                params.append(f"{C_TYPES[var.type]}{'' if C_TYPES[var.type].endswith('*') else ' '}{var.c}")
        for k, v in enumerate(self.fn.outputs):
            if k == 0 and self.sig.returns:
                continue
            var = self.variables[v.name]
            kind = ARRAY_TYPES[var.type] if var.ndims else C_TYPES[var.type]
            params.append(f"{kind}{'' if kind.endswith('*') else ' '}*hx_out_{var.c[2:]}")
        ret = self.sig.c_return
        return f"{ret}{'' if ret.endswith('*') else ' '}{self.c_name}({', '.join(params)})"

    def compile(self) -> CompiledFunction:
        if self.fn.external is not None and self.fn.body:
            raise self.refuse("an external function with an algorithm section")
        out = Emitter(self.names, 1)
        self.prologue(out)
        if self.fn.external is not None:
            self.external_call(out)
        else:
            self.block(out, self.fn.body, self.scope())
        lines = [f"/* {self.fn.name}{' (impure)' if self.fn.impure else ''} */",
                 "HX_FUNCTION " + self.prototype() + " {"]
        lines += out.lines
        if self.returns_used:
            lines.append("hx_exit:")
        lines += self.epilogue()
        lines += ["}", ""]
        return CompiledFunction(self.sig, "HX_FUNCTION " + self.prototype() + ";", lines, set(self.calls),
                                self.fn.external)

    def prologue(self, out: Emitter) -> None:
        out.line("(void)rt;")
        inputs = [self.variables[v.name] for v in self.fn.inputs]
        for var in inputs:
            if var.ndims:
                out.line(f"{ARRAY_TYPES[var.type]} {var.c} = *hx_in_{var.c[2:]};")
            out.line(f"(void){var.c};")
        # the declared sizes of array inputs, against the arguments'
        scope = self.scope([v.name for v in self.fn.inputs])
        for var in inputs:
            for i, d in enumerate(var.decl.dims):
                if d is None:
                    continue
                ex = Expressions(self.context(scope), out)
                size = ex.integer(d, f"the size of input {var.name}")
                out.line(f"if ({var.c}.dims[{i}] != ({size})) hxSizeError(rt, "
                         f"{c_string(f'{_where(self.fn)}: input {var.name}')}, {i + 1}, {var.c}.dims[{i}], {size});")
        # outputs and locals: sized, allocated and bound in the order their sizes and bindings need
        rest = [self.variables[v.name] for v in self.fn.variables if v.role != "input"]
        known = {v.name for v in self.fn.inputs}
        for var in _dependency_order(rest, known, self):
            self.declare(out, var, known)
            known.add(var.name)

    def declare(self, out: Emitter, var: _Variable, known: set[str]) -> None:
        scope = self.scope(sorted(known))
        d = var.decl
        if var.type == "String":
            out.line(f'const char *{var.c} = "";')
            out.line(f"HxSlot *{var.slot} = hxSlot(rt);")
            out.allocates = True
        elif var.type == "Object":
            out.line(f"void *{var.c} = NULL;")
        elif not var.ndims:
            out.line(f"{C_TYPES[var.type]} {var.c} = 0;")
        elif any(x is None for x in d.dims):
            if d.binding is None:   # sized by the assignments to it: a slot
                var.resizable = True
                out.line(f"{ARRAY_TYPES[var.type]} {var.c};")
                out.line(f"HxSlot *{var.slot} = hxSlot(rt);")
                out.line(f"memset(&{var.c}, 0, sizeof {var.c});")
                out.allocates = True
            else:   # sized by its binding
                ex = Expressions(self.context(scope, d.binding and getattr(d.binding, "span", None)), out)
                value = ex.convert(ex.array(d.binding, var.type), var.type)
                if value.ndims != var.ndims:
                    raise FunctionError(f"{_where(self.fn)}: {var.name} has {var.ndims} dimension(s), its "
                                        f"binding {value.ndims}")
                sizes = [ex.integer(x, f"the size of {var.name}") if x is not None else value.dims[i]
                         for i, x in enumerate(d.dims)]
                self.allocate(out, var, sizes)
                ex.check_dims(tuple(sizes), value.dims, f"the binding of {var.name}")
                out.line(f"memcpy({var.c}.data, {value.c}.data, sizeof({ELEMENT_TYPES[var.type]}) * "
                         f"(size_t)({value.count()}));")
                out.line(f"(void){var.c};")
                return
        else:
            ex = Expressions(self.context(scope), out)
            self.allocate(out, var, [ex.integer(x, f"the size of {var.name}") for x in d.dims])
        out.line(f"(void){var.c};")
        if d.binding is not None:
            self.block(out, (flat.Assign((ir.Ref((var.name,)),), d.binding),), self.scope(sorted(known | {var.name})))

    def allocate(self, out: Emitter, var: _Variable, sizes: list[str]) -> None:
        element = ELEMENT_TYPES[var.type]
        out.line(f"{ARRAY_TYPES[var.type]} {var.c};")
        for i, s in enumerate(sizes):
            out.line(f"{var.c}.dims[{i}] = {s};")
        what = c_string(f"{_where(self.fn)}: the size of {var.name}")
        out.line(f"{var.c}.data = ({element} *)hxAllocateZero(rt, sizeof({element}) * "
                 f"(size_t)hxCount(rt, {var.c}.dims, {var.ndims}, {what}));")
        out.allocates = True

    def epilogue(self) -> list[str]:
        lines = []
        for k, v in enumerate(self.fn.outputs):
            var = self.variables[v.name]
            if k == 0 and self.sig.returns:
                continue
            lines.append(f"    if (hx_out_{var.c[2:]}) *hx_out_{var.c[2:]} = {var.c};")
        if self.sig.returns:
            lines.append(f"    return {self.variables[self.fn.outputs[0].name].c};")
        return lines

    # -- statements ----------------------------------------------------------------------

    def block(self, out: Emitter, statements: tuple[flat.Statement, ...], scope: dict[str, Value]) -> None:
        for st in statements:
            body = out.child()
            self.statement(body, st, scope)
            out.scoped(body, "rt")

    def statement(self, out: Emitter, st: flat.Statement, scope: dict[str, Value]) -> None:
        ex = Expressions(self.context(scope, st.span), out)
        match st:
            case flat.Assign(targets=targets, value=value):
                if len(targets) == 1:
                    self.assign(ex, targets[0], value, st.span)
                else:
                    self.assign_outputs(ex, targets, value, st.span)
            case flat.If(branches=branches, otherwise=otherwise):
                self.if_statement(out, ex, list(branches), otherwise, scope)
            case flat.For(index=index, range=over, body=body):
                self.for_statement(out, ex, index, over, body, scope)
            case flat.While(condition=condition, body=body):
                with out.block("for (;;) {"):
                    c = out.fresh("w")
                    out.line(f"int {c};")
                    cond_out = out.child()
                    value = Expressions(self.context(scope, st.span), cond_out).boolean(condition)
                    cond_out.line(f"{c} = {value};")
                    out.scoped(cond_out, "rt")
                    out.line(f"if (!{c}) break;")
                    self.block(out, body, scope)
            case flat.Break():
                out.line("break;")
            case flat.Return():
                self.returns_used = True
                out.line("goto hx_exit;")
            case flat.Terminate(message=message):
                text = ex.scalar(message, "the message of terminate()")
                out.line(f"hxTerminate(rt, {text.c});")
            case flat.CallStatement(call=call):
                self.call_statement(ex, call, st.span)
            case _:
                raise self.refuse(f"the statement {type(st).__name__}", st.span)

    def if_statement(self, out: Emitter, ex: Expressions, branches, otherwise, scope) -> None:
        (condition, body), rest = branches[0], branches[1:]
        c = ex.boolean(condition, "the condition of if")
        with out.block(f"if ({c}) {{"):
            self.block(out, body, scope)
        if rest or otherwise:
            with out.block("else {"):
                if rest:
                    inner = out.child()
                    inner.indent = out.indent
                    self.if_statement(inner, Expressions(ex.cx, inner), rest, otherwise, scope)
                    if inner.allocates:
                        out.scoped(inner, "rt")
                    else:
                        out.lines.extend(inner.lines)
                else:
                    self.block(out, otherwise, scope)

    def for_statement(self, out: Emitter, ex: Expressions, index: str, over: ir.Expr, body, scope) -> None:
        c_index = "m_" + re.sub(r"[^A-Za-z0-9_]", "_", index)
        if isinstance(over, ir.Range):
            first = ex.once(ex.scalar(over.start, "the start of a for range"))
            step = ex.once(ex.scalar(over.step, "the step of a for range")) if over.step else Value("Integer", "1")
            last = ex.once(ex.scalar(over.stop, "the end of a for range"))
            if {first.type, step.type, last.type} == {"Integer"}:
                n = ex.temp("Integer", f"hxRangeCount({first.c}, {step.c}, {last.c})", "n")
                k = out.fresh("k")
                inner = dict(scope)
                inner[index] = Value("Integer", c_index)
                with out.block(f"for (int {k} = 0; {k} < {n}; {k}++) {{"):
                    out.line(f"const int {c_index} = {first.c} + {k} * {step.c};")
                    out.line(f"(void){c_index};")
                    self.block(out, body, inner)
                return
        values = ex.array(over)
        if values.ndims != 1:
            raise self.refuse(f"a for loop over an array of {values.ndims} dimensions")
        k = out.fresh("k")
        inner = dict(scope)
        inner[index] = Value(values.type, c_index)
        with out.block(f"for (int {k} = 0; {k} < {values.dims[0]}; {k}++) {{"):
            out.line(f"const {ELEMENT_TYPES[values.type]} {c_index} = {values.data(k)};")
            out.line(f"(void){c_index};")
            self.block(out, body, inner)

    def call_statement(self, ex: Expressions, call: ir.Call, span) -> None:
        if call.name == "assert":
            self.assertion(ex, call)
            return
        if call.name == "terminate":
            text = ex.scalar(call.args[0], "the message of terminate()")
            ex.out.line(f"hxTerminate(rt, {text.c});")
            return
        sig = self.signature(call.name)
        if sig is None:
            raise self.refuse(f"the call statement {call.name}()", span)
        user_call(ex, call, sig, wanted=())

    def assertion(self, ex: Expressions, call: ir.Call) -> None:
        """``assert(condition, message, level)``: an error (or, at level warning, a warning)
        naming the function and its file:line, with the message evaluated only if it fails."""
        named = dict(call.named)
        args = list(call.args)
        if len(args) < 2 and "message" not in named:
            raise ex.cx.error("assert() without a message")
        condition = ex.boolean(args[0], "the condition of assert()")
        message_node = args[1] if len(args) > 1 else named["message"]
        level_node = args[2] if len(args) > 2 else named.get("level")
        warning = _is_warning(level_node)
        with ex.out.block(f"if (!({condition})) {{"):
            message = ex.scalar(message_node, "the message of assert()")
            if message.type != "String":
                raise ex.cx.error("assert() with a message that is not a String")
            function = "hxWarning" if warning else "hxError"
            prefix = f"{ex.cx.where}: assertion{' (warning level)' if warning else ''} failed: "
            ex.out.line(f"{function}(rt, \"%s%s\", {c_string(prefix)}, {message.c});")

    def assign(self, ex: Expressions, target: ir.Expr | None, value: ir.Expr, span) -> None:
        if target is None:
            return
        match target:
            case ir.Ref(name=name) if name in self.variables:
                var = self.variables[name]
                if var.decl.role == "input":
                    raise FunctionError(f"{_where(self.fn, span)}: an assignment to the input {name}")
                self.store(ex, var, ex.value(value, var.type))
            case ir.Subscript(base=ir.Ref(name=name), indices=indices) if name in self.variables:
                var = self.variables[name]
                if var.decl.role == "input":
                    raise FunctionError(f"{_where(self.fn, span)}: an assignment to the input {name}")
                base = self.value_of(var)
                if not base.is_array:
                    raise FunctionError(f"{_where(self.fn, span)}: {name} is subscripted but not an array")
                v = ex.value(value, var.type)
                if v.c == base.c:   # x[...] := x: read a copy
                    v = ex.read_slice(base, ex.index_plan(base, (), name))
                v = _typed(ex, v, var.type, name)
                plan = ex.index_plan(base, indices, name)
                if all(p[0] == "scalar" for p in plan):
                    if v.is_array:
                        raise FunctionError(f"{_where(self.fn, span)}: an array assigned to an element of {name}")
                    ex.out.line(f"{base.data(_flat_index(base, [p[1] for p in plan]))} = {v.c};")
                    return
                dims = ex.slice_dims(plan)
                if v.is_array:
                    ex.check_dims(v.dims, tuple(dims), f"the assignment to a part of {name}")
                    v = ex.once(v)
                else:
                    v = ex.once(v)
                ex.slice_loops(base, plan, lambda src, c: ex.out.line(
                    f"{base.data(src)} = {v.data(c) if v.is_array else v.c};"))
            case _:
                raise self.refuse(f"the assignment target {type(target).__name__}", span)

    def store(self, ex: Expressions, var: _Variable, v: Value) -> None:
        """``var := v`` for a whole variable."""
        v = _typed(ex, v, var.type, var.name)
        if var.type == "String":
            if v.is_array:
                raise ex.cx.error(f"an array assigned to the String {var.name}")
            ex.out.line(f"{var.c} = hxStringStore(rt, {var.slot}, {v.c});")
            return
        if not var.ndims:
            if v.is_array:
                raise ex.cx.error(f"an array assigned to the scalar {var.name}")
            ex.out.line(f"{var.c} = {v.c};")
            return
        if v.ndims != var.ndims:
            raise ex.cx.error(f"a value of {v.ndims} dimension(s) assigned to {var.name}, which has {var.ndims}")
        if v.c == var.c:
            return
        element = ELEMENT_TYPES[var.type]
        if var.resizable:
            for i, d in enumerate(v.dims):
                ex.out.line(f"{var.c}.dims[{i}] = {d};")
            ex.out.line(f"{var.c}.data = ({element} *)hxSlotReserve(rt, {var.slot}, sizeof({element}) * "
                        f"(size_t)({v.count()}));")
        else:
            ex.check_dims(self.value_of(var).dims, v.dims, f"the assignment to {var.name}")
        ex.out.line(f"memcpy({var.c}.data, {v.c}.data, sizeof({element}) * (size_t)({v.count()}));")

    def assign_outputs(self, ex: Expressions, targets, value: ir.Expr, span) -> None:
        """``(a, , c) := f(x)``."""
        if not isinstance(value, ir.Call):
            raise FunctionError(f"{_where(self.fn, span)}: (...) := an expression that is not a call")
        sig = self.signature(value.name)
        if sig is None:
            raise self.refuse(f"(...) := {value.name}()", span)
        if len(targets) > len(sig.outputs):
            raise FunctionError(f"{_where(self.fn, span)}: {len(targets)} targets for {value.name}(), which has "
                                f"{len(sig.outputs)} output(s)")
        wanted: list[str | None] = []
        after: list[tuple[ir.Expr, Value]] = []
        for target, (_, type_, nd) in zip(targets, sig.outputs):
            if target is None:
                wanted.append(None)
                continue
            var = self.variables.get(target.name) if isinstance(target, ir.Ref) else None
            if var is not None and not nd and var.type == type_ and type_ not in ("String",) \
                    and var.decl.role != "input":
                wanted.append(var.c)   # straight into the variable
                continue
            temp = ex.out.fresh("r")
            ex.out.line(f"{ARRAY_TYPES[type_] if nd else C_TYPES[type_]} {temp};")
            wanted.append(temp)
            after.append((target, Value(type_, temp, tuple(f"{temp}.dims[{i}]" for i in range(nd)))))
        user_call(ex, value, sig, wanted=tuple(wanted))
        for target, v in after:
            self.assign_value(ex, target, v, span)

    def assign_value(self, ex: Expressions, target: ir.Expr, v: Value, span) -> None:
        """An assignment whose right side is already computed (into ``v``)."""
        holder = "hx_value_" + v.c
        ex.cx.variables[holder] = v
        try:
            self.assign(ex, target, ir.Ref((holder,)), span)
        finally:
            del ex.cx.variables[holder]

    # -- external functions --------------------------------------------------------------

    def external_call(self, out: Emitter) -> None:
        ext = self.fn.external
        if ext.language not in ("C", "builtin"):
            raise self.refuse(f'external "{ext.language}"')
        scope = self.scope()
        ex = Expressions(self.context(scope), out)
        args = [self.external_argument(ex, a) for a in ext.args]
        if ext.language == "builtin" and ext.function not in LIBM:
            raise self.refuse(f'external "builtin" function {ext.function}() (not a C99 libm function)')
        call = f"{ext.function}({', '.join(args)})"
        if ext.language == "C":
            out.line("{")
            out.line("    const char *hx_context = rt->context;")
            out.line(f"    rt->context = {c_string(self.fn.name)};")
        if ext.output is None:
            out.line(f"    {call};")
        else:
            var = self.variables.get(ext.output)
            if var is None or var.decl.role != "output" or var.ndims:
                raise FunctionError(f"{_where(self.fn)}: the external call's value goes to {ext.output!r}, "
                                    "which is not a scalar output")
            if var.type == "String":
                out.line(f"    {var.c} = hxStringStore(rt, {var.slot}, {call});")
            else:
                out.line(f"    {var.c} = {call};")
        if ext.language == "C":
            out.line("    rt->context = hx_context;")
            out.line("}")

    def external_argument(self, ex: Expressions, node: ir.Expr) -> str:
        match node:
            case ir.Ref(name=name) if name in self.variables:
                var = self.variables[name]
                if var.decl.role == "output":
                    if var.ndims:
                        return f"{var.c}.data"
                    if var.type == "String":
                        raise self.refuse(f"the String output {name} as an argument of an external function")
                    return f"&{var.c}"
                if var.ndims:
                    return f"{var.c}.data"
                return var.c
            case ir.Call(name="size", args=(ir.Ref(name=name), ir.IntLiteral(value=k))) if name in self.variables:
                var = self.variables[name]
                if not 1 <= k <= var.ndims:
                    raise FunctionError(f"{_where(self.fn)}: size({name}, {k}) of a variable with {var.ndims} "
                                        "dimension(s)")
                return f"(size_t){var.c}.dims[{k - 1}]"
        v = ex.scalar(node, "an argument of an external function")
        return v.c

    def external_prototype(self) -> str | None:
        """The C prototype MLS 12.9.1 gives the external function, for when no Include declares it."""
        ext = self.fn.external
        if ext is None or ext.language != "C":
            return None
        params = []
        for a in ext.args:
            match a:
                case ir.Ref(name=name) if name in self.variables:
                    var = self.variables[name]
                    if var.ndims:
                        base = ELEMENT_TYPES[var.type]
                        params.append(f"{'const ' if var.decl.role == 'input' else ''}{base} *")
                    elif var.decl.role == "output":
                        params.append(f"{C_TYPES[var.type]}*" if C_TYPES[var.type].endswith("*")
                                      else f"{C_TYPES[var.type]} *")
                    else:
                        params.append(C_TYPES[var.type])
                case ir.Call(name="size"):
                    params.append("size_t")
                case _:
                    t = self.literal_type(a)
                    params.append(C_TYPES[t])
        if ext.output is None:
            ret = "void"
        else:
            ret = C_TYPES[self.variables[ext.output].type]
        return f"{ret}{'' if ret.endswith('*') else ' '}{ext.function}({', '.join(params) or 'void'});"

    def literal_type(self, node: ir.Expr) -> str:
        scratch = Emitter(Names(), 0)
        return Expressions(self.context(self.scope()), scratch).scalar(node).type


def _is_warning(level: ir.Expr | None) -> bool:
    """``AssertionLevel.warning``: ``enumeration(error, warning)``'s second literal (2), or its name."""
    match level:
        case ir.IntLiteral(value=2):
            return True
        case ir.Ref(name=name):
            return name.endswith("warning")
    return False


def _typed(ex: Expressions, v: Value, type_: str, name: str) -> Value:
    if v.type == type_:
        return v
    if common_type(v.type, type_) == type_ == "Real":
        return ex.convert(v, "Real") if v.is_array else v
    raise ex.cx.error(f"a {v.type} value assigned to the {type_} {name}")


def _flat_index(base: Value, indices: list[str]) -> str:
    text = indices[0]
    for d in range(1, len(indices)):
        text = f"({text}) * ({base.dims[d]}) + {indices[d]}"
    return text


def _dependency_order(variables: list[_Variable], known: set[str], compiler: FunctionCompiler) -> list[_Variable]:
    """Outputs and locals ordered so that each one's sizes and binding read only what comes before
    (declaration order where nothing forces another)."""
    def reads(var: _Variable) -> set[str]:
        found: set[str] = set()
        for node in (*[d for d in var.decl.dims if d is not None], var.decl.binding):
            if node is not None:
                found |= set(_expression_names(node))
        return found & set(compiler.variables)

    pending = list(variables)
    done = set(known)
    ordered = []
    while pending:
        for var in pending:
            if reads(var) - {var.name} <= done:
                ordered.append(var)
                done.add(var.name)
                pending.remove(var)
                break
        else:
            raise FunctionError(f"{_where(compiler.fn)}: the sizes or bindings of "
                                f"{', '.join(v.name for v in pending)} depend on each other")
    return ordered


def _expression_names(node: ir.Expr):
    """Every name read in ``node`` (into arrays, subscripts, ranges and comprehensions too)."""
    match node:
        case ir.Ref(name=name):
            yield name
        case ir.Subscript(base=base, indices=indices):
            yield base.name
            for i in indices:
                yield from _expression_names(i)
        case ir.Binary(lhs=a, rhs=b):
            yield from _expression_names(a)
            yield from _expression_names(b)
        case ir.Unary(operand=a):
            yield from _expression_names(a)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            for x in (c, t, o):
                yield from _expression_names(x)
        case ir.Call(args=args, named=named):
            for a in (*args, *(v for _, v in named)):
                yield from _expression_names(a)
        case ir.Array(elements=elements):
            for e in elements:
                yield from _expression_names(e)
        case ir.Matrix(rows=rows):
            for row in rows:
                for e in row:
                    yield from _expression_names(e)
        case ir.Range(start=a, stop=b, step=s):
            for x in (a, b, s):
                if x is not None:
                    yield from _expression_names(x)
        case ir.Comprehension(body=body, iterators=iterators):
            yield from _expression_names(body)
            for _, over in iterators:
                if over is not None:
                    yield from _expression_names(over)

