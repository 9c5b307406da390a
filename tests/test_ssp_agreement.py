"""Cross-tool agreement: OSP libcosim runs each scenario's package ``fmus/<scenario>.ssp``, and
its trajectories match the harness's run of the same package, same macro step, same ordering.

libcosim's fixed-step algorithm steps every FMU from the values of the previous step: that is
the harness's Jacobi master (``run.algorithm = "jacobi"``), so the comparison runs the harness
that way.  What still differs is how time is computed.  libcosim counts integer nanoseconds and
calls ``fmi2DoStep(t_n, t_{n+1} - t_n)`` with ``t_n = (n * h_ns) / 1e9``; the harness calls
``fmi2DoStep(t_0 + n * h, h)``.  The two are the same doubles exactly when h is a whole number of
nanoseconds that is also a binary fraction: a multiple of 5^9 ns = 1.953125 ms.

1. At h = 2^-9 s (1.953125 ms), 2 s: every recorded signal agrees **bit for bit** (atol 0).  That
   shows the rest is the same arithmetic: the wiring libcosim reads from the .ssd, the .ssv
   parameter sets, initialisation, the order of set/step/get.  (The controllers need a finer
   step to fly well; what is compared here is the co-simulation, not the flight.)  libcosim also
   holds every parameter value of the package's parameter sets (where it has any).
2. At h = 5e-5 s, 2 s: the times differ in the last bit (3 * 5e-5 is not 1.5e-4), and nothing
   amplifies that: the plant's position and attitude agree to **1e-12** (m, rad; measured
   2026-12-14: at most 3e-14).
3. At the scenarios' own h = 1e-4 s, 2 s: over the first 10 ms the plant agrees to 1e-12.  After
   that, under a Jacobi master at this step, the sliding-mode attitude commands U2, U3 flip
   sign from one step to the next with the amplitude of the switching gain (10 N m): the extra
   step of delay Jacobi puts in the loop is too much for the boundary layer at 1e-4 s
   (Gauss-Seidel at 1e-4 s and Jacobi at 5e-5 s do not chatter).  That limit cycle amplifies a
   one-ulp difference of the time to about 1e-3 within 2 s -- as much as the harness alone shows
   when the initial roll angle changes by 1e-15 rad (measured: 1e-4 to 2e-3 rad, 2e-4 to
   3e-3 m, both ways).  So the tolerance is the limit cycle's, not arithmetic: **1 cm** in x, y,
   z and **0.01 rad** in roll, pitch, yaw (measured at most 3.3 mm and 1.9e-3 rad).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver

from pyharness.runner import run_scenario
from pyharness.scenario import Record, load_scenario
from sspsystem.ssp import read_ssp
from tests import libcosim_run  # noqa: F401  (sets libcosim's log level)

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted(p.stem for p in (ROOT / "scenarios").glob("*.toml"))
STOP = 2.0
BINARY_STEP = 2.0 ** -9          # 1953125 ns, a binary fraction
PLANT = ("plant.x", "plant.y", "plant.z", "plant.phi", "plant.theta", "plant.psi")
TOLERANCE = {"plant.x": 0.01, "plant.y": 0.01, "plant.z": 0.01,
             "plant.phi": 0.01, "plant.theta": 0.01, "plant.psi": 0.01}
EARLY_STEPS, EARLY_TOLERANCE = 100, 1e-12
SMOOTH_STEP, SMOOTH_TOLERANCE = 5e-5, 1e-12

def _name(v) -> str:
    return v.name.decode() if isinstance(v.name, bytes) else v.name


def libcosim(ssp: Path, step: float, stop: float, signals: list[str], parameters: dict[str, dict],
             package_default: bool = False):
    """Trajectories of Real ``signals`` (rows at t = k * step) and the final parameter values;
    ``package_default``: libcosim is given no step, and takes the package's (``step`` is then what
    the package says, to read the rows)."""
    n = round(stop / step)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp),
                                             step_size=None if package_default else round(step * 1e9))
    slaves = {_name(s): s.index for s in execution.slave_infos()}
    series = CosimObserver.create_time_series(buffer_size=n + 2)   # the default keeps 10000 samples
    last = CosimObserver.create_last_value()
    execution.add_observer(observer=series)
    execution.add_observer(observer=last)
    variables = {i: {_name(v): v for v in execution.slave_variables(s)} for i, s in slaves.items()}
    for signal in signals:
        instance, _, variable = signal.partition(".")
        series.start_time_series(slave_index=slaves[instance], value_reference=variables[instance][variable].reference,
                                 variable_type=CosimVariableType.REAL)
    assert execution.simulate_until(target_time=round(stop * 1e9)), f"libcosim failed to run {ssp}"
    out = {}
    for signal in signals:
        instance, _, variable = signal.partition(".")
        times, _, values = series.time_series_real_samples(
            slave_index=slaves[instance], value_reference=variables[instance][variable].reference,
            from_step=0, sample_count=n + 1)
        out["rows"] = np.rint(np.array(times) / (step * 1e9)).astype(int)
        out[signal] = np.array(values)
    held = {}
    for instance, values in parameters.items():
        for name, value in values.items():
            v = variables[instance][name]
            read = {CosimVariableType.REAL.value: last.last_real_values,
                    CosimVariableType.INTEGER.value: last.last_integer_values,
                    CosimVariableType.BOOLEAN.value: last.last_boolean_values}[v.type]
            held[f"{instance}.{name}"] = (read(slave_index=slaves[instance], variable_references=[v.reference])[0],
                                          value)
    return out, held


def harness(scenario_path: Path, ssp: Path, step: float, stop: float, signals: list[str],
            algorithm: str = "jacobi", interval: float | None = None):
    scenario = load_scenario(scenario_path)
    scenario = replace(scenario, system=ssp,
                       controller=replace(scenario.controller, choice=None),   # the package's controller
                       run=replace(scenario.run, start_time=0.0, stop_time=stop, step=step, algorithm=algorithm),
                       # every step (a package's own recording interval is kept otherwise: issue 29)
                       record=Record(tuple(s.replace("[", "[[]") for s in signals), interval or step),
                       errors={}, checks={})
    result = run_scenario(scenario)
    assert result.ok, result.error
    return result.frame


@pytest.fixture(scope="module")
def packages(hexlow_ssps, tmp_path_factory):
    systems = {name: read_ssp(path, tmp_path_factory.mktemp(f"ssp-{name}")) for name, path in hexlow_ssps.items()}
    return hexlow_ssps, systems


def _signals(system) -> list[str]:
    connected = sorted({c.start for c in system.connections})
    return connected + [s for s in PLANT if s not in connected]


def test_every_scenario_has_a_package(hexlow_ssps):
    assert sorted(hexlow_ssps) == SCENARIOS
    assert all(p.exists() and p.parent.name == "fmus" and p.parent != ROOT / "fmus" for p in hexlow_ssps.values())


@pytest.mark.parametrize("name", SCENARIOS)
def test_bit_for_bit_at_a_binary_step(name, packages, hexlow_scenarios):
    paths, systems = packages
    signals = _signals(systems[name])
    parameters = {c.name: c.parameters for c in systems[name].components.values() if c.parameters}
    theirs, held = libcosim(paths[name], BINARY_STEP, STOP, signals, parameters)
    ours = harness(hexlow_scenarios / f"{name}.toml", paths[name], BINARY_STEP, STOP, signals)
    rows = theirs["rows"]
    assert rows[0] == 0 and rows[-1] >= round(STOP / BINARY_STEP) - 1
    for signal in signals:
        a, b = theirs[signal], ours[signal].to_numpy()[rows]
        assert np.array_equal(a, b), (signal, float(np.max(np.abs(a - b))))
    for parameter, (value, bound) in held.items():
        assert value == bound, parameter


@pytest.mark.parametrize("name", SCENARIOS)
def test_agreement_to_rounding_where_jacobi_does_not_chatter(name, packages, hexlow_scenarios):
    paths, _ = packages
    theirs, _ = libcosim(paths[name], SMOOTH_STEP, STOP, list(PLANT), {})
    ours = harness(hexlow_scenarios / f"{name}.toml", paths[name], SMOOTH_STEP, STOP, list(PLANT))
    rows = theirs["rows"]
    assert rows[0] == 0 and rows[-1] >= round(STOP / SMOOTH_STEP) - 1
    worst = {s: float(np.max(np.abs(theirs[s] - ours[s].to_numpy()[rows]))) for s in PLANT}
    assert max(worst.values()) <= SMOOTH_TOLERANCE, worst


@pytest.mark.parametrize("name", SCENARIOS)
def test_agreement_at_the_scenario_step(name, packages, hexlow_scenarios):
    paths, systems = packages
    step = load_scenario(hexlow_scenarios / f"{name}.toml").run.step
    theirs, _ = libcosim(paths[name], step, STOP, list(PLANT), {})
    ours = harness(hexlow_scenarios / f"{name}.toml", paths[name], step, STOP, list(PLANT))
    rows = theirs["rows"]
    assert rows[0] == 0 and rows[-1] >= round(STOP / step) - 1
    deviation = {s: np.abs(theirs[s] - ours[s].to_numpy()[rows]) for s in PLANT}
    early = {s: float(np.max(d[rows <= EARLY_STEPS])) for s, d in deviation.items()}
    assert max(early.values()) <= EARLY_TOLERANCE, early
    worst = {s: float(np.max(d)) for s, d in deviation.items()}
    assert all(worst[s] <= TOLERANCE[s] for s in PLANT), worst


@pytest.mark.parametrize("name", SCENARIOS)
def test_libcosim_at_the_package_default_flies_the_scenario(name, packages, hexlow_scenarios):
    """An integrator opens the package in libcosim and gives no step: libcosim takes the package's
    OSP annotation (``run.jacobi_step``), and its Jacobi flight is the scenario's Gauss-Seidel one
    at the scenario's step within issue 13's bounds (1 cm, 0.1 degree)."""
    paths, systems = packages
    scenario = load_scenario(hexlow_scenarios / f"{name}.toml")
    assert systems[name].jacobi_step is None or systems[name].jacobi_step == scenario.run.jacobi_step
    theirs, _ = libcosim(paths[name], scenario.run.jacobi_step, STOP, list(PLANT), {}, package_default=True)
    ours = harness(hexlow_scenarios / f"{name}.toml", paths[name], scenario.run.step, STOP, list(PLANT),
                   algorithm=scenario.run.algorithm)
    times = theirs["rows"] * scenario.run.jacobi_step
    assert times[-1] >= STOP - 2 * scenario.run.jacobi_step, "libcosim did not take the package's step"
    rows = np.rint(times / scenario.run.step).astype(int)
    on_grid = np.isclose(rows * scenario.run.step, times, rtol=0, atol=1e-12)
    bound = {"plant.x": 0.01, "plant.y": 0.01, "plant.z": 0.01,
             "plant.phi": np.radians(0.1), "plant.theta": np.radians(0.1), "plant.psi": np.radians(0.1)}
    worst = {s: float(np.max(np.abs(theirs[s][on_grid] - ours[s].to_numpy()[rows[on_grid]]))) for s in PLANT}
    assert all(worst[s] <= bound[s] for s in PLANT), worst


@pytest.mark.slow
def test_the_package_default_flies_case2_as_the_scenario_over_the_whole_run_but_the_yaw_snap(
        packages, hexlow_scenarios):
    """Issue 29: over the whole 32 s, libcosim at the package's default (Jacobi, 5e-5 s) and the
    scenario (Gauss-Seidel, 1e-4 s) part by 0.397 degree of yaw for 20 ms at 15.58 s, and stay
    within 1 cm and 0.1 degree everywhere else.  The cause is a threshold crossed at a shallow
    slope: ATCGP zeroes the yaw demand when z falls below z_cg = 2 m (c_z, a communication-point
    event), here at about -0.25 m/s; the two masters' altitudes differ by half a millimetre there
    (Jacobi vs Gauss-Seidel, within issue 13's bounds), so the snap comes 2 ms later under Jacobi,
    and the yaw's 140 degree/s response to it, shifted by 2 ms, is the split.  Shifted back by the
    difference of the two crossings, the yaw agrees within 0.1 degree in the snap too.  (Jacobi at
    the same step, libcosim and the harness agree over the whole run to 1e-11: test_ssp_tools.)"""
    paths, _ = packages
    scenario = load_scenario(hexlow_scenarios / "case2_landing.toml")
    signals = list(PLANT)
    theirs, _ = libcosim(paths["case2_landing"], scenario.run.jacobi_step, 32.0, signals, {}, package_default=True)
    ours = harness(hexlow_scenarios / "case2_landing.toml", paths["case2_landing"], scenario.run.step, 32.0,
                   signals, algorithm=scenario.run.algorithm)
    t = theirs["rows"] * scenario.run.jacobi_step
    on_grid = np.isclose(np.rint(t / scenario.run.step) * scenario.run.step, t, rtol=0, atol=1e-12)
    t, rows = t[on_grid], np.rint(t[on_grid] / scenario.run.step).astype(int)
    a = {s: ours[s].to_numpy()[rows] for s in signals}
    b = {s: theirs[s][on_grid] for s in signals}
    assert_snap_is_a_time_shift(t, a, b)


def assert_snap_is_a_time_shift(t: np.ndarray, a: dict, b: dict, z_cg: float = 2.0) -> None:
    """``a`` (the scenario) and ``b`` (the package's default) within 1 cm and 0.1 degree but for 50 ms
    after the last descent through z_cg, where the yaw split is ``b``'s 0-3 ms later crossing."""
    def crossing(z):   # the last downward crossing of z_cg, interpolated between rows
        k = np.flatnonzero((z[:-1] >= z_cg) & (z[1:] < z_cg))[-1]
        return float(t[k] + (z[k] - z_cg) / (z[k] - z[k + 1]) * (t[k + 1] - t[k]))

    t_gs, t_jacobi = crossing(a["plant.z"]), crossing(b["plant.z"])
    assert 15.5 < t_gs < 15.65 and 0 < t_jacobi - t_gs <= 3e-3, (t_gs, t_jacobi)     # measured 2 ms
    window = (t >= t_gs - 1e-3) & (t <= t_gs + 0.05)
    bound = {"plant.x": 0.01, "plant.y": 0.01, "plant.z": 0.01,
             "plant.phi": np.radians(0.1), "plant.theta": np.radians(0.1), "plant.psi": np.radians(0.1)}
    worst = {s: float(np.max(np.abs(a[s] - b[s])[~window])) for s in PLANT}
    assert all(worst[s] <= bound[s] for s in PLANT), worst
    split = float(np.max(np.abs(a["plant.psi"] - b["plant.psi"])[window]))
    assert np.radians(0.2) < split < np.radians(1.0), np.degrees(split)          # measured 0.397 degree
    shifted = np.interp(t[window] + (t_jacobi - t_gs), t, b["plant.psi"])
    assert np.max(np.abs(a["plant.psi"][window] - shifted)) <= np.radians(0.1)


@pytest.mark.slow
def test_the_yaw_snap_split_is_the_later_crossing_of_z_cg(packages, hexlow_scenarios):
    """The cause above without libcosim: the harness's own Jacobi run at the package's step (which
    libcosim's equals to 1e-11 over the whole run, test_ssp_tools) against the scenario, to 16 s
    (about 4 s on an idle core: the slow tier)."""
    paths, _ = packages
    scenario = load_scenario(hexlow_scenarios / "case2_landing.toml")
    signals = list(PLANT)
    toml, ssp = hexlow_scenarios / "case2_landing.toml", paths["case2_landing"]
    jacobi = harness(toml, ssp, scenario.run.jacobi_step, 16.0, signals, interval=1e-3)   # a row every 1 ms
    ours = harness(toml, ssp, scenario.run.step, 16.0, signals, algorithm=scenario.run.algorithm, interval=1e-3)
    assert_snap_is_a_time_shift(ours["time"].to_numpy(), {s: ours[s].to_numpy() for s in signals},
                                {s: jacobi[s].to_numpy() for s in signals})
