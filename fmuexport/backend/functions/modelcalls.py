"""Compiled functions called from the model's code (equations, parameter code, when-clauses,
assertions), the model's external objects, and the protection of the model callbacks.

A call in a flat expression names a :class:`~fmuexport.flat.Function` with positional, complete
arguments, arrays as nested ``ir.Array`` (packed here into C arrays); ``$output``/``$element``
select one scalar of its outputs.  A call of a function with one scalar output is a C call in the
expression.  Any other is made by a helper that computes every output; in
``modelEvaluate`` the helper keeps them for the rest of the evaluation, so the scalars that
several equations select from one call (same function, same arguments) cost one call
(impure functions included: one call per evaluation).

An external object (``Model.external_objects``) is a pointer in the instance's run-time,
made by its constructor when first used after the parameters may have changed: in
``modelCalculateParameters`` (in the order of the parameters its arguments read and that read
it), and after an FMU state was set, where its arguments are compared (by a hash) with those it
was made with and it is made again if they differ; destroyed with the instance and at
``fmi2Reset``.

Every model callback runs in ``hxProtect``: an error in a function (a subscript out of range,
an assertion, ``ModelicaError``) is logged, sets ``ModelData.functionFailed`` and returns; until
the instance is reset or a state is set, ``modelCheck`` returns the message, so that the FMI
function returns fmi2Error, and the other callbacks go on computing without logging errors
again (so that the framework can leave the values of the last communication point readable).
"""

from __future__ import annotations

import re
from collections.abc import Callable

from modelica import ir

from fmuexport import flat
from fmuexport.backend.functions.expressions import FunctionError, Signature
from fmuexport.backend.functions.program import FunctionProgram
from fmuexport.backend.functions.values import ARRAY_TYPES, C_TYPES, ELEMENT_TYPES, c_string
from fmuexport.errors import ExportError
from fmuexport.middle.model import Assignment, Model

__all__ = ["CALLBACKS", "ModelFunctions", "function_may_terminate", "model_functions"]


def model_functions(model: Model, options: object = None) -> ModelFunctions:
    """The :class:`ModelFunctions` of ``model`` for one set of code generation options (shared
    by every writer of that generation: it numbers the call helpers)."""
    cache = model.__dict__.setdefault("_model_functions", {})
    if options not in cache:
        cache[options] = ModelFunctions(model)
    return cache[options]


def function_may_terminate(model: Model, options: object = None) -> bool:
    """Whether a compiled function the model calls may call terminate() (once its code is generated)."""
    if not (model.flat_functions or model.external_objects):
        return False
    from fmuexport.backend.codegen import generate_model
    generate_model(model, options) if options is not None else generate_model(model)
    return model_functions(model, options).program.terminates


def _at(node: object) -> str:
    span = getattr(node, "span", None)
    return f" at {span.file}:{span.line}" if span is not None else ""


class ModelFunctions:
    def __init__(self, model: Model) -> None:
        self.model = model
        self.program = FunctionProgram(dict(model.flat_functions),  # type: ignore[arg-type]
                                       tuple(o.type for o in model.external_objects))  # type: ignore[attr-defined]
        self.objects: list[flat.ExternalObject] = list(model.external_objects)  # type: ignore[arg-type]
        self.object_index = {o.name: k for k, o in enumerate(self.objects)}
        self.memos: dict[str, int] = {}      # C key of a call -> its helper's number
        self.helpers: list[str] = []
        self.output_types: set[str] = set()
        self.object_code: dict[int, list[str]] = {}

    @property
    def active(self) -> bool:
        """Whether the model calls any compiled function or has external objects."""
        return bool(self.program.used or self.objects)

    def refuse(self, what: str, node: object = None) -> ExportError:
        return ExportError(f"{self.model.origin}: {what}{_at(node)}")

    # -- calls -------------------------------------------------------------------------

    def call(self, node: ir.Call, go: Callable[[ir.Expr], str], memoize: bool) -> str:
        """The C text of ``node`` in the model's code; ``go`` translates a model expression."""
        try:
            sig = self.program.use(node.name)
        except FunctionError as error:
            raise ExportError(str(error)) from None
        j, k = flat.output_selector(node)
        if set(dict(node.named)) - {flat.OUTPUT, flat.ELEMENT}:
            raise self.refuse(f"{node.name}() with named arguments", node)
        if len(node.args) != len(sig.inputs):
            raise self.refuse(f"{node.name}() takes {len(sig.inputs)} argument(s), got {len(node.args)}", node)
        if not 1 <= j <= len(sig.outputs):
            raise self.refuse(f"output {j} of {node.name}(), which has {len(sig.outputs)} output(s)", node)
        args = [self.argument(sig, formal, a, go) for formal, a in zip(sig.inputs, node.args)]
        _, out_type, out_nd = sig.outputs[j - 1]
        if out_type in ("String", "Object"):
            raise self.refuse(f"the {out_type} output {j} of {node.name}() in the model's equations", node)
        if j == 1 and sig.returns and len(sig.outputs) == 1:   # a plain C call
            if k != 1:
                raise self.refuse(f"element {k} of the scalar output of {node.name}()", node)
            texts = [a[0] for a in args]
            nulls = ["NULL"] * (len(sig.outputs) - 1)
            return f"{sig.c_name}({', '.join(['RT', *texts, *nulls])})"
        helper = self.helper(node, sig, args)
        member = f"o{j}"
        what = c_string(f"{self.model.origin}: element {k} of output {j} of {node.name}(){_at(node)}")
        if out_nd == 0:
            if k != 1:
                raise self.refuse(f"element {k} of the scalar output {j} of {node.name}()", node)
            return f"{helper}(RT, {1 if memoize else 0}{''.join(', ' + a[1] for a in args)})->{member}"
        return (f"HX_ELEMENT(RT, {helper}(RT, {1 if memoize else 0}{''.join(', ' + a[1] for a in args)})"
                f"->{member}, {out_nd}, {k}, {what})")

    def argument(self, sig: Signature, formal: tuple[str, str, int], node: ir.Expr,
                 go: Callable[[ir.Expr], str]) -> tuple[str, str, str]:
        """``(as a direct argument, as a helper argument, the helper's parameter)`` for one argument."""
        name, type_, nd = formal
        if type_ == "Object":
            if not (isinstance(node, ir.Ref) and node.name in self.object_index):
                raise self.refuse(f"argument {name} of {sig.name}() must be an external object", node)
            text = self.object(node.name)
            return text, text, "void *"
        if type_ == "String":
            if isinstance(node, ir.StringLiteral):
                return c_string(node.value), c_string(node.value), "const char *"
            raise self.refuse(f"argument {name} of {sig.name}(): a String that is not a literal (String "
                              "parameters must reach the back end as their values)", node)
        if nd == 0:
            if isinstance(node, (ir.Array, ir.Matrix)):
                raise self.refuse(f"an array for the scalar argument {name} of {sig.name}()", node)
            text = go(node)
            if type_ != "Real":
                text = f"(int)({text})"
            return text, text, C_TYPES[type_]
        elements, dims = _packed(node, nd)
        if elements is None:
            raise self.refuse(f"argument {name} of {sig.name}() must be an array {{...}} of {nd} dimension(s) "
                              "(the front end passes array arguments as ir.Array)", node)
        element = ELEMENT_TYPES[type_]
        texts = [go(e) if type_ == "Real" else f"(int)({go(e)})" for e in elements] or ["0"]
        data = f"({element}[]){{{', '.join(texts)}}}"
        dims_text = "{" + ", ".join(map(str, dims)) + "}"
        direct = f"&({ARRAY_TYPES[type_]}){{{data}, {dims_text}}}"
        return direct, data, f"{element} *|{','.join(map(str, dims))}"

    def helper(self, node: ir.Call, sig: Signature, args) -> str:
        """The helper computing every output of this call (one per distinct call)."""
        key = sig.c_name + "(" + ", ".join(a[1] for a in args) + ")"
        k = self.memos.get(key)
        if k is None:
            k = self.memos[key] = len(self.memos)
            self.helpers += self.helper_code(k, sig, args, node)
        return f"hx_call_{k}"

    def helper_code(self, k: int, sig: Signature, args, node: ir.Call) -> list[str]:
        struct = f"HxOut_{sig.c_name}"
        if struct not in self.output_types:
            self.output_types.add(struct)
            fields = [f"    {ARRAY_TYPES[t] if nd else C_TYPES[t]} o{m + 1};"
                      for m, (_, t, nd) in enumerate(sig.outputs) if t not in ("String",)]
            self.helpers += ["typedef struct {", *fields, f"}} {struct};", ""]
        params, call_args, setup = ["HxRuntime *rt", "int memo"], [], []
        for m, ((_, type_, nd), (_, _, param)) in enumerate(zip(sig.inputs, args)):
            if nd:
                element, dims = param.split("|")
                params.append(f"{element}a{m}")
                setup.append(f"    {ARRAY_TYPES[type_]} v{m} = {{a{m}, {{{dims}}}}};")
                call_args.append(f"&v{m}")
            else:
                params.append(f"{param}{'' if param.endswith('*') else ' '}a{m}")
                call_args.append(f"a{m}")
        outs = []
        for m, (_, t, _nd) in enumerate(sig.outputs):
            if m == 0 and sig.returns:
                continue
            outs.append(f"&o->o{m + 1}" if t != "String" else "NULL")
        call = f"{sig.c_name}({', '.join(['rt', *call_args, *outs])})"
        if sig.returns and sig.outputs[0][1] != "String":
            call = f"o->o1 = {call}"
        return [f"/* {sig.name}(...){_at(node)}: every output, once per evaluation of modelEvaluate */",
                f"static inline const {struct} *hx_call_{k}({', '.join(params)}) {{",
                f"    {struct} *o;",
                *setup,
                f"    if (memo && rt->memoStamp[{k}] == rt->stamp) return (const {struct} *)rt->memo[{k}];",
                f"    o = ({struct} *)hxAllocate(rt, sizeof *o);",
                f"    {call};",
                f"    if (memo) {{ rt->memo[{k}] = o; rt->memoStamp[{k}] = rt->stamp; }}",
                "    return o;",
                "}", ""]

    # -- external objects --------------------------------------------------------------

    def object(self, name: str) -> str:
        k = self.object_index[name]
        self.object_code.setdefault(k, [])
        return f"HX_OBJECT({k})"

    def object_functions(self, go: Callable[[ir.Expr], str]) -> list[str]:
        """``hx_object_k``: object k made from its constructor's arguments (again where they changed)."""
        lines: list[str] = []
        for k, obj in enumerate(self.objects):
            ctor = obj.constructor
            try:
                sig = self.program.use(ctor.name)
                destructor = self.program.use(obj.destructor)
            except FunctionError as error:
                raise ExportError(f"{self.model.origin}: external object {obj.name}: {error}") from None
            if not sig.outputs or sig.outputs[0][1] != "Object":
                raise self.refuse(f"the constructor {ctor.name} of external object {obj.name} returns no object")
            if len(ctor.args) != len(sig.inputs):
                raise self.refuse(f"the constructor of external object {obj.name} takes {len(sig.inputs)} "
                                  f"argument(s), got {len(ctor.args)}", obj)
            body = [f"/* {obj.name} = {ctor.name}(...){_at(obj)} */",
                    f"static void hx_destroy_{k}(HxRuntime *rt, void *object) {{",
                    f"    {destructor.c_name}(rt, object);",
                    "}", "",
                    f"static void *hx_object_{k}(const ModelData *d) {{",
                    "    HxRuntime *rt = RT;",
                    "    uint64_t h = HX_HASH_SEED;",
                    "    (void)d;"]
            call_args = []
            for m, (formal, a) in enumerate(zip(sig.inputs, ctor.args)):
                name, type_, nd = formal
                direct, data, param = self.argument(sig, formal, a, go)
                if "HX_REL" in direct or "HX_ZREL" in direct:
                    raise self.refuse(f"argument {name} of the constructor of {obj.name} holds a relation that "
                                      "generates events", obj)
                if type_ == "Object":
                    j = self.object_index[a.name]  # type: ignore[union-attr]
                    if j >= k:
                        raise self.refuse(f"external object {obj.name} is made from {a.name}, "  # type: ignore
                                          "which is made after it", obj)
                    body.append(f"    void *a{m} = {direct};")
                    body.append(f"    h = hxHashInt(h, (long long)rt->objects[{j}].generation);")
                elif type_ == "String":
                    body.append(f"    const char *a{m} = {direct};")
                    body.append(f"    h = hxHashString(h, a{m});")
                elif nd == 0:
                    body.append(f"    {C_TYPES[type_]} a{m} = {direct};")
                    body.append(f"    h = {'hxHashDouble' if type_ == 'Real' else 'hxHashInt'}(h, a{m});")
                else:
                    element, dims = param.split("|")
                    count = 1
                    for x in dims.split(","):
                        count *= int(x)
                    body.append(f"    {ARRAY_TYPES[type_]} a{m} = {{{data}, {{{dims}}}}};")
                    size = f"sizeof({ELEMENT_TYPES[type_]}) * {count}"
                    body.append(f"    h = hxHashBytes(hxHashInt(h, {count}), a{m}.data, {size});")
                    call_args.append(f"&a{m}")
                    continue
                call_args.append(f"a{m}")
            others = ["NULL"] * (len(sig.outputs) - 1)
            body += [f"    if (!rt->objects[{k}].pointer || rt->objects[{k}].hash != h) {{",
                     f"        void *p = {sig.c_name}({', '.join(['rt', *call_args, *others])});",
                     f"        hxObjectSet(rt, {k}, p, h, hx_destroy_{k}, {c_string(obj.name)});",
                     "    }",
                     f"    rt->objects[{k}].checked = 1;",
                     f"    return rt->objects[{k}].pointer;",
                     "}", ""]
            lines += body
        return lines

    def parameter_order(self, code: list[Assignment]) -> list[Assignment | int]:
        """The parameter code with each external object (as its index) where it is made: after
        the parameters its constructor reads, before the first assignment that reads it."""
        if not self.objects:
            return list(code)
        reads = {k: set(_names(o.constructor)) for k, o in enumerate(self.objects)}
        targets = {a.target for a in code}
        pending: list[Assignment | int] = [*range(len(self.objects)), *code]
        done: set[str] = set()
        ordered: list[Assignment | int] = []
        while pending:
            for item in pending:
                needs = (reads[item] if isinstance(item, int) else set(_names(item.expression))) & (
                    targets | set(self.object_index))
                if needs <= done:
                    ordered.append(item)
                    done.add(self.objects[item].name if isinstance(item, int) else item.target)
                    pending.remove(item)
                    break
            else:
                raise self.refuse("the external objects and the parameters read each other in a cycle")
        return ordered

    # -- the generated file ------------------------------------------------------------

    def definitions(self, go: Callable[[ir.Expr], str]) -> list[str]:
        """Everything model.c needs before its callbacks: the run-time macros, the compiled
        functions, the call helpers and the object constructors."""
        objects = self.object_functions(go) if self.objects else []
        lines = ['#include <stdint.h>', '#include <stdlib.h>', '#include <string.h>', '#include "functions.h"', "",
                 "#define RT ((HxRuntime *)(d)->runtime)",
                 "/* what a protected callback (hxProtect) passes to its body */",
                 "typedef struct { ModelData *d; const ModelData *cd; double *z; double value; const char *message; }"
                 " HxCallback;",
                 "/* object k of the run-time, made (again) where its arguments may have changed */",
                 "#define HX_OBJECT(k) (RT->objects[k].checked ? RT->objects[k].pointer : hx_object_##k(d))",
                 "/* the k-th element (1-based, row-major) of an output array with nd dimensions */",
                 "#define HX_ELEMENT(rt, a, nd, k, what) "
                 "((a).data[HX_INDEX((rt), (k), hxNumel((a).dims, (nd)), 0, (what))])",
                 ""]
        lines += self.program.c_code()
        if self.objects:
            lines += [f"static void *hx_object_{k}(const ModelData *d);" for k in range(len(self.objects))]
            lines.append("")
        lines += self.helpers
        lines += objects
        return lines


def _packed(node: ir.Expr, nd: int) -> tuple[list[ir.Expr] | None, list[int]]:
    """The elements (row-major) and sizes of a nested {...} (or [...]) of ``nd`` dimensions."""
    if isinstance(node, ir.Matrix):
        node = ir.Array(tuple(ir.Array(row) for row in node.rows))
    if nd == 0:
        return (None, []) if isinstance(node, (ir.Array, ir.Matrix)) else ([node], [])
    if not isinstance(node, ir.Array):
        return None, []
    parts = [_packed(e, nd - 1) for e in node.elements]
    if any(p[0] is None for p in parts):
        return None, []
    inner = parts[0][1] if parts else [0] * (nd - 1)
    if any(p[1] != inner for p in parts):
        return None, []
    return [e for p in parts for e in p[0]], [len(node.elements), *inner]  # type: ignore[misc]


def _names(node: ir.Expr):
    from fmuexport.middle.model import expression_nodes
    for n in expression_nodes(node):
        if isinstance(n, ir.Ref):
            yield n.name


# -- protected callbacks -----------------------------------------------------------------

#: each public callback of model.c: its header as codegen writes it, its arguments, what it
#: returns when the run-time failed
CALLBACKS = {
    "void modelCalculateParameters(ModelData *d) {": ("void", "d", None),
    "void modelEvaluate(ModelData *d) {": ("void", "d", None),
    "void modelWhen(ModelData *d) {": ("void", "d", None),
    "void modelWhenConditions(ModelData *d) {": ("void", "d", None),
    "void modelEventIndicators(ModelData *d, double z[]) {": ("void", "d, z", None),
    "double modelNextTimeEvent(const ModelData *d) {": ("double", "d", "INFINITY"),
    "const char *modelCheck(const ModelData *d) {": ("const char *", "d", "hxErrorMessage(RT)"),
}


def protect(lines: list[str], objects: int) -> list[str]:
    """Each model callback renamed ``hx_unprotected_<name>`` and called through ``hxProtect``."""
    out: list[str] = []
    wrappers: dict[int, list[str]] = {}
    for line in lines:
        if line in CALLBACKS:
            ret, args, failed = CALLBACKS[line]
            name = re.search(r"(model\w+)\(", line).group(1)  # type: ignore[union-attr]
            params = line[line.index("(") + 1:line.rindex(")")]
            out.append(f"static {ret}{'' if ret.endswith('*') else ' '}hx_unprotected_{name}({params}) {{")
            wrappers[len(out)] = _wrapper(name, ret, params, args, failed, objects)
            continue
        out.append(line)
    # each wrapper after the closing brace of its function
    result: list[str] = []
    pending: list[list[str]] = []
    for i, line in enumerate(out):
        if i in wrappers:
            pending.append(wrappers[i])
        result.append(line)
        if line == "}" and pending:
            result += ["", *pending.pop(0)]
    return result


def _wrapper(name: str, ret: str, params: str, args: str, failed: str | None, objects: int) -> list[str]:
    const = params.startswith("const")
    fields = {"d": "d", "z": "z"}
    body = [f"static void hx_body_{name}(void *data) {{",
            "    HxCallback *cb = (HxCallback *)data;"]
    passed = ", ".join("cb->cd" if a == "d" and const else "cb->" + fields[a] for a in args.split(", "))
    call = f"hx_unprotected_{name}({passed})"
    if ret == "void":
        body.append(f"    {call};")
    elif ret == "double":
        body.append(f"    cb->value = {call};")
    else:
        body.append(f"    cb->message = {call};")
    body += ["}", ""]
    signature = f"{ret}{'' if ret.endswith('*') else ' '}{name}({params}) {{"
    body += [signature, "    HxCallback cb;"]
    body.append("    cb.d = (ModelData *)d;" if const else "    cb.d = d;")
    body += ["    cb.cd = d;", "    cb.z = " + ("z;" if "z" in args else "NULL;"), "    cb.value = 0.0;",
             "    cb.message = NULL;"]
    if name == "modelCheck":
        body.append("    if (d->functionFailed) return hxErrorMessage(RT);")
    else:   # after an error the callbacks still compute (the last good values stay readable), quietly
        body.append("    RT->quiet = d->functionFailed;")
    if name == "modelEvaluate":
        body.append("    RT->stamp++;   /* the memoized calls of this evaluation start afresh */")
    if name == "modelCalculateParameters" and objects:
        body.append(f"    {{ int k; for (k = 0; k < {objects}; k++) RT->objects[k].checked = 0; }}")
    body.append("    if (hxProtect(RT, hx_body_" + name + ", &cb)) {")
    body.append("        cb.d->functionFailed = 1;")
    body.append(f"        return{'' if failed is None else ' ' + failed};")
    body.append("    }")
    if ret == "double":
        body.append("    return cb.value;")
    elif ret != "void":
        body.append("    return cb.message;")
    body += ["}"]
    return body
