"""The co-simulation system of a monolithic example, as an SSP System Structure Description.

A closed-loop example (``HexLow.Examples.*``) instantiates the blocks that are
also exported one by one (reference, disturbance, planner, controller, plant)
and wires them with equations ``a.u = b.y``.  This module turns such a model into
the ``.ssd`` that wires the blocks' FMUs the same way and binds the parameter
values the example gives them, so that the co-simulation and the monolithic FMU
are the same case by construction:

* each sub-component becomes a component whose FMU is the exported class with
  exactly its variables (so a redeclared controller maps to the right FMU);
* each equation between an input of one sub-component and an output of another
  becomes a connection;
* each parameter whose value in the example differs from the FMU's default
  becomes a parameter binding.
"""

from __future__ import annotations

from pathlib import Path

from fmpy import read_model_description
from modelica import ir
from modelica.ir.flatten import flatten

from fmuexport.frontend import (FIXED_STEP, SOLVER_PARAMETERS, ExportError, class_of, experiment_of,
                                parameter_values)
from fmuexport.library import load_files

__all__ = ["example_system"]


def _ref(node: ir.Expr) -> str | None:
    return node.name if isinstance(node, ir.Ref) else None


def example_system(paths: list[Path], example: str, fmus: dict[str, Path], name: str):
    """The :class:`sspsystem.system.System` of ``example``, with FMUs taken from ``fmus``
    (FMU name -> path); raises :class:`ExportError` when a sub-component has no FMU."""
    from sspsystem.system import Component, Connection, Connector, System

    program, _ = load_files([Path(p) for p in paths])
    flat = flatten(program, example)
    values = parameter_values(flat, example)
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
    for equation in flat.equations:
        a, b = _ref(equation.lhs), _ref(equation.rhs)
        if a is None or b is None:
            continue
        ia, _, va = a.partition(".")
        ib, _, vb = b.partition(".")
        if ia not in components or ib not in components or ia == ib:
            continue
        fa = variables_of[_fmu_name(components[ia], fmus)].get(va.replace(", ", ","))
        fb = variables_of[_fmu_name(components[ib], fmus)].get(vb.replace(", ", ","))
        if fa is None or fb is None:
            continue
        if fa.causality == "input" and fb.causality == "output":
            start, end = (ib, fb), (ia, fa)
        elif fa.causality == "output" and fb.causality == "input":
            start, end = (ia, fa), (ib, fb)
        else:
            continue
        connections.append(Connection(start[0], start[1].name, end[0], end[1].name))
        for instance, var in (start, end):
            components[instance].connectors[var.name] = Connector(
                var.name, var.causality, var.type, var.unit or "")
    return System(name, components, connections, start_time=experiment.start_time,
                  stop_time=experiment.stop_time)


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
