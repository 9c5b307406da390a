"""The compiled parts of the harness, each its own C unit compiled at first use into a user cache.

- :mod:`~pyharness.core.stepper` (``stepper.c``): the compiled engine, many macro steps per call,
  behind the same :class:`~pyharness.algorithm.Algorithm` interface as the Python engine and bit
  for bit the same (a test compares them); its plan's layout is :mod:`~pyharness.core.layout`'s,
  checked against the C structures on every load;
- ``logproxy.c``, in the same library: the FMI logger of every instance (:func:`log_target`);
- :mod:`~pyharness.core.csvrows` (``csvrows.c``), a library of its own: rows of doubles as CSV
  text, as ``%.17g`` writes them (:func:`csv_rows`);
- :mod:`~pyharness.core.build`: the compiler (``$CC``, else ``cc``) and the cache.

Without a compiler every one has a Python fallback (:class:`CoreUnavailable` says why).
"""

from pyharness.core.build import CoreUnavailable
from pyharness.core.csvrows import csv_rows, load_csv
from pyharness.core.library import load_core, log_target

__all__ = ["CoreUnavailable", "csv_rows", "load_core", "load_csv", "log_target"]
