"""The co-simulation system of a monolithic example, as an SSP System Structure Description.

A closed-loop example (``HexLow.Examples.*``) instantiates the blocks that are
also exported one by one (reference, disturbance, planner, controller, plant)
and wires them with ``connect(b.y, a.u)`` (or equations ``a.u = b.y``).  This module turns such a model into
the ``.ssd`` that wires the blocks' FMUs the same way and binds the parameter
values the example gives them, so that the co-simulation and the monolithic FMU
are the same case by construction:

* each sub-component becomes a component whose FMU is the exported class with
  exactly its variables (so a redeclared controller maps to the right FMU);
* each equation between an input of one sub-component and an output of another,
  and each ``connect()`` of an output to inputs, becomes a connection;
* each parameter whose value in the example differs from the FMU's default
  becomes a parameter binding.
"""

from __future__ import annotations

from pathlib import Path

from fmpy import read_model_description
from modelica import ir
from modelica.ir.flatten import flatten

from fmuexport.legacy.arrays import scalarize
from fmuexport.errors import ExportError
from fmuexport.legacy.frontend import class_of, experiment_of
from fmuexport.middle.causalization import parameter_values
from fmuexport.middle.model import FIXED_STEP, SOLVER_PARAMETERS
from fmuexport.legacy.library import load_files

__all__ = ["example_system"]


def _ref(node: ir.Expr) -> str | None:
    return node.name if isinstance(node, ir.Ref) else None


def example_system(paths: list[Path], example: str, fmus: dict[str, Path], name: str):
    """The :class:`sspsystem.system.System` of ``example``, with FMUs taken from ``fmus``
    (FMU name -> path); raises :class:`ExportError` when a sub-component has no FMU."""
    from sspsystem.system import Component, Connection, Connector, System

    program, _ = load_files([Path(p) for p in paths])
    flat = flatten(program, example)
    try:
        values = parameter_values(flat, example)
    except ExportError:
        values = {}  # a binding of array expressions (K = diagonal(...)*M): sizes are literals
    # array expressions in bindings element by element, as the exporter reads them
    values = parameter_values(scalarize(flat, values), example)
    experiment = experiment_of(class_of(program, example))
    prefixes: dict[str, set[str]] = {}
    for v in flat.variables:
        head, dot, rest = v.name.partition(".")
        if dot:
            prefixes.setdefault(head, set()).add(rest)

    descriptions = {n: read_model_description(str(p)) for n, p in fmus.items()}
    variables_of = {n: {v.name: v for v in md.modelVariables} for n, md in descriptions.items()}
    components: dict[str, Component] = {}
    for instance, names in prefixes.items():
        # the FMU whose variables are exactly this sub-component's (its own
        # internalStepSize aside) is the class it instantiates
        match = [n for n, vs in variables_of.items() if _own_names(vs) == names]
        if len(match) != 1:
            if not any(v.causality in ("input", "output") for v in flat.variables
                       if v.name.startswith(instance + ".")) and all(
                    n.count(".") == 0 for n in names):
                continue  # a parameter record of the example, not a block
            raise ExportError(f"{example}: sub-component {instance!r} matches "
                              f"{'no' if not match else 'more than one'} exported FMU ({', '.join(match)})")
        fmu = match[0]
        own = variables_of[fmu]
        parameters: dict[str, object] = {}
        for var_name, v in own.items():
            if v.causality != "parameter" or var_name in SOLVER_PARAMETERS:
                continue
            key = f"{instance}.{var_name.replace(',', ', ')}"
            if key not in values:
                continue
            value = values[key]
            default = float(v.start) if v.type == "Real" else (
                int(v.start) if v.type == "Integer" else v.start == "true")
            if v.type == "Boolean":
                value = bool(value)
            elif v.type == "Integer":
                value = int(value)
            if value != default:
                parameters[var_name] = value
        # Each block alone is not stiff (the stiff loop closes through the master, at its macro
        # step), so it steps with the fixed-step RK4, one substep per 1e-4 s macro step (the
        # monolithic example's closed loop needs the adaptive integrator): Case 2 takes 2.3x less
        # CPU than with the TR-BDF2 and its Jacobian, and z agrees with it to 6 digits
        if FIXED_STEP in own:
            parameters[FIXED_STEP] = True
        components[instance] = Component(instance, Path(fmus[fmu]), {}, parameters)

    connections = []
    for output, end in _signals(flat, components, variables_of, fmus, example):
        connections.append(Connection(output[0], output[1].name, end[0], end[1].name))
        for instance, var in (output, end):
            components[instance].connectors[var.name] = Connector(
                var.name, var.causality, var.type, var.unit or "")
    return System(name, components, connections, start_time=experiment.start_time,
                  stop_time=experiment.stop_time)


def _signals(flat, components, variables_of, fmus, example):
    """Each connection of the example: (the output of a sub-component, an input it drives), in
    the order in which the inputs are first named by the equations.

    An equation ``a.u = b.y`` joins two variables; a ``connect()`` of one output to several
    inputs is flattened into a chain of such equations (``plant.z = planner.z``,
    ``planner.z = ctrl.z``: input to input), so the variables joined directly or through
    others form one set, whose one output drives every input in it."""
    parent: dict[tuple[str, str], tuple[str, str]] = {}
    seen: dict[tuple[str, str], int] = {}  # member -> index of the first equation naming it
    variables: dict[tuple[str, str], object] = {}

    def root(key):
        while parent[key] != key:
            parent[key] = parent[parent[key]]
            key = parent[key]
        return key

    for index, equation in enumerate(flat.equations):
        ends = []
        for node in (equation.lhs, equation.rhs):
            name = _ref(node)
            instance, _, rest = (name or "").partition(".")
            if instance not in components:
                break
            var = variables_of[_fmu_name(components[instance], fmus)].get(rest.replace(", ", ","))
            if var is None or var.causality not in ("input", "output"):
                break
            ends.append((instance, rest))
            variables[(instance, rest)] = var
        if len(ends) != 2 or ends[0][0] == ends[1][0]:
            continue
        for key in ends:
            parent.setdefault(key, key)
            seen.setdefault(key, index)
        parent[root(ends[0])] = root(ends[1])

    sets: dict[tuple[str, str], list[tuple[str, str]]] = {}
    for key in sorted(parent, key=seen.__getitem__):
        sets.setdefault(root(key), []).append(key)
    found = []
    for members in sets.values():
        outputs = [k for k in members if variables[k].causality == "output"]
        if len(outputs) > 1:
            raise ExportError(f"{example}: the outputs {', '.join('.'.join(k) for k in outputs)} are joined "
                              "(directly or through inputs): a signal has one output")
        # a set of inputs alone is driven by the example itself, not by a block
        found += [(seen[k], (outputs[0][0], variables[outputs[0]]), (k[0], variables[k]))
                  for k in members if outputs and variables[k].causality == "input"]
    return [(output, end) for _, output, end in sorted(found, key=lambda f: f[0])]


def _own_names(variables: dict) -> set[str]:
    """An FMU's variables as the flat model names them: without the generated
    derivative variables and the CS solver's parameters."""
    return {k.replace(",", ", ") for k, v in variables.items()
            if k not in SOLVER_PARAMETERS and not (v.derivative is not None and k.startswith("der_"))}


def _fmu_name(component, fmus: dict[str, Path]) -> str:
    for n, p in fmus.items():
        if Path(p) == component.source:
            return n
    raise KeyError(component.source)
