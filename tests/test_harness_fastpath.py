"""The harness's fast paths against a plain fmpy loop, bit for bit.

The plain loop is what anyone would write with fmpy: one ``FMU2Slave`` per
component, ``setReal`` of its inputs from a dict of the last values,
``doStep``, ``getReal`` of its outputs, in the harness's order, with the
harness's initialisation protocol (outputs propagated in initialisation mode
until they settle).  The Python engine (a plan of untyped ctypes calls on
preallocated buffers) and the compiled core must produce exactly its numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.ssp import read_ssd
from tests.fmu_calls import cs_instance, remove
from tests.harness_systems import oscillator, write_scenario

STOP, STEP = 3.0, 0.001


def plain_fmpy_loop(ssd, order: list[str], recorded: list[str], algorithm: str) -> np.ndarray:
    system = read_ssd(ssd)
    assert not any(c.converts for c in system.connections)
    fmus = {}
    try:
        for name in order:
            component = system.components[name]
            fmu = cs_instance(component.source, name)
            fmus[name] = fmu
            fmu.setupExperiment(startTime=0.0, stopTime=STOP)
            for variable, value in component.parameters.items():
                fmu.setReal([fmu.vr[variable]], [float(value)])
        incoming = {n: [c for c in system.connections if c.end_element == n] for n in order}
        outputs = {n: [s.partition(".")[2] for s in recorded if s.partition(".")[0] == n] for n in order}
        bus = {s: 0.0 for s in recorded}

        def exchange(source: dict, step_from: float | None) -> None:
            for n in order:
                fmu = fmus[n]
                if incoming[n]:
                    fmu.setReal([fmu.vr[c.end_connector] for c in incoming[n]],
                                [source[c.start] for c in incoming[n]])
                if step_from is not None:
                    fmu.doStep(step_from, STEP)
                values = fmu.getReal([fmu.vr[v] for v in outputs[n]])
                for v, x in zip(outputs[n], values):
                    bus[f"{n}.{v}"] = x

        for fmu in fmus.values():
            fmu.enterInitializationMode()
        for _ in range(len(fmus) + 1):
            before = dict(bus)
            exchange(bus, None)
            if before == bus:
                break
        for fmu in fmus.values():
            fmu.exitInitializationMode()
        exchange(bus, None)
        rows = [[0.0, *(bus[s] for s in recorded)]]
        for n in range(round(STOP / STEP)):
            exchange(dict(bus) if algorithm == "jacobi" else bus, n * STEP)
            rows.append([(n + 1) * STEP, *(bus[s] for s in recorded)])
        for fmu in fmus.values():
            fmu.terminate()
            fmu.freeInstance()
    finally:
        for fmu in fmus.values():
            remove(fmu)
    return np.array(rows)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_fast_paths_are_bit_for_bit_a_plain_fmpy_loop(tmp_path, test_fmus, algorithm):
    ssd = oscillator(test_fmus, tmp_path / "sys")
    frames = {}
    for engine in ("python", "compiled"):
        scenario = load_scenario(write_scenario(tmp_path / f"{engine}.toml", str(ssd), stop_time=STOP, step=STEP,
                                                extra=f'algorithm = "{algorithm}"\nengine = "{engine}"\n'))
        prepared = prepare(scenario)
        order, recorded = prepared.ordering.order, prepared.recorded
        prepared.close()
        result = run_scenario(scenario)
        assert result.ok, result.error
        assert list(result.frame.columns) == ["time", *recorded]
        frames[engine] = result.frame.to_numpy()
    plain = plain_fmpy_loop(ssd, order, recorded, algorithm)
    assert plain.shape == frames["python"].shape == (round(STOP / STEP) + 1, 1 + len(recorded))
    assert np.array_equal(plain, frames["python"])
    assert np.array_equal(plain, frames["compiled"])
