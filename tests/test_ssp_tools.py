"""Every package of ``make ssp`` means the same in every SSP tool we can run (issue 29): OSP libcosim,
ecos (ecospy) and the harness fly it alike.

Until issue 29 each package's five ``.ssv`` parameter sets carried their component's name as the
set's name; ecos applies the sets of one name (its ``--parameterSet``), so it ran four of the five
FMUs at their defaults, without a word.  Now every set is named ``initialValues``
(``pyharness.package.PARAMETER_SET``): libcosim's default (each component's first set), ecos with
that name and the harness (every binding) apply every value, and each tool holds every one.

All three are Jacobi masters at the package's Jacobi step (5e-5 s, its OSP annotation, which
libcosim takes when given no step); their times differ in the last bits (libcosim counts integer
nanoseconds, ecos accumulates t += h, the harness computes t_0 + n h), and at this step nothing
amplifies that.  Compared every 1 ms, within 1e-6 of each signal's largest magnitude over the run
(plus 1e-12):

- libcosim and the harness: every Real output of every component (every connection's source and
  every output), and every Boolean output at the end (libcosim keeps no time series of Booleans);
- ecos and the harness: every output that depends on no input (the plant's, the reference's, the
  disturbance's; their Booleans exactly), and every input, which ecos holds as the output that fed
  it.  ecos reads a component's outputs after it has set the component's next inputs (its step:
  step every FMU, move the values along the connections, set, get), so the outputs of a
  direct-feedthrough FMU (the planner's, the controller's) it records are the FMU's answer to the
  inputs at t_n, where libcosim and the harness record the step's outputs: the same flight, read
  at another moment (measured: the SMC's U2 in ecos's row n is the harness's of row n + 1).  The
  flows between the FMUs, which is what the flight is made of, are compared through the inputs.

The default tier flies 0.2 s of each package; the slow tier the whole of each scenario, where
libcosim and the harness (Jacobi, the same step) also stay within issue 29's 1 cm and 0.1 degree
(measured: within 1.2e-9 of each output's magnitude in every scenario).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver

from ecos_run import ecos_available, run_ssp_in_ecos
from pyharness.package import PARAMETER_SET
from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.ssp import read_ssp
from tests import libcosim_run  # noqa: F401  (sets libcosim's log level)

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
SHORT = 0.2
RTOL, ATOL = 1e-6, 1e-12
needs_ecos = pytest.mark.skipif(ecos_available() is not None, reason=str(ecos_available()))


def _name(v) -> str:
    return v.name.decode() if isinstance(v.name, bytes) else v.name


@dataclass
class Package:
    """What is compared of a package: its recorded Real and Boolean signals (every connection's
    source and every output), those of them that depend on an input (ModelStructure), its Real
    connections (source, input), its parameter values by component, and its Jacobi step."""

    reals: list[str]
    booleans: list[str]
    feedthrough: set[str]
    connections: list[tuple[str, str]]
    parameters: dict[str, dict[str, object]]
    step: float
    #: every how many steps the package records (its recording interval, kept at the Jacobi step)
    every: int


def package(ssp: Path) -> Package:
    prepared = prepare(load_scenario(ssp).with_overrides(['run.algorithm="jacobi"']))
    try:
        kinds = {s: prepared.fmus[s.partition(".")[0]].variables[s.partition(".")[2]].type for s in prepared.recorded}
        feedthrough = {f"{name}.{u.variable.name}" for name, fmu in prepared.fmus.items()
                       for u in fmu.model_description.outputs
                       if u.dependencies is None or any(d.causality == "input" for d in u.dependencies)}
        connections = [(c.start, c.end) for c in prepared.system.connections if kinds.get(c.start) == "Real"]
        values = {n: dict(c.parameters) for n, c in prepared.system.components.items() if c.parameters}
        run, interval = prepared.scenario.run, prepared.scenario.record.interval
        return Package([s for s, k in kinds.items() if k == "Real"], [s for s, k in kinds.items() if k == "Boolean"],
                       feedthrough, connections, values, run.step, max(1, round((interval or run.step) / run.step)))
    finally:
        prepared.close()


def harness(ssp: Path, stop: float, signals: list[str]) -> dict[str, np.ndarray]:
    # at the package's Jacobi step, recording at the package's interval (kept: issue 29)
    result = run_scenario(load_scenario(ssp).with_overrides(['run.algorithm="jacobi"', f"run.stop_time={stop!r}"]))
    assert result.ok, result.error
    frame = result.frame
    return {"time": frame["time"].to_numpy(), **{s: frame[s].to_numpy() for s in signals}}


def libcosim(ssp: Path, stop: float, step: float, every: int, reals: list[str], booleans: list[str],
             parameters: dict[str, dict[str, object]]) -> tuple[dict[str, np.ndarray], dict, dict]:
    """libcosim opened with nothing but the package (its step, its parameter sets)."""
    n = round(stop / step)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp))
    slaves = {_name(s): s.index for s in execution.slave_infos()}
    series, last = CosimObserver.create_time_series(buffer_size=n + 2), CosimObserver.create_last_value()
    execution.add_observer(observer=series)
    execution.add_observer(observer=last)
    variables = {i: {_name(v): v for v in execution.slave_variables(s)} for i, s in slaves.items()}

    def where(signal):
        instance, _, variable = signal.partition(".")
        return slaves[instance], variables[instance][variable]

    for signal in reals:
        index, v = where(signal)
        series.start_time_series(slave_index=index, value_reference=v.reference, variable_type=CosimVariableType.REAL)
    assert execution.simulate_until(target_time=round(stop * 1e9)), f"libcosim failed to run {ssp}"
    out = {}
    for signal in reals:
        index, v = where(signal)
        times, _, values = series.time_series_real_samples(slave_index=index, value_reference=v.reference,
                                                           from_step=0, sample_count=n + 1)
        out["time"] = np.array(times)[::every] * 1e-9
        out[signal] = np.array(values)[::every]
    flags = {s: bool(last.last_boolean_values(slave_index=where(s)[0], variable_references=[where(s)[1].reference])[0])
             for s in booleans}
    read = {CosimVariableType.REAL.value: last.last_real_values,
            CosimVariableType.INTEGER.value: last.last_integer_values,
            CosimVariableType.BOOLEAN.value: last.last_boolean_values}
    held = {}
    for instance, values in parameters.items():
        for name, value in values.items():
            index, v = where(f"{instance}.{name}")
            held[f"{instance}.{name}"] = (read[v.type](slave_index=index, variable_references=[v.reference])[0], value)
    return out, flags, held


def agree(a: dict[str, np.ndarray], b: dict[str, np.ndarray], signals: list[str], what: str,
          rtol: float = RTOL) -> dict[str, float]:
    """Every signal of ``a`` and ``b`` within ``rtol`` of its magnitude (+ ATOL); the worst relative gaps."""
    n = min(len(a["time"]), len(b["time"]))
    assert n >= 2 and np.allclose(a["time"][:n], b["time"][:n], rtol=0, atol=1e-9), what
    worst = {}
    for s in signals:
        x, y = np.asarray(a[s][:n], dtype=float), np.asarray(b[s][:n], dtype=float)
        scale = max(float(np.max(np.abs(x))), float(np.max(np.abs(y))))
        gap = float(np.max(np.abs(x - y)))
        assert gap <= rtol * scale + ATOL, f"{what}: {s} apart by {gap:.3g} (largest magnitude {scale:.3g})"
        worst[s] = gap / scale if scale else 0.0
    return worst


def test_every_component_s_parameter_set_has_the_one_name(hexlow_ssps, tmp_path):
    import xml.etree.ElementTree as ET
    import zipfile

    for name, ssp in hexlow_ssps.items():
        with zipfile.ZipFile(ssp) as package:
            sets = [n for n in package.namelist() if n.endswith(".ssv")]
            assert len(sets) >= 4, name
            assert {ET.fromstring(package.read(n)).get("name") for n in sets} == {PARAMETER_SET}, name
        assert read_ssp(ssp, tmp_path / name).components["ctrl"].parameters, name


#: plant position [m] and attitude [rad]: issue 29's bounds over the whole run (1 cm, 0.1 degree)
PLANT = {"plant.x": 0.01, "plant.y": 0.01, "plant.z": 0.01,
         "plant.phi": np.radians(0.1), "plant.theta": np.radians(0.1), "plant.psi": np.radians(0.1)}
#: ecos over a whole run, where its accumulated time (t += h; t_0 + n h in the others) is amplified:
#: the ablation's tumble after its overturn at 8.2 s, a chaotic motion (docs/integrators.md), puts
#: its inputs 7.3e-6 apart at 10.1 s (measured 2026-12-24; libcosim, which counts exact
#: nanoseconds, stays within 1.2e-9 of the harness there)
ECOS_WHOLE_RUN = {"ablation_misoperation": 2e-5}


def _check(name: str, stop: float, hexlow_ssps, ecos_rtol: float = RTOL) -> None:
    ssp = hexlow_ssps[name]
    p = package(ssp)
    ours = harness(ssp, stop, p.reals + p.booleans)
    theirs, flags, held = libcosim(ssp, stop, p.step, p.every, p.reals, p.booleans, p.parameters)
    assert ours["time"][-1] == pytest.approx(stop) and len(p.reals) > 40
    agree(ours, theirs, p.reals, f"{name}: libcosim vs the harness")
    n = min(len(ours["time"]), len(theirs["time"]))
    for signal, bound in PLANT.items():
        assert np.max(np.abs(ours[signal][:n] - theirs[signal][:n])) <= bound, (name, signal)
    for s in p.booleans:
        assert flags[s] == bool(ours[s][-1]), f"{name}: libcosim {s} at the end"
    assert held and all(a == b for a, b in held.values()), {k: v for k, v in held.items() if v[0] != v[1]}
    states = [s for s in p.reals if s not in p.feedthrough]
    flags = [s for s in p.booleans if s not in p.feedthrough]
    ecos = run_ssp_in_ecos(ssp, p.step, stop, states + [end for _, end in p.connections], flags, every=p.every)
    assert len(ecos["time"]) == len(ours["time"])
    agree(ours, ecos, states, f"{name}: ecos vs the harness", ecos_rtol)
    fed = {end: ours[start] for start, end in p.connections}
    agree({"time": ours["time"], **fed}, ecos, list(fed), f"{name}: ecos's inputs vs the harness's sources", ecos_rtol)
    for s in flags:
        assert np.array_equal(ours[s], ecos[s]), f"{name}: ecos {s}"


@needs_ecos
@pytest.mark.parametrize("name", SCENARIOS)
def test_libcosim_ecos_and_the_harness_agree_on_every_output(name, hexlow_ssps):
    _check(name, SHORT, hexlow_ssps)


@pytest.mark.slow
@needs_ecos
@pytest.mark.parametrize("name", SCENARIOS)
def test_libcosim_ecos_and_the_harness_agree_over_the_whole_run(name, hexlow_ssps):
    system = read_ssp(hexlow_ssps[name])
    system.close()
    _check(name, system.stop_time, hexlow_ssps, ECOS_WHOLE_RUN.get(name, RTOL))
