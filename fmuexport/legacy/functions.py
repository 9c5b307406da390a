"""User-written Modelica functions compiled to C functions (issue 14).

The front end inlines a function into the expression it computes wherever it can
(assignments and ``if``); what it cannot inline -- ``for``, ``while``, ``break``,
``return``, external functions -- it leaves as a call (see
:mod:`fmuexport.legacy.frontend_fixes`), and so it does with calls in bindings.  Here each such
function becomes one ``static double`` C function, emitted once in ``model.c`` and called
from the equations, not inlined into them.

Supported: inputs that are scalars (Real, Integer, Boolean, passed as double) or vectors
of Real (``input Real a[:]``: a pointer and a length, ``size(a, 1)``), one scalar output,
protected scalars and vectors (their size a literal or ``size(input, 1)``), the statements
``:=`` (to a scalar or a vector element), ``if``/``elseif``/``else``, ``for i in a:b`` and
``a:s:b``, ``while``, ``break``, ``return``; the built-ins of :mod:`fmuexport.backend.cexpr`, ``size``
and calls of other such functions; ``external "builtin"`` (a libm function) and
``external "C"`` with an ``Include`` annotation.  A subscript out of range makes the result
NaN, which the framework reports as an error naming the variable it reaches.  Everything
else is refused with the function's file and the construct.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from modelica import ir
from modelica.ir import flatten as _flatten

from fmuexport.backend.cexpr import BINARY_OPERATORS, C_FUNCTIONS, TRANSPARENT_CALLS, c_double
from fmuexport.errors import ExportError

__all__ = ["CFunction", "FunctionError", "Functions"]

#: C99 libm functions an ``external "builtin"`` declaration may name (Modelica.Math's set)
_LIBM = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh",
         "acosh", "atanh", "exp", "log", "log10", "sqrt", "fabs", "floor", "ceil", "pow", "fmod"}
_SCALAR_TYPES = {"Real", "Integer", "Boolean"}


class FunctionError(ExportError):
    """A function the exporter cannot compile; the message names it, its file and the construct."""


@dataclass
class CFunction:
    """One compiled function: its C name, its inputs (``array`` for a vector), its C text."""

    name: str  # the Modelica name, qualified
    c_name: str
    arrays: tuple[bool, ...]  # per input: passed as (pointer, length)
    text: list[str] = field(default_factory=list)
    include: str = ""  # an external "C" function's Include annotation, emitted once at file scope
    element: bool = False  # a vector output: the call passes the element wanted, last


def _c_name(qualified: str) -> str:
    return "hx_f_" + re.sub(r"[^A-Za-z0-9]", "_", qualified)


class Functions:
    """The functions one model calls, compiled on first use.

    ``resolve(name)`` finds the function a call names: the front end's kept calls carry
    the qualified name; a call it left alone (in a binding) names the function as written,
    resolved from the exported class outward, as Modelica resolves it.
    """

    def __init__(self, program: ir.Program, class_chain: tuple[ir.Class, ...],
                 kept: dict[str, object], sources: list[Path]) -> None:
        self.scope = _flatten.Scope(program, class_chain)
        self.kept = kept
        self.sources = sources
        self.compiled: dict[str, CFunction] = {}  # qualified name -> function, callees first
        self._by_call: dict[str, CFunction | None] = {}
        self._active: set[str] = set()

    # -- resolution ---------------------------------------------------------------------

    def _found(self, name: str, scope: _flatten.Scope):
        if name in self.kept:
            return self.kept[name]
        found = scope.function(name)
        return found if found is not None and found.cls.restriction == "function" else None

    def function(self, name: str, scope: _flatten.Scope | None = None) -> CFunction | None:
        """The compiled function a call ``name(...)`` refers to, or None if it names none."""
        key = name if scope is None else None
        if key is not None and key in self._by_call:
            return self._by_call[key]
        found = self._found(name, scope or self.scope)
        result = None if found is None else self._compile(found)
        if key is not None:
            self._by_call[key] = result
        return result

    def where(self, qualified: str) -> str:
        path = self._file_of(qualified)
        return str(path) if path else qualified

    def _file_of(self, qualified: str) -> Path | None:
        """The file that holds the text of function ``qualified`` (searched by its name)."""
        short = qualified.rsplit(".", 1)[-1]
        pattern = re.compile(rf"\bfunction\s+{re.escape(short)}\b")
        for path in self.sources:
            try:
                if pattern.search(path.read_text(errors="replace")):
                    return path
            except OSError:
                continue
        return None

    # -- compilation --------------------------------------------------------------------

    def _compile(self, found) -> CFunction:
        qualified = ".".join(c.name for c in reversed(found.chain))
        if qualified in self.compiled:
            return self.compiled[qualified]
        if qualified in self._active:
            raise FunctionError(f"{self.where(qualified)}: function {qualified} calls itself "
                                "(recursion is not supported)")
        self._active.add(qualified)
        try:
            function = _Compiler(self, found, qualified).compile()
        finally:
            self._active.discard(qualified)
        self.compiled[qualified] = function
        return function


class _Compiler:
    def __init__(self, functions: Functions, found, qualified: str) -> None:
        self.functions = functions
        self.found = found
        self.qualified = qualified
        self.inner = functions.scope.inside(found)
        self.c_name = _c_name(qualified)
        self.sizes: dict[str, str] = {}  # vector -> the C expression of its length
        self.kinds: dict[str, str] = {}  # local name -> Modelica type

    def refuse(self, what: str) -> FunctionError:
        return FunctionError(f"{self.functions.where(self.qualified)}: function {self.qualified}: "
                             f"{what} is not supported by the exporter")

    def compile(self) -> CFunction:
        merged = _flatten.effective(self.found, self.inner)
        if merged.equations or merged.initial_equations:
            raise self.refuse("an equation section in a function")
        components = [m.component for m in merged.members.values()]
        self.local = frozenset(merged.members)
        inputs = [c for c in components if c.causality == "input"]
        outputs = [c for c in components if c.causality == "output"]
        others = [c for c in components if c.causality not in ("input", "output")]
        if len(outputs) != 1:
            raise self.refuse(f"{len(outputs)} outputs (a function kept as a call must have one)")
        output = outputs[0]
        if len(output.dimensions) > 1:
            raise self.refuse(f"the {len(output.dimensions)}-dimensional output {output.name!r}")
        for c in components:
            if c.type_name not in _SCALAR_TYPES:
                raise self.refuse(f"the {c.type_name} component {c.name!r}")
            if c.variability == "constant" or c.variability == "parameter":
                pass
            self.kinds[c.name] = c.type_name
        parameters, arrays = [], []
        for c in inputs:
            if len(c.dimensions) > 1:
                raise self.refuse(f"the {len(c.dimensions)}-dimensional input {c.name!r}")
            if c.dimensions:
                if c.type_name != "Real":
                    raise self.refuse(f"the {c.type_name} array input {c.name!r}")
                parameters.append(f"const double *m_{c.name}, int n_{c.name}")
                self.sizes[c.name] = f"n_{c.name}"
                arrays.append(True)
            else:
                parameters.append(f"double m_{c.name}")
                arrays.append(False)
        element = bool(output.dimensions)
        if element:
            # the front end gives each element u[k] of the result the whole call: the C
            # function runs the body and returns element k (passed last)
            parameters.append("int hx_k")
            arrays.append(False)
            self.result = (f"((hx_k >= 1 && hx_k <= n_{output.name}) ? m_{output.name}[hx_k - 1] "
                           f": NAN)")
        else:
            self.result = f"m_{output.name}"
        external = self._external()
        if external is not None and element:
            raise self.refuse("an external function with a vector output")
        signature = (f"static double {self.c_name}({', '.join(parameters) or 'void'})")
        lines = [f"/* {self.qualified} */", signature + " {"]
        lines += [f"    (void)n_{c.name};" for c in inputs if c.dimensions]
        if external is not None:
            kind, call, include = external
            lines += [f"    return {call};", "}", ""]
            return CFunction(self.qualified, self.c_name, tuple(arrays), lines, include)
        if len(self.found.cls.algorithms) != 1:
            raise self.refuse(f"{len(self.found.cls.algorithms)} algorithm sections")
        for c in [output, *others]:
            if len(c.dimensions) > 1:
                raise self.refuse(f"the {len(c.dimensions)}-dimensional local {c.name!r}")
            if c.dimensions:
                size = self.expr(c.dimensions[0])
                self.sizes[c.name] = f"n_{c.name}"
                lines.append(f"    const int n_{c.name} = (int)({size});")
                lines.append(f"    double m_{c.name}[n_{c.name} > 0 ? n_{c.name} : 1];")
                lines.append(f"    for (int k = 0; k < n_{c.name}; k++) m_{c.name}[k] = 0.0;")
            else:
                value = c.modification.value
                lines.append(f"    double m_{c.name} = {self.expr(value) if value is not None else '0.0'};")
            lines.append(f"    (void)m_{c.name};")
        body = self.statements(self.found.cls.algorithms[0], 1, output.name)
        lines += body
        lines += [f"    return {self.result};", "}", ""]
        return CFunction(self.qualified, self.c_name, tuple(arrays), lines, element=element)

    # -- external functions: the parser drops their clause, so it is read from the source --

    def _external(self) -> tuple[str, str, str] | None:
        if self.found.cls.algorithms:
            return None
        path = self.functions._file_of(self.qualified)
        if path is None:
            raise self.refuse("a function without an algorithm section (and no source to read "
                              "its external clause from)")
        short = self.qualified.rsplit(".", 1)[-1]
        text = path.read_text(errors="replace")
        block = re.search(rf"\bfunction\s+{re.escape(short)}\b(.*?)\bend\s+{re.escape(short)}\s*;",
                          text, re.S)
        if block is None or "external" not in block.group(1):
            raise self.refuse("a function without an algorithm section")
        clause = re.search(r'\bexternal\s+"(\w+)"\s*(?:(\w+)\s*=\s*)?(\w+)\s*\(([^()]*)\)\s*'
                           r'(annotation\s*\((.*)\))?\s*;', block.group(1), re.S)
        if clause is None:
            raise self.refuse("this external clause (only `external \"C\"|\"builtin\" "
                              "y = f(u, ...)` with scalar arguments)")
        language, result, c_function, arguments, _, annotation = clause.groups()
        args = [a.strip() for a in arguments.split(",") if a.strip()]
        for a in args:
            if a not in self.kinds or a in self.sizes:
                raise self.refuse(f"the external argument {a!r} (only scalar inputs)")
        call = f"{c_function}({', '.join('m_' + a for a in args)})"
        if language == "builtin":
            if c_function not in _LIBM:
                raise self.refuse(f"external \"builtin\" {c_function!r} (not a C99 libm function)")
            return language, call, ""
        if language != "C":
            raise self.refuse(f"external \"{language}\"")
        include = ""
        if annotation:
            if re.search(r"\bLibrary\s*=", annotation):
                raise self.refuse("a Library annotation (the FMU links only libc and libm; "
                                  "give the C code in an Include annotation)")
            found = re.search(r'\bInclude\s*=\s*"((?:[^"\\]|\\.)*)"', annotation, re.S)
            if found:
                include = bytes(found.group(1), "utf-8").decode("unicode_escape")
        if not include:
            raise self.refuse(f"external \"C\" {c_function!r} without an Include annotation")
        return language, call, include

    # -- statements ----------------------------------------------------------------------

    def statements(self, body, depth: int, output: str) -> list[str]:
        pad = "    " * depth
        lines: list[str] = []
        for s in body:
            match s:
                case ir.Assign(target=ir.Ref(name=name), value=value):
                    if name not in self.kinds or name in self.sizes:
                        raise self.refuse(f"an assignment to {name!r}")
                    lines.append(f"{pad}m_{name} = {self.expr(value)};")
                case ir.Assign(target=ir.Subscript(base=ir.Ref(name=name), indices=(index,)), value=value):
                    if name not in self.sizes:
                        raise self.refuse(f"an assignment to an element of {name!r}")
                    lines.append(f"{pad}{{ const int k = (int)({self.expr(index)});")
                    lines.append(f"{pad}  if (k < 1 || k > {self.sizes[name]}) return NAN;"
                                 "  /* subscript out of range */")
                    lines.append(f"{pad}  m_{name}[k - 1] = {self.expr(value)}; }}")
                case ir.IfStatement(branches=branches, otherwise=otherwise):
                    for k, branch in enumerate(branches):
                        keyword = "if" if k == 0 else "} else if"
                        lines.append(f"{pad}{keyword} ({self.expr(branch.condition)}) {{")
                        lines += self.statements(branch.body, depth + 1, output)
                    if otherwise:
                        lines.append(f"{pad}}} else {{")
                        lines += self.statements(otherwise, depth + 1, output)
                    lines.append(f"{pad}}}")
                case ir.ForStatement(index=index, over=ir.Range(start=start, stop=stop, step=step), body=inner):
                    if index in self.kinds:
                        raise self.refuse(f"a for index {index!r} that shadows a component")
                    self.kinds[index] = "Integer"
                    st = self.expr(step) if step is not None else "1.0"
                    # the elements of a:s:b are a + k s for k = 0 ... floor((b - a) / s) (MLS 10.4.2.1)
                    lines.append(f"{pad}{{ const double lo_{index} = {self.expr(start)}, "
                                 f"hi_{index} = {self.expr(stop)}, st_{index} = {st};")
                    lines.append(f"{pad}  const double n_{index} = st_{index} != 0.0 ? "
                                 f"floor((hi_{index} - lo_{index}) / st_{index}) : -1.0;")
                    lines.append(f"{pad}  for (double k_{index} = 0.0; k_{index} <= n_{index}; k_{index} += 1.0) {{")
                    lines.append(f"{pad}    const double m_{index} = lo_{index} + k_{index} * st_{index};")
                    lines += self.statements(inner, depth + 1, output)
                    lines.append(f"{pad}}} }}")
                    del self.kinds[index]
                case ir.WhileStatement(condition=condition, body=inner):
                    lines.append(f"{pad}while ({self.expr(condition)}) {{")
                    lines += self.statements(inner, depth + 1, output)
                    lines.append(f"{pad}}}")
                case ir.Break():
                    lines.append(f"{pad}break;")
                case ir.Return():
                    lines.append(f"{pad}return {self.result};")
                case _:
                    raise self.refuse(f"the statement {type(s).__name__}")
        return lines

    # -- expressions ---------------------------------------------------------------------

    def expr(self, node: ir.Expr) -> str:
        node = _flatten._literals(node, self.inner, self.local)
        return self._expr(node)

    def _expr(self, n: ir.Expr) -> str:  # noqa: C901 - one case per node type
        go = self._expr
        match n:
            case ir.RealLiteral(value=v) | ir.IntLiteral(value=v):
                return c_double(v) if v >= 0 else f"({c_double(v)})"
            case ir.BoolLiteral(value=v):
                return "1.0" if v else "0.0"
            case ir.Ref(name=name) if name in self.kinds and name not in self.sizes:
                return f"m_{name}"
            case ir.Ref(name=name):
                raise self.refuse(f"the reference to {name!r} here")
            case ir.Subscript(base=ir.Ref(name=name), indices=(index,)) if name in self.sizes:
                return (f"((int)({go(index)}) >= 1 && (int)({go(index)}) <= {self.sizes[name]} ? "
                        f"m_{name}[(int)({go(index)}) - 1] : NAN)")
            case ir.Unary(op="-", operand=o):
                return f"(-{go(o)})"
            case ir.Unary(op="+", operand=o):
                return go(o)
            case ir.Unary(op="not", operand=o):
                return f"(!{go(o)})"
            case ir.Binary(op="^", lhs=lhs, rhs=rhs):
                return f"pow({go(lhs)}, {go(rhs)})"
            case ir.Binary(op="*", lhs=ir.Ref(name=a), rhs=ir.Ref(name=b)) if a in self.sizes and b in self.sizes:
                return self._dot(a, b)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs) if op in BINARY_OPERATORS:
                return f"({go(lhs)} {BINARY_OPERATORS[op]} {go(rhs)})"
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return f"({go(c)} ? {go(t)} : {go(o)})"
            case ir.Call(name="size", args=(ir.Ref(name=name), ir.IntLiteral(value=1))) if name in self.sizes:
                return f"((double){self.sizes[name]})"
            case ir.Call(name="size", args=(ir.Ref(name=name),)) if name in self.sizes:
                return f"((double){self.sizes[name]})"
            case ir.Call(name=name, args=args) if name in TRANSPARENT_CALLS:
                return go(args[TRANSPARENT_CALLS[name]])
            case ir.Call(name=name, args=args) if name in C_FUNCTIONS:
                c_name, arity = C_FUNCTIONS[name]
                if len(args) != arity:
                    raise self.refuse(f"{name}() with {len(args)} arguments")
                return f"{c_name}({', '.join(go(a) for a in args)})"
            case ir.Call(name=name, args=args):
                callee = self.functions.function(name, self.inner)
                if callee is None:
                    raise self.refuse(f"the call of {name}()")
                if callee.element:
                    raise self.refuse(f"the call of {name}(), which returns a vector, in a function")
                return f"{callee.c_name}({', '.join(self.argument(a, array) for a, array in zip(args, callee.arrays))})"
        raise self.refuse(f"the expression {type(n).__name__}")

    def _dot(self, a: str, b: str) -> str:
        """``v * v`` of two vectors: their scalar product (sizes must agree, else NaN)."""
        if self.sizes[a] == self.sizes[b]:
            return f"hx_dot(m_{a}, m_{b}, {self.sizes[a]})"
        return f"({self.sizes[a]} == {self.sizes[b]} ? hx_dot(m_{a}, m_{b}, {self.sizes[a]}) : NAN)"

    def argument(self, node: ir.Expr, array: bool) -> str:
        if not array:
            return self._expr(node)
        if isinstance(node, ir.Ref) and node.name in self.sizes:
            return f"m_{node.name}, {self.sizes[node.name]}"
        if isinstance(node, ir.Array):
            return (f"(const double[]){{{', '.join(self._expr(e) for e in node.elements)}}}, "
                    f"{len(node.elements)}")
        raise self.refuse("this vector argument")
