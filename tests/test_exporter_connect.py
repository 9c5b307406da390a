"""connect() diagrams: the generated C grows linearly with the size of the diagram (issue 14).

A chain ``Constant -> Lag -> Lag -> ... -> Lag`` of N first-order blocks wired with connect()
(the blocks and connectors of tests/models/UserModels/Blocks).  The front end turns each
connection into aliases; substituted without care they can multiply (issue 14 measured a
28 MB model.c for a 4-block diagram).  Here the size of model.c per block must stay the same
from N = 5 to N = 50, and the chain must give the analytic answer: with T = 1 and a unit step,
the N-th lag is the Erlang distribution function 1 - e^-t sum_{k<N} t^k / k!.
"""

from __future__ import annotations

import math
import shutil
import time

import pytest
from fmpy import simulate_fmu

from fmuexport.codegen import generate_model
from fmuexport.export import export_fmu
from fmuexport.frontend import read_model
from tests.user_models import USER_MODELS


def _chain_package(root, n: int):
    """The collection's Blocks and a class ``UserModels.C<n>``, alone in a package."""
    package = root / f"chain{n}" / "UserModels"
    if package.exists():
        return package.parent
    package.mkdir(parents=True)
    shutil.copytree(USER_MODELS / "Blocks", package / "Blocks")
    lines = ["within UserModels;", f"model C{n} \"{n} lags in a chain\"",
             "  Blocks.Constant step(k = 1);"]
    lines += [f"  Blocks.Lag lag{i}(T = 1);" for i in range(1, n + 1)]
    lines += ["  Blocks.RealOutput y;", "equation", "  connect(step.y, lag1.u);"]
    lines += [f"  connect(lag{i}.y, lag{i + 1}.u);" for i in range(1, n)]
    lines += [f"  connect(lag{n}.y, y);", f"end C{n};"]
    (package / f"C{n}.mo").write_text("\n".join(lines) + "\n")
    (package / "package.mo").write_text("package UserModels\nend UserModels;\n")
    (package / "package.order").write_text(f"Blocks\nC{n}\n")
    return package


@pytest.fixture(scope="module")
def sizes(tmp_path_factory):
    root = tmp_path_factory.mktemp("chains")
    out = {}
    for n in (5, 10, 25, 50):
        started = time.perf_counter()
        model = read_model([_chain_package(root, n)], f"UserModels.C{n}")
        out[n] = (len(generate_model(model).encode()), time.perf_counter() - started)
    return out


def test_generated_code_grows_linearly_with_the_chain(sizes):
    per_block_small = (sizes[10][0] - sizes[5][0]) / 5
    per_block_large = (sizes[50][0] - sizes[25][0]) / 25
    assert per_block_large > 0
    # the same few lines per block whatever the length of the chain
    # (measured: 720 bytes from N = 25 to 50, 706 from 5 to 10)
    assert per_block_large <= 1.2 * per_block_small, sizes
    assert sizes[50][0] < 50 * 2 * per_block_small + 20_000, sizes


def test_the_front_end_and_code_generation_stay_fast(sizes):
    assert sizes[50][1] < 10.0, sizes  # seconds for the 50-block chain, on 2 shared cores


def test_a_chain_gives_the_erlang_answer(tmp_path):
    n = 10
    fmu = export_fmu([_chain_package(tmp_path, n)], f"UserModels.C{n}", tmp_path / "out")
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=10.0, output_interval=0.5,
                              relative_tolerance=1e-8, output=["y"])
        for t, y in zip(result["time"], result["y"]):
            want = 1 - math.exp(-t) * sum(t ** k / math.factorial(k) for k in range(n))
            assert abs(y - want) <= 1e-5 * (1 + abs(want)), (fmi_type, t, y, want)
