"""SI base-unit exponents of a Modelica unit string, for FMI ``<BaseUnit>``.

Modelica writes units as in its specification (section 19.1): factors joined by
``.``, integer exponents written after the symbol (``m/s2``, ``kg.m2``), one
``/``, parentheses for a compound denominator (``N.m/(rad/s)``), ``1`` for a
dimensionless numerator.  Unknown symbols give ``None``: the unit is then still
declared, only without a ``BaseUnit``.
"""

from __future__ import annotations

import math
import re

__all__ = ["base_units"]

_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

# symbol -> (exponents over _BASE, factor to SI)
_UNITS: dict[str, tuple[tuple[int, ...], float]] = {
    "m": ((0, 1, 0, 0, 0, 0, 0, 0), 1.0),
    "kg": ((1, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "g": ((1, 0, 0, 0, 0, 0, 0, 0), 1e-3),
    "s": ((0, 0, 1, 0, 0, 0, 0, 0), 1.0),
    "A": ((0, 0, 0, 1, 0, 0, 0, 0), 1.0),
    "K": ((0, 0, 0, 0, 1, 0, 0, 0), 1.0),
    "mol": ((0, 0, 0, 0, 0, 1, 0, 0), 1.0),
    "cd": ((0, 0, 0, 0, 0, 0, 1, 0), 1.0),
    "rad": ((0, 0, 0, 0, 0, 0, 0, 1), 1.0),
    "deg": ((0, 0, 0, 0, 0, 0, 0, 1), math.pi / 180),
    "N": ((1, 1, -2, 0, 0, 0, 0, 0), 1.0),
    "J": ((1, 2, -2, 0, 0, 0, 0, 0), 1.0),
    "W": ((1, 2, -3, 0, 0, 0, 0, 0), 1.0),
    "Pa": ((1, -1, -2, 0, 0, 0, 0, 0), 1.0),
    "Hz": ((0, 0, -1, 0, 0, 0, 0, 0), 1.0),
    "V": ((1, 2, -3, -1, 0, 0, 0, 0), 1.0),
    "min": ((0, 0, 1, 0, 0, 0, 0, 0), 60.0),
    "h": ((0, 0, 1, 0, 0, 0, 0, 0), 3600.0),
    "1": ((0,) * 8, 1.0),
}
_PREFIX = {"G": 1e9, "M": 1e6, "k": 1e3, "c": 1e-2, "m": 1e-3, "u": 1e-6, "n": 1e-9}

_TOKEN = re.compile(r"\s*(?:([A-Za-z]+)([+-]?\d+)?|(1)|([./()]))")

type _Dim = tuple[list[int], float]


class _Parser:
    def __init__(self, text: str) -> None:
        self.tokens: list[tuple[str, str]] = []
        position = 0
        while position < len(text):
            match = _TOKEN.match(text, position)
            if match is None or match.end() == position:
                raise ValueError(text)
            symbol, exponent, one, op = match.groups()
            if symbol:
                self.tokens.append(("unit", symbol + ("^" + exponent if exponent else "")))
            elif one:
                self.tokens.append(("unit", "1"))
            else:
                self.tokens.append(("op", op))
            position = match.end()
        self.k = 0

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.k] if self.k < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        token = self.tokens[self.k]
        self.k += 1
        return token

    def expression(self) -> _Dim:
        value = self.factors()
        if self.peek() == ("op", "/"):
            self.take()
            denominator = self.operand()
            value = ([a - b for a, b in zip(value[0], denominator[0])], value[1] / denominator[1])
        return value

    def factors(self) -> _Dim:
        value = self.operand()
        while self.peek() == ("op", "."):
            self.take()
            other = self.operand()
            value = ([a + b for a, b in zip(value[0], other[0])], value[1] * other[1])
        return value

    def operand(self) -> _Dim:
        kind, text = self.take()
        if (kind, text) == ("op", "("):
            value = self.expression()
            if self.take() != ("op", ")"):
                raise ValueError(text)
            return value
        if kind != "unit":
            raise ValueError(text)
        symbol, _, exponent = text.partition("^")
        power = int(exponent) if exponent else 1
        dims, factor = _symbol(symbol)
        return ([d * power for d in dims], factor**power)


def _symbol(symbol: str) -> tuple[tuple[int, ...], float]:
    if symbol in _UNITS:
        return _UNITS[symbol]
    if len(symbol) > 1 and symbol[0] in _PREFIX and symbol[1:] in _UNITS:
        dims, factor = _UNITS[symbol[1:]]
        return dims, factor * _PREFIX[symbol[0]]
    raise KeyError(symbol)


def base_units(unit: str) -> tuple[dict[str, int], float] | None:
    """``{"kg": 1, "m": 1, "s": -2}, 1.0`` for ``"N"``; None when not understood."""
    try:
        parser = _Parser(unit)
        dims, factor = parser.expression()
        if parser.peek() is not None:
            return None
    except (ValueError, KeyError, IndexError):
        return None
    return dict(zip(_BASE, dims)), factor
