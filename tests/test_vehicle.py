"""The two vehicles of ``HexLow.Parameters.Table1`` and what the switch ``consistent`` changes.

Exported from the library here (the plant alone, a few seconds), run with fmpy. Every expected
number is computed in this file from the derivation of docs/paper-notes.md ("Two vehicles"),
not read from the model.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.export import export_fmu
from tests.conftest import ROOT

M, G, L, KT, KQ = 5.2, 9.81, 0.48, 1.126e-4, 2.365e-5
# the consistent vehicle's components (Table1's defaults)
M_ROTOR_SET, M_ARM, W_CORE, H_CORE, TAU_ROTOR = 0.22, 0.08, 0.25, 0.15, 0.03
OMEGA_MAX, OMEGA_IDLE = 450.0, 100.0


@pytest.fixture(scope="module")
def plant(tmp_path_factory):
    return str(export_fmu([ROOT / "modelica" / "HexLow"], "HexLow.Plant.Hexacopter", tmp_path_factory.mktemp("plant")))


def _run(plant, stop, start, outputs, step=1e-3):
    start = {"fixedStepSolver": True, "internalStepSize": 1e-4, **start}
    return simulate_fmu(plant, fmi_type="CoSimulation", stop_time=stop, output_interval=step,
                        start_values=start, output=outputs)


def _first(plant, start, outputs):
    """The outputs right after initialization (the allocation has no state)."""
    r = _run(plant, 1e-3, start, outputs)
    return {n: float(r[n][0]) for n in outputs}


def _derived_inertia():
    """Six rotor sets at 60 degree spacing on arms of l (sum of sin^2 = 3), six rods, a cuboid."""
    core = M - 6 * (M_ROTOR_SET + M_ARM)
    ix = 3 * M_ROTOR_SET * L**2 + 3 * M_ARM * L**2 / 3 + core * (W_CORE**2 + H_CORE**2) / 12
    iz = 6 * M_ROTOR_SET * L**2 + 6 * M_ARM * L**2 / 3 + core * (2 * W_CORE**2) / 12
    return ix, iz


def test_consistent_inertia_is_the_derivation():
    core = M - 6 * (M_ROTOR_SET + M_ARM)
    ix = 3 * M_ROTOR_SET * L**2 + 3 * M_ARM * L**2 / 3 + core * (W_CORE**2 + H_CORE**2) / 12
    iz = 6 * M_ROTOR_SET * L**2 + 6 * M_ARM * L**2 / 3 + core * (2 * W_CORE**2) / 12
    assert ix == pytest.approx(0.1946, abs=1e-4) and iz == pytest.approx(0.3764, abs=1e-4)
    # point masses at the six hub positions give the same sums
    angles = np.radians([0, 60, 120, 180, 240, 300])
    assert M_ROTOR_SET * np.sum((L * np.sin(angles)) ** 2) == pytest.approx(3 * M_ROTOR_SET * L**2)
    assert (ix, iz) == _derived_inertia()
    assert ix / 5.6e-3 > 30 and iz / 9.1e-3 > 40   # Table 1's, 35 and 41 times smaller


@pytest.mark.parametrize("consistent", [False, True])
def test_the_switch_selects_the_vehicle(plant, consistent):
    names = ["par.Ix", "par.Iy", "par.Iz", "par.tauRotor", "alloc.par.Ix", "omegaMin", "par.m"]
    v = _first(plant, {"par.consistent": consistent, "z0": 5.0, "U1": M * G}, names)
    if consistent:
        ix, iz = _derived_inertia()
        expected = [ix, ix, iz, TAU_ROTOR, ix, OMEGA_IDLE, M]
    else:
        expected = [5.6e-3, 5.6e-3, 9.1e-3, 0.0, 5.6e-3, 0.0, M]  # Table 1 as printed
    assert [v[n] for n in names] == pytest.approx(expected, rel=1e-12)


def test_rotor_lag_step_response_has_its_time_constant(plant):
    """From hover, a 20 % thrust step: omega(t) = w1 + (w0 - w1) exp(-t/tau) on every rotor."""
    w0, w1 = math.sqrt(M * G / (6 * KT)), math.sqrt(1.2 * M * G / (6 * KT))
    r = _run(plant, 0.15, {"par.consistent": True, "z0": 5.0, "U1": 1.2 * M * G},
             ["omega[1]", "omega[4]", "thrust"], step=1e-3)
    t = r["time"]
    expected = w1 + (w0 - w1) * np.exp(-t / TAU_ROTOR)
    np.testing.assert_allclose(r["omega[1]"], expected, rtol=1e-6)
    np.testing.assert_allclose(r["omega[4]"], expected, rtol=1e-6)
    at_tau = np.searchsorted(t, TAU_ROTOR)
    assert (r["omega[1]"][at_tau] - w0) / (w1 - w0) == pytest.approx(1 - math.exp(-1), abs=1e-6)
    np.testing.assert_allclose(r["thrust"], 6 * KT * r["omega[1]"] ** 2, rtol=1e-9)


def test_table1_rotors_follow_their_command_at_once(plant):
    r = _run(plant, 0.05, {"z0": 5.0, "U1": 1.2 * M * G}, ["omega[1]", "thrust"])
    assert np.all(r["thrust"] == pytest.approx(1.2 * M * G, rel=1e-12))
    assert np.all(r["omega[1]"] == pytest.approx(math.sqrt(1.2 * M * G / (6 * KT)), rel=1e-12))


ALLOCATION = ["alloc.T", "alloc.tauRoll", "alloc.tauPitch", "alloc.tauYaw"]
ALLOCATION += [f"alloc.omegaSq[{i}]" for i in range(1, 7)]


def _allocate(plant, consistent, U):
    start = {"par.consistent": consistent, "z0": 5.0, **dict(zip(["U1", "U2", "U3", "U4"], U))}
    v = _first(plant, start, ALLOCATION)
    return np.array([v[n] for n in ALLOCATION[:4]]), np.array([v[n] for n in ALLOCATION[4:]])


# K of eq (2), rotor i at angle (i-1)*60 deg + the pattern of Allocation.M; K+ by numpy
_PATTERN = np.array([[1, 1, 1, 1, 1, 1],
                     [-0.5, -1, -0.5, 0.5, 1, 0.5],
                     [math.sqrt(3) / 2, 0, -math.sqrt(3) / 2, -math.sqrt(3) / 2, 0, math.sqrt(3) / 2],
                     [-1, 1, -1, 1, -1, 1]])
K = _PATTERN * np.array([[KT], [KT * L], [KT * L], [KQ]])


def _largest_share(base, change, lo, hi):
    """The largest a in [0, 1] with lo <= base + a*change <= hi, by bisection (independent of the
    closed form the model uses)."""
    if np.all((base + change >= lo) & (base + change <= hi)):
        return 1.0
    a, b = 0.0, 1.0
    for _ in range(200):
        mid = (a + b) / 2
        x = base + mid * change
        a, b = (mid, b) if np.all((x >= lo - 1e-9) & (x <= hi + 1e-9)) else (a, mid)
    return a


def _expected(U, lo=OMEGA_IDLE**2, hi=OMEGA_MAX**2):
    kinv = np.linalg.pinv(K)
    base = np.full(6, min(max(U[0] / (6 * KT), lo), hi))
    rp = kinv @ np.array([0, U[1], U[2], 0])
    yaw = kinv @ np.array([0, 0, 0, U[3]])
    base = base + _largest_share(base, rp, lo, hi) * rp
    return K @ (base + _largest_share(base, yaw, lo, hi) * yaw)


@pytest.mark.parametrize("U", [[110.0, 6.0, 3.0, 4.0], [M * G, 3.0, 0.0, 8.0], [200.0, 2.0, 0.0, 1.0],
                               [M * G, 1.0, -0.5, 0.2], [10.0, 3.0, 0.0, 0.0], [80.0, -12.0, 9.0, -3.0]])
def test_priority_matches_an_independent_mixer(plant, U):
    produced, w2 = _allocate(plant, True, U)
    assert np.all(w2 >= OMEGA_IDLE**2 * (1 - 1e-12)) and np.all(w2 <= OMEGA_MAX**2 * (1 + 1e-12))
    np.testing.assert_allclose(produced, _expected(U), rtol=1e-6, atol=1e-6)


def test_priority_keeps_thrust_then_roll_pitch_then_yaw(plant):
    # near full thrust, roll and pitch and yaw demanded: the thrust is kept, roll/pitch scaled
    # down together (direction kept), yaw gets a smaller share than roll/pitch
    U = [110.0, 6.0, 3.0, 4.0]
    produced, _ = _allocate(plant, True, U)
    share_rp = produced[1] / U[1]
    assert produced[0] == pytest.approx(U[0], rel=1e-9)
    assert 0 < share_rp < 1 and produced[2] / U[2] == pytest.approx(share_rp, rel=1e-9)
    assert produced[3] / U[3] < share_rp
    # a roll demand that fits, with a yaw demand that does not: roll in full, yaw reduced
    produced, _ = _allocate(plant, True, [M * G, 3.0, 0.0, 8.0])
    assert produced[:3] == pytest.approx([M * G, 3.0, 0.0], rel=1e-9, abs=1e-9) and 0 < produced[3] < 8.0
    # more thrust than the rotors have: all at the top, no torque
    produced, _ = _allocate(plant, True, [200.0, 2.0, 0.0, 1.0])
    assert produced[0] == pytest.approx(6 * KT * OMEGA_MAX**2, rel=1e-9)
    np.testing.assert_allclose(produced[1:], 0, atol=1e-9)
    # within the limits nothing is changed
    produced, _ = _allocate(plant, True, [M * G, 1.0, -0.5, 0.2])
    assert produced == pytest.approx([M * G, 1.0, -0.5, 0.2], rel=1e-9)


def test_table1_clips_each_rotor_alone(plant):
    """Table 1's element-wise clip, for contrast: the thrust is what is left, not what was asked."""
    produced, w2 = _allocate(plant, False, [110.0, 6.0, 3.0, 4.0])
    assert max(w2) == pytest.approx(OMEGA_MAX**2, rel=1e-12)
    assert produced[0] < 110.0 - 1.0


NOISE = ["phi_dot", "theta_dot", "psi_dot", "etaDot[1]", "etaDot[2]", "etaDot[3]", "p", "q", "r"]


def _rates(plant, start, stop=5.0):
    # in the air, level, hover thrust: the true Euler rates stay (nearly) 0
    return _run(plant, stop, {"z0": 5.0, "U1": M * G, **start}, NOISE, step=1e-3)


def _noise(r):
    return {n: r[n] - r[f"etaDot[{i}]"] for i, n in enumerate(["phi_dot", "theta_dot", "psi_dot"], start=1)}


def test_sensor_noise_is_off_by_default(plant):
    assert all(np.all(x == 0) for x in _noise(_rates(plant, {}, stop=1.0)).values())


def test_sensor_noise_has_its_deviation_and_is_seeded(plant):
    sigma = 0.01
    quiet = _rates(plant, {})
    a = _rates(plant, {"sensorNoise": True, "sigmaRate": sigma, "noiseSeed": 3})
    b = _rates(plant, {"sensorNoise": True, "sigmaRate": sigma, "noiseSeed": 3})
    c = _rates(plant, {"sensorNoise": True, "sigmaRate": sigma, "noiseSeed": 4})
    assert all(np.array_equal(a[n], b[n]) for n in NOISE)            # deterministic
    assert not np.array_equal(a["phi_dot"], c["phi_dot"])             # the seed matters
    assert all(np.array_equal(a[n], quiet[n]) for n in ["p", "q", "r"])  # the body does not feel it
    noise = _noise(a)
    for x in noise.values():
        assert abs(np.mean(x)) < 4 * sigma / math.sqrt(len(x))
        assert np.std(x) == pytest.approx(sigma, rel=0.05)
    # the channels are independent, and white at the sample interval (1 ms, the output interval)
    assert abs(np.corrcoef(noise["phi_dot"], noise["theta_dot"])[0, 1]) < 0.06
    assert abs(np.corrcoef(noise["phi_dot"][1:], noise["phi_dot"][:-1])[0, 1]) < 0.06


# ----------------------------------------------------------------------------- the FMUs and the scenario
CARRIES_THE_RECORD = {"Hexacopter": "plant", "CGPlanner": "planner", "SMC": "ctrl", "PID": "ctrl", "FLC": "ctrl"}


@pytest.mark.parametrize("name", [*CARRIES_THE_RECORD, "Reference", "Disturbance", "Case2Landing"])
def test_every_fmu_with_the_record_offers_the_switch(hexlow_fmus, name):
    from fmpy import read_model_description

    by_name = {v.name: v for v in read_model_description(str(hexlow_fmus[name])).modelVariables}
    if name in ("Reference", "Disturbance"):
        assert "par.consistent" not in by_name
        return
    switch = by_name["par.consistent"]
    assert (switch.type, switch.causality, switch.variability) == ("Boolean", "parameter", "fixed")
    assert switch.start in ("false", False)
    assert by_name["par.Ix"].causality == "calculatedParameter"   # follows the switch, not set alone


def test_the_consistent_scenario_sets_the_switch_in_every_block_that_carries_it():
    from pyharness.scenario import load_scenario

    scenario = load_scenario(ROOT / "scenarios" / "case2_landing_consistent.toml")
    switched = {name.removesuffix(".par.consistent") for name, value in scenario.parameters.items()
                if name.endswith(".par.consistent") and value is True}
    assert switched == set(CARRIES_THE_RECORD.values())
    for variant in scenario.variants:
        assert scenario.variant(variant).parameters["plant.par.consistent"] is True
