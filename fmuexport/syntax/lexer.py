"""Modelica's lexical units (specification 3.6, section 2 and appendix A.1), read by one compiled pattern.

:func:`tokenize` turns a text into :class:`Tokens`: three parallel lists (kind, value, offset)
that the parser walks by index.  A keyword's or an operator's kind is its own text (``"end"``,
``":="``); the other kinds are ``IDENT`` (Q-identifiers keep their quotes: ``'x'`` and ``x`` are
different names), ``INT``, ``REAL``, ``STRING`` (escapes resolved), ``ANNOTATION``, ``EOF`` and
``ERROR``.

An annotation is one token: ``annotation`` followed by a balanced ``( ... )`` becomes an
``ANNOTATION`` whose value is the source text between the parentheses and the offset of the
``(``.  Most of a library's bytes are graphics and documentation inside annotations; scanning them
for their closing parenthesis, strings and comments skipped whole, is what makes parsing fast.

A lexical error does not raise here: it ends the list with an ``ERROR`` token, so that the parser
reports the first problem of the file in reading order, whichever kind it is.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import fields

from fmuexport.syntax.ast import Span

__all__ = ["KEYWORDS", "Tokens", "tokenize", "unescape"]

KEYWORDS = frozenset("""
    algorithm and annotation block break class connect connector constant constrainedby der
    discrete each else elseif elsewhen encapsulated end enumeration equation expandable extends
    external false final flow for function if import impure in initial inner input loop model not
    operator or outer output package parameter partial protected public pure record redeclare
    replaceable return stream then true type when while within""".split())

# Whitespace and comments are skipped by the same match that reads the token after them.  The
# alternatives are tried in order: real before integer (longest match: "1.5", "1.e3", "2." in
# "2.*x"), the two-character operators before the one-character ones, and last the errors.
_TOKEN = re.compile(r"""
    (?:[ \t\r\n\f\v]+ | //[^\n]* | /\*[\s\S]*?\*/)*
    (?:
      (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
    | (?P<real>[0-9]+\.[0-9]*(?:[eE][+-]?[0-9]+)? | [0-9]+[eE][+-]?[0-9]+ | \.[0-9]+(?:[eE][+-]?[0-9]+)?)
    | (?P<int>[0-9]+)
    | (?P<string>"[^"\\]*(?:\\[\s\S][^"\\]*)*")
    | (?P<qident>'(?:[^'\\\n]|\\[^\n])*')
    | (?P<unclosed>/\*)
    | (?P<op>\.[-+*/^] | <= | >= | == | <> | := | [-+*/^<>=()\[\]{},;:.])
    | (?P<bad>" | ' | [\s\S])
    | (?P<eof>\Z)
    )""", re.VERBOSE)

# the body of an annotation: runs of plain text, strings, quoted names and comments as wholes
_ANNOTATION_BODY = re.compile(r"""
      [^()"'/]+
    | "[^"\\]*(?:\\[\s\S][^"\\]*)*"
    | '(?:[^'\\\n]|\\[^\n])*'
    | //[^\n]*
    | /\*[\s\S]*?\*/
    | (?P<bad>/\* | " | ')
    | [()/]""", re.VERBOSE)

_SKIP = re.compile(r"(?:[ \t\r\n\f\v]+|//[^\n]*|/\*[\s\S]*?\*/)*")
_ESCAPE = re.compile(r"\\(.)", re.S)
_ESCAPES = {"'": "'", '"': '"', "?": "?", "\\": "\\", "a": "\a", "b": "\b", "f": "\f", "n": "\n",
            "r": "\r", "t": "\t", "v": "\v"}
_OPERATORS = {op: op for op in ".+ .- .* ./ .^ <= >= == <> := + - * / ^ < > = ( ) [ ] { } , ; : .".split()}
_KINDS = {word: word for word in KEYWORDS}
_BAD = {"/*": "unterminated comment: '/*' without '*/'",
        '"': "unterminated string: '\"' without its closing '\"'",
        "'": "unterminated quoted identifier: \"'\" without its closing \"'\""}


def unescape(text: str) -> str:
    """The value of a string literal's body (between its quotes); ValueError on an escape that
    Modelica does not have, with the offset of its backslash."""
    if "\\" not in text:
        return text

    def one(m: re.Match) -> str:
        try:
            return _ESCAPES[m.group(1)]
        except KeyError:
            raise ValueError(m.start()) from None

    return _ESCAPE.sub(one, text)


class Tokens:
    """The tokens of one text: ``kinds``, ``values`` and ``offsets`` (into ``text``), the last
    one ``EOF`` or ``ERROR``; :meth:`span` turns an offset into a :class:`Span`."""

    __slots__ = ("text", "file", "kinds", "values", "offsets", "_lines", "_line0", "_column0")

    def __init__(self, text: str, file: str, line: int = 1, column: int = 1):
        self.text = text
        self.file = file
        self.kinds: list[str] = []
        self.values: list[object] = []
        self.offsets: list[int] = []
        self._lines: list[int] | None = None
        self._line0 = line
        self._column0 = column

    def position(self, offset: int) -> tuple[int, int]:
        """The one-based line and column of ``offset``."""
        lines = self._lines
        if lines is None:
            lines = self._lines = _line_starts(self.text)
        index = bisect_right(lines, offset)
        column = offset - lines[index - 1] + 1
        if index == 1:
            column += self._column0 - 1
        return index + self._line0 - 1, column

    def span(self, offset: int) -> Span:
        """The :class:`Span` of ``offset`` (made without the dataclass's ``__init__``: a parse
        makes one for every node, and this way costs half as much)."""
        lines = self._lines
        if lines is None:
            lines = self._lines = _line_starts(self.text)
        index = bisect_right(lines, offset)
        column = offset - lines[index - 1] + 1
        if index == 1:
            column += self._column0 - 1
        return _make_span(self.file, index + self._line0 - 1, column)


_new = object.__new__
_set_file, _set_line, _set_column = Span.file.__set__, Span.line.__set__, Span.column.__set__


def _fast_span(file: str, line: int, column: int) -> Span:
    span = _new(Span)
    _set_file(span, file)
    _set_line(span, line)
    _set_column(span, column)
    return span


# Span's slots set directly; should Span gain a field, its constructor is used again
_make_span = _fast_span if [f.name for f in fields(Span)] == ["file", "line", "column"] else Span


def _line_starts(text: str) -> list[int]:
    starts = [0]
    find = text.find
    i = find("\n")
    while i >= 0:
        starts.append(i + 1)
        i = find("\n", i + 1)
    return starts


def tokenize(text: str, file: str, line: int = 1, column: int = 1) -> Tokens:
    """The tokens of ``text``; ``line`` and ``column`` are where it starts in ``file`` (an
    annotation's text is tokenized where it stands)."""
    tokens = Tokens(text, file, line, column)
    kinds, values, offsets = tokens.kinds, tokens.values, tokens.offsets
    kind_of, operators = _KINDS.get, _OPERATORS
    match = _TOKEN.match
    pos = 0
    while True:
        m = match(text, pos)
        group = m.lastgroup
        pos = m.end()
        if group == "ident":
            word = m.group(group)
            kind = kind_of(word)
            start = pos - len(word)
            if kind is None:
                kinds.append("IDENT")
                values.append(word)
                offsets.append(start)
                continue
            if kind == "annotation":
                pos = _annotation(text, start, pos, tokens)
                if pos < 0:
                    return tokens
                continue
            kinds.append(kind)
            values.append(word)
            offsets.append(start)
        elif group == "op":
            op = m.group(group)
            kinds.append(operators[op])
            values.append(op)
            offsets.append(pos - len(op))
        elif group == "real" or group == "int":
            number = m.group(group)
            kinds.append("REAL" if group == "real" else "INT")
            values.append(number)
            offsets.append(pos - len(number))
        elif group == "string":
            literal = m.group(group)
            start = pos - len(literal)
            try:
                value = unescape(literal[1:-1])
            except ValueError as error:
                at = start + 1 + error.args[0]
                _error(tokens, at, f"unknown escape '{text[at:at + 2]}' in a string (Modelica has "
                                   "\\' \\\" \\? \\\\ \\a \\b \\f \\n \\r \\t \\v)")
                return tokens
            kinds.append("STRING")
            values.append(value)
            offsets.append(start)
        elif group == "qident":
            word = m.group(group)
            kinds.append("IDENT")
            values.append(word)
            offsets.append(pos - len(word))
        elif group == "eof":
            kinds.append("EOF")
            values.append(None)
            offsets.append(pos)
            return tokens
        else:
            bad = m.group(group)
            start = pos - len(bad)
            _error(tokens, start, _BAD.get(bad) or f"unexpected character {bad!r}")
            return tokens


def _annotation(text: str, start: int, pos: int, tokens: Tokens) -> int:
    """Read ``annotation ( ... )`` from ``start`` (the keyword) as one token; the offset after
    it, or -1 when the text ended the tokens with an error.  ``annotation`` not followed by
    ``(`` stays a keyword, for the parser to say what it expected."""
    paren = _SKIP.match(text, pos).end()
    if text.startswith("(", paren):
        depth = 0
        for m in _ANNOTATION_BODY.finditer(text, paren):
            piece = m.group()
            if piece == "(":
                depth += 1
            elif piece == ")":
                depth -= 1
                if depth == 0:
                    tokens.kinds.append("ANNOTATION")
                    tokens.values.append((text[paren + 1:m.start()], paren))
                    tokens.offsets.append(start)
                    return m.end()
            elif m.lastgroup == "bad":
                _error(tokens, m.start(), _BAD[piece])
                return -1
        _error(tokens, paren, "the annotation's '(' is not closed: ')' expected before the end of the file")
        return -1
    tokens.kinds.append("annotation")
    tokens.values.append("annotation")
    tokens.offsets.append(start)
    return pos


def _error(tokens: Tokens, offset: int, message: str) -> None:
    tokens.kinds.append("ERROR")
    tokens.values.append(message)
    tokens.offsets.append(offset)
