"""What the middle of the compiler hands the back end: a causalized model.

:class:`Model` is every variable with the attributes ``modelDescription.xml`` needs, the sorted
assignments (and the algebraic loops among them), the when-clauses, the initialization system
and the experiment: the back end (:mod:`fmuexport.backend`) generates C and the model
description from it and from nothing else.  Expressions are the ``modelica`` package's IR nodes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from modelica import ir

from fmuexport.flat import expression_nodes

__all__ = ["FIXED_STEP", "INTERNAL_STEP", "SOLVER_PARAMETERS", "Assertion", "Assignment", "Enumeration", "Experiment",
           "InitialBlock", "Initialization", "Loop", "Model", "Variable", "WhenBranch", "WhenClause",
           "expression_nodes", "held_pre", "is_held_pre", "solved_by", "variables_in"]

#: The Real parameter every FMU carries for the step of its fixed-step Co-Simulation RK4.
INTERNAL_STEP = "internalStepSize"
#: The Boolean parameter that selects that RK4 instead of the adaptive TR-BDF2 integrator.
FIXED_STEP = "fixedStepSolver"
#: The parameters every FMU adds for its Co-Simulation solver (no Modelica variable has them).
SOLVER_PARAMETERS = (INTERNAL_STEP, FIXED_STEP)

#: The named argument that marks ``pre(b)`` as the guess of a mixed loop's discrete ``b``.
_HELD = "$held"


def held_pre(ref: ir.Expr) -> ir.Call:
    """The value of a discrete variable ``ref`` of a mixed continuous/discrete loop as its
    continuous equations read it: the loop's current guess, ``b`` as the last evaluation
    left it (see :mod:`fmuexport.middle.causal`).  For sorting, solving and differentiation
    it is ``pre(b)`` (not an unknown of the loop); the back end reads ``b``'s storage and
    repeats the evaluation until no guess changes, the values of ``pre()`` fixed."""
    return ir.Call("pre", (ref,), ((_HELD, ir.BoolLiteral(True)),))


def is_held_pre(node: ir.Expr) -> bool:
    """``node`` is a :func:`held_pre`."""
    return isinstance(node, ir.Call) and node.name == "pre" and any(k == _HELD for k, _ in node.named)


def variables_in(node: ir.Expr):
    """Every variable ``node`` reads, subscripted elements by their scalar name, and time."""
    for n in expression_nodes(node):
        match n:
            case ir.Ref(name=name):
                yield name
            case ir.Subscript(base=base, indices=indices):
                if all(isinstance(i, ir.IntLiteral) for i in indices):
                    yield f"{base.name}[{', '.join(str(i.value) for i in indices)}]"
                else:
                    yield base.name  # unknown element: never in an allowed set



@dataclass(frozen=True)
class Enumeration:
    """A Modelica enumeration type: its qualified name and its literals in order (a variable of it
    holds the literal's position, 1..n, as an Integer)."""

    name: str
    literals: tuple[str, ...]


@dataclass
class Variable:
    """One scalar of the FMU, with the attributes modelDescription.xml needs."""

    name: str  # Modelica name, e.g. "p.m" or "K[1, 2]"
    type: str  # "Real", "Integer" or "Boolean"
    causality: str  # FMI: parameter calculatedParameter input output local independent
    variability: str  # FMI: constant fixed tunable discrete continuous
    initial: str | None  # FMI: exact approx calculated, or None where it must be omitted
    start: float | None  # the value written as start=, or None when calculated
    unit: str = ""
    display_unit: str = ""  # Modelica's displayUnit, written where the unit converts to it
    minimum: float | None = None
    maximum: float | None = None
    nominal: float | None = None  # a Real's nominal attribute: the scale of a state's error
    description: str = ""
    derivative_of: str | None = None  # for a derivative: the state's name
    vr: int = -1  # value reference, unique per type
    enumeration: Enumeration | None = None  # an Integer declared of an enumeration type

    @property
    def fmi_name(self) -> str:
        """The FMI name: array subscripts written without spaces, as other tools do."""
        return self.name.replace(", ", ",")


@dataclass(frozen=True)
class Assignment:
    """``target := expression``, one line of generated code."""

    target: str
    expression: ir.Expr
    span: ir.Span | None = None


@dataclass(frozen=True)
class Loop(Assignment):
    """An algebraic loop (or an implicit equation): ``unknowns`` solved by Newton's method on
    ``residuals`` (each ``lhs - rhs``), the ``torn`` variables computed from them in order.
    ``target`` is the first unknown; ``expression`` a call over everything the loop reads,
    so that sorting sees its inputs."""

    unknowns: tuple[str, ...] = ()
    residuals: tuple[ir.Expr, ...] = ()
    torn: tuple[tuple[str, ir.Expr], ...] = ()
    index: int = 0
    guesses: tuple[float, ...] = ()  # the unknowns' start values: Newton's start at initialization

    @property
    def solved(self) -> tuple[str, ...]:
        return (*self.unknowns, *(name for name, _ in self.torn))


def solved_by(a: Assignment) -> tuple[str, ...]:
    """The variables one entry of :attr:`Model.equations` computes."""
    return a.solved if isinstance(a, Loop) else (a.target,)


@dataclass(frozen=True)
class InitialBlock:
    """One step of the causalized initialization system (see
    :mod:`fmuexport.middle.initialization`): ``unknowns[0] := assignment`` where the equation is
    explicit in its unknown, else Newton's method on ``residuals`` (each ``lhs - rhs``) for
    ``unknowns`` from ``guesses`` (a true loop, or an implicit equation).  ``calculate``: it reads
    a calculated parameter computed from an unknown found before it, so the parameter code runs
    first; ``evaluate``: it reads what ``modelEvaluate`` computes, which runs first (after the
    parameter code).  ``impure``: the impure functions an assignment calls; it is then evaluated
    once, and again only where one of the variables in ``cache`` (all it reads) has changed."""

    unknowns: tuple[str, ...]
    residuals: tuple[ir.Expr, ...]
    assignment: ir.Expr | None = None
    guesses: tuple[float, ...] = ()
    calculate: bool = False
    evaluate: bool = False
    impure: tuple[str, ...] = ()
    cache: tuple[str, ...] = ()
    span: ir.Span | None = None


@dataclass(frozen=True)
class Initialization:
    """The initialization system: ``unknowns`` (free states, ``fixed = false`` parameters) such
    that every residual of the initial equations is zero; solved whenever the calculated
    parameters are while initializing (at entering and leaving initialization), after them,
    in the order of ``blocks`` (each an assignment or a Newton iteration, see
    :class:`InitialBlock`); without blocks, by Newton's method on all of it from ``guesses``."""

    unknowns: tuple[str, ...] = ()
    residuals: tuple[ir.Expr, ...] = ()
    guesses: tuple[float, ...] = ()
    span: ir.Span | None = None
    blocks: tuple[InitialBlock, ...] = ()
    #: initial equations the others already determine (a fixed start of a dummy state tied to
    #: a fixed state): not solved for, but checked to hold once the others are: (lhs, rhs, text)
    checks: tuple[tuple[ir.Expr, ir.Expr, str], ...] = ()

    def ordered(self) -> tuple[InitialBlock, ...]:
        """The blocks, or one Newton block of the whole system where there are none."""
        if self.blocks or not self.unknowns:
            return self.blocks
        return (InitialBlock(self.unknowns, self.residuals, None, self.guesses, True, True, span=self.span),)

    @property
    def iterated(self) -> bool:
        """Whether any block is solved by Newton's method."""
        return any(b.assignment is None for b in self.ordered())


@dataclass(frozen=True)
class Experiment:
    start_time: float = 0.0
    stop_time: float = 1.0
    tolerance: float = 1e-6
    interval: float | None = None
    internal_step: float = 1e-3


@dataclass(frozen=True)
class WhenBranch:
    """One ``when``/``elsewhen`` branch: its condition (a Boolean or a vector of them) and
    its body, each statement ``("assign", target, value)`` or ``("reinit", state, value)``."""

    condition: ir.Expr
    statements: tuple[tuple[str, str, ir.Expr], ...]


@dataclass(frozen=True)
class WhenClause:
    branches: tuple[WhenBranch, ...]
    span: ir.Span | None = None


@dataclass(frozen=True)
class Assertion:
    condition: ir.Expr
    message: str


@dataclass
class Model:
    """A causalized model, ready for code generation."""

    class_name: str
    description: str
    variables: list[Variable]
    states: list[str]
    derivatives: list[str]  # derivatives[i] is the derivative of states[i]
    parameter_code: list[Assignment]  # calculated parameters and calculated starts, in order
    equations: list[Assignment]  # everything else, in evaluation order
    assertions: list[Assertion]
    experiment: Experiment
    whens: list[WhenClause] = field(default_factory=list)
    source_files: list[Path] = field(default_factory=list)
    parameter_values: dict[str, float] = field(default_factory=dict)  # defaults, calculated ones too
    where: str = ""  # the file that defines the class, for messages
    functions: dict[str, object] = field(default_factory=dict)  # call name -> C function
    function_table: list[object] = field(default_factory=list)  # every one, callees first
    initial: Initialization = field(default_factory=Initialization)
    # from the compiler's own front end: the functions the model calls (fmuexport.flat.Function,
    # by qualified name) and its external objects (fmuexport.flat.ExternalObject), in order
    flat_functions: dict[str, object] = field(default_factory=dict)
    external_objects: tuple[object, ...] = ()
    #: what the export says on its way (the result is right, but not as written)
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.by_name = {v.name: v for v in self.variables}

    @property
    def origin(self) -> str:
        """``file: Class``, the prefix of a refusal that the front end gave no line for."""
        return f"{self.where}: {self.class_name}" if self.where else self.class_name

    def of_type(self, type_: str) -> list[Variable]:
        return [v for v in self.variables if v.type == type_]

