"""results.csv is written by a fast writer: byte for byte what pandas' to_csv writes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pyharness.results import write_csv


def _pandas(frame: pd.DataFrame, path) -> bytes:
    frame.to_csv(path, index=False, float_format="%.17g")
    return path.read_bytes()


@pytest.mark.parametrize("rows", [0, 1, 3, 20000])
def test_fast_csv_is_pandas_byte_for_byte(tmp_path, rows):
    rng = np.random.default_rng(1)
    values = rng.standard_normal((rows, 6)) * 10.0 ** rng.integers(-300, 300, (rows, 6))
    if rows:
        values[0, :] = [0.0, -0.0, 1.0, 2.0 ** 60, 5e-324, -1.7976931348623157e308]
    frame = pd.DataFrame(values, columns=["plant.z", "ctrl.K[1,2]", 'a"b', "x y", "b.flag", "t.u"])
    frame.insert(0, "time", np.arange(rows) * 1e-4)
    write_csv(frame, tmp_path / "fast.csv", chunk=7)
    assert (tmp_path / "fast.csv").read_bytes() == _pandas(frame, tmp_path / "pandas.csv")


def test_nan_and_other_types_go_to_pandas(tmp_path):
    for frame in (pd.DataFrame({"time": [0.0, 1.0], "a": [1.0, np.nan]}),
                  pd.DataFrame({"time": [0.0, 1.0], "n": [1, 2]})):
        write_csv(frame, tmp_path / "fast.csv")
        assert (tmp_path / "fast.csv").read_bytes() == _pandas(frame, tmp_path / "pandas.csv")


def _hard_values(rng, n):
    """Random bit patterns, and the values where a shortcut to 17 digits goes wrong first:
    neighbours of powers of ten, rounding ties, large integers, the ends of the range."""
    powers = 10.0 ** np.arange(-30, 30)
    near = np.concatenate([np.nextafter(powers, 0), powers, np.nextafter(powers, np.inf)])
    ties = (4e15 + rng.integers(0, 2**52, n).astype(np.float64)) / 4  # x.25, x.75: 18 digits ending in 5
    dyadic = rng.integers(2**52, 2**53, n).astype(np.float64) / 2.0 ** rng.integers(1, 90, n)
    bits = rng.integers(0, 2**64, n, dtype=np.uint64).view(np.float64)
    special = [0.0, -0.0, 0.1, 1e-5, 1e-4, 1e16, 1e17, 99999999999999999.0, 5e-324, 2.2250738585072014e-308,
               1.7976931348623157e308, np.inf, -np.inf, np.nan]
    values = np.concatenate([near, -near, ties, -dyadic, rng.integers(-2**53, 2**53, n).astype(np.float64),
                             rng.standard_normal(n) * 10.0 ** rng.integers(-20, 20, n), bits, special])
    return values.reshape(-1, 1)


def test_compiled_formatter_is_pythons_17g_value_for_value():
    core = pytest.importorskip("pyharness.core")
    try:
        core.load_core()
    except core.CoreUnavailable as error:
        pytest.skip(str(error))
    values = _hard_values(np.random.default_rng(3), 200_000)
    written = core.csv_rows(values, "\n").decode().split("\n")[:-1]
    expected = ["%.17g" % v for v in values[:, 0].tolist()]
    assert len(written) == len(expected)
    wrong = [(e, w) for e, w in zip(expected, written) if e != w]
    assert not wrong, wrong[:10]
    assert (core.csv_rows(np.array([[1.5, -2.0], [0.25, 1e300]]), "\r\n")
            == b"1.5,-2\r\n0.25,1.0000000000000001e+300\r\n")
