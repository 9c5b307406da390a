"""The FMI 3.0 variables of a :class:`~fmuexport.middle.model.Model`.

FMI 3.0 numbers value references across all types (FMI 2.0: per type) and has array
variables.  The Model is scalarized (``A[1, 2]``, ``x[3]``); here its scalars become FMI 3.0
variables:

- value reference 0 is the independent variable ``time`` (FMI 3.0 requires one);
- the scalars of one Modelica array, ``name[i, j, ...]``, become one array variable ``name``
  with a ``<Dimension>`` per index when they are the complete set ``1..n`` in every dimension and
  agree in everything FMI 3.0 says once for an array (type, causality, variability, initial,
  unit, display unit, bounds, description, enumeration type).  Continuous states and their
  derivatives stay scalars, named as in FMI 2.0: the state vector is then ordered as in the
  FMI 2.0 FMU (one ``<ContinuousStateDerivative>`` per state), which FMI 3.0 allows (2.4.9:
  states "not statically associated with a variable" may be dummies such as ``x[4]``) and which
  importers that count ``<ContinuousStateDerivative>`` elements rather than array elements
  (fmusim 0.0.39) run.  An incomplete set, or one whose elements differ, stays scalar too;
- Modelica Real, Integer, Boolean and enumeration types become Float64, Int32, Boolean and
  Enumeration (whose values FMI 3.0 gets and sets as Int64);
- each event indicator is a local Float64 ``_eventIndicator[k]`` (FMI 3.0 lists event
  indicators as variables in ``<EventIndicator>``);
- each ``sample(start, interval)`` is an input clock ``_clock[j]``, time-based and periodic,
  whose interval and first tick the importer reads with ``fmi3GetIntervalDecimal`` and
  ``fmi3GetShiftDecimal`` (``intervalVariability="fixed"``: they depend on parameters and on
  the start time).

:func:`layout` also computes the dependencies of ``<ModelStructure>`` in FMI 3.0's terms, whose
knowns include the parameters and the independent variable.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from modelica import ir
from modelica.ir.rewrite import names

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, c_identifier_map, event_texts
from fmuexport.errors import ExportError
from fmuexport.middle.model import Enumeration, Model, Variable, expression_nodes, solved_by

__all__ = ["FMI3_TYPES", "Layout", "Variable3", "layout"]

#: Modelica base type -> FMI 3.0 type (an Integer of an enumeration type is an Enumeration)
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
_TYPE_ORDER = {"Real": 0, "Integer": 1, "Boolean": 2}
_ELEMENT = re.compile(r"^(?P<base>.+)\[(?P<indices>[0-9]+(?:, [0-9]+)*)\]$")


@dataclass
class Variable3:
    """One FMI 3.0 variable: a scalar or an array of the Model's scalars, or one the FMI 3.0
    FMU adds (``kind``: ``"time"``, ``"indicator"``, ``"clock"``)."""

    name: str
    type: str  # Float64 Int32 Boolean Enumeration Clock
    vr: int
    causality: str
    variability: str
    initial: str | None = None
    description: str = ""
    unit: str = ""
    display_unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    nominal: float | None = None
    enumeration: Enumeration | None = None
    elements: tuple[Variable, ...] = ()  # the Model's scalars, in row-major order
    dims: tuple[int, ...] = ()           # () for a scalar
    kind: str = "model"
    index: int = -1                      # the event indicator's or the sample's slot
    derivative: int | None = None        # the value reference of the state, for a derivative
    reinit: bool = False                 # a state that a reinit() changes

    @property
    def starts(self) -> list[float] | None:
        """The start value of each element, or None when the variable has none to declare."""
        if self.kind != "model" or self.initial == "calculated":
            return None
        values = [e.start for e in self.elements]
        return None if any(v is None for v in values) else values


@dataclass
class Layout:
    """The FMI 3.0 variables of a model, by value reference, and how to find each scalar."""

    variables: list[Variable3]
    #: a Model name -> (its FMI 3.0 variable, its position among that variable's elements)
    element_of: dict[str, tuple[Variable3, int]] = field(default_factory=dict)
    #: the Model's arrays left as scalars, each with the reason
    scalar_arrays: dict[str, str] = field(default_factory=dict)
    #: the Model's scalars, what FMI 3.0 variables each depends on in continuous time (Output,
    #: ContinuousStateDerivative) and during initialization (InitialUnknown; None: on every known)
    running: dict[str, set[int]] = field(default_factory=dict)
    starting: dict[str, set[int] | None] = field(default_factory=dict)

    @property
    def model_variables(self) -> list[Variable3]:
        return [v for v in self.variables if v.kind == "model"]

    def of_kind(self, kind: str) -> list[Variable3]:
        return [v for v in self.variables if v.kind == kind]


def _index(name: str) -> tuple[str, tuple[int, ...]] | None:
    match = _ELEMENT.match(name)
    if match is None:
        return None
    return match.group("base"), tuple(int(i) for i in match.group("indices").split(", "))


def _same(a: Variable, b: Variable) -> bool:
    return (a.type, a.causality, a.variability, a.initial, a.unit, a.display_unit, a.minimum,
            a.maximum, a.nominal, a.description, a.enumeration) == (
        b.type, b.causality, b.variability, b.initial, b.unit, b.display_unit, b.minimum,
        b.maximum, b.nominal, b.description, b.enumeration)


def _arrays(model: Model, ordered: list[Variable]) -> tuple[dict[str, tuple[str, tuple[int, ...]]],
                                                            dict[str, str]]:
    """Which scalars make up a whole array: ``{scalar name: (array name, dims)}``, and the arrays
    kept scalar with the reason."""
    states = set(model.states)
    groups: dict[str, list[tuple[tuple[int, ...], Variable]]] = {}
    for v in ordered:
        parsed = _index(v.name)
        if parsed is not None:
            groups.setdefault(parsed[0], []).append((parsed[1], v))
    taken = {v.name for v in model.variables}
    members: dict[str, tuple[str, tuple[int, ...]]] = {}
    kept: dict[str, str] = {}
    for base, entries in groups.items():
        rank = {len(indices) for indices, _ in entries}
        first = entries[0][1]
        if len(rank) != 1:
            kept[base] = "its elements have different numbers of subscripts"
            continue
        dims = tuple(max(indices[k] for indices, _ in entries) for k in range(rank.pop()))
        complete = {indices for indices, _ in entries} == set(_all_indices(dims))
        if any(v.name in states or v.derivative_of is not None for _, v in entries):
            kept[base] = "continuous states and their derivatives stay scalars (see the module)"
        elif not complete or len(entries) != math.prod(dims):
            kept[base] = "not every element 1..n is a variable of the FMU (some are eliminated or " \
                         "computed as aliases)"
        elif not all(_same(first, v) for _, v in entries):
            kept[base] = "its elements differ in an attribute FMI 3.0 declares once per array"
        elif base.replace(", ", ",") in taken or base in taken:
            kept[base] = "a scalar variable has the array's name"
        else:
            for _, v in entries:
                members[v.name] = (base, dims)
    return members, kept


def _all_indices(dims: tuple[int, ...]):
    if not dims:
        yield ()
        return
    for i in range(1, dims[0] + 1):
        for rest in _all_indices(dims[1:]):
            yield (i, *rest)


def _reinit_targets(model: Model) -> set[str]:
    return {target for clause in model.whens for branch in clause.branches
            for kind, target, _ in branch.statements if kind == "reinit"}


def _refuse_unclocked_samples(model: Model) -> None:
    """``sample()`` becomes a clock, active in one event iteration pass of its tick: outside a
    when condition (``b = sample(0, 1)``) its value would be read as a Boolean variable, which
    FMI 3.0 clocks do not provide; refused rather than given another meaning."""
    def calls(expression):
        return any(isinstance(n, ir.Call) and n.name == "sample" for n in expression_nodes(expression))

    places = [("an equation", a.expression) for a in (*model.parameter_code, *model.equations)]
    places += [("an assertion", a.condition) for a in model.assertions]
    places += [("a when clause's statement", value) for clause in model.whens
               for branch in clause.branches for _, _, value in branch.statements]
    for where, expression in places:
        if calls(expression):
            raise ExportError(f"{model.origin}: sample() in {where}: the FMI 3.0 export makes each "
                              "sample() a clock, which only a when condition can read (use "
                              "--fmi-version 2, where sample() is a time event)")


def _c_text_as_modelica(model: Model, text: str) -> str:
    """``R(vr_T)`` in a generated C expression written as the variable's name, ``T``."""
    names_of = {ident: name for name, ident in c_identifier_map(model).items()}
    return re.sub(r"\b(?:PRE_)?[RIB]\((vr_\w+)\)", lambda m: names_of.get(m.group(1), m.group(0)), text)


def _dependencies(model: Model, knowns: set[str], code) -> dict[str, set[str]]:
    deps: dict[str, set[str]] = {}
    for a in code:
        found: set[str] = set()
        for n in names(a.expression):
            if n in knowns:
                found.add(n)
            elif n in deps:
                found |= deps[n]
        for target in solved_by(a):
            if target not in knowns:
                deps[target] = found
    return deps


def layout(model: Model, options: CodegenOptions = DEFAULT_OPTIONS) -> Layout:
    """The FMI 3.0 variables of ``model`` (refusing what the FMI 3.0 export does not support)."""
    _refuse_unclocked_samples(model)
    ordered = sorted(model.variables, key=lambda v: (_TYPE_ORDER[v.type], v.vr))
    members, kept = _arrays(model, ordered)
    reinit = _reinit_targets(model)
    variables = [Variable3("time", "Float64", 0, "independent", "continuous",
                           description="Simulation time", unit="s", kind="time")]
    result = Layout(variables, scalar_arrays=kept)
    arrays: dict[str, Variable3] = {}
    for v in ordered:
        if v.name in members:
            base, dims = members[v.name]
            if base in arrays:
                continue
            elements = sorted((w for w in ordered if members.get(w.name, ("",))[0] == base),
                              key=lambda w: _index(w.name)[1])
            name = base.replace(", ", ",")
        else:
            elements, dims, name = [v], (), v.fmi_name
        first = elements[0]
        variable = Variable3(
            name=name, type="Enumeration" if first.enumeration else FMI3_TYPES[first.type],
            vr=len(variables), causality=first.causality, variability=first.variability,
            initial=first.initial, description=first.description, unit=first.unit,
            display_unit=first.display_unit, minimum=first.minimum, maximum=first.maximum,
            nominal=first.nominal, enumeration=first.enumeration, elements=tuple(elements), dims=dims,
            reinit=first.name in reinit)
        if dims:
            arrays[base] = variable
        variables.append(variable)
        for k, e in enumerate(elements):
            result.element_of[e.name] = (variable, k)
    for v in variables:  # the state's value reference, now that every one is known
        if v.kind == "model" and v.elements[0].derivative_of is not None:
            v.derivative = result.element_of[v.elements[0].derivative_of][0].vr
    texts = event_texts(model, options)
    for k, text in enumerate(texts["indicators"]):
        variables.append(Variable3(
            f"_eventIndicator[{k + 1}]", "Float64", len(variables), "local", "continuous",
            initial="calculated", kind="indicator", index=k,
            description=f"event indicator of {_c_text_as_modelica(model, text)} (> 0 where it "
                        f"holds)"))
    for j, (start, interval) in enumerate(texts["samples"]):
        variables.append(Variable3(
            f"_clock[{j + 1}]", "Clock", len(variables), "input", "discrete", kind="clock", index=j,
            description=f"sample({_c_text_as_modelica(model, start)}, "
                        f"{_c_text_as_modelica(model, interval)})"))
    _structure(model, result)
    return result


def _structure(model: Model, result: Layout) -> None:
    """Dependencies for ``<ModelStructure>``, from the sorted code, in FMI 3.0 variables."""
    vr = {name: v.vr for name, (v, _) in result.element_of.items()}
    vr["time"] = 0
    when_assigned = {target for clause in model.whens for branch in clause.branches
                     for kind, target, _ in branch.statements if kind == "assign"}
    # continuous time and communication points: inputs, states (continuous and discrete),
    # parameters and the independent variable
    knowns = ({"time"} | set(model.states) | when_assigned
              | {v.name for v in model.variables if v.causality in ("input", "parameter")})
    running = _dependencies(model, knowns, [*model.parameter_code, *model.equations])
    for name in vr:
        if name != "time":
            result.running[name] = {vr[n] for n in running.get(name, {name} & knowns)}
    # initialization: inputs, variables with initial="exact", the independent variable; with an
    # initialization system or when clauses active at initialization, every known (no list)
    at_start = any(isinstance(n, ir.Call) and n.name == "initial"
                   for clause in model.whens for branch in clause.branches
                   for n in expression_nodes(branch.condition))
    if model.initial.unknowns or at_start:
        result.starting = {name: None for name in vr if name != "time"}
        return
    knowns = {"time"} | {v.name for v in model.variables
                         if v.causality == "input" or v.initial == "exact"}
    starting = _dependencies(model, knowns, [*model.parameter_code, *model.equations])
    for name in vr:
        if name != "time":
            result.starting[name] = {vr[n] for n in starting.get(name, {name} & knowns)}
