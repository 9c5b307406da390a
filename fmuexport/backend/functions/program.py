"""Every function a model calls, compiled once: C names, prototypes, definitions, and what
their external declarations need (Include code, include and library directories, libraries).

Only the functions the generated code reaches are compiled (a function of
``Model.flat_functions`` that no equation calls any more costs nothing, and cannot be refused).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from fmuexport import flat
from fmuexport.backend.functions.cfunction import CompiledFunction, FunctionCompiler, signature_of
from fmuexport.backend.functions.expressions import FunctionError, Signature
from fmuexport.backend.functions.libraries import resolve_includes

__all__ = ["ExternalNeeds", "FunctionProgram"]

#: the warnings a user's Include code may give without failing the build (-Werror is for generated code)
_LENIENT = ("pedantic", "unused-function", "unused-parameter", "unused-variable", "unused-but-set-variable",
            "sign-compare", "missing-field-initializers", "implicit-fallthrough", "unused-value")


@dataclass
class ExternalNeeds:
    """What the compiled external functions need, in the order first met: the Include code
    (each text once), the include directories, the libraries with the directories they may be
    found in, and which function asked for each (for messages)."""

    includes: list[str] = field(default_factory=list)
    include_directories: list[str] = field(default_factory=list)
    libraries: list[tuple[str, tuple[str, ...], tuple[str, ...], str]] = field(default_factory=list)
    # (library, library directories, include directories, the function that names it)


class FunctionProgram:
    """The compiled functions of one model (``functions`` is ``Model.flat_functions``)."""

    def __init__(self, functions: dict[str, flat.Function], object_types: tuple[str, ...] = ()) -> None:
        self.functions = functions
        # the external object classes: of the model's objects, and each class with a constructor
        self.object_classes = frozenset(object_types) | frozenset(
            n.rsplit(".", 1)[0] for n in functions if n.endswith(".constructor"))
        self.c_names: dict[str, str] = {}
        taken: set[str] = set()
        for name in functions:
            base = "hx_f_" + re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", name)).strip("_")
            c, n = base, 1
            while c in taken:
                n += 1
                c = f"{base}_{n}"
            taken.add(c)
            self.c_names[name] = c
        self.signatures: dict[str, Signature] = {}
        self.used: set[str] = set()          # called from the model's code
        self.compiled: dict[str, CompiledFunction] = {}

    def signature(self, name: str) -> Signature | None:
        """The signature of function ``name``, None if it names none."""
        fn = self.functions.get(name)
        if fn is None:
            return None
        if name not in self.signatures:
            self.signatures[name] = signature_of(fn, self.c_names[name], self.object_classes)
        return self.signatures[name]

    def use(self, name: str) -> Signature:
        """``name`` is called from the model: its signature (compiled with what it calls later)."""
        sig = self.signature(name)
        if sig is None:
            raise FunctionError(f"no function {name}")
        self.used.add(name)
        return sig

    def compile(self) -> list[CompiledFunction]:
        """The used functions and everything they call, compiled (callers of each other in any
        order: every prototype comes first)."""
        pending = sorted(self.used)
        while pending:
            name = pending.pop()
            if name in self.compiled:
                continue
            fn = self.functions[name]
            compiled = FunctionCompiler(fn, self.c_names[name], self.signature, self.object_classes).compile()
            self.compiled[name] = compiled
            pending.extend(sorted(compiled.calls - set(self.compiled)))
        return [self.compiled[n] for n in sorted(self.compiled)]

    @property
    def terminates(self) -> bool:
        """Whether a compiled function may call terminate() (after :meth:`compile`)."""
        def found(statements) -> bool:
            for st in statements:
                if isinstance(st, flat.Terminate) or (isinstance(st, flat.CallStatement)
                                                      and st.call.name == "terminate"):
                    return True
                if isinstance(st, flat.If) and (any(found(b) for _, b in st.branches) or found(st.otherwise)):
                    return True
                if isinstance(st, (flat.For, flat.While)) and found(st.body):
                    return True
            return False
        return any(found(self.functions[n].body) for n in self.compiled)

    def needs(self) -> ExternalNeeds:
        """What the compiled external functions need (after :meth:`compile`)."""
        needs = ExternalNeeds()
        for name in sorted(self.compiled):
            ext = self.functions[name].external
            if ext is None or ext.language != "C":
                continue
            for text in ext.include:
                if text not in needs.includes:
                    needs.includes.append(text)
            for d in ext.include_directories:
                if d not in needs.include_directories:
                    needs.include_directories.append(d)
            for library in ext.libraries:
                if library not in [entry[0] for entry in needs.libraries]:
                    needs.libraries.append((library, tuple(ext.library_directories),
                                            tuple(ext.include_directories), name))
        return needs

    def c_code(self) -> list[str]:
        """The Include code, prototypes of external C functions no Include declares, the
        prototypes and the definitions of the compiled functions."""
        compiled = self.compile()
        if not compiled:
            return []
        needs = self.needs()
        lines = ["/* ---- compiled Modelica functions (fmuexport.backend.functions) ---- */",
                 "#if defined(__GNUC__)   /* a function no equation reaches any more costs a warning, not an error */",
                 "#define HX_FUNCTION static __attribute__((unused))",
                 "#else",
                 "#define HX_FUNCTION static",
                 "#endif"]
        if needs.includes:
            # their quoted includes lead to the copies in sources/extern/ (libraries.CopiedTree); a
            # user's code is not held to this file's warnings
            texts, _ = resolve_includes(needs.includes, needs.include_directories)
            lines += ["/* the Include annotations of external functions */", "#if defined(__GNUC__)",
                      "#pragma GCC diagnostic push",
                      *(f'#pragma GCC diagnostic ignored "-W{w}"' for w in _LENIENT), "#endif"]
            for text in texts:
                lines += text.splitlines()
            lines += ["#if defined(__GNUC__)", "#pragma GCC diagnostic pop", "#endif"]
        declared: set[str] = set()
        for c in compiled:
            fn = self.functions[c.signature.name]
            if fn.external is not None and fn.external.language == "C" and not fn.external.include:
                proto = FunctionCompiler(fn, c.signature.c_name, self.signature,
                                         self.object_classes).external_prototype()
                if proto and fn.external.function not in declared:
                    declared.add(fn.external.function)
                    lines.append(f"/* {fn.name}: external \"C\" without an Include (MLS 12.9.1 types) */")
                    lines.append(proto)
        lines += [c.prototype for c in compiled]
        lines.append("")
        for c in compiled:
            lines += c.definition
        return lines
