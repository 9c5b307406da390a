"""Corrections to the pinned front end (``modelica`` 0.0.205) where it gives a wrong answer.

Each one wraps a function of the front end and changes only the case it gets wrong; the
rest of its behaviour is left as it is.  Imported for its effect by :mod:`fmuexport.legacy.frontend`.
"""

from __future__ import annotations

import contextlib
import importlib
import dataclasses
import re

from modelica import ir
from modelica.ir import flatten as _flatten
from modelica.ir.rewrite import names
from modelica.lang.lexer import Kind

from fmuexport.middle.model import Enumeration

_parse = importlib.import_module("modelica.lang.parse")  # the package exports a function `parse`

__all__ = ["DISPLAY_UNITS", "KEPT_FUNCTIONS", "enumeration_of", "forget_flattening", "install", "is_final",
           "qualified_name", "structural_names"]

_front_end_rebind = _flatten._rebind


def _rebind_keeping_modifiers(found, scope, outer, prefix):
    """``redeclare model G = Square(c = 5)``: the front end binds ``G`` to ``Square`` itself
    and drops ``(c = 5)`` (a silent wrong answer: z = 4, expected 20).  The front end still
    checks the redeclaration (replaceable, constraint); then ``G`` is bound to the short class
    written in the redeclaration, which extends ``Square`` with its modifier, resolved where it
    was written."""
    rebound = _front_end_rebind(found, scope, outer, prefix)
    fixed = {}
    for name, entry in outer.entries.items():
        replacement = entry.redeclare
        if isinstance(replacement, ir.Class) and replacement.extends and (
                replacement.extends[0].modification.entries
                or replacement.extends[0].modification.value is not None):
            fixed[name] = _flatten.Found(replacement, (replacement, *scope.chain))
    return rebound.bound(fixed)


_front_end_integer = _flatten._integer
_front_end_boolean = _flatten._boolean
#: While :func:`structural_names` is active: the names the flattener evaluated structurally.
_recording: list[set[str]] = []


#: the flattener at work (set by _component_indexing_outer): its array shapes give ``end``
_current: list[object] = [None]


def _sizes_known(node):
    """``size(xs, 1)`` (what ``end`` is read as) replaced by the size of a declared array."""
    shapes = getattr(_current[0], "shapes", None)
    if not shapes:
        return node
    match node:
        case ir.Call(name="size", args=(ir.Ref(parts=parts), ir.IntLiteral(value=k))) if (
                tuple(parts) in shapes and 1 <= k <= len(shapes[tuple(parts)])):
            return ir.IntLiteral(shapes[tuple(parts)][k - 1])
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            return ir.Binary(op, _sizes_known(lhs), _sizes_known(rhs))
        case ir.Unary(op=op, operand=o):
            return ir.Unary(op, _sizes_known(o))
    return node


def _integer_recorded(node, values, what):
    if _recording:
        _recording[-1].update(names(node))
    return _front_end_integer(_sizes_known(node), values, what)


def _boolean_recorded(node, values, what):
    if _recording:
        _recording[-1].update(names(node))
    return _front_end_boolean(node, values, what)


@contextlib.contextmanager
def structural_names():
    """The names the flattener reads as structural (a subscript ``rates[k]``, a dimension, a
    range, the condition of an if-equation or of a conditional component) while the block
    runs: their values are consumed at flattening, so setting them later would change
    nothing."""
    found: set[str] = set()
    _recording.append(found)
    try:
        yield found
    finally:
        _recording.pop()


_front_end_inline = _flatten._inline
#: The front end's refusals to inline a function that the exporter compiles to C instead.
_NOT_INLINABLE = ("cannot be turned into an expression", "needs exactly one algorithm section")
#: qualified name -> the function class (a ``Found``) of each call kept as a call.
KEPT_FUNCTIONS: dict[str, object] = {}


def qualified_name(found) -> str:
    """``UserModels.Math.sin``: the function's name from the top of the program."""
    return ".".join(c.name for c in reversed(found.chain))


def _inline_or_keep(found, scope, call, depth):
    """The front end inlines a function into the expression it computes and refuses what it
    cannot inline (loops, ``return``, ``break``, external functions).  Such a call is kept as
    a call, under the function's qualified name, for the exporter to compile the function
    to C (:mod:`fmuexport.legacy.functions`), which refuses in turn what it cannot compile."""
    try:
        return _front_end_inline(found, scope, call, depth)
    except _flatten.FlattenError as error:
        if not any(reason in str(error) for reason in _NOT_INLINABLE):
            raise
    name = qualified_name(found)
    KEPT_FUNCTIONS[name] = found
    return ir.Call(name, call.args, call.named)


_front_end_index_value = _flatten._index_value


def _index_value_of_matrix(value, indices, path):
    """``A[2, 2] = [0, w; -w, 0]``: the front end indexes ``{...}`` literals element by element
    but gives every element the whole ``[...; ...]`` literal (``A[1, 1]`` bound to the matrix,
    then refused as a matrix expression).  A matrix literal is read as the nested vector
    literal it stands for, row by row, where it is indexed by two subscripts within its rows
    and columns; otherwise it is left to the front end."""
    if (isinstance(value, ir.Matrix) and len(indices) >= 2 and value.rows
            and 1 <= indices[0] <= len(value.rows) and all(len(r) == len(value.rows[0]) for r in value.rows)
            and 1 <= indices[1] <= len(value.rows[0])
            and not any(isinstance(e, (ir.Array, ir.Matrix)) for r in value.rows for e in r)):
        value = ir.Array(tuple(ir.Array(tuple(row)) for row in value.rows))
    return _front_end_index_value(value, indices, path)


_front_end_component = _flatten._Flattener._component
_ELEMENT = re.compile(r"\[(\d+(?:, \d+)*)\]$")


def _has_array(modification) -> bool:
    return isinstance(modification.value, (ir.Array, ir.Matrix)) or any(
        _has_array(entry) for entry in modification.entries.values())


def _index_array_refs(modification, indices, here, shapes):
    """``Real x[n](start = x0)`` with ``x0`` an array of the same shape declared beside it:
    element ``x[k]`` starts at ``x0[k]`` (the front end gave every element the whole ``x0``)."""
    def indexed(value):
        if (isinstance(value, ir.Ref) and shapes.get((*here, *value.parts)) is not None
                and len(shapes[(*here, *value.parts)]) == len(indices)):
            # written already prefixed (the front end prefixes only the names of locals)
            return ir.Ref((*here, *value.parts[:-1], _flatten.element(value.parts[-1], indices)))
        return value

    value = indexed(modification.value)
    entries = {k: _index_array_refs(e, indices, here, shapes) for k, e in modification.entries.items()}
    if value is modification.value and all(entries[k] is e for k, e in modification.entries.items()):
        return modification
    return dataclasses.replace(modification, value=value, entries=entries)


def _component_indexing_outer(self, member, path, outer, floor, local, *, writer, inners=None):
    """``sys(A = [-1, 0; 0, -2], x0 = {1, 3})`` on ``parameter Real A[n, n]``: the front end
    indexes the declaration's own binding per element but hands every element the whole
    modifier from outside (``sys.x0[1]`` bound to ``{1, 3}``, refused later).  An element
    of an array gets its own entry of an array-valued modifier, as of its own binding; so do
    the elements of a component array, ``lag[3](T = {1, 2, 4})``."""
    _current[0] = self
    _refuse_modified_final(member.component, path, outer)
    match = _ELEMENT.search(path[-1]) if path else None
    if match and not member.component.dimensions:
        indices = tuple(int(i) for i in match.group(1).split(", "))
        if _has_array(outer):
            outer = _flatten._index_modification(outer, indices, path)
        own = _index_array_refs(member.component.modification, indices, path[:-1], self.shapes)
        if own is not member.component.modification:
            member = dataclasses.replace(member, component=dataclasses.replace(
                member.component, modification=own))
    return _front_end_component(self, member, path, outer, floor, local, writer=writer, inners=inners)


_front_end_dotted = _parse._Parser._dotted
_front_end_bracketed = _parse._Parser._bracketed
_front_end_subscript = _parse._Parser._subscript
_front_end_primary = _parse._Parser._primary


def _dotted_remembered(self):
    parts = _front_end_dotted(self)
    self._hx_last_dotted = parts
    return parts


def _bracketed_with_end(self):
    """``xs[end]``, ``M[end, end - 1]``: the parser refuses ``end`` in a subscript; it is
    read as ``size(xs, k)`` of the name the brackets follow, which the flattener evaluates."""
    stack = self.__dict__.setdefault("_hx_brackets", [])
    stack.append([getattr(self, "_hx_last_dotted", None), 1])
    try:
        return _front_end_bracketed(self)
    finally:
        stack.pop()


def _subscript_counted(self):
    stack = self.__dict__.get("_hx_brackets")
    found = _front_end_subscript(self)
    if stack:
        stack[-1][1] += 1  # the next subscript of the same brackets is the next dimension
    return found


#: the operator of ``lag[i].y`` as the parser leaves it (see :func:`_primary_with_end`)
MEMBER = "[]."


def _primary_with_end(self):
    token = self.token
    stack = self.__dict__.get("_hx_brackets")
    if token.kind is Kind.KEYWORD and token.text == "end" and stack and stack[-1][0]:
        self.at += 1
        base, dimension = stack[-1]
        return ir.Call("size", (ir.Ref(base), ir.IntLiteral(dimension)), ())
    return _or_member_of_element(self, _front_end_primary, "a subscript on an inner component")


def _or_member_of_element(self, parse, refusal: str):
    """``parse`` as the front end does; where it refuses a subscript on an earlier name with
    ``refusal``, the same tokens again as ``lag[i].y`` (:func:`_member_of_element`)."""
    start = self.at
    try:
        return parse(self)
    except _parse.ModelicaSyntaxError as error:
        if refusal not in str(error):
            raise
    self.at = start
    return _member_of_element(self)


def _member_of_element(self):
    """``lag[i].y``, ``lag[end].y``: a variable of an element of a component array.  The
    parser refuses a subscript before a dot; it is read as ``Binary(MEMBER, lag[i], "y")``,
    which the for-loop substitution carries like any expression and the flattener resolves to
    the variable ``lag[2].y`` once the subscript is known.  Only the last name of the chain
    may be subscripted after the dot (``lag[i].x[2]`` is refused)."""
    where = self._at(self.token)
    base = ir.Subscript(ir.Ref(self._dotted(), where), self._bracketed())
    rest = []
    while self._accept(Kind.OP, "."):
        rest.extend(self._dotted())
    if self._check(Kind.OP, "["):
        raise self._error(f"a subscript after a member of an "
                          f"element ({base.base.name}[...].{'.'.join(rest)}[...]) is not supported yet")
    return ir.Binary(MEMBER, base, ir.StringLiteral(".".join(rest)))


_front_end_prefix_expr = _flatten._prefix_expr


def _colons_as_ranges(node):
    """``A[:, 2]``: the bare colon, every index of its dimension k, as ``1:size(A, k)``."""
    if isinstance(node, ir.Subscript) and any(isinstance(i, ir.Colon) for i in node.indices):
        return ir.Subscript(node.base, tuple(
            ir.Range(ir.IntLiteral(1), ir.Call("size", (node.base, ir.IntLiteral(k)), ()))
            if isinstance(i, ir.Colon) else i for k, i in enumerate(node.indices, start=1)))
    return node


def _prefix_expr_with_colons(node, prefix, local, **options):
    """``c = M[:, 2]``: the flattener reads a range subscript as a slice (an array literal
    that array equations split element by element) but refuses the bare colon; it is read as
    the range of its whole dimension, whose size the flattener knows (as for ``end``).
    ``lag[2].y`` (a ``MEMBER`` node) becomes the name of the element's variable.

    An array literal's elements are prefixed like any expression: the front end returned
    ``{u, a}`` and ``[a, b; c, d]`` as they were, so in a component's ``v = M*{u, a}`` or
    ``D = diagonal({a, 10*a})*M`` the names were read as the enclosing model's (a silent wrong
    answer where it has an ``a``, "unknown variable" where not)."""
    if isinstance(node, ir.Array):
        return dataclasses.replace(node, elements=tuple(
            _prefix_expr_with_colons(e, prefix, local, **options) for e in node.elements))
    if isinstance(node, ir.Matrix):
        return dataclasses.replace(node, rows=tuple(
            tuple(_prefix_expr_with_colons(e, prefix, local, **options) for e in row) for row in node.rows))
    if isinstance(node, ir.Binary) and node.op == MEMBER:
        element_ref = _prefix_expr_with_colons(node.lhs, prefix, local, **options)
        if not isinstance(element_ref, ir.Ref):
            raise _flatten.FlattenError(f"a slice of a component array ({node.lhs.base.name}[...].{node.rhs.value})"
                                        f" is not supported{_flatten.at(node.lhs.base.span)}")
        return ir.Ref((*element_ref.parts, *node.rhs.value.split(".")), node.lhs.base.span)
    return _front_end_prefix_expr(_colons_as_ranges(node), prefix, local, **options)


_front_end_prefix_modification = _flatten._prefix_modification


def _subscripts(node):
    """The ``Subscript`` and ``MEMBER`` nodes in ``node``."""
    match node:
        case ir.Subscript():
            return [node]
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            return ([node] if op == MEMBER else []) + _subscripts(lhs) + _subscripts(rhs)
        case ir.Unary(operand=o):
            return _subscripts(o)
        case ir.Call(args=args, named=named):
            return [s for a in (*args, *(v for _, v in named)) for s in _subscripts(a)]
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            return _subscripts(c) + _subscripts(t) + _subscripts(o)
        case ir.Array(elements=elements):
            return [s for e in elements for s in _subscripts(e)]
        case ir.Matrix(rows=rows):
            return [s for r in rows for e in r for s in _subscripts(e)]
    return []


def _needs_values(mod, prefix) -> bool:
    found = _subscripts(mod.value) if mod.value is not None else []
    return any(isinstance(n, ir.Binary) or not all(isinstance(i, ir.IntLiteral) for i in n.indices)
               for n in found) or bool(prefix and found) or any(
        _needs_values(entry, prefix) for entry in mod.entries.values())


def _prefix_modification_with_subscripts(mod, prefix, local):
    """``output Real ylast = lag[end].y``, ``Real r[2] = A[1, :]`` inside a component: the
    front end prefixes a modification without the parameter values, which a subscript needs
    (refused inside a component: "subscripted references are not expanded here"; left as a
    ``Subscript`` at the top, where only literal subscripts are read later).  Such a
    modification is prefixed with the values; any other is left to the front end."""
    flattener = _current[0]
    if not mod or flattener is None or not _needs_values(mod, prefix):
        return _front_end_prefix_modification(mod, prefix, local)
    return ir.Modification(
        value=None if mod.value is None else _flatten._prefix_expr(
            mod.value, prefix, local, strict=False, values=flattener.values),
        entries={name: _prefix_modification_with_subscripts(entry, prefix, local)
                 for name, entry in mod.entries.items()})


_front_end_endpoint = _parse._Parser._endpoint


def _endpoint_of_element(self):
    """``connect(lag[i].y, lag[i + 1].u)``: the parser takes a subscript only on the last
    name of a connect endpoint; one on an earlier name is read as for an expression."""
    return _or_member_of_element(self, _front_end_endpoint, "must be on the last name")


def _is_member(node) -> bool:
    return isinstance(node, ir.Binary) and node.op == MEMBER


_front_end_substitute_equation = _flatten._substitute_equation


def _substitute_equation_in_members(node, values):
    """A ``for`` loop's index substituted into connect endpoints ``lag[i].y`` as well (the
    front end takes only a reference or a subscript as an endpoint)."""
    if isinstance(node, ir.Connect) and (_is_member(node.a) or _is_member(node.b)):
        return dataclasses.replace(node, a=_flatten._substitute(node.a, values),
                                   b=_flatten._substitute(node.b, values))
    return _front_end_substitute_equation(node, values)


_front_end_prefix_ref = _flatten._prefix_ref
#: True while a connect endpoint that names an element of a component array is resolved
_element_heads: list[bool] = [False]


def _prefix_ref_of_element(ref, prefix, local, **options):
    """``lag[2].y`` written in this class: its head ``lag[2]`` is an element of the local
    component array ``lag`` (only while a connect endpoint of that form is resolved)."""
    match = _ELEMENT.search(ref.parts[0]) if _element_heads[0] else None
    if match and ref.parts[0][:match.start()] in local:
        return ir.Ref((*prefix, *ref.parts), ref.span)
    return _front_end_prefix_ref(ref, prefix, local, **options)


_front_end_equation = _flatten._Flattener._equation


def _element_endpoint(flattener, end, prefix, local):
    """``lag[i + 1].u`` (a ``MEMBER`` node, the index known) as the reference ``lag[3].u``."""
    if not _is_member(end):
        return end
    base = end.lhs.base
    indices = tuple(_flatten._integer(_flatten._prefix_expr(i, prefix, local, values=flattener.values),
                                      flattener.values, f"a subscript on connect() endpoint {base.name!r}")
                    for i in end.lhs.indices)
    return ir.Ref((*base.parts[:-1], _flatten.element(base.parts[-1], indices), *end.rhs.value.split(".")),
                  base.span)


def _equation_with_element_connects(self, equation, prefix, local, **options):
    """``connect(lag[1].y, lag[2].u)``: the endpoints resolved to the elements' connectors,
    then joined by the front end like any other connect."""
    if not (isinstance(equation, ir.Connect) and (_is_member(equation.a) or _is_member(equation.b))):
        return _front_end_equation(self, equation, prefix, local, **options)
    equation = dataclasses.replace(equation, a=_element_endpoint(self, equation.a, prefix, local),
                                   b=_element_endpoint(self, equation.b, prefix, local))
    _element_heads[0] = True
    try:
        return _front_end_equation(self, equation, prefix, local, **options)
    finally:
        _element_heads[0] = False


_front_end_if_equation = _flatten._Flattener._if_equation


def _if_expressions(node):
    """The equations of an if-equation with a run-time condition as if-expressions, or None.

    Each branch (``else`` included) must hold the same number of plain equations; the k-th
    equations of the branches become one: ``lhs = if c1 then rhs1 elseif ... else rhsN`` where
    their left-hand sides agree, else the residual form ``0 = if c1 then lhs1 - rhs1 ...``."""
    bodies = [b.body for b in node.branches] + [node.otherwise]
    if not node.otherwise or any(len(b) != len(bodies[0]) for b in bodies) or not all(
            isinstance(e, ir.Equal) for b in bodies for e in b):
        return None
    equations = []
    for k in range(len(bodies[0])):
        same_lhs = all(b[k].lhs == bodies[0][k].lhs for b in bodies)
        value = (bodies[-1][k].rhs if same_lhs
                 else ir.Binary("-", bodies[-1][k].lhs, bodies[-1][k].rhs))
        for branch, body in zip(reversed(node.branches), reversed(bodies[:-1])):
            this = body[k].rhs if same_lhs else ir.Binary("-", body[k].lhs, body[k].rhs)
            value = ir.IfExpr(branch.condition, this, value)
        lhs = bodies[0][k].lhs if same_lhs else ir.IntLiteral(0)
        equations.append(ir.Equal(lhs, value, bodies[0][k].span))
    return equations


def _if_equation_at_run_time(self, node, prefix, local, *, scope, outer=None, initial=False,
                             defer=True):
    """``if time < tSwitch then der(x) = 1; else der(x) = -2; end if;``: the front end takes
    only if-equations whose condition is a parameter (choosing equations at flattening) and
    refuses the others.  Those are if-expressions, switching at events like any relation."""
    try:
        return _front_end_if_equation(self, node, prefix, local, scope=scope, outer=outer,
                                      initial=initial, defer=defer)
    except _flatten.FlattenError as error:
        if defer or "must be known when the model is flattened" not in str(error):
            raise
        equations = _if_expressions(node)
        if equations is None:
            raise
    for equation in equations:
        self._equation(equation, prefix, local, scope=scope, outer=outer, initial=initial)


_front_end_instantiate = _flatten._Flattener.instantiate
_front_end_section_equations = _flatten._section_equations
#: (flattener, prefix) of the instances being instantiated, innermost last
_instances: list[tuple[object, tuple[str, ...]]] = []


def _instantiate_tracked(self, found, scope, prefix, outer, floor, inners=None):
    _instances.append((self, tuple(prefix)))
    try:
        return _front_end_instantiate(self, found, scope, prefix, outer, floor, inners)
    finally:
        _instances.pop()


def _bound(node, flattener, prefix):
    """An integer range bound of a for loop in an instance's algorithm, or None: literals and
    this instance's own parameters only (their values are then structural)."""
    env = {}
    for name in set(names(node)):
        full = ".".join((*prefix, name))
        if full not in flattener.values:
            return None
        env[name] = flattener.values[full]
        if _recording:
            _recording[-1].add(full)
    try:
        value = _flatten.evaluate(node, env)
    except Exception:  # noqa: BLE001 - not evaluable here: left to the front end's refusal
        return None
    return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        and value == int(value) else None


def _substitute_statement(statement, mapping):
    from modelica.ir.rewrite import substitute as sub

    match statement:
        case ir.Assign(target=target, value=value):
            target = sub(target, mapping) if isinstance(target, ir.Subscript) else target
            return ir.Assign(target, sub(value, mapping))
        case ir.IfStatement(branches=branches, otherwise=otherwise):
            return ir.IfStatement(
                tuple(ir.StatementBranch(sub(b.condition, mapping),
                                         tuple(_substitute_statement(x, mapping) for x in b.body))
                      for b in branches),
                tuple(_substitute_statement(x, mapping) for x in otherwise))
        case ir.ForStatement(index=index, over=over, body=body):
            inner = {k: v for k, v in mapping.items() if k != index}
            return ir.ForStatement(index, sub(over, mapping),
                                   tuple(_substitute_statement(x, inner) for x in body))
    return statement


def _unrolled(section, flattener, prefix):
    """``for k in 1:n loop ... end for`` with bounds known at flattening, written out."""
    out = []
    for statement in section:
        if isinstance(statement, ir.ForStatement) and isinstance(statement.over, ir.Range):
            over = statement.over
            lo, hi = _bound(over.start, flattener, prefix), _bound(over.stop, flattener, prefix)
            step = 1 if over.step is None else _bound(over.step, flattener, prefix)
            if lo is not None and hi is not None and step:
                for k in range(lo, hi + (1 if step > 0 else -1), step):
                    body = [_substitute_statement(x, {statement.index: ir.IntLiteral(k)})
                            for x in statement.body]
                    out += _unrolled(body, flattener, prefix)
                continue
        out.append(statement)
    return out


def _section_equations_unrolled(section, owner):
    """An algorithm section of a model with ``for`` loops: the front end refuses loops in its
    symbolic execution; a loop whose range is known at flattening (literals, the instance's
    parameters, which become structural) is unrolled first."""
    if _instances and any(isinstance(x, ir.ForStatement) for x in section):
        flattener, prefix = _instances[-1]
        section = _unrolled(section, flattener, prefix)
    return _front_end_section_equations(section, owner)


# --------------------------------------------------------------------------------------
# final elements and display units: the front end reads both and drops them

#: where each component declared ``final`` was written: (file, line, column)
_FINAL: set[tuple[str, int, int]] = set()
#: flat variable name -> its ``displayUnit``, for the flattening under way (read by the reader)
DISPLAY_UNITS: dict[str, str] = {}


#: id of the ``max`` literal the front end gives an enumeration's variables -> (that literal, kept
#: alive so that the id stays its own, and the enumeration), for the flattening under way
_ENUMERATION_BOUNDS: dict[int, tuple[ir.IntLiteral, Enumeration]] = {}


def forget_flattening() -> None:
    """Before a flattening: what the last one recorded is not this one's."""
    DISPLAY_UNITS.clear()
    _FROM_RECORD.clear()
    _ENUMERATION_BOUNDS.clear()


_front_end_base_of = _flatten._base_of


def _base_of_remembering_enumerations(found, scope):
    """The front end lays a variable of an enumeration type down as an Integer with ``min = 1``,
    ``max = n``, the type forgotten.  The type (through ``type`` aliases) is kept aside, keyed by
    the ``max`` literal that this call makes for the variable (FMI 3.0 ``Enumeration``)."""
    base, attributes = _front_end_base_of(found, scope)
    current = found
    while isinstance(current, _flatten.Found):
        if current.cls.literals:
            bound = attributes.entries.get("max")
            if bound is not None and isinstance(bound.value, ir.IntLiteral):
                _ENUMERATION_BOUNDS[id(bound.value)] = (
                    bound.value, Enumeration(qualified_name(current), tuple(current.cls.literals)))
            break
        if current.cls.restriction != "type" or len(current.cls.extends) != 1:
            break
        current = scope.inside(current).resolve(current.cls.extends[0].type_name)
    return base, attributes


def enumeration_of(variable) -> Enumeration | None:
    """The enumeration type of a flat variable of the last flattening (None: not one, or its
    ``max`` was modified, so that it is exported as a plain Integer)."""
    entry = _ENUMERATION_BOUNDS.get(id(variable.maximum))
    return entry[1] if entry is not None and entry[0] is variable.maximum else None

_front_end_component_clause = _parse._Parser._component_clause
_front_end_parser_init = _parse._Parser.__init__


def _parser_init_forgetting(self, source, filename="<string>", *args, **kwargs):
    """A file parsed anew: what an earlier parse of it declared final is forgotten."""
    stale = {key for key in _FINAL if key[0] == str(filename)}
    _FINAL.difference_update(stale)
    _front_end_parser_init(self, source, filename, *args, **kwargs)



def _span_key(span):
    return (str(span.file), span.line, span.column) if span is not None else None


def _component_clause_final(self, *, replaceable=False):
    """``final parameter Real zTouch = ...``: the parser accepts ``final`` and drops it, so a
    modifier could still override the element, silently.  The declarations are remembered."""
    at, final = self.at, False
    while (token := self.tokens[at]).kind is Kind.KEYWORD:
        final = final or token.text == "final"
        at += 1
    declared = _front_end_component_clause(self, replaceable=replaceable)
    if final:
        _FINAL.update(_span_key(c.span) for c in declared if c.span is not None)
    return declared


#: the field modifiers that a record binding (``planner(par = par)``) was split into, held for
#: the flattening under way: they bind a final field to the same field of another record
_FROM_RECORD: dict[int, object] = {}  # id -> the modifier, kept alive
_front_end_record_binding = _flatten._Flattener._record_binding


def _record_binding_split(self, outer, merged, found, prefix):
    split = _front_end_record_binding(self, outer, merged, found, prefix)
    _FROM_RECORD.update((id(entry), entry) for name, entry in split.entries.items() if name not in outer.entries)
    return split


def is_final(component) -> bool:
    """Whether the declaration of ``component`` (an ``ir.Component`` of a parsed file) says ``final``."""
    return _span_key(component.span) in _FINAL


def _refuse_modified_final(component, path, outer):
    """A ``final`` element admits no modifier from outside (Modelica 3.6, 7.2.6); binding the
    whole record that holds it (``par = par``) is no modifier of the element."""
    if _FROM_RECORD.get(id(outer)) is outer:
        return
    if _span_key(component.span) in _FINAL and (outer.entries or outer.value is not None):
        where = f"{component.span.file}:{component.span.line}: " if component.span is not None else ""
        raise _flatten.FlattenError(
            f"{where}{'.'.join(path)} is final and cannot be modified (a derived parameter: set what it "
            "is derived from instead)")


_front_end_leaf = _flatten._Flattener._leaf


def _leaf_keeping_display_unit(self, component, path, total, base, variability):
    """``Real phi(unit = "rad", displayUnit = "deg")``: the flat variable has no display unit;
    it is kept aside for the modelDescription (FMI 2.0 ``displayUnit``)."""
    _front_end_leaf(self, component, path, total, base, variability)
    entry = total.entries.get("displayUnit")
    if entry is not None and isinstance(entry.value, ir.StringLiteral) and entry.value.value:
        DISPLAY_UNITS[".".join(path)] = entry.value.value


_front_end_extends_member = _flatten._extends_member


def _extends_member_with_constants(member, picked_up, writer, name):
    """``extends PartialClosedLoop(ref(psi = {0, 2.8*D2R, ...}))``, ``import ...Constants.D2R``:
    the front end puts a package constant's value into a component's own modification (where the
    component is declared) but not into a modification an ``extends`` clause writes, so the
    binding named ``D2R`` and was refused ("bound to non-parameter").  Such a modification's
    constants are resolved in the scope that wrote it, as the front end does for the others; a
    name that is a component of the writing class is left alone, as there."""
    if picked_up is not None and writer.chain:
        local = frozenset(c.name for c in writer.chain[0].components)
        picked_up = _flatten._literal_modification(picked_up, writer, local)
    return _front_end_extends_member(member, picked_up, writer, name)


def install() -> None:
    """Put the corrections in place (idempotent)."""
    _flatten._rebind = _rebind_keeping_modifiers
    _flatten._extends_member = _extends_member_with_constants
    _flatten._integer = _integer_recorded
    _flatten._boolean = _boolean_recorded
    _flatten._inline = _inline_or_keep
    _flatten._index_value = _index_value_of_matrix
    _flatten._prefix_expr = _prefix_expr_with_colons
    _flatten._prefix_modification = _prefix_modification_with_subscripts
    _flatten._prefix_ref = _prefix_ref_of_element
    _flatten._substitute_equation = _substitute_equation_in_members
    _flatten._Flattener._equation = _equation_with_element_connects
    _parse._Parser._endpoint = _endpoint_of_element
    _flatten._Flattener._component = _component_indexing_outer
    _flatten._Flattener._leaf = _leaf_keeping_display_unit
    _flatten._base_of = _base_of_remembering_enumerations
    _parse._Parser._component_clause = _component_clause_final
    _parse._Parser.__init__ = _parser_init_forgetting
    _flatten._Flattener._record_binding = _record_binding_split
    _flatten._Flattener._if_equation = _if_equation_at_run_time
    _flatten._Flattener.instantiate = _instantiate_tracked
    _flatten._section_equations = _section_equations_unrolled
    _parse._Parser._dotted = _dotted_remembered
    _parse._Parser._bracketed = _bracketed_with_end
    _parse._Parser._subscript = _subscript_counted
    _parse._Parser._primary = _primary_with_end
