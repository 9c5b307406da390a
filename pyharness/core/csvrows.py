"""CSV rows of doubles formatted in C (``csvrows.c``), its own library beside the stepping core."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from pyharness.core.build import compile_library

__all__ = ["csv_rows", "load_csv"]

_SOURCES = (Path(__file__).with_name("csvrows.c"),)
_loaded: ctypes.CDLL | None = None


def load_csv() -> ctypes.CDLL:
    """The CSV formatter, built on first use (and again when csvrows.c changes)."""
    global _loaded
    if _loaded is None:
        library = compile_library("csvrows", _SOURCES)
        library.hexlow_csv_value_chars.restype = ctypes.c_long
        library.hexlow_csv_rows.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, ctypes.c_char_p,
                                            ctypes.c_char_p]
        library.hexlow_csv_rows.restype = ctypes.c_long
        _loaded = library
    return _loaded


def csv_rows(block: np.ndarray, eol: str) -> bytes:
    """The rows of a 2-D float64 array as CSV lines, each value as ``"%.17g" % value`` writes it
    (csvrows.c), each line ending in ``eol``; raises :class:`CoreUnavailable` without a compiler."""
    library = load_csv()
    block = np.ascontiguousarray(block, dtype=np.float64)
    rows, columns = block.shape
    end = eol.encode()
    out = ctypes.create_string_buffer(rows * (columns * library.hexlow_csv_value_chars() + len(end)) + 1)
    n = library.hexlow_csv_rows(block.ctypes.data, rows, columns, end, out)
    return out.raw[:n]
