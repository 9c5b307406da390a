"""HexLow block tests that need only the Modelica front end.

Every number is computed by hand from the paper's equations (with the interpretations of
docs/paper-notes.md) and compared with the flattened, causalized block. The helpers live in
``hexlow_frontend`` (evaluate, wrap, rk4) and ``hexlow_fastsim`` (compiled RK4) so that the
same checks can later be pointed at the FMUs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pathlib import Path

from hexlow_frontend import (
    all_classes,
    evaluate,
    expressions,
    implicit_blocks,
    rk4,
    system_of,
    wrap,
)

M, G, IX, IY, IZ, L = 5.2, 9.81, 5.6e-3, 5.6e-3, 9.1e-3, 0.48
KT, KQ, ZCG = 1.126e-4, 2.365e-5, 2.0
DEG = math.pi / 180

CONCRETE = [n for n, kind in all_classes() if kind in ("block", "model")
            and not n.endswith(("PartialController", "PartialClosedLoop"))]
EXPORTED = ["HexLow.Plant.Hexacopter", "HexLow.Plant.Allocation", "HexLow.Planner.CGPlanner",
            "HexLow.Controllers.SMC", "HexLow.Controllers.PID", "HexLow.Controllers.FLC",
            "HexLow.Sources.Reference", "HexLow.Sources.Disturbance"]


LIBRARY = Path(__file__).resolve().parents[1] / "modelica" / "HexLow"

# About five minutes on 2 cores: the slow tier (make test-slow), as issue 17 asks.
pytestmark = pytest.mark.slow

#: The front end's own simulator (modelica.sim) evaluates these planner tests; it refuses a when
#: clause whose condition is a Boolean variable ("a when-condition has to be a relation"), which
#: the release latch of CGPlanner now is.  The planner's behaviour is checked on its FMU, which
#: handles the when clause (tests/test_references.py, the scenarios' [checks]); strict, so that
#: they count again as soon as the front end's simulator takes the model.
PLANNER_IN_FRONT_END_SIMULATOR = pytest.mark.xfail(
    strict=True, reason="modelica.sim: a when-condition has to be a relation (CGPlanner's latch)")

#: The same simulator has no translation for the library's algorithmic functions, which the plant
#: calls (Functions.prioritizedSpeedSq, the rotor limits' priority, and Functions.normalNoise, the
#: gyro noise; both behind the vehicle switch, but a flattened model holds both branches). The
#: plant is checked on its FMU: tests/test_vehicle.py (allocation, priority, rotor lag, noise)
#: and tests/test_references.py and the scenarios (its flight); strict, as above.
PLANT_IN_FRONT_END_SIMULATOR = pytest.mark.xfail(
    strict=True, reason="modelica.sim: no translation for the plant's algorithmic functions "
                        "(Functions.prioritizedSpeedSq, Functions.normalNoise)")

#: The controllers' laws are checked by hand for these gains (the hand-set ones before the tuning),
#: whatever the library ships as defaults (the tuner's, which change with a retuning)
SMC_GAINS = "k1=fill(6, 3), lambda=fill(10, 3), delta=fill(0.1, 3), lambdaz=30, deltaz=0.05, k1z=2, k2z=1"
PID_GAINS = "pz=4, pAtt=35, pYaw=20"
FLC_GAINS = "eAttN=0.1, UattN=8, deAttN=6.5"


# ----------------------------------------------------------------------------- structure
@pytest.mark.parametrize("name", CONCRETE)
def test_flattens_and_causalizes_explicitly(name):
    system = system_of(name)
    assert implicit_blocks(system) == []
    # the blocks that switch say so with relations (events), the smooth ones have none
    switching = {"HexLow.Plant.Hexacopter", "HexLow.Planner.CGPlanner", "HexLow.Controllers.SMC",
                 "HexLow.Controllers.PID", "HexLow.Controllers.FLC", "HexLow.Sources.Disturbance"}
    if any(name.startswith(s) for s in switching) or name.startswith("HexLow.Examples"):
        from fmuexport.backend.codegen import event_counts  # noqa: PLC0415
        from fmuexport.export import read_model  # noqa: PLC0415

        counts = event_counts(read_model([LIBRARY], name))
        assert counts["relations"] + counts["when_conditions"] > 0, name


@pytest.mark.parametrize("name", EXPORTED)
def test_interface_has_units_and_descriptions(name):
    from modelica.ir.flatten import flatten
    from hexlow_frontend import library

    flat = flatten(library(), name)
    for v in flat.variables:
        if v.causality in ("input", "output") or v.variability == "parameter":
            assert v.comment, f"{name}.{v.name} has no description"
            if v.base_type == "Real" and v.causality in ("input", "output"):
                assert v.unit, f"{name}.{v.name} has no unit"
            if v.base_type == "Boolean":
                assert v.comment.startswith("= true, if"), f"{name}.{v.name}: {v.comment}"


def test_interface_names_for_the_harness():
    from hexlow_frontend import inputs_of
    from modelica.ir.flatten import flatten
    from hexlow_frontend import library

    def outputs(block):
        return {v.name for v in flatten(library(), block).variables if v.causality == "output"}

    plant_out = {"x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r",
                 "phi_dot", "theta_dot", "psi_dot", "tipHeight", "overturned"}
    assert plant_out <= outputs("HexLow.Plant.Hexacopter")
    assert {"U1", "U2", "U3", "U4", "d_z", "d_phi", "d_theta", "d_psi"} <= set(inputs_of("HexLow.Plant.Hexacopter"))
    ctrl_in = {"z_d", "phi_d", "theta_d", "psi_d", "z", "vz", "phi", "theta", "psi",
               "phi_dot", "theta_dot", "psi_dot"}
    for c in ("SMC", "PID", "FLC"):
        assert ctrl_in <= set(inputs_of(f"HexLow.Controllers.{c}"))
        assert {"U1", "U2", "U3", "U4"} <= outputs(f"HexLow.Controllers.{c}")
    assert {"x_ref", "y_ref", "z_ref", "psi_ref", "x", "y", "z", "vx", "vy", "vz", "phi", "theta",
            "psi", "U1"} <= set(inputs_of("HexLow.Planner.CGPlanner"))
    assert {"z_d", "phi_d", "theta_d", "psi_d", "c_z"} <= outputs("HexLow.Planner.CGPlanner")
    assert {"x_ref", "y_ref", "z_ref", "psi_ref"} <= outputs("HexLow.Sources.Reference")
    assert {"d_z", "d_phi", "d_theta", "d_psi", "phi_mis", "theta_mis"} <= outputs("HexLow.Sources.Disturbance")


# ----------------------------------------------------------------------------- functions
def test_sat_at_and_inside_the_boundary_layer():
    v = expressions({"a": "HexLow.Functions.sat(0.05, 0.05)", "b": "HexLow.Functions.sat(-0.05, 0.05)",
                     "c": "HexLow.Functions.sat(0.02, 0.05)", "d": "HexLow.Functions.sat(-0.7, 0.05)",
                     "e": "HexLow.Functions.sat(3, 0.05)", "f": "HexLow.Functions.sat(0, 0.05)"})
    assert v == pytest.approx({"a": 1, "b": -1, "c": 0.4, "d": -1, "e": 1, "f": 0})


def test_smooth_step_and_derivatives():
    v = expressions({"a": "HexLow.Functions.smoothStep(-1)", "b": "HexLow.Functions.smoothStep(0.5)",
                     "c": "HexLow.Functions.smoothStep(2)", "d": "HexLow.Functions.smoothStepDer(0.5)",
                     "e": "HexLow.Functions.smoothStepDer2(0.25)", "f": "HexLow.Functions.smoothStepDer(1.5)"})
    assert v == pytest.approx({"a": 0, "b": 0.5, "c": 1, "d": 1.875, "e": 60 * 0.25 * 0.75 * 0.5, "f": 0})


# ----------------------------------------------------------------------------- allocation
def allocation_matrices():
    v = evaluate(wrap("HexLow.Plant.Allocation"))
    K = np.array([[v[f"b.K[{i}, {j}]"] for j in range(1, 7)] for i in range(1, 5)])
    Kinv = np.array([[v[f"b.Kinv[{i}, {j}]"] for j in range(1, 5)] for i in range(1, 7)])
    return K, Kinv


@PLANT_IN_FRONT_END_SIMULATOR
def test_mixer_times_its_inverse_is_identity():
    K, Kinv = allocation_matrices()
    assert K @ Kinv == pytest.approx(np.eye(4), abs=1e-12)
    assert Kinv == pytest.approx(np.linalg.pinv(K), rel=1e-9, abs=1e-9)
    s = math.sqrt(3) / 2
    pattern = np.array([[1] * 6, [-.5, -1, -.5, .5, 1, .5], [s, 0, -s, -s, 0, s], [-1, 1, -1, 1, -1, 1]])
    assert K == pytest.approx(np.diag([KT, KT * L, KT * L, KQ]) @ pattern, rel=1e-12)


@PLANT_IN_FRONT_END_SIMULATOR
def test_allocation_hover_and_rotor_limits():
    v = evaluate(wrap("HexLow.Plant.Allocation", {"U1": str(M * G)}))
    for i in range(1, 7):
        assert v[f"b.omegaSq[{i}]"] == pytest.approx(M * G / 6 / KT)
    assert math.sqrt(v["b.omegaSq[1]"]) == pytest.approx(274.78, abs=0.01)
    # a roll torque that needs negative thrust on three rotors: clipped at 0, never negative
    v = evaluate(wrap("HexLow.Plant.Allocation", {"U1": "5", "U2": "8"}))
    assert min(v[f"b.omegaSq[{i}]"] for i in range(1, 7)) == 0
    assert min(v[f"b.omegaSqCmd[{i}]"] for i in range(1, 7)) < 0
    v = evaluate(wrap("HexLow.Plant.Allocation", {"U1": "5", "U2": "8"}, "limitRotors=false"))
    assert v["b.T"] == pytest.approx(5) and v["b.tauRoll"] == pytest.approx(8)


# ----------------------------------------------------------------------------- plant
@PLANT_IN_FRONT_END_SIMULATOR
def test_plant_at_rest_on_the_ground_stays_at_rest():
    t, d = rk4(wrap("HexLow.Plant.Hexacopter"), 2.0, 1e-3,
               ["b.z", "b.vz", "b.x", "b.phi", "b.tipHeight", "b.overturned"])
    assert np.abs(d["b.z"]).max() < 1e-12 and np.abs(d["b.vz"]).max() < 1e-12
    assert np.abs(d["b.x"]).max() < 1e-12 and np.abs(d["b.phi"]).max() < 1e-12
    assert d["b.tipHeight"][-1] == pytest.approx(0.45) and not d["b.overturned"].any()


@PLANT_IN_FRONT_END_SIMULATOR
def test_free_fall_lands_and_stops():
    t, d = rk4(wrap("HexLow.Plant.Hexacopter", modifiers="z0=3"), 2.0, 1e-4, ["b.z", "b.vz", "b.normalForce"])
    impact = math.sqrt(2 * G * (3 - G / 100**2))  # the gear touches at z = g/omegaContact^2
    assert d["b.vz"].min() == pytest.approx(-impact, rel=1e-3)
    assert -0.015 < d["b.z"].min() < -0.005            # the gear spring: about 9 mm (Hunt-Crossley)
    assert abs(d["b.z"][-1]) < 1e-6 and abs(d["b.vz"][-1]) < 1e-6
    assert d["b.normalForce"][-1] == pytest.approx(M * G, rel=1e-6)


@PLANT_IN_FRONT_END_SIMULATOR
def test_hover_thrust_holds_altitude():
    t, d = rk4(wrap("HexLow.Plant.Hexacopter", {"U1": str(M * G)}, "z0=5"), 2.0, 1e-3, ["b.z", "b.vz"])
    assert np.abs(d["b.z"] - 5).max() < 1e-9


@PLANT_IN_FRONT_END_SIMULATOR
def test_pure_roll_torque_gives_phi_ddot_U2_over_Ix():
    v = evaluate(wrap("HexLow.Plant.Hexacopter", {"U1": str(M * G), "U2": "0.02"}, "z0=5"))
    assert v["der_b.p"] == pytest.approx(0.02 / IX, rel=1e-9)
    assert v["der_b.q"] == pytest.approx(0, abs=1e-9) and v["der_b.r"] == pytest.approx(0, abs=1e-9)
    v = evaluate(wrap("HexLow.Plant.Hexacopter", {"U1": str(M * G), "d_phi": "-1.5", "d_psi": "0.3"}, "z0=5"))
    assert v["der_b.p"] == pytest.approx(-1.5 / IX) and v["der_b.r"] == pytest.approx(0.3 / IZ)


@PLANT_IN_FRONT_END_SIMULATOR
def test_thrust_tilt_and_disturbance_force():
    v = evaluate(wrap("HexLow.Plant.Hexacopter", {"U1": "60", "d_z": "2"}, "z0=5, phi0=0.2, theta0=0.1, psi0=0.3"))
    phi, th, psi, T = 0.2, 0.1, 0.3, 62.0
    assert v["der_b.vx"] == pytest.approx(
        T / M * (math.sin(phi) * math.sin(psi) + math.cos(phi) * math.sin(th) * math.cos(psi)), rel=1e-9)
    assert v["der_b.vy"] == pytest.approx(
        T / M * (-math.sin(phi) * math.cos(psi) + math.cos(phi) * math.sin(th) * math.sin(psi)), rel=1e-9)
    assert v["der_b.vz"] == pytest.approx(T / M * math.cos(phi) * math.cos(th) - G, rel=1e-9)


@PLANT_IN_FRONT_END_SIMULATOR
def test_tip_height_and_overturn_flag():
    level = evaluate(wrap("HexLow.Plant.Hexacopter", modifiers="z0=1"))
    assert level["b.tipHeight"] == pytest.approx(1.45) and level["b.overturned"] == 0
    tilted = evaluate(wrap("HexLow.Plant.Hexacopter", modifiers="z0=0.2, phi0=1.1"))
    # rotor 5 at (0, l) rolls down by l*sin(phi), its disc by r*sin(phi)
    hub = 0.2 + 0.35 - L * math.sin(1.1) + 0.1 * math.cos(1.1)
    assert tilted["b.tipHeight"] == pytest.approx(hub - 0.21 * math.sin(1.1), rel=1e-9)
    assert tilted["b.overturned"] == 1


# ----------------------------------------------------------------------------- planner
def planner(inputs, modifiers=""):
    return evaluate(wrap("HexLow.Planner.CGPlanner", inputs, modifiers))


@PLANNER_IN_FRONT_END_SIMULATOR
def test_acm_angles_for_given_accelerations_and_yaw():
    ax, ay, psi, U1 = 1.2, -2.5, 0.4, 55.0
    v = planner({"ax_ref": str(ax), "ay_ref": str(ay), "psi": str(psi), "U1": str(U1), "z": "5"})
    phi = math.asin(M * (ax * math.sin(psi) - ay * math.cos(psi)) / U1)
    theta = math.asin(M * (ax * math.cos(psi) + ay * math.sin(psi)) / (U1 * math.cos(phi)))
    assert v["b.phi_acm"] == pytest.approx(phi, rel=1e-12)
    assert v["b.theta_acm"] == pytest.approx(theta, rel=1e-12)


@PLANNER_IN_FRONT_END_SIMULATOR
def test_acm_clamps_asin_and_bounds_thrust():
    v = planner({"ax_ref": "0", "ay_ref": "-20", "U1": "0", "z": "5"}, "tiltMax=1.5")
    assert v["b.phi_acm"] == pytest.approx(math.pi / 2) and math.isfinite(v["b.theta_acm"])


@PLANNER_IN_FRONT_END_SIMULATOR
@pytest.mark.parametrize("z, zeroed", [(1.0, True), (2.0, True), (2.5, False), (10.0, False)])
def test_atcgp_above_and_below_z_cg(z, zeroed):
    v = planner({"ax_ref": "1", "ay_ref": "-1", "psi_ref": "0.2", "U1": str(M * G), "z": str(z)})
    assert v["b.c_z"] == (1 if zeroed else 0)
    for a in ("phi", "theta", "psi"):
        expect = 0 if zeroed else v[f"b.{a}_acm"]
        assert v[f"b.{a}_d"] == pytest.approx(expect, abs=1e-15)
    assert abs(v["b.phi_acm"]) > 0.05 and v["b.psi_acm"] == pytest.approx(0.2)


@PLANNER_IN_FRONT_END_SIMULATOR
def test_atcgp_off_passes_the_demand():
    v = planner({"ax_ref": "1", "U1": str(M * G), "z": "1"}, "useATCGP=false")
    assert v["b.theta_d"] == pytest.approx(v["b.theta_acm"]) and v["b.theta_d"] > 0.05


@PLANNER_IN_FRONT_END_SIMULATOR
def test_alcgp_delta_h_for_a_given_attitude_error():
    # demand from the ACM: ay_ref only (roll), measured attitude off by (0.1, -0.05)
    base = {"ay_ref": "-2", "U1": str(M * G), "z": "1.5", "vz": "-0.5", "phi": "0.05", "theta": "0.05"}
    v = planner(base, "k_z=10, dhMax=3")
    e = math.hypot(v["b.phi_acm"] - 0.05, v["b.theta_acm"] - 0.05)
    assert v["b.eNorm"] == pytest.approx(e)
    assert v["b.dhTarget"] == pytest.approx(min(10 * e, 3))
    assert v["b.alcgpFiring"] == 1
    assert v["der_b.dh"] == pytest.approx(min(10 * e, 3) / 0.05)
    assert v["b.z_d"] == pytest.approx(0)                       # dh starts at 0
    # never during climb-out, never above z_cg, never when switched off
    for change, mods in ((dict(vz="0.5"), ""), (dict(z="2.5"), ""), ({}, "useALCGP=false")):
        w = planner({**base, **change}, mods)
        assert w["b.alcgpFiring"] == 0 and w["der_b.dh"] == 0


@PLANNER_IN_FRONT_END_SIMULATOR
def test_alcgp_latch_holds_and_releases():
    # integrate the planner alone: fire below z_cg while descending, hold above z_cg, release
    # once the reference target (y_ref, a state of the wrapper that drops to 0 at t = 1 s) is reached
    inputs = {"ay_ref": "-2", "U1": str(M * G), "y_ref": "yr",
              "vz": "noEvent(if time < 0.5 then -0.5 else 0.5)",
              "z": "noEvent(if time < 0.5 then 1.5 else 3)"}
    s = wrap("HexLow.Planner.CGPlanner", inputs, extra="  Real yr(start=5, fixed=true);",
             equations="  der(yr) = noEvent(if time < 1.0 then 0 else -200*yr);")
    t, d = rk4(s, 3.0, 1e-3, ["b.dh", "b.released"], every=10)
    at = lambda s: d["b.dh"][int(round(s / 0.01))]  # noqa: E731
    assert at(0.5) == pytest.approx(3, rel=1e-3)      # fired to dhMax = k_z*max(e, eLim) capped
    assert at(0.99) == pytest.approx(at(0.5), rel=1e-3)  # held above z_cg
    assert d["b.released"][-1] == pytest.approx(1)
    assert at(3.0) == pytest.approx(3 * math.exp(-2 / 2), rel=3e-2)  # released, tauRelease 2 s


@pytest.mark.parametrize("z, gated", [(5.0, False), (1.5, True)])
def test_desired_rates_are_the_filtered_derivative_of_the_acm_demand(z, gated):
    # a demand that ramps: ay_ref = -0.5 t gives phi_acm = asin(m 0.5 t/U1); above z_cg the rate
    # output follows its derivative after a few tauRate (0.02 s), below z_cg ATCGP holds it at 0
    inputs = {"ay_ref": "-0.5*time", "U1": str(M * G), "z": str(z)}
    t, d = rk4(wrap("HexLow.Planner.CGPlanner", inputs), 1.0, 1e-3, ["b.phi_d_dot", "b.phi_acm"])
    if gated:
        assert max(abs(x) for x in d["b.phi_d_dot"]) == 0.0
    else:
        u = M * 0.5 * t[-1] / (M * G)
        exact = M * 0.5 / (M * G) / math.sqrt(1 - u * u)
        lag = 0.02 * exact  # a first-order filter lags a ramp by tauRate
        assert d["b.phi_d_dot"][-1] == pytest.approx(exact, rel=1e-3)
        assert d["b.phi_acm"][-1] == pytest.approx(math.asin(u), abs=lag + 1e-9)


# ----------------------------------------------------------------------------- controllers
def controller(name, inputs, modifiers=""):
    return evaluate(wrap(f"HexLow.Controllers.{name}", inputs, modifiers))


@pytest.mark.parametrize("name", ["SMC", "PID", "FLC"])
def test_hover_equilibrium_thrust(name):
    phi, theta = 0.1, 0.05
    v = controller(name, {"z_d": "5", "z": "5", "phi": str(phi), "theta": str(theta), "phi_d": str(phi),
                          "theta_d": str(theta)})
    assert v["b.U1"] == pytest.approx(M * G / (math.cos(phi) * math.cos(theta)), rel=1e-12)
    for u in ("U2", "U3", "U4"):
        assert v[f"b.{u}"] == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("name", ["SMC", "PID", "FLC"])
def test_all_zero_inputs_and_landing_cut(name):
    v = controller(name, {})
    assert v["b.landed"] == 1 and v["b.U1"] == 0
    assert all(v[f"b.{u}"] == 0 for u in ("U2", "U3", "U4"))


def test_smc_laws_by_hand():
    z_e, vz, phi_e, dphi, dphi_d = 0.01, -0.02, 0.004, 0.03, 0.02
    v = controller("SMC", {"z_d": str(5 + z_e), "z": "5", "vz": str(vz), "phi_d": str(phi_e), "phi_dot": str(dphi),
                           "phi_d_dot": str(dphi_d)}, SMC_GAINS)
    sigma_z = 2 * z_e + 1 * (0 - vz)
    U1 = M * (G + 2 / 1 * (0 - vz)) + 30 * max(-1, min(1, sigma_z / 0.05))
    assert v["b.U1"] == pytest.approx(U1, rel=1e-12)
    # the error rate uses the desired rate (eq 25): deta_e = phi_d_dot - phi_dot
    sigma = 6 * phi_e + (dphi_d - dphi)
    assert v["b.U2"] == pytest.approx(IX * 6 * (dphi_d - dphi) + 10 * max(-1, min(1, sigma / 0.1)), rel=1e-12)
    # far outside the boundary layer the switching term is +-lambda
    v = controller("SMC", {"z_d": "5", "z": "5", "theta_d": "0.5", "psi_d": "-1"}, SMC_GAINS)
    assert v["b.U3"] == pytest.approx(10) and v["b.U4"] == pytest.approx(-10)


def test_smc_yaw_error_is_wrapped():
    v = controller("SMC", {"z_d": "5", "z": "5", "psi_d": str(math.pi - 0.01), "psi": str(-math.pi + 0.01)})
    assert v["b.psi_e"] == pytest.approx(-0.02)


def test_pid_gains_and_output_limits():
    v = controller("PID", {"z_d": "5", "z": "5", "phi_d": "0.01"}, PID_GAINS)
    assert v["b.U2"] == pytest.approx(IX * 3 * 35**2 * 0.01)
    v = controller("PID", {"z_d": "50", "z": "5", "phi_d": "1", "psi_d": "-1"}, PID_GAINS)
    assert v["b.U2"] == pytest.approx(15) and v["b.U4"] == pytest.approx(-8) and v["b.U1"] == pytest.approx(120)


def test_pid_integrator_clamps():
    t, d = rk4(wrap("HexLow.Controllers.PID", {"z_d": "5", "z": "5", "phi_d": "0.5"}, PID_GAINS), 1.0, 1e-3,
               ["b.xiPhi", "b.xiPhiMax"])
    assert d["b.xiPhi"][-1] == pytest.approx(d["b.xiPhiMax"][-1], rel=1e-2)
    assert d["b.xiPhi"].max() <= d["b.xiPhiMax"][-1] * 1.01


@pytest.mark.parametrize("inputs, xi_z, xi_phi", [
    ({"z_d": "7", "z": "5", "phi_d": "0.05"}, 0.0, 0.05 * 0.2),  # |z_e| = 2 m outside e_N = 1 m
    ({"z_d": "5.5", "z": "5", "phi_d": "0.2"}, 0.5 * 0.2, 0.0),  # |phi_e| = 0.2 rad outside 0.1 rad
])
def test_flc_integrates_only_inside_the_fuzzy_universe(inputs, xi_z, xi_phi):
    """Conditional integration: an FLC integral stands still while its fuzzy PD is saturated
    (a 2 m jump of z_d used to wind the altitude integral up to its clamp)."""
    _, d = rk4(wrap("HexLow.Controllers.FLC", inputs, FLC_GAINS), 0.2, 1e-3, ["b.xiZ", "b.xiPhi"])
    assert d["b.xiZ"][-1] == pytest.approx(xi_z, rel=1e-9, abs=1e-15)
    assert d["b.xiPhi"][-1] == pytest.approx(xi_phi, rel=1e-9, abs=1e-15)


def fuzzy(e, de):
    """Hand-computed zero-order Sugeno output of Internal.FuzzyPD (unit scaling)."""
    c = [-1, -2 / 3, -1 / 3, 0, 1 / 3, 2 / 3, 1]
    s = [-1, -0.6, -0.25, 0, 0.25, 0.6, 1]
    mu = lambda x: [max(0, 1 - abs(min(max(x, -1), 1) - ck) * 3) for ck in c]  # noqa: E731
    me, md = mu(e), mu(de)
    num = sum(me[i] * md[j] * s[min(max(i + j - 3, 0), 6)] for i in range(7) for j in range(7))
    return num / (sum(me) * sum(md))


@pytest.mark.parametrize("e, de", [(0, 0), (0.1, 0), (0.2, -0.5), (-0.9, -0.3), (2, 2), (0.5, 0.5)])
def test_fuzzy_pd_against_hand_inference(e, de):
    v = evaluate(wrap("HexLow.Controllers.Internal.FuzzyPD", {"e": str(e), "de": str(de)}))
    assert v["b.u"] == pytest.approx(fuzzy(e, de), abs=1e-12)
    assert v["b.activation"] == pytest.approx(1)


def test_fuzzy_small_signal_slope():
    assert fuzzy(0.1, 0) == pytest.approx(0.075)
    v = controller("FLC", {"z_d": "5", "z": "5", "phi_d": "0.01"}, FLC_GAINS)
    assert v["b.U2"] == pytest.approx(8 * 0.75 * 0.01 / 0.1)


# ----------------------------------------------------------------------------- sources
def test_reference_is_smooth_through_waypoints():
    s = wrap("HexLow.Sources.Reference", modifiers="t={0, 4, 1000, 1001, 1002, 1003, 1004, 1005}, "
                                                  "x={0, 2, 0, 0, 0, 0, 0, 0}, z={0, 6, 5, 5, 5, 5, 5, 5}")
    t, d = rk4(s, 6, 1e-2, ["b.x_ref", "b.z_ref", "b.vz_ref", "b.az_ref"])
    assert d["b.z_ref"][0] == 0 and d["b.z_ref"][200] == pytest.approx(3) and d["b.z_ref"][-1] == pytest.approx(6)
    assert d["b.vz_ref"][200] == pytest.approx(1.875 * 6 / 4)
    assert d["b.x_ref"][-1] == pytest.approx(2)
    assert np.abs(np.diff(d["b.vz_ref"])).max() < 0.05


def test_disturbance_defaults_within_the_paper_ranges():
    v = evaluate(wrap("HexLow.Sources.Disturbance"))
    for c in ("z", "phi", "theta", "psi"):
        amps = [v[f"b.A_{c}{k}"] for k in (1, 2)]
        freqs = [v[f"b.w_{c}{k}"] for k in (1, 2)]
        assert all(1.5 <= a <= 8 for a in amps) and sum(amps) <= 8
        assert all(0.02 * math.pi - 1e-12 <= w <= 2.5 * math.pi + 1e-12 for w in freqs)
    v = evaluate(wrap("HexLow.Sources.Disturbance"), 1.3)
    assert v["b.d_phi"] == pytest.approx(1.5 * math.sin(2.5 * math.pi * 1.3) + 4 * math.sin(0.5 * math.pi * 1.3 + 1))
    assert v["b.phi_mis"] == 0


def test_misoperation_pulse():
    s = wrap("HexLow.Sources.Disturbance", modifiers="misStart=2, misDuration=1, misRise=0.2, misPhi=0.5")
    assert evaluate(s, 1.0)["b.phi_mis"] == 0
    assert evaluate(s, 2.0)["b.phi_mis"] == pytest.approx(0.25)
    assert evaluate(s, 2.5)["b.phi_mis"] == pytest.approx(0.5)
    assert evaluate(s, 3.5)["b.phi_mis"] == 0


# ----------------------------------------------------------------------------- closed loop
def closed_loop(name, stop, h=1e-4):
    from hexlow_fastsim import FastModel

    return FastModel(system_of(name)).run(stop, h, every=int(round(0.01 / h)))


@pytest.mark.slow  # the same checks run on the FMUs in tests/test_library_fmus.py
@PLANT_IN_FRONT_END_SIMULATOR
def test_hover_settles():
    t, d = closed_loop("HexLow.Examples.Hover", 15)
    late = t > 10
    assert np.abs(d["z_e"][late]).max() < 0.01
    assert np.abs(d["phiDeg"][late]).max() < 0.1 and np.abs(d["thetaDeg"][late]).max() < 0.1
    assert d["plant.z"].min() >= -1e-6


@pytest.mark.slow  # the same checks run on the FMUs in tests/test_library_fmus.py
@PLANT_IN_FRONT_END_SIMULATOR
def test_hover_with_default_disturbance_stays_within_2_degrees():
    t, d = closed_loop("HexLow.Examples.HoverDisturbed", 20)
    late = t > 8
    assert np.abs(d["phiDeg"][late]).max() < 2 and np.abs(d["thetaDeg"][late]).max() < 2
