"""The Modelica parser (fmuexport/syntax): every construct of the 3.6 grammar into its exact tree,
precedence, errors with their line and column, ``parse(unparse(x)) == x``, and the libraries.

The Modelica Standard Library comes from ``../shared/msl`` (the tests that read it skip, saying
so, where it is absent): a sample of its files in the default tier, every file (parse and round
trip) in the slow tier.
"""

from __future__ import annotations

import ast as python_ast
import doctest
import pickle
import random
from pathlib import Path

import pytest

from fmuexport.errors import ExportError
from fmuexport.syntax import (ModelicaSyntaxError, ast, parse, parse_annotation, parse_expression, parse_file,
                              unparse)
from fmuexport.syntax.lexer import tokenize

ROOT = Path(__file__).resolve().parents[1]


def _shared() -> Path:
    """``../shared`` beside the repository's root; in a git worktree, beside the main checkout's."""
    candidates = [ROOT.parent / "shared"]
    git = ROOT / ".git"
    if git.is_file():  # a worktree: "gitdir: <main>/.git/worktrees/<name>"
        candidates.append(Path(git.read_text().split("gitdir:", 1)[1].strip()).parents[2].parent / "shared")
    return next((c for c in candidates if c.is_dir()), candidates[0])


MSL = _shared() / "msl"
MSL_FILES = sorted(MSL.rglob("*.mo")) if (MSL / "Modelica" / "package.mo").is_file() else []
needs_msl = pytest.mark.skipif(not MSL_FILES, reason=f"the Modelica Standard Library is not at {MSL} "
                                                     "(it comes with ../shared/msl)")
OWN_FILES = sorted((ROOT / "modelica" / "HexLow").rglob("*.mo")) + sorted((ROOT / "tests" / "models").rglob("*.mo"))


# ------------------------------------------------------------------------------------------------
# Building expected trees


def N(dotted: str) -> ast.Name:
    return ast.Name(tuple(dotted.lstrip(".").split(".")), dotted.startswith("."))


def R(*parts, fq: bool = False) -> ast.ComponentRef:
    """``R("a", P("b", I(1)), "c")`` is ``a.b[1].c``; ``R("a.b")`` is ``a.b``."""
    out = []
    for p in parts:
        out.extend(ast.RefPart(n) for n in p.split(".")) if isinstance(p, str) else out.append(p)
    return ast.ComponentRef(tuple(out), fq)


def P(name: str, *subscripts) -> ast.RefPart:
    return ast.RefPart(name, subscripts)


def I(n: int) -> ast.Integer:  # noqa: E743
    return ast.Integer(n)


def B(op: str, lhs, rhs) -> ast.Binary:
    return ast.Binary(op, lhs, rhs)


def U(op: str, operand) -> ast.Unary:
    return ast.Unary(op, operand)


def C(function, *args, named=(), iterators=()) -> ast.Call:
    return ast.Call(R(function) if isinstance(function, str) else function, args, tuple(named), tuple(iterators))


def M(binding=None, arguments=None, assign=False) -> ast.Modification:
    return ast.Modification(arguments, binding, assign)


def EM(name: str, binding=None, arguments=None, each=False, final=False, description="") -> ast.ElementModification:
    modification = M(binding, arguments) if binding is not None or arguments is not None else None
    return ast.ElementModification(N(name), modification, each, final, description)


def CM(*arguments) -> ast.ClassModification:
    return ast.ClassModification(arguments)


a, b, c, x, y = R("a"), R("b"), R("c"), R("x"), R("y")


def only_class(text: str) -> ast.ClassDef:
    (definition,) = parse(text, "t.mo").classes
    return definition


def elements(body: str) -> tuple[ast.Element, ...]:
    return only_class(f"model M\n{body}\nend M;").composition.elements


def equations(body: str) -> tuple[ast.Equation, ...]:
    (section,) = only_class(f"model M\nequation\n{body}\nend M;").composition.equations
    return section.equations


def statements(body: str) -> tuple[ast.Statement, ...]:
    (section,) = only_class(f"function f\nalgorithm\n{body}\nend f;").composition.algorithms
    return section.statements


def error(text: str, parse_as=None) -> str:
    with pytest.raises(ModelicaSyntaxError) as info:
        (parse_as or (lambda t: parse(t, "t.mo")))(text)
    return str(info.value)


# ------------------------------------------------------------------------------------------------
# Lexical units


def test_tokens_keywords_operators_numbers_strings_and_quoted_names():
    tokens = tokenize("x1 := 'a b' .* 2.5e-3 <> \"s\\\"\\n\" /* c */ end // d\n.5 2. 3E2 7", "t.mo")
    assert tokens.kinds == ["IDENT", ":=", "IDENT", ".*", "REAL", "<>", "STRING", "end", "REAL", "REAL", "REAL",
                            "INT", "EOF"]
    assert tokens.values[2] == "'a b'"  # the quotes are part of the name: 'x' and x differ
    assert tokens.values[6] == 's"\n'
    assert [tokens.position(o) for o in tokens.offsets[7:9]] == [(1, 42), (2, 1)]


def test_every_escape_of_the_specification_and_no_other():
    assert parse_expression(r'"\'\"\?\\\a\b\f\n\r\t\v"') == ast.String("'\"?\\\a\b\f\n\r\t\v")
    assert error(r'"a\qb"', parse_expression) == "<expr>:1:3: unknown escape '\\q' in a string (Modelica has " \
                                                 "\\' \\\" \\? \\\\ \\a \\b \\f \\n \\r \\t \\v)"


def test_max_munch_reads_a_real_before_an_elementwise_operator():
    assert parse_expression("2.*x") == B("*", ast.Real(2.0), x)
    assert parse_expression("2 .* x") == B(".*", I(2), x)
    assert parse_expression("1.e3") == ast.Real(1000.0)
    assert parse_expression("1e3").text == "1e3"


# ------------------------------------------------------------------------------------------------
# Expressions

EXPRESSIONS = [
    ("-2^2", U("-", B("^", I(2), I(2)))),
    ("-a*b", U("-", B("*", a, b))),
    ("-a + b", B("+", U("-", a), b)),
    ("(-a)*b", B("*", U("-", a), b)),
    ("a - b - c", B("-", B("-", a, b), c)),
    ("a - (b - c)", B("-", a, B("-", b, c))),
    ("a / b * c", B("*", B("/", a, b), c)),
    ("a + b * c ^ 2", B("+", a, B("*", b, B("^", c, I(2))))),
    ("a .+ b .* c ./ x .- y .^ 2", B(".-", B(".+", a, B("./", B(".*", b, c), x)), B(".^", y, I(2)))),
    ("a < b and not c or x >= y", B("or", B("and", B("<", a, b), U("not", c)), B(">=", x, y))),
    ("not a == b", U("not", B("==", a, b))),
    ("a <> b", B("<>", a, b)),
    ("a or b and c", B("or", a, B("and", b, c))),
    ("1:n", ast.Range(I(1), R("n"))),
    ("1:2:n", ast.Range(I(1), R("n"), I(2))),
    ("a + 1:b", ast.Range(B("+", a, I(1)), b)),
    ("if a then b elseif c then x else y", ast.IfExpression(((a, b), (c, x)), y)),
    ("1 + (if a then b else c)", B("+", I(1), ast.IfExpression(((a, b),), c))),
    ("true and false", B("and", ast.Boolean(True), ast.Boolean(False))),
    (".Modelica.Constants.pi", R("Modelica.Constants.pi", fq=True)),
    ("a[i].b[j, :].c", R(P("a", R("i")), P("b", R("j"), ast.Colon()), "c")),
    ("x[end - 1]", R(P("x", B("-", ast.End(), I(1))))),
    ("x[2:end]", R(P("x", ast.Range(I(2), ast.End())))),
    ("f(a, b, k = 2)", C("f", a, b, named=[("k", I(2))])),
    ("f()", C("f")),
    ("f(k = g(x), m = 1)", C("f", named=[("k", C("g", x)), ("m", I(1))])),
    ("a.b[1].f(x)", C(R("a", P("b", I(1)), "f"), x)),
    ("der(x)", C("der", x)),
    ("initial()", C("initial")),
    ("pure(f(x))", C("pure", C("f", x))),
    ("sum(x[i] for i in 1:n)", C("sum", R(P("x", R("i"))), iterators=[ast.Iterator("i", ast.Range(I(1), R("n")))])),
    ("sum(a[i, j] for i, j in 1:3)", C("sum", R(P("a", R("i"), R("j"))),
                                        iterators=[ast.Iterator("i"), ast.Iterator("j", ast.Range(I(1), I(3)))])),
    ("g(function h(k = 1), x)", C("g", ast.FunctionArgument(N("h"), (("k", I(1)),)), x)),
    ("g(f = function .A.h())", C("g", named=[("f", ast.FunctionArgument(N(".A.h")))])),
    ("{a, b, c}", ast.ArrayConstructor((a, b, c))),
    ("{{1, 2}, {3, 4}}", ast.ArrayConstructor((ast.ArrayConstructor((I(1), I(2))),
                                               ast.ArrayConstructor((I(3), I(4)))))),
    ("{f(i) for i in 1:n}", ast.ArrayComprehension(C("f", R("i")), (ast.Iterator("i", ast.Range(I(1), R("n"))),))),
    ("[a, b; c, x]", ast.Matrix(((a, b), (c, x)))),
    ("[a; b]", ast.Matrix(((a,), (b,)))),
    ("(a, , b)", ast.OutputList((a, None, b))),
    ("(a)", a),
    ("((a + b))", B("+", a, b)),
    ('"a" + "b"', B("+", ast.String("a"), ast.String("b"))),
    ("'quoted name'.x", R(P("'quoted name'"), "x")),
    ("1e-3", ast.Real(0.001)),
    ("2", I(2)),
]


@pytest.mark.parametrize(("text", "tree"), EXPRESSIONS, ids=[t for t, _ in EXPRESSIONS])
def test_expression_tree(text, tree):
    assert parse_expression(text) == tree
    assert parse_expression(unparse(tree)) == tree


@pytest.mark.parametrize(("text", "message"), [
    ("2^3^4", "1:4: '^' does not chain: write (a^b)^c or a^(b^c)"),
    ("a < b < c", "1:7: relations do not chain: '<' followed by '<'; combine them with 'and', or parenthesize"),
    ("a * -b", "1:5: a sign starts an expression, it cannot follow an operator: write '(-x)'"),
    ("not not a", "1:5: 'not not' is not an expression: parenthesize the inner one, 'not (not x)'"),
    ("f(k = 1, 2)", "1:10: expected a named argument 'name = value' after a named argument of 'f', found '2'"),
    ("{}", "1:2: expected an expression after '{', found '}'"),
    ("if a then b", "1:12: expected 'else' or 'elseif' in the if-expression, found the end of the text"),
    ("a +", "1:4: expected an expression after '+', found the end of the text"),
    ("a b", "1:3: expected the end of the text after the expression, found 'b'"),
    ("x[1", "1:4: expected ',' or ']' in the subscripts, found the end of the text"),
    ("a.", "1:3: expected an identifier in the name, found the end of the text"),
])
def test_expression_error(text, message):
    assert error(text, parse_expression) == f"<expr>:{message}"


def test_unparse_parenthesizes_only_where_the_grammar_needs_it():
    for text in ["a - (b - c)", "(-a) * b", "-a * b", "(a^b)^c", "a^(b^c)", "x^(-1)", "(a < b) == c",
                 "not (a and b)", "(1:3) * 2", "(if a then b else c) + 1", "a + (-b)", "2 .^ x", "-(-a)"]:
        assert unparse(parse_expression(text)) == text


def test_unparse_of_a_node_that_is_not_one():
    with pytest.raises(TypeError):
        unparse(object())


# ------------------------------------------------------------------------------------------------
# Classes


def test_stored_definition_within_and_final():
    d = parse("within A.B;\nfinal model M end M;\nfunction f end f;", "t.mo")
    assert d.within == N("A.B") and d.file == "t.mo"
    assert [(k.name, k.restriction, k.final) for k in d.classes] == [("M", "model", True), ("f", "function", False)]
    assert parse("within;\npackage P end P;", "t.mo").within == ast.Name(())
    assert parse("package P end P;", "t.mo").within is None
    assert parse("", "t.mo") == ast.StoredDefinition(None, (), "t.mo")


@pytest.mark.parametrize(("prefixes", "restriction", "purity"), [
    ("class", "class", None), ("model", "model", None), ("record", "record", None),
    ("operator record", "operator record", None), ("block", "block", None), ("connector", "connector", None),
    ("expandable connector", "expandable connector", None), ("type", "type", None), ("package", "package", None),
    ("function", "function", None), ("pure function", "function", "pure"), ("impure function", "function", "impure"),
    ("operator function", "operator function", None), ("impure operator function", "operator function", "impure"),
    ("operator", "operator", None),
])
def test_class_prefixes(prefixes, restriction, purity):
    for head, partial, encapsulated in [("", False, False), ("partial ", True, False),
                                        ("encapsulated partial ", True, True)]:
        k = only_class(f"{head}{prefixes} C \"d\" end C;")
        assert (k.restriction, k.purity, k.partial, k.encapsulated, k.description) == \
            (restriction, purity, partial, encapsulated, "d")


def test_short_class_with_prefixes_subscripts_and_modification():
    k = only_class('type V = input Real[3](each unit = "m") "a vector" annotation(A = 1);')
    assert k == ast.ClassDef("V", "type", "short", description="a vector", base=N("Real"), base_prefixes=("input",),
                             base_subscripts=(I(3),), modification=CM(EM("unit", ast.String("m"), each=True)),
                             annotation=ast.Annotation("A = 1"))


def test_enumerations_and_der():
    assert only_class('type E = enumeration(one "the first", two annotation(x = 1)) "e";') == ast.ClassDef(
        "E", "type", "enumeration", description="e",
        literals=(ast.EnumLiteral("one", "the first"), ast.EnumLiteral("two", "", ast.Annotation("x = 1"))))
    assert only_class("type E = enumeration(:);").literals is None
    assert only_class("type E = enumeration();").literals == ()
    assert only_class("function df = der(f, x, y);") == ast.ClassDef("df", "function", "der", base=N("f"),
                                                                     der_variables=("x", "y"))


def test_long_class_and_class_extends():
    k = only_class('model extends Base(k = 2) "d"\n  Real x;\nend Base;')
    assert (k.kind, k.name, k.modification, k.description) == ("extends", "Base", CM(EM("k", I(2))), "d")
    assert [e.name for e in k.composition.elements] == ["x"]


def test_public_and_protected_sections():
    found = elements("Real a;\nprotected\nReal b;\nimport A.B;\npublic\nReal c;")
    assert [(type(e).__name__, e.visibility) for e in found] == [
        ("Component", "public"), ("Component", "protected"), ("Import", "protected"), ("Component", "public")]


def test_the_four_imports():
    assert elements('import SI = Modelica.Units.SI "units";\nimport A.B.*;\nimport A.B .*;\nimport A.B.{C, D};\n'
                    'import A.B.C;') == (
        ast.Import("renamed", N("Modelica.Units.SI"), "SI", description="units"),
        ast.Import("unqualified", N("A.B")), ast.Import("unqualified", N("A.B")),
        ast.Import("multiple", N("A.B"), names=("C", "D")), ast.Import("qualified", N("A.B.C")))


def test_extends_with_modification_and_annotation():
    (e,) = elements("extends .A.Base(k = 2, redeclare package Medium = W) annotation(IconMap(x = 1));")
    redeclared = ast.ClassDef("Medium", "package", "short", base=N("W"), redeclare=True)
    assert e == ast.Extends(N(".A.Base"), CM(EM("k", I(2)), ast.ElementRedeclaration(redeclared)),
                            ast.Annotation("IconMap(x = 1)"))


def test_extends_with_inheritance_breaks():
    (e,) = elements("extends A(break x, break connect(a.p, b[1].n), k = 1);")
    assert e.modification.arguments == (ast.InheritanceBreak("x"),
                                        ast.InheritanceBreak(connect=(R("a.p"), R(P("b", I(1)), "n"))),
                                        EM("k", I(1)))


def test_a_component_clause_is_one_component_per_declaration_with_the_clause_prefixes():
    found = elements('flow discrete input Real[3] a = x, b[2](start = 1) "b";')
    common = dict(type_name=N("Real"), type_subscripts=(I(3),), connector_type="flow", variability="discrete",
                  causality="input")
    assert found == (ast.Component("a", modification=M(x), **common),
                     ast.Component("b", subscripts=(I(2),), modification=M(arguments=CM(EM("start", I(1)))),
                                   description="b", **common))


@pytest.mark.parametrize(("text", "fields"), [
    ("stream Real v;", dict(connector_type="stream")),
    ("parameter Real v = 1;", dict(variability="parameter", modification=M(I(1)))),
    ("constant Integer v := 3;", dict(variability="constant", type_name=N("Integer"),
                                      modification=M(I(3), assign=True))),
    ("output Real v;", dict(causality="output")),
    ("redeclare final inner outer Real v;", dict(redeclare=True, final=True, inner=True, outer=True)),
    ("replaceable Real v constrainedby Real(min = 0) \"d\" annotation(A);",
     dict(replaceable=True, constraining=ast.ConstrainingClause(N("Real"), CM(EM("min", I(0)))), description="d",
          annotation=ast.Annotation("A"))),
    ("Real v if a > 0 \"optional\";", dict(condition=B(">", a, I(0)), description="optional")),
    ("Real v(start = 1) = 2;", dict(modification=M(I(2), CM(EM("start", I(1)))))),
    ("Real v = break;", dict(modification=M(ast.BreakBinding()))),
])
def test_component_prefixes_and_declaration(text, fields):
    (component,) = elements(text)
    assert component == ast.Component(**{"name": "v", "type_name": N("Real"), **fields})


def test_modification_arguments():
    (k,) = elements("M m(each final a.b = 1 \"d\", c(d = 2) = 3, redeclare each Real e = 4, "
                    "redeclare replaceable model R = S constrainedby T(x = 1), final replaceable Real f, "
                    "redeclare function g = h);")
    each_real = ast.Component("e", N("Real"), modification=M(I(4)), redeclare=True)
    model = ast.ClassDef("R", "model", "short", base=N("S"), redeclare=True, replaceable=True,
                         constraining=ast.ConstrainingClause(N("T"), CM(EM("x", I(1)))))
    real = ast.Component("f", N("Real"), final=True, replaceable=True)
    assert k.modification.arguments.arguments == (
        EM("a.b", I(1), each=True, final=True, description="d"),
        ast.ElementModification(N("c"), M(I(3), CM(EM("d", I(2))))),
        ast.ElementRedeclaration(each_real, each=True),
        ast.ElementRedeclaration(model, replaceable=True, constraining=model.constraining),
        ast.ElementReplaceable(real, final=True),
        ast.ElementRedeclaration(ast.ClassDef("g", "function", "short", base=N("h"), redeclare=True)),
    )


def test_replaceable_class_with_its_description_after_constrainedby():
    (k,) = elements('replaceable package Medium = A.B constrainedby A.P "Medium"\n'
                    '  annotation(choicesAllMatching = true);')
    assert (k.replaceable, k.constraining.type_name, k.description, k.annotation.text) == \
        (True, N("A.P"), "Medium", "choicesAllMatching = true")
    assert error('model M replaceable package P = Q "a" constrainedby R "b"; end M;') == \
        "t.mo:1:55: 'P' has a description both before and after 'constrainedby'"


def test_equations():
    assert equations('a = b "d" annotation(x);\nconnect(p[i].n, .q.r[j].s) annotation(Line(points={{0,0},{1,1}}));\n'
                     'assert(x > 0, "positive");\n(a, , b) = f(x);') == (
        ast.Equality(a, b, "d", ast.Annotation("x")),
        ast.Connect(R(P("p", R("i")), "n"), R("q", P("r", R("j")), "s", fq=True),
                    annotation=ast.Annotation("Line(points={{0,0},{1,1}})")),
        ast.CallEquation(C("assert", B(">", x, I(0)), ast.String("positive"))),
        ast.Equality(ast.OutputList((a, None, b)), C("f", x)))


def test_structured_equations():
    assert equations("if a then x = 1; elseif b then x = 2; else x = 3; end if;\n"
                     "for i in 1:n, j loop x[i] = y[j]; end for;\n"
                     "when sample(0, 1) then reinit(x, 0); elsewhen initial() then y = pre(y); end when;") == (
        ast.IfEquation(((a, (ast.Equality(x, I(1)),)), (b, (ast.Equality(x, I(2)),))), (ast.Equality(x, I(3)),)),
        ast.ForEquation((ast.Iterator("i", ast.Range(I(1), R("n"))), ast.Iterator("j")),
                        (ast.Equality(R(P("x", R("i"))), R(P("y", R("j")))),)),
        ast.WhenEquation(((C("sample", I(0), I(1)), (ast.CallEquation(C("reinit", x, I(0))),)),
                          (C("initial"), (ast.Equality(y, C("pre", y)),)))))


def test_statements():
    assert statements('x := 1 "d";\n(a, b) := f(x);\n(, b) := f(x);\ng(x);\nbreak;\nreturn;\n'
                      'if a then x := 1; elseif b then x := 2; else x := 3; end if;\n'
                      'for i in 1:3 loop x := x + i; end for;\nwhile x < 3 loop x := x + 1; end while;\n'
                      'when a then y := 1; elsewhen b then y := 2; end when;') == (
        ast.Assignment(x, I(1), "d"),
        ast.Assignment(ast.OutputList((a, b)), C("f", x)),
        ast.Assignment(ast.OutputList((None, b)), C("f", x)),
        ast.CallStatement(C("g", x)), ast.Break(), ast.Return(),
        ast.IfStatement(((a, (ast.Assignment(x, I(1)),)), (b, (ast.Assignment(x, I(2)),))),
                        (ast.Assignment(x, I(3)),)),
        ast.ForStatement((ast.Iterator("i", ast.Range(I(1), I(3))),), (ast.Assignment(x, B("+", x, R("i"))),)),
        ast.WhileStatement(B("<", x, I(3)), (ast.Assignment(x, B("+", x, I(1))),)),
        ast.WhenStatement(((a, (ast.Assignment(y, I(1)),)), (b, (ast.Assignment(y, I(2)),)))))


def test_sections_in_order_initial_ones_marked():
    k = only_class("model M\n  Real x;\ninitial equation\n  x = 1;\nequation\n  der(x) = -x;\n"
                   "initial algorithm\n  x := 2;\nalgorithm\n  x := 3;\nend M;")
    assert [s.initial for s in k.composition.equations] == [True, False]
    assert [s.initial for s in k.composition.algorithms] == [True, False]
    assert k.composition.equations[1].equations == (ast.Equality(C("der", x), U("-", x)),)


@pytest.mark.parametrize(("clause", "external"), [
    ('external "C" y = f(a, 2) annotation(Library = "m");',
     ast.External("C", y, "f", (a, I(2)), ast.Annotation('Library = "m"'))),
    ('external "builtin";', ast.External("builtin")),
    ("external;", ast.External()),
    ('external "C" f(x, size(x, 1));', ast.External("C", None, "f", (x, C("size", x, I(1))))),
])
def test_external_clause(clause, external):
    k = only_class(f"function f\n  input Real x;\n{clause}\n  annotation(Inline = true);\nend f;")
    assert k.composition.external == external
    assert k.composition.annotation == ast.Annotation("Inline = true")


def test_description_strings_are_joined():
    (k,) = elements('Real x "a" + "b" + "c";')
    assert k.description == "abc"
    assert only_class('model M "x" + "y" end M;').description == "xy"


# ------------------------------------------------------------------------------------------------
# Annotations


def test_annotations_are_kept_as_their_text_and_parsed_on_demand_once():
    text = 'model M\n  Real x annotation (Dialog(group = "G", enable = a > 1),\n    Evaluate = true);\nend M;'
    (k,) = parse(text, "t.mo").classes[0].composition.elements
    assert k.annotation.text == 'Dialog(group = "G", enable = a > 1),\n    Evaluate = true'
    assert (k.annotation.span.line, k.annotation.span.column) == (2, 21)
    modification = parse_annotation(k.annotation)
    assert modification == CM(EM("Dialog", arguments=CM(EM("group", ast.String("G")), EM("enable", B(">", a, I(1))))),
                              EM("Evaluate", ast.Boolean(True)))
    assert parse_annotation(k.annotation) is modification
    evaluate = modification.arguments[1]
    assert (evaluate.span.file, evaluate.span.line, evaluate.span.column) == ("t.mo", 3, 5)


def test_annotation_text_keeps_strings_comments_and_parentheses_inside():
    text = 'model M annotation(Documentation(info = "<html>) (</html>"), x = 1 /* ) */ // )\n); end M;'
    annotation = only_class(text).composition.annotation
    assert annotation.text == 'Documentation(info = "<html>) (</html>"), x = 1 /* ) */ // )\n'
    assert parse_annotation(annotation).arguments[1] == EM("x", I(1))


def test_an_error_inside_an_annotation_is_reported_where_it_is():
    k = only_class("model M\n  Real x annotation(Dialog(group = ));\nend M;")
    with pytest.raises(ModelicaSyntaxError) as info:
        parse_annotation(k.composition.elements[0].annotation)
    assert str(info.value) == "t.mo:2:36: expected an expression after '=', found ')'"


# ------------------------------------------------------------------------------------------------
# Errors


@pytest.mark.parametrize(("text", "message"), [
    ("model M\n  Real x\nend M;", "3:1: expected ';' after the component declaration, found 'end'"),
    ("model M\n  Real x;\nend N;", "3:5: the class 'M' ends with 'end N'"),
    ("model M\nequation\n  x = ;\nend M;", "3:7: expected an expression after '=', found ';'"),
    ("model M\nequation\n  x + 1;\nend M;", "3:8: expected '=' in the equation, found ';'"),
    ('model M\n  Real x = "abc;\nend M;', "2:12: unterminated string: '\"' without its closing '\"'"),
    ("model M\n  /* open\nend M;", "2:3: unterminated comment: '/*' without '*/'"),
    ("model M\n  Real x = 1 # 2;\nend M;", "2:14: unexpected character '#'"),
    ("model M\n  Real x annotation(Dialog(;\nend M;",
     "2:20: the annotation's '(' is not closed: ')' expected before the end of the file"),
    ("model M\n  Real end;\nend M;",
     "2:8: expected an identifier as the name of a component of type 'Real', found the keyword 'end'"),
    ("model M\n  Real x;\n",
     "3:1: expected 'end M' or an element, a section or the annotation of the class 'M', found the end of the file"),
    ("model M\n  Real x;\nend M", "3:6: expected ';' after the definition of the class 'M', found the end of the file"),
    ("modle M end M;", "1:1: expected a class definition at the top level of the file, found 'modle'"),
    ("model M\nequation\n  if x then y = 1; end when;\nend M;",
     "3:24: expected 'if' after 'end' of the if-equation, found 'when'"),
    ("model M\n  Real x(start = 1;\nend M;", "2:19: expected ',' or ')' in the modification, found ';'"),
    ("function f\nalgorithm\n  x = 1;\nend f;", "3:5: expected ':=' or '(' after 'x' in the statement, found '='"),
    ("model M\n  annotation(x = 1);\n  Real y;\nend M;",
     "3:3: expected 'end M' after the annotation of the class 'M' (the class annotation comes last), found 'Real'"),
    ("within A.B\nmodel M end M;", "2:1: expected ';' after the 'within' clause, found 'model'"),
    ("model M\n  annotation;\nend M;", "2:13: expected '(' after 'annotation', found ';'"),
    ("model M\n  extends A(break);\nend M;",
     "2:18: expected an identifier after 'break' in the extends clause, found ')'"),
    ("model M\nequation\n  connect(a, 1);\nend M;", "3:14: expected a connector in 'connect(...)', found '1'"),
    ("model M\n  M m(redeclare model X end X);\nend M;",
     "2:25: expected '=' after 'model X' (a class in a modification is a short class), found 'end'"),
    ("model M\n  Real x;\nend M;\nReal y;", "4:1: expected a class definition after the class 'M', found 'Real'"),
    ("model M \"d\" + \nend M;", "2:1: expected a string after '+' in the description, found 'end'"),
    ("package P\n  model M \"x\" end M\nend P;",
     "3:1: expected ';' after the definition of the class 'M', found 'end'"),
])
def test_syntax_error_says_where_what_was_expected_and_what_was_found(text, message):
    assert error(text) == f"t.mo:{message}"


def test_syntax_error_is_an_export_error_with_its_place():
    with pytest.raises(ExportError) as info:
        parse("model M\n  Real x\nend M;", "lib/m.mo")
    e = info.value
    assert isinstance(e, ModelicaSyntaxError)
    assert (e.file, e.line, e.column, e.message) == ("lib/m.mo", 3, 1, "expected ';' after the component "
                                                                       "declaration, found 'end'")
    assert str(pickle.loads(pickle.dumps(e))) == str(e)


def test_a_nesting_too_deep_for_the_stack_is_a_syntax_error():
    assert "nests too deeply" in error("(" * 3000 + "x" + ")" * 3000, parse_expression)
    assert "nests too deeply" in error("package P " * 3000)


def test_parse_file_reads_utf8_tolerates_a_bom_and_says_what_it_cannot_read(tmp_path):
    (tmp_path / "bom.mo").write_bytes(b"\xef\xbb\xbfmodel M \"\xc3\xa9\" end M;\n")
    d = parse_file(tmp_path / "bom.mo")
    assert d.classes[0].description == "é" and d.file == str(tmp_path / "bom.mo")
    (tmp_path / "latin1.mo").write_bytes(b"model M\n  Real x \"\xe9\";\nend M;\n")
    with pytest.raises(ModelicaSyntaxError, match=r"latin1.mo:2:11: not UTF-8 text \(byte 0xe9\)"):
        parse_file(tmp_path / "latin1.mo")
    with pytest.raises(ModelicaSyntaxError, match="missing.mo:1:1: cannot read the file"):
        parse_file(tmp_path / "missing.mo")
    (tmp_path / "binary.mo").write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ModelicaSyntaxError):
        parse_file(tmp_path / "binary.mo")


def test_spans_say_where_each_node_was_written():
    d = parse("within P;\nmodel M\n  parameter Real k = 2*x;\nequation\n  y = k;\nend M;", "p/M.mo")
    k = d.classes[0]
    (component,) = k.composition.elements
    equation = k.composition.equations[0].equations[0]
    assert [str(n.span) for n in (k, component, component.modification.binding.rhs, equation)] == [
        "p/M.mo:2:1", "p/M.mo:3:18", "p/M.mo:3:24", "p/M.mo:5:3"]


# ------------------------------------------------------------------------------------------------
# Round trip and whole libraries

EVERY_CONSTRUCT = '''within A.B;
encapsulated partial model M "desc"
  import SI = Modelica.Units.SI;
  import Modelica.Math.*;
  import Modelica.Math.{sin, cos};
  extends Base(k = 2, redeclare package Medium = Water, break x) annotation(IconMap(primitivesVisible=false));
  replaceable model R = Resistor(R = 1) constrainedby TwoPin "The load" annotation(choicesAllMatching = true);
  parameter Real a = 1, b[2](each start = 0) "B";
  inner outer Real[3] c(final unit = "m", x.y = 2) = {1, 2, 3} if a > 0 "cond" annotation(Dialog);
  flow discrete input Integer n := 3;
  redeclare final replaceable Real d constrainedby Real(min = 0);
  Real z = break;
  type E = enumeration(one "first", two);
  type F = enumeration(:);
  type V = input Real[3](each unit = "m");
  function df = der(f, x, y);
  pure operator function plus "p"
    input Real u;
    output Real w;
  external "C" w = c_plus(u) annotation(Library = "m");
  end plus;
  operator record Cplx end Cplx;
  expandable connector Bus end Bus;
  model extends Inner(k = 3) "d" end Inner;
protected
  Real e(start = 1, fixed = true) = if a > 1 then -2^2 elseif a < 0 then (-a) * b[end] else sum(b[i] for i in 1:2);
public
  Real f = g(function h(k = 1), x = {i for i in 1:n}, m = [1, 2; 3, 4]);
initial equation
  e = 1;
equation
  a = b[1] "eq desc" annotation(x=1);
  connect(p[i].n, .q.r[j].s) annotation(Line(points = {{0, 0}, {1, 1}}));
  if a > 1 then x = 1; elseif a < 0 then x = 2; else x = 3; end if;
  for i in 1:n, j in 1:m loop x[i] = y[j]; end for;
  when sample(0, 1) then reinit(x, 0); elsewhen initial() then y = pre(y); end when;
  (a, , b) = f(x);
algorithm
  (a, b) := f(x);
  while x < 3 loop x := x + 1; if x > 2 then break; end if; end while;
  when a then y := 1; elsewhen b then return; end when;
initial algorithm
  y := 0 "start";
  annotation(Icon(graphics = {Text(textString = "%name")}));
end M;
'''


def test_every_construct_round_trips():
    d = parse(EVERY_CONSTRUCT, "m.mo")
    text = unparse(d)
    assert parse(text, "m.mo") == d
    assert unparse(parse(text, "m.mo")) == text  # the layout is a fixed point


def test_unparse_of_any_node():
    k = only_class(EVERY_CONSTRUCT.split("\n", 1)[1])
    composition = k.composition
    nodes = [k, composition, *composition.elements, *composition.equations, *composition.algorithms,
             composition.equations[1].equations[1], composition.algorithms[0].statements[1],
             composition.elements[0].name, composition.elements[3].annotation, composition.elements[5].modification]
    for node in nodes:
        assert isinstance(unparse(node), str) and unparse(node)
    assert unparse(composition.elements[0]) == "import SI = Modelica.Units.SI"
    assert unparse(composition.elements[9].constraining) == "constrainedby Real(min = 0)"


def test_parse_every_file_of_hexlow_and_the_test_models():
    assert OWN_FILES
    for path in OWN_FILES:
        d = parse_file(path)
        assert d.classes, path
        assert parse(unparse(d), str(path)) == d, path


def _sample(files, count):
    """The largest files and an even spread of the rest."""
    largest = sorted(files, key=lambda p: p.stat().st_size)[-4:]
    return sorted(set(largest) | set(files[::max(1, len(files) // count)]))


@needs_msl
def test_parse_a_sample_of_the_msl():
    # how fast: make bench (bench/front_end.py, the whole library)
    for path in _sample(MSL_FILES, 150):
        assert parse_file(path).classes, path


@needs_msl
def test_a_sample_of_the_msl_round_trips():
    for path in _sample(MSL_FILES, 20):
        d = parse_file(path)
        assert parse(unparse(d), str(path)) == d, path


@needs_msl
@pytest.mark.slow
def test_parse_every_file_of_the_msl():
    failures = []
    for path in MSL_FILES:
        try:
            parse_file(path)
        except ModelicaSyntaxError as e:
            failures.append(str(e))
    assert not failures, "\n".join(failures)
    assert len(MSL_FILES) >= 2500


@needs_msl
@pytest.mark.slow
def test_every_file_of_the_msl_round_trips():
    different = [str(p) for p in MSL_FILES if parse(unparse(d := parse_file(p)), str(p)) != d]
    assert not different, different


def _mutations(text: str, rng: random.Random, count: int):
    """Truncations, deleted tokens and inserted punctuation of ``text``."""
    offsets = tokenize(text, "x").offsets
    for _ in range(count):
        how = rng.randrange(3)
        if how == 0:
            yield text[:rng.randrange(len(text))]
        elif how == 1:
            k = rng.randrange(len(offsets) - 1)
            yield text[:offsets[k]] + text[offsets[k + 1]:]
        else:
            k = rng.randrange(len(text))
            yield text[:k] + rng.choice("()[]{};,.=\"'/*+-:") + text[k:]


def _fuzz(texts, count: int, seed: int) -> int:
    rng = random.Random(seed)
    errors = 0
    for text in texts:
        for variant in _mutations(text, rng, count):
            try:
                parse(variant, "fuzz.mo")
            except ModelicaSyntaxError as e:
                assert e.line >= 1 and e.column >= 1 and e.message
                errors += 1
    return errors


def test_broken_text_always_ends_in_a_syntax_error():
    texts = [EVERY_CONSTRUCT] + [p.read_text(encoding="utf-8") for p in OWN_FILES[:: max(1, len(OWN_FILES) // 6)]]
    assert _fuzz(texts, 150, seed=1) > 100


@needs_msl
@pytest.mark.slow
def test_broken_msl_files_always_end_in_a_syntax_error():
    rng = random.Random(2)
    texts = [p.read_text(encoding="utf-8-sig") for p in rng.sample(MSL_FILES, 80)]
    assert _fuzz(texts, 50, seed=3) > 1000


def test_the_stage_imports_nothing_of_the_exporter_but_its_errors():
    import fmuexport.syntax

    found = []
    for path in sorted((ROOT / "fmuexport" / "syntax").glob("*.py")):
        for node in python_ast.walk(python_ast.parse(path.read_text(encoding="utf-8"))):
            modules = ([a.name for a in node.names] if isinstance(node, python_ast.Import) else
                       [node.module] if isinstance(node, python_ast.ImportFrom) and node.module else [])
            found += [f"{path.name}: {m}" for m in modules if m.split(".")[0] == "fmuexport"
                      and m != "fmuexport.errors" and not m.startswith("fmuexport.syntax")]
    assert not found
    assert doctest.testmod(fmuexport.syntax).failed == 0
