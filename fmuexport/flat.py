"""What the stages hand on: the flat class (front end -> middle) and its functions (-> back end).

The front end (:mod:`fmuexport.frontend`) ends with a :class:`FlatClass`: every scalar of the
instance tree (arrays and records expanded, ``x[2].y[1]``), its equations, when-clauses,
initial equations and assertions in the ``modelica`` package's flat form
(:class:`modelica.ir.flat.FlatModel`, whose expression nodes every later stage reads), and every
function those expressions call, as a :class:`Function`.  Nothing here refers to a class, a
scope or a modification any more: names are resolved, parameters that fix structure are
evaluated, ``connect()`` is expanded.

A call in a flat expression, ``ir.Call(name, args)``, names a :class:`Function` of
:attr:`FlatClass.functions` by its qualified name, or a built-in operator or function
(``der``, ``pre``, ``sin``...).  Its arguments are positional and complete (defaults filled
in); an array argument is an ``ir.Array`` of its elements (nested, row-major, for a matrix).
A call whose value is not a scalar first output selects one scalar of its outputs with the
named arguments ``("$output", IntLiteral(j))`` (the j-th output, 1-based, in declaration
order) and ``("$element", IntLiteral(k))`` (the k-th scalar of that output, 1-based,
row-major; 1 for a scalar); every other use of ``named`` in a flat call is an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from modelica import ir
from modelica.ir.flat import FlatModel

__all__ = ["ELEMENT", "OUTPUT", "Assign", "Break", "CallStatement", "External", "ExternalObject", "FlatClass", "For",
           "Function", "FunctionVariable", "If", "Return", "Statement", "Terminate", "While", "expression_nodes",
           "output_selector"]

#: The named arguments of a call that select one scalar of its outputs.
OUTPUT = "$output"
ELEMENT = "$element"


def output_selector(call: ir.Call) -> tuple[int, int]:
    """``(j, k)`` of a flat call: output ``j``, its scalar ``k`` (``(1, 1)`` when not named)."""
    named = dict(call.named)
    j, k = named.get(OUTPUT, ir.IntLiteral(1)), named.get(ELEMENT, ir.IntLiteral(1))
    return j.value, k.value  # type: ignore[union-attr]


# --------------------------------------------------------------------------------------------
# Functions


@dataclass(frozen=True)
class FunctionVariable:
    """An input, output or protected variable of a function.

    ``type`` is ``"Real"``, ``"Integer"``, ``"Boolean"``, ``"String"``, or the qualified name of
    an external object class (``"Modelica.Blocks.Types.ExternalCombiTimeTable"``, its values
    opaque pointers).  An enumeration is an ``"Integer"``.  ``dims`` are its dimensions, each an
    expression over the function's inputs (``size(u, 1)``, ``n``) or ``None`` for ``:`` (the size
    of the argument passed, for an input; for an output or a local, whatever the first
    assignment gives it).  ``binding`` is the default of an input, or the value an output or a
    local starts with."""

    name: str
    type: str
    role: Literal["input", "output", "local"]
    dims: tuple[ir.Expr | None, ...] = ()
    binding: ir.Expr | None = None


@dataclass(frozen=True)
class External:
    """``external "C" y = f(a, size(a, 1))``: ``language`` ``"C"`` or ``"builtin"``; ``output``
    the variable the C function's value is assigned to (None for a ``void`` function);
    ``args`` over the function's variables (``size(x, k)`` allowed).  Where the declaration
    writes no call, ``function`` is the Modelica function's last name and ``args`` its inputs
    then its outputs, as the specification says (12.9.1).

    The annotations, resolved: ``include`` the ``Include`` code, ``libraries`` the ``Library``
    names, ``include_directories`` and ``library_directories`` absolute paths (from
    ``IncludeDirectory`` / ``LibraryDirectory``, ``modelica://`` URIs resolved; the defaults of
    the specification, ``modelica://<top-level package>/Resources/Include`` and
    ``.../Resources/Library``, where the annotations give none and the directory exists)."""

    language: str
    function: str
    output: str | None = None
    args: tuple[ir.Expr, ...] = ()
    include: tuple[str, ...] = ()
    libraries: tuple[str, ...] = ()
    include_directories: tuple[str, ...] = ()
    library_directories: tuple[str, ...] = ()


@dataclass(frozen=True)
class Assign:
    """``target := value`` or ``(t1, , t3) := f(...)`` (``targets`` with None for a skipped
    output).  A target is an ``ir.Ref`` to a variable of the function (or a model variable, in
    an algorithm section), possibly inside an ``ir.Subscript`` (``x[i]``, ``A[i, :]``)."""

    targets: tuple[ir.Expr | None, ...]
    value: ir.Expr
    span: ir.Span | None = None


@dataclass(frozen=True)
class If:
    branches: tuple[tuple[ir.Expr, tuple[Statement, ...]], ...]
    otherwise: tuple[Statement, ...] = ()
    span: ir.Span | None = None


@dataclass(frozen=True)
class For:
    """``for index in range loop body end for``; ``range`` an ``ir.Range`` or an array
    expression whose elements the index takes in turn."""

    index: str
    range: ir.Expr
    body: tuple[Statement, ...]
    span: ir.Span | None = None


@dataclass(frozen=True)
class While:
    condition: ir.Expr
    body: tuple[Statement, ...]
    span: ir.Span | None = None


@dataclass(frozen=True)
class CallStatement:
    """A call for its effect: ``assert(c, msg, level)``, a function without outputs
    (``Modelica.Utilities.Streams.print(...)``), ``ModelicaError``-raising externals."""

    call: ir.Call
    span: ir.Span | None = None


@dataclass(frozen=True)
class Terminate:
    message: ir.Expr
    span: ir.Span | None = None


@dataclass(frozen=True)
class Break:
    span: ir.Span | None = None


@dataclass(frozen=True)
class Return:
    span: ir.Span | None = None


Statement = Assign | If | For | While | CallStatement | Terminate | Break | Return


@dataclass(frozen=True)
class Function:
    """A function the model calls, with its names resolved.

    ``variables``: the inputs in the order of their declaration (the positional order of a
    call), then the outputs in order, then the protected variables.  ``body`` the algorithm
    (empty for an external function), ``external`` the external declaration.  Calls inside
    name other :class:`Function` s of the same :class:`FlatClass` or built-ins; references to
    package constants are replaced by their values.  ``annotations``: the ones that matter for
    compilation, resolved (``derivative``: a list, one dict per annotation, of the qualified
    ``name`` of the derivative function (translated too), its ``order`` and ``noDerivative``/
    ``zeroDerivative`` input names, and ``error`` where the derivative function could not be
    translated; ``inverse``; ``smoothOrder``; ``Inline``, ``LateInline``,
    ``InlineAfterIndexReduction``), as plain values."""

    name: str
    variables: tuple[FunctionVariable, ...]
    body: tuple[Statement, ...] = ()
    external: External | None = None
    impure: bool = False
    annotations: dict[str, object] = field(default_factory=dict)
    span: ir.Span | None = None

    @property
    def inputs(self) -> tuple[FunctionVariable, ...]:
        return tuple(v for v in self.variables if v.role == "input")

    @property
    def outputs(self) -> tuple[FunctionVariable, ...]:
        return tuple(v for v in self.variables if v.role == "output")

    @property
    def locals(self) -> tuple[FunctionVariable, ...]:
        return tuple(v for v in self.variables if v.role == "local")


# --------------------------------------------------------------------------------------------
# The flat class


@dataclass(frozen=True)
class ExternalObject:
    """A parameter whose type extends ``ExternalObject`` (``CombiTimeTable.tableID``): its flat
    name, its class, and the call of the class's ``constructor`` (a :class:`Function` whose
    output is the object) that makes it; ``destructor`` the name of the function that frees
    it.  Constructed once the parameters are known, freed with the instance."""

    name: str
    type: str
    constructor: ir.Call
    destructor: str
    span: ir.Span | None = None


@dataclass(frozen=True)
class FlatClass:
    """The front end's result for one class.

    ``model``: the scalar variables and equations.  ``functions``: every function the model's
    expressions call, transitively, by qualified name.  ``external_objects``: the external
    objects, in the order they are constructed (one's constructor may take another).
    ``structural``: the parameters whose values the front end used to decide structure
    (dimensions, ``for`` ranges, branches of ``if``-equations, conditional components,
    ``Evaluate = true``): the FMU exports them as constants.  ``display_units``: the
    ``displayUnit`` of each variable that declares one.  ``experiment``: the values of the
    class's ``experiment`` annotation (``StartTime``, ``StopTime``, ``Interval``,
    ``Tolerance``), and ``vendor`` those of its ``__HexLow`` annotation.  ``files``: every file
    read to translate the class (the FMU's source list and the build's dependencies);
    ``where`` the file that defines the class, for messages."""

    name: str
    model: FlatModel
    functions: dict[str, Function] = field(default_factory=dict)
    external_objects: tuple[ExternalObject, ...] = ()
    structural: frozenset[str] = frozenset()
    display_units: dict[str, str] = field(default_factory=dict)
    #: the ``stateSelect`` of each variable that declares one other than ``default``, by flat name:
    #: ``"never"``, ``"avoid"``, ``"prefer"`` or ``"always"`` (the middle's state selection)
    state_select: dict[str, str] = field(default_factory=dict)
    description: str = ""
    experiment: dict[str, float] = field(default_factory=dict)
    vendor: dict[str, object] = field(default_factory=dict)
    files: tuple[str, ...] = ()
    where: str = ""
    #: the variables declared of an enumeration type, by flat name: the type's qualified name and
    #: its literals in order (the variable holds the literal's position, 1..n, as an Integer)
    enumerations: dict[str, tuple[str, tuple[str, ...]]] = field(default_factory=dict)


def expression_nodes(node: ir.Expr):
    """``node`` and every expression below it (subscripts included): a walker over the IR that
    every stage uses."""
    yield node
    match node:
        case ir.Subscript(indices=indices):
            children = indices
        case ir.Unary(operand=o):
            children = (o,)
        case ir.Binary(lhs=lhs, rhs=rhs):
            children = (lhs, rhs)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            children = (c, t, o)
        case ir.Call(args=args):
            children = args
        case ir.Array(elements=elements):
            children = elements
        case _:
            children = ()
    for child in children:
        yield from expression_nodes(child)
