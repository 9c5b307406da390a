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
