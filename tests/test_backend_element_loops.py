"""Runs of assignments to the elements of an array that differ only in the element (an FFT
block's ``buf[iTick] := u``, scalarized to ``buf[k] := if iTick == k then u else pre(buf[k])``
for every k) are written as one C loop over the value references: the same expressions in the
same order, in a model.c that gcc compiles in a fraction of the time (the MSL's
``Rectifier6pulseFFT``: 4000 such assignments)."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.backend.compiler import LINUX64
from tests.exporting import export_text

MODELS = """package Loops
  model Buffer "a running index writes a sampled value into a buffer, as an FFT block does"
    parameter Integer n = 16;
    Integer i(start = 0, fixed = true);
    discrete Real buf[n](each start = -1, each fixed = true);
  algorithm
    when sample(0, 0.1) then
      i := pre(i) + 1;
      if i <= n then
        buf[i] := i * i + time;
      end if;
    end when;
  end Buffer;
end Loops;
"""


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return export_text(tmp_path_factory.mktemp("element_loops"), MODELS, "Loops.Buffer", platforms=(LINUX64,),
                       frontend="new")


def test_the_buffer_is_written_by_one_loop(fmu):
    with zipfile.ZipFile(fmu) as z:
        code = z.read("sources/model.c").decode()
    assert "for (hx_k = 0; hx_k < 16; hx_k++) R(vr_buf_1 + hx_k) = " in code
    assert "R(vr_buf_2) =" not in code


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_loop_gives_what_each_assignment_gave(fmu, fmi_type):
    names = [f"buf[{k}]" for k in range(1, 17)]
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=2.0, output_interval=0.05, output=names)
    for t_check in (0.55, 2.0):
        row = result[np.argmin(np.abs(result["time"] - t_check))]
        ticks = int(np.floor(t_check / 0.1 + 1e-9)) + 1  # samples at 0, 0.1, ... up to t_check
        for k in range(1, 17):
            # buf[k] is written at the k-th sample, t = (k - 1) * 0.1
            expected = k * k + (k - 1) * 0.1 if k <= ticks else -1.0
            assert row[f"buf[{k}]"] == pytest.approx(expected, abs=1e-12), (t_check, k)
