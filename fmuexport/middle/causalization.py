"""From the front end's flat model to the model the back end generates code for.

``modelica.ir.causalize`` arranges the flat equations into a computation (alias elimination,
index reduction, matching, BLT sorting, tearing; with this package's alias elimination,
:mod:`fmuexport.middle.alias_elimination`); :mod:`fmuexport.middle.state_selection` chooses which
state set an index-reduced model integrates.  This module reads the result into
:class:`~fmuexport.middle.model.Model`: every variable with its FMI causality, variability,
initial, start, unit and bounds; the sorted assignments; the when-clauses; the initialization
system; and what the FMI ``ModelStructure`` needs.  Whatever the back end cannot generate is
refused here, with the file and line where the front end knows them.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from modelica import ir
from modelica.ir import causalize as _causalize_module
from modelica.ir.causalize import CausalizationError, causalize
from modelica.ir.evaluate import EvaluationError, evaluate
from modelica.ir.flat import FlatModel
from modelica.ir.system import System
from modelica.ir.rewrite import names
from modelica.lang.unparse import unparse_expr

from fmuexport.errors import ExportError
from fmuexport.flat import FlatClass
from fmuexport.middle import alias_elimination, state_selection
from fmuexport.middle.evaluated import fix_parameters
from fmuexport.middle.expressions import reads as current_reads
from fmuexport.middle.function_calls import hide_arrays, opaque_names, restore_arrays
from fmuexport.middle.initialization import causal_initialization, computed_reads, impure_calls, impure_functions
from fmuexport.middle.pipeline import causalize_class
from fmuexport.middle.model import (FIXED_STEP, INTERNAL_STEP, SOLVER_PARAMETERS, Assertion, Assignment, Enumeration,
                                    Experiment, InitialBlock, Initialization, Loop, Model, Variable, WhenBranch,
                                    WhenClause, expression_nodes, solved_by, variables_in)

__all__ = ["CausalizationError", "ClassInfo", "causalize", "discrete_when_targets", "experiment_from", "literal_value",
           "model_of", "parameter_values", "read_system"]

_RESERVED = SOLVER_PARAMETERS

_RELATIONS = {"<", "<=", ">", ">="}


@dataclass(frozen=True)
class ClassInfo:
    """What the middle needs of the exported class besides its equations: its description,
    its experiment, whether its Co-Simulation integrates fixed-step by default, and the
    ``displayUnit`` of its variables (by flat name, where one is declared)."""

    description: str = ""
    experiment: Experiment = Experiment()
    fixed_step: bool = False
    display_units: Mapping[str, str] = field(default_factory=dict)


_PIECEWISE_CALLS = {"sign", "floor", "ceil", "integer", "div", "mod", "rem", "pre", "edge", "change",
                    "sample", "initial"}


def _piecewise(node: ir.Expr) -> bool:
    """Whether ``node`` holds a relation, an if-expression or another function that is
    constant piecewise: symbolically its derivative is 0, though its value moves."""
    return any(isinstance(n, ir.IfExpr)
               or (isinstance(n, ir.Binary) and n.op in _RELATIONS | {"==", "<>"})
               or (isinstance(n, ir.Call) and n.name in _PIECEWISE_CALLS)
               for n in expression_nodes(node))


_front_end_affine = _causalize_module._affine


def _affine_guarded(work, equation):
    """The front end's affine reading, refused where it would be wrong.

    ``modelica`` 0.0.205 reads ``y = if h > 0.5 then 1 else 2`` as affine in ``y`` alone
    (the derivative in ``h`` is 0) and then substitutes h = 0 into the offset, so ``y``
    becomes a constant: a silent wrong answer.  An equation whose residual is piecewise
    in an unknown that the reading drops is left to causalization proper instead.
    """
    found = _front_end_affine(work, equation)
    if found is None:
        return None
    expression = _causalize_module.residual(equation)
    appearing = {n for n in names(expression) if work.is_unknown(n)}
    if appearing - set(found.unknowns) and _piecewise(expression):
        return None
    return found


_causalize_module._affine = _affine_guarded
alias_elimination.install()


# --------------------------------------------------------------------------------------
# helpers


def _where(span: ir.Span | None, fallback: str) -> str:
    return f"{span.file}:{span.line}" if span is not None else fallback


def literal_value(node: ir.Expr | None) -> float | None:
    """The number a literal (or a signed literal) stands for, else None."""
    match node:
        case ir.RealLiteral(value=v) | ir.IntLiteral(value=v):
            return float(v)
        case ir.BoolLiteral(value=v):
            return 1.0 if v else 0.0
        case ir.Unary(op="-", operand=inner):
            value = literal_value(inner)
            return None if value is None else -value
        case ir.Unary(op="+", operand=inner):
            return literal_value(inner)
    return None


def _constant_value(node: ir.Expr | None) -> float | None:
    """The number a binding of literals and constants stands for (``0.02*pi``, ``2/3``,
    ``sqrt(3)/2``: the flattener has put in the constants' values), else None: a binding that
    names no variable is a settable parameter with that start value, not a calculated one."""
    if node is None:
        return None
    value = literal_value(node)
    if value is not None:
        return value
    if any(True for _ in names(node)):
        return None
    try:
        value = evaluate(node, {})
    except (EvaluationError, TypeError, ValueError, ZeroDivisionError, OverflowError):
        return None  # a user function, or not a number: left to the generated code
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    if isinstance(value, (int, float)) and math.isfinite(value):
        return float(value)
    return None


def _number(value: object, what: str) -> float:
    if isinstance(value, bool):
        return 1.0 if value else 0.0
    if isinstance(value, (int, float)):
        return float(value)
    raise ExportError(f"{what}: expected a number, got {value!r}")



def _parameter_order(variables, where: str, known: frozenset[str] = frozenset()) -> tuple[list[str], list[str]]:
    """Independent parameters and, in dependency order, the calculated ones; ``known`` names
    parameters that are not variables (external objects)."""
    params = [v for v in variables if v.is_constant]
    names_ = {v.name for v in params}
    independent: list[str] = []
    pending: dict[str, set[str]] = {}
    for v in params:
        if v.binding is None or _constant_value(v.binding) is not None:
            independent.append(v.name)
            continue
        used = set(names(v.binding))
        bad = used - names_ - {"time"} - known  # an external object is a parameter the FMU makes
        if bad:
            raise ExportError(
                f"{_where(getattr(v.binding, 'span', None), where)}: parameter {v.name!r} "
                f"is bound to non-parameter {sorted(bad)[0]!r}"
            )
        pending[v.name] = used & names_
    ordered: list[str] = []
    done = set(independent)
    while pending:
        ready = [n for n, deps in pending.items() if deps <= done]
        if not ready:
            raise ExportError(f"{where}: parameter bindings form a cycle: {sorted(pending)}")
        for n in ready:
            ordered.append(n)
            done.add(n)
            del pending[n]
    return independent, ordered

def _evaluation_env(by_name, values: dict[str, float]) -> dict[str, object]:
    """``values`` as the front end's evaluator takes them: a Boolean parameter as a bool (the
    evaluator refuses 0.0 as the condition of ``if b then ... else ...``), the rest as numbers."""
    return {n: (x != 0.0) if by_name[n].base_type == "Boolean" else x for n, x in values.items()}


def _default_values(by_name, independent: list[str], calculated: list[str], where: str,
                    lenient: bool = False, opaque: frozenset[str] = frozenset()) -> dict[str, float]:
    """Every parameter's default value, for start values and bounds: NaN for one computed by a
    compiled function or from an external object (``opaque``), known only to the generated code;
    ``lenient``: one that cannot be evaluated here for another reason is left out, for the FMU to
    compute."""
    env: dict[str, object] = {}
    for n in independent:
        v = by_name[n]
        value = _constant_value(v.binding) if v.binding is not None else literal_value(v.start)
        env[n] = 0.0 if value is None else value
    # a Boolean parameter may be bound in another's binding (record switches such as Table1's
    # consistent): evaluate with its literal's bool, not the 0.0/1.0 stored for the start value
    env = _evaluation_env(by_name, env)
    for n in calculated:
        try:
            env[n] = evaluate(by_name[n].binding, env)
        except (EvaluationError, ArithmeticError, ValueError, TypeError) as error:
            if _reads_opaque(by_name[n].binding, opaque, env):
                env[n] = math.nan
                continue
            if lenient:
                continue
            raise ExportError(f"{where}: cannot evaluate parameter {n!r}: {error}") from None
    if lenient:
        return {k: _number(x, k) for k, x in env.items() if isinstance(x, (bool, int, float))}
    return {k: _number(x, k) for k, x in env.items()}



def _reads_opaque(node: ir.Expr, opaque: frozenset[str], env: Mapping[str, object]) -> bool:
    """Whether ``node`` calls a compiled function, reads an external object, or reads a
    parameter whose default is unknown (NaN) for that reason."""
    for n in expression_nodes(node):
        if isinstance(n, ir.Call) and n.name in opaque:
            return True
        if isinstance(n, ir.Ref) and (n.name in opaque or (isinstance(env.get(n.name), float)
                                                           and math.isnan(env[n.name]))):
            return True
    return False


def parameter_values(flat: FlatModel, where: str = "<model>", lenient: bool = False) -> dict[str, float]:
    """Every parameter's value in a flattened model, calculated ones included (``lenient``: those
    that can be evaluated here)."""
    independent, calculated = _parameter_order(flat.variables, where)
    return _default_values({v.name: v for v in flat.variables}, independent, calculated, where, lenient)


# --------------------------------------------------------------------------------------
# the reader


class _Reader:
    def __init__(self, flat: FlatModel, system: System, info: ClassInfo, where: str,
                 structural: set[str] = frozenset(), own_middle: bool = False, known: frozenset[str] = frozenset(),
                 opaque: frozenset[str] = frozenset()) -> None:
        self.system = system
        # the compiler's own middle (fmuexport.middle.pipeline): pre(b) reads the value b had
        # when the event pass began, so it orders nothing; terminate() in when-clauses
        self.own_middle = own_middle
        self.objects: frozenset[str] = frozenset()  # the external objects' names (model_of sets them)
        self.impure: frozenset[str] = frozenset()   # the impure functions' names (model_of sets them)
        self.structural = structural
        self.known = known    # parameters that are not variables (external objects)
        self.opaque = opaque  # compiled functions and external objects
        # causalization drops eliminated aliases from its variables; they stay FMU variables
        kept = {v.name for v in system.variables}
        self.all_variables = list(system.variables) + [
            v for v in flat.variables if v.name not in kept
        ]

        self.info = info
        self.where = where
        self.flat = {v.name: v for v in self.all_variables}
        self.initial_checks: list[tuple[ir.Expr, ir.Expr, str]] = []  # see drop_redundant_initial
        self.warnings: list[str] = []
        self.use(state_selection.Selection(system))

    def use(self, selection: state_selection.Selection) -> None:
        """Integrate the states of ``selection`` (its system's first mode), with the
        variables it adds (the state set of dynamic state selection)."""
        self.selection = selection
        added = [v for v in selection.system.variables if v.name not in self.flat]
        self.system = selection.system
        self.all_variables += added
        self.flat.update((v.name, v) for v in added)
        self.mode = selection.mode
        self.states = list(self.mode.states)
        self.derivative = dict(self.mode.derivative)
        self.der_of = {d: s for s, d in self.derivative.items()}

    def refuse(self, what: str, span: ir.Span | None = None) -> ExportError:
        return ExportError(f"{_where(span, self.where)}: {what}")

    def check_supported(self) -> None:
        for block in self.mode.blocks:
            if block.assignment is not None and (block.torn or len(block.unknowns) != 1):
                span = block.equations[0].span if block.equations else None
                unknowns = ", ".join(block.solved)
                raise self.refuse(
                    f"a torn block with an assignment for {unknowns} is not supported", span
                )
        for v in self.system.variables:
            if v.base_type == "String":
                raise self.refuse(f"String variable {v.name!r} is not supported")
        for s in self.states:
            if s in self.system.aliases:
                raise self.refuse(f"state {s!r} was eliminated as an alias; not supported")

    def initial_unknowns(self) -> list[str]:
        """What the initial equations determine: the ``fixed = false`` parameters, the states
        declared ``fixed = false``, and as many states without ``fixed`` as it takes (those
        without a start value first; the others keep their start, as tools do)."""
        equations = self.system.initial_equations
        free = [v.name for v in self.all_variables if v.is_constant and v.variability != "constant"
                and v.fixed is False]
        if not equations and not free:
            return []
        free += [s for s in self.states if self.flat[s].fixed is False]
        maybe = sorted((s for s in self.states if self.flat[s].fixed is None),
                       key=lambda s: self.flat[s].start is not None)
        need = len(equations) - len(free)
        redundant = self.redundant_initial(free + maybe) if need > len(maybe) else []
        if redundant and need - len(maybe) <= len(redundant):
            self.drop_redundant_initial(redundant[:need - len(maybe)])
            equations = self.system.initial_equations
            need = len(equations) - len(free)
        if need < 0 or need > len(maybe):
            span = equations[0].span if equations else None
            raise self.refuse(
                f"the initialization system has {len(equations)} initial equation(s) for "
                f"{len(free)} unknown(s) ({', '.join(free) or 'none'}) and {len(maybe)} state(s) "
                "without fixed = true: it is not square", span)
        return free + maybe[:need]

    def redundant_initial(self, unknowns: list[str]) -> list[int]:
        """The initial equations that read none of ``unknowns`` (the free states and
        parameters): where there are more equations than unknowns, these are the ones the others
        and the model's equations already determine (a dummy state's ``fixed = true`` start,
        tied by a constraint to a state's), last first."""
        free = set(unknowns)
        found = []
        for k in reversed(range(len(self.system.initial_equations))):
            e = self.system.initial_equations[k]
            if not free & (set(current_reads(e.lhs)) | set(current_reads(e.rhs))):
                found.append(k)
        return found

    def drop_redundant_initial(self, dropped: list[int]) -> None:
        """The initial equations ``dropped`` taken out of the initialization system and kept as
        checks (:attr:`Initialization.checks`): an FMU whose start values contradict them
        stops at initialization, naming the equation; the export says so."""
        equations = self.system.initial_equations
        for k in sorted(dropped):
            e = equations[k]
            text = f"{unparse_expr(e.lhs)} = {unparse_expr(e.rhs)}"
            place = _where(e.span, self.where)
            self.initial_checks.append((e.lhs, e.rhs, f"{text} ({place})"))
            self.warnings.append(f"{place}: the initial equation {text} is redundant (the other initial "
                                 "equations already determine it): it is not solved for but checked at "
                                 "initialization")
        self.system = dataclasses.replace(
            self.system, initial_equations=tuple(e for k, e in enumerate(equations) if k not in set(dropped)))

    def initial_blocks(self, free: list[str], guesses: dict[str, float], code: list[Assignment],
                       equations: list[Assignment], variables: list[Variable]) -> tuple[InitialBlock, ...]:
        """The initialization system in blocks, solved in order (see
        :mod:`fmuexport.middle.initialization`)."""
        entries, impure_computed = [], {}
        for a in (*code, *equations):
            parts = (*a.residuals, *(x for _, x in a.torn)) if isinstance(a, Loop) else (a.expression,)
            entries.append((solved_by(a), a.expression))
            called = [f for x in parts for f in impure_calls(x, self.impure)]
            if called:
                impure_computed.update((n, called) for n in solved_by(a))
        return causal_initialization(free, self.system.initial_equations, guesses, computed_reads(entries),
                                     {a.target for a in code}, self.impure, impure_computed,
                                     {v.name: v.type for v in variables}, self.where)

    def when_clauses(self, when_assigned: set[str]) -> list[WhenClause]:
        clauses = []
        for when in self.system.whens:
            branches = []
            for branch in when.branches:
                body = []
                for statement in branch.body:
                    match statement:
                        case ir.Assign(target=target, value=value):
                            body.append(("assign", _target_name(target, self.where), value))
                        case ir.Reinit(target=target, value=value):
                            if target.name not in self.derivative:
                                raise self.refuse(f"reinit({target.name}, ...): {target.name!r} "
                                                  "is not a continuous state")
                            body.append(("reinit", target.name, value))
                        case ir.Assert(condition=condition, message=message, span=span) if self.own_middle:
                            text = message.value if isinstance(message, ir.StringLiteral) else "assertion failed"
                            body.append(("assert", f"{text} ({_where(span, self.where)})", condition))
                        case ir.CallStatement(call=ir.Call(name="terminate", args=args)) if self.own_middle:
                            message = args[0] if args else ir.StringLiteral("terminate()")
                            body.append(("terminate", "", message))
                        case _:
                            raise self.refuse(f"'{type(statement).__name__}' in a when clause is "
                                              "not supported (only v = expr, reinit(x, expr) and terminate(msg))")
                branches.append(WhenBranch(branch.condition, tuple(body)))
            clauses.append(WhenClause(tuple(branches)))
        return clauses

    def known_value(self, env: dict[str, float], v) -> float:
        """The value of a parameter or constant the FMU exports as a number."""
        if v.name not in env:
            raise self.refuse(f"the value of {v.name} (a constant, a structural parameter or a parameter "
                              "exported with its value) cannot be computed at export: its binding calls a function "
                              "or an external object", getattr(v.binding, "span", None))
        return env[v.name]

    def bound(self, node: ir.Expr | None, env: dict[str, object], what: str) -> float | None:
        """``node``'s value; ``env`` as :func:`_evaluation_env` gives it (Booleans as bools)."""
        if node is None:
            return None
        try:
            value = _number(evaluate(node, env), what)
        except EvaluationError as error:
            if _reads_opaque(node, self.opaque, env):
                return None   # computed by a compiled function: no value at export time
            raise self.refuse(f"{what} must be a parameter expression: {error}") from None
        return None if math.isnan(value) and _reads_opaque(node, self.opaque, env) else value

    def nominal(self, v, env: dict[str, object]) -> float | None:
        """A Real's ``nominal`` at the parameters' defaults, where it is a positive finite number
        (the scale an importer's integrator measures a state's error on: a stiff spring's
        ``phi_rel(nominal = 1e-4)``); None otherwise (an importer then takes 1)."""
        node = getattr(v, "nominal", None)
        if node is None or v.base_type != "Real":
            return None
        value = self.bound(node, env, f"nominal of {v.name}")
        return abs(value) if value is not None and math.isfinite(value) and value != 0 else None

    def read(self, class_name: str) -> Model:
        independent, calculated = _parameter_order(self.all_variables, self.where, self.known | self.objects)
        env = _default_values(self.flat, independent, calculated, self.where, lenient=self.own_middle,
                              opaque=self.opaque)
        typed = _evaluation_env(self.flat, env)
        # an index-reduced model: the state set, switched at run time where it can be
        self.use(state_selection.select(self.system, self.flat, typed, self.where))
        self.check_supported()
        calculated_set = set(calculated)
        computed = {n for b in self.mode.blocks for n in b.solved} | set(self.system.aliases)
        when_assigned = {name for clause in self.system.whens for branch in clause.branches
                         for st in branch.body if isinstance(st, ir.Assign)
                         for name in [_target_name(st.target, self.where)]}
        variables: list[Variable] = []
        parameter_code: list[Assignment] = []
        declared_state_starts: list[Assignment] = []
        free = self.initial_unknowns()

        for v in self.all_variables:
            if v.name in _RESERVED:
                raise self.refuse(f"the name {v.name!r} is reserved for the Co-Simulation solver")
            common = dict(
                name=v.name,
                type=v.base_type,
                unit=v.unit,
                display_unit=self.info.display_units.get(v.name, "") if v.unit else "",
                minimum=self.bound(v.minimum, typed, f"min of {v.name}"),
                maximum=self.bound(v.maximum, typed, f"max of {v.name}"),
                nominal=self.nominal(v, typed),
                description=v.comment,
            )
            discrete = v.base_type != "Real"
            if v.variability == "constant":
                variables.append(
                    Variable(causality="local", variability="constant", initial="exact",
                             start=self.known_value(env, v), **common)
                )
            elif v.name in free:
                # found by the initialization system (see initial_unknowns)
                causality = "calculatedParameter" if v.is_constant else (
                    "output" if v.causality == "output" else "local")
                variables.append(
                    Variable(causality=causality, variability="fixed" if v.is_constant else "continuous",
                             initial="calculated", start=None, **common)
                )
            elif v.is_constant and v.name in self.structural:
                # evaluated at flattening (a subscript, a dimension, an if-equation's condition):
                # a settable parameter would be ignored, silently; so it is a constant
                common["description"] = ("structural: fixed at export. " + v.comment).strip()
                variables.append(
                    Variable(causality="local", variability="constant", initial="exact",
                             start=self.known_value(env, v), **common)
                )
            elif v.is_constant and v.name in calculated_set:
                variables.append(
                    Variable(causality="calculatedParameter", variability="fixed",
                             initial="calculated", start=None, **common)
                )
                parameter_code.append(Assignment(v.name, v.binding))
            elif v.is_constant:
                variables.append(
                    Variable(causality="parameter", variability="fixed", initial="exact",
                             start=self.known_value(env, v), **common)
                )
            elif v.causality == "input":
                start = self.bound(v.start, typed, f"start of {v.name}") if v.start else 0.0
                variables.append(
                    Variable(causality="input", variability="discrete" if discrete else "continuous",
                             initial=None, start=start, **common)
                )
            elif v.name in self.derivative:
                literal = literal_value(v.start) if v.start is not None else 0.0
                causality = "output" if v.causality == "output" else "local"
                if literal is None:
                    # a start written as a parameter expression: computed at initialisation
                    variables.append(
                        Variable(causality=causality, variability="continuous",
                                 initial="calculated", start=None, **common)
                    )
                    declared_state_starts.append(Assignment(v.name, v.start))
                else:
                    variables.append(
                        Variable(causality=causality, variability="continuous",
                                 initial="exact" if v.fixed or v.start is not None else "approx",
                                 start=literal, **common)
                    )
            elif v.name in self.der_of:
                state = self.der_of[v.name]
                common["unit"] = common["unit"] or _derivative_unit(self.flat[state].unit)
                variables.append(
                    Variable(causality="output" if v.causality == "output" else "local",
                             variability="continuous", initial="calculated", start=None,
                             derivative_of=state, **common)
                )
            elif v.name in when_assigned:
                # discrete-time: keeps its value between the events that assign it
                start = self.bound(v.start, typed, f"start of {v.name}") if v.start is not None else 0.0
                variables.append(
                    Variable(causality="output" if v.causality == "output" else "local",
                             variability="discrete", initial="exact", start=start, **common)
                )
            elif v.name in computed:
                variables.append(
                    Variable(causality="output" if v.causality == "output" else "local",
                             variability="discrete" if discrete else "continuous",
                             initial="calculated", start=None, **common)
                )
            else:
                raise self.refuse(f"variable {v.name!r} is determined by no equation")

        for state, der in self.derivative.items():
            if der not in self.flat:
                raise self.refuse(f"no derivative variable for state {state!r}")

        equations = []
        for b in self.mode.blocks:
            span = b.equations[0].span if b.equations else None
            if b.assignment is not None:
                equations.append(Assignment(b.unknowns[0], b.assignment, span))
                continue
            residuals = tuple(ir.Binary("-", e.lhs, e.rhs) for e in b.equations)
            read = current_reads if self.own_middle else names
            reads = sorted({n for r in (*residuals, *(x for _, x in b.torn)) for n in read(r)}
                           - set(b.solved) - {"time"})
            equations.append(Loop(b.unknowns[0], ir.Call("hx_loop", tuple(ir.Ref((n,)) for n in reads)),
                                  span, tuple(b.unknowns), residuals, tuple(b.torn),
                                  sum(isinstance(a, Loop) for a in equations),
                                  tuple(self.bound(self.flat[u].start, typed, f"start of {u}") or 0.0
                                        for u in b.unknowns)))
        # eliminated aliases are computed from what the blocks computed; an alias
        # der_x = v only says that v is the derivative of x, and is no variable
        present = {v.name for v in variables}
        equations += [Assignment(name, expr) for name, expr in self.system.aliases.items()
                      if name in present]
        for v in variables:
            if v.name in self.der_of:
                v.derivative_of = self.der_of[v.name]
        equations = _sorted(equations, {v.name for v in variables if v.name not in computed},
                            current_reads if self.own_middle else names)
        discrete = {v.name for v in variables if v.type != "Real" or v.variability == "discrete"
                    or v.causality in ("parameter", "calculatedParameter")
                    or v.variability == "constant"}
        for a in equations:
            if not isinstance(a, Loop) and self.flat[a.target].base_type != "Real":
                culprit = _continuous_in_noevent(a.expression, discrete)
                if culprit is not None:
                    raise self.refuse(
                        f"{self.flat[a.target].base_type} variable {a.target!r} is computed from "
                        f"{culprit} inside noEvent(): a {self.flat[a.target].base_type} must be a "
                        "discrete-time expression (Modelica 3.8); write the relation without "
                        "noEvent so that it generates an event", a.span)

        assertions = [
            Assertion(a.condition, _message(a, self.where)) for a in self.system.asserts
        ]
        if self.selection.guard is not None:
            assertions.append(Assertion(self.selection.guard, self.selection.message))
        experiment = self.info.experiment
        variables.append(
            Variable(name=INTERNAL_STEP, type="Real", causality="parameter", variability="fixed",
                     initial="exact", start=experiment.internal_step, unit="s",
                     minimum=1e-12,
                     description="Step of the fixed-step Co-Simulation RK4 (used when fixedStepSolver)")
        )
        variables.append(
            Variable(name=FIXED_STEP, type="Boolean", causality="parameter", variability="fixed",
                     initial="exact", start=1.0 if self.info.fixed_step else 0.0,
                     description="= true, if Co-Simulation integrates with fixed-step RK4 at "
                                 "internalStepSize instead of the adaptive TR-BDF2 integrator "
                                 "at the experiment's tolerance")
        )
        _number_value_references(variables)
        guesses = tuple(self.bound(self.flat[n].start, typed, f"start of {n}") or env.get(n, 0.0)
                        if self.flat[n].start is not None else env.get(n, 0.0) for n in free)
        code = parameter_code + declared_state_starts
        return Model(
            class_name=class_name,
            description=self.info.description,
            variables=variables,
            states=list(self.states),
            derivatives=[self.derivative[s] for s in self.states],
            parameter_code=code,
            equations=equations,
            assertions=assertions,
            experiment=experiment,
            whens=self.when_clauses(when_assigned),
            initial=Initialization(
                tuple(free), tuple(ir.Binary("-", e.lhs, e.rhs) for e in self.system.initial_equations),
                guesses, self.system.initial_equations[0].span if self.system.initial_equations else None,
                self.initial_blocks(free, dict(zip(free, guesses)), code, equations, variables),
                tuple(self.initial_checks)),
            parameter_values=env,
            warnings=list(self.warnings),
        )




def _target_name(target: ir.Expr, where: str) -> str:
    """The scalar name a when clause assigns: ``v`` or ``v[1, 2]``."""
    match target:
        case ir.Ref(name=name):
            return name
        case ir.Subscript(base=ir.Ref(name=base), indices=indices) if all(
                isinstance(i, ir.IntLiteral) for i in indices):
            return f"{base}[{', '.join(str(i.value) for i in indices)}]"
    raise ExportError(f"{where}: unsupported assignment target {target!r} in a when clause")


def _continuous_in_noevent(node: ir.Expr, discrete: set[str]) -> str | None:
    """The first relation on a continuous-time variable inside noEvent/smooth, as text."""
    for n in expression_nodes(node):
        if isinstance(n, ir.Call) and n.name in ("noEvent", "smooth"):
            for m in expression_nodes(n):
                if isinstance(m, ir.Binary) and m.op in _RELATIONS:
                    continuous = sorted(v for v in variables_in(m) if v == "time" or v not in discrete)
                    if continuous:
                        return f"a relation '{m.op}' on {continuous[0]}"
    return None




def _derivative_unit(unit: str) -> str:
    """The unit of der(x) from x's: "m" -> "m/s", "m/s" -> "m/s2"; "" where unclear."""
    match = re.fullmatch(r"(.*)/s(\d*)", unit)
    if match:
        return f"{match.group(1)}/s{int(match.group(2) or 1) + 1}"
    if unit and "/" not in unit:
        return "1/s" if unit == "1" else f"{unit}/s"
    return ""


def _message(assertion: ir.Assert, where: str) -> str:
    text = assertion.message.value if isinstance(assertion.message, ir.StringLiteral) else ""
    return f"{text or 'assertion failed'} ({_where(assertion.span, where)})"


def _sorted(assignments: list[Assignment], known: set[str], read=names) -> list[Assignment]:
    """Order assignments so each reads only values computed before it.

    The front end already sorts its blocks; aliases come after them, and an alias
    may be read by nothing but other aliases, so a stable topological pass suffices.
    """
    pending = list(assignments)
    targets = {n for a in assignments for n in solved_by(a)}
    done = set(known) | {"time"}
    ordered: list[Assignment] = []
    while pending:
        progressed = False
        rest = []
        for a in pending:
            needs = {n for n in read(a.expression) if n in targets}
            if needs <= done:
                ordered.append(a)
                done.update(solved_by(a))
                progressed = True
            else:
                rest.append(a)
        if not progressed:
            raise ExportError(f"cyclic assignments for {[a.target for a in rest]}")
        pending = rest
    return ordered


def _number_value_references(variables: list[Variable]) -> None:
    counters = {"Real": 0, "Integer": 0, "Boolean": 0}
    for v in variables:
        v.vr = counters[v.type]
        counters[v.type] += 1


def discrete_when_targets(flat: FlatModel, where: str) -> FlatModel:
    """Mark what when clauses assign as discrete, so that causalization takes it as known
    (the front end would otherwise report it as determined by no equation)."""
    assigned = {_target_name(st.target, where) for when in flat.whens for branch in when.branches
                for st in branch.body if isinstance(st, ir.Assign)}
    if not assigned:
        return flat
    return dataclasses.replace(flat, variables=tuple(
        dataclasses.replace(v, variability="discrete") if v.name in assigned and not v.is_constant
        else v for v in flat.variables))


#: Calls the code generator translates itself (operators and built-ins), never user functions.


def read_system(flat: FlatModel, system: System, class_name: str, info: ClassInfo, where: str,
                structural: set[str] = frozenset(), known: frozenset[str] = frozenset(),
                opaque: frozenset[str] = frozenset()) -> Model:
    """Read ``system``, the causalization of ``flat``, into a :class:`Model`; ``structural`` are
    the parameters the front end evaluated at translation (exported as constants); ``where``
    the class's file, for messages; ``known`` the external objects (parameters that are no
    variables), ``opaque`` them and the compiled functions (whose values only the generated
    code knows)."""
    return _Reader(flat, system, info, where, structural, known, opaque).read(class_name)


def experiment_from(values: Mapping[str, float], vendor: Mapping[str, object]) -> Experiment:
    """The :class:`Experiment` of an ``experiment`` annotation's values; the fixed step of
    Co-Simulation from ``__HexLow(internalStepSize = ...)``, else the interval up to 1 ms."""
    interval = values.get("Interval")
    step = vendor.get(INTERNAL_STEP)
    if not isinstance(step, (int, float)) or isinstance(step, bool):
        step = min(interval, 1e-3) if interval else 1e-3
    return Experiment(start_time=values.get("StartTime", 0.0), stop_time=values.get("StopTime", 1.0),
                      tolerance=values.get("Tolerance", 1e-6), interval=interval, internal_step=float(step))


def model_of(flat_class: FlatClass) -> Model:
    """The causalized :class:`Model` of the front end's :class:`~fmuexport.flat.FlatClass` (by the
    compiler's own middle, :mod:`fmuexport.middle.pipeline`), its functions and external objects
    passed on to the back end."""
    where = flat_class.where or flat_class.name
    functions, objects = opaque_names(flat_class.functions, flat_class.external_objects)
    # array arguments seen as $array(...) calls and $output/$element as $named(...): the IR's
    # names() and simplify() pass over the one and drop the other
    flat = hide_arrays(flat_class.model)
    by_name = {v.name: v for v in flat.variables}
    try:
        values = _evaluation_env(by_name, parameter_values(flat, where, lenient=True))
    except ExportError:
        values = {}
    # the parameters fixed at export (Evaluate = true...) substituted: a capacitance fixed at 0
    flat, fixed = fix_parameters(flat, flat_class.structural, values)
    flat_class = dataclasses.replace(flat_class, structural=frozenset(flat_class.structural) | fixed)
    system = causalize_class(dataclasses.replace(flat_class, model=flat), values)
    info = ClassInfo(flat_class.description, experiment_from(flat_class.experiment, flat_class.vendor),
                     bool(flat_class.vendor.get(FIXED_STEP, False)), flat_class.display_units)
    parameters = {v.name for v in flat.variables if v.is_constant and v.variability != "constant"}
    reader = _Reader(flat, system, info, where, set(flat_class.structural) & parameters, own_middle=True,
                     known=objects, opaque=functions | objects)
    reader.objects = frozenset(o.name for o in flat_class.external_objects)
    reader.impure = impure_functions(flat_class.functions)
    model = reader.read(flat_class.name)
    restore_arrays(model)
    model.source_files = sorted(Path(f) for f in flat_class.files)
    model.where = where
    model.flat_functions = dict(flat_class.functions)
    model.external_objects = tuple(flat_class.external_objects)
    for v in model.variables:
        declared = flat_class.enumerations.get(v.name)
        if declared is not None and v.type == "Integer":
            v.enumeration = Enumeration(*declared)
        if v.start is not None and not math.isfinite(v.start):
            raise ExportError(f"{where}: start value of {v.name!r} is not finite")
    return model
