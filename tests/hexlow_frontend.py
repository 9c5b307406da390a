"""Front-end helpers for the HexLow block tests: wrap a block, evaluate it, integrate it.

Only the ``modelica`` front end is needed (parse -> flatten -> causalize -> emit). A block's
inputs are bound by equations in a generated wrapper model, so the block's own equations are
evaluated exactly as the exporter will see them. The helpers return plain dictionaries and
NumPy arrays so that they can be reused unchanged by FMU-level tests.
"""

from __future__ import annotations

import functools
import itertools
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "modelica" / "HexLow"
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fmuexport.legacy.library import load_library  # noqa: E402
from modelica import ir  # noqa: E402
from modelica.ir.causalize import causalize  # noqa: E402
from modelica.ir.flatten import flatten  # noqa: E402
from modelica.lang import parse  # noqa: E402
from modelica.sim import build  # noqa: E402

__all__ = [
    "LIBRARY",
    "all_classes",
    "evaluate",
    "events",
    "expressions",
    "implicit_blocks",
    "inputs_of",
    "library",
    "rk4",
    "system_of",
    "wrap",
]

_counter = itertools.count()


@functools.lru_cache(maxsize=1)
def library() -> ir.Program:
    """The whole HexLow library as one program (parsed once per session)."""
    return load_library(LIBRARY)


def all_classes() -> list[tuple[str, str]]:
    """(qualified name, restriction) of every class in the library, packages excluded."""
    out: list[tuple[str, str]] = []

    def walk(cls: ir.Class, prefix: str) -> None:
        name = f"{prefix}.{cls.name}" if prefix else cls.name
        kind = getattr(cls, "restriction", None) or getattr(cls, "kind", "")
        kind = str(kind)
        if "package" not in kind:
            out.append((name, kind))
        for sub in cls.classes:
            walk(sub, name)

    for cls in library().classes:
        walk(cls, "")
    return out


def _causalize(flat):
    """Causalize as the exporter does: the array expressions written element by element (the
    front end's simulator has no ``diagonal``), and what when clauses assign is discrete (known)."""
    from fmuexport.legacy.arrays import scalarize  # noqa: PLC0415
    from fmuexport.errors import ExportError
    from fmuexport.middle.causalization import discrete_when_targets as _discrete_when_targets, parameter_values  # noqa: PLC0415

    try:
        values = parameter_values(flat, flat.name)
    except ExportError:
        values = {}  # sizes are literals then, as in fmuexport.legacy.frontend.read_model
    return causalize(_discrete_when_targets(scalarize(flat, values), flat.name))


def system_of(name: str):
    """Flatten and causalize one class of the library."""
    return _causalize(flatten(library(), name))


def implicit_blocks(system) -> list:
    """Blocks that are not explicit assignments (must be empty for the exporter)."""
    return [b for b in system.modes[0].blocks if b.assignment is None or b.torn]


def wrap(block: str, inputs: dict[str, str] | None = None, modifiers: str = "",
         extra: str = "", equations: str = ""):
    """A causalized model that instantiates ``block`` as ``b`` and binds its inputs.

    ``inputs`` maps input names to Modelica expressions (they may use ``time``);
    ``modifiers`` is the text inside ``b(...)``; ``extra`` adds declarations and ``equations``
    equations to the wrapper. A time-varying input that feeds long expression chains is best
    made a state of the wrapper (a leaf), because the front end substitutes input expressions
    into every use and nested if-expressions then grow exponentially.
    """
    name = f"Wrap{next(_counter)}"
    bound = dict.fromkeys(inputs_of(block), "0")
    bound.update(inputs or {})
    inputs = bound
    mods = f"({modifiers})" if modifiers else ""
    eqs = "\n".join(f"  b.{k} = {v};" for k, v in (inputs or {}).items())
    source = f"model {name}\n  {block} b{mods};\n{extra}\nequation\n{eqs}\n{equations}\nend {name};\n"
    program = library()
    extra_classes = parse(source, f"<{name}>").classes
    merged = ir.Program(tuple(program.classes) + tuple(extra_classes))
    return _causalize(flatten(merged, name))


@functools.cache
def inputs_of(block: str) -> tuple[str, ...]:
    """Names of the top-level inputs of ``block``."""
    flat = flatten(library(), block)
    return tuple(v.name for v in flat.variables if v.causality == "input")


def _kernel(system):
    return build(system, observed_jacobian=False)


def evaluate(system, t: float = 0.0) -> dict[str, float]:
    """Every variable of ``system`` at time ``t`` with the states at their start values."""
    k = _kernel(system)
    p, y, w = k.start(t)
    out = np.zeros(len(k.code.observed))
    k.observe(t, y, p, w, out)
    return {n: float(v) for n, v in zip(k.code.observed, out)}


def rk4(system, stop: float, h: float, names: list[str] | None = None, every: int = 1,
        start: float = 0.0):
    """Fixed-step classical Runge-Kutta; returns (time, {name: array}).

    Compiled through the front end's C dialect (``hexlow_fastsim``), which emits only the
    right-hand side: the Python kernel also differentiates the model, and for a block with
    time-varying inputs that costs minutes. Time is ``start + n*h``. ``names`` selects the
    recorded variables (all when None), sampled every ``every`` steps.
    """
    from hexlow_fastsim import FastModel  # noqa: PLC0415

    t, data = FastModel(system).run(stop, h, every=every, start=start)
    names = list(data) if names is None else names
    return t, {n: data[n] for n in names}


def expressions(values: dict[str, str]) -> dict[str, float]:
    """Evaluate Modelica expressions (which may call HexLow functions) at t = 0."""
    name = f"Expr{next(_counter)}"
    decl = "\n".join(f"  Real {k};" for k in values)
    eqs = "\n".join(f"  {k} = {v};" for k, v in values.items())
    source = f"model {name}\n{decl}\nequation\n{eqs}\nend {name};\n"
    merged = ir.Program(tuple(library().classes) + tuple(parse(source, f"<{name}>").classes))
    out = evaluate(causalize(flatten(merged, name)))
    return {k: out[k] for k in values}


def events(system) -> int:
    """Number of zero-crossing indicators the front end would watch (0 for an event-free model)."""
    from modelica.sim.emit import Emitter  # noqa: PLC0415

    return len(Emitter(system).events())
