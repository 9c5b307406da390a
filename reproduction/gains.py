"""Small-signal gains of the controllers, measured on their FMUs.

At a level hover (z = z_d = 5 m, everything else zero) each controller's roll
torque is read for a small roll error and for a small roll rate: U2/e_phi is the
proportional gain [N m/rad], -U2/phi_dot the derivative gain [N m s/rad].  The
SMC inside its boundary layer is a PD controller too, and that is what these
numbers compare: with the hand-set gains an SMC of lambda k1/delta = 600 N m/rad
met a PID of 20.6, mostly a gain comparison; the shipped gains are the tuner's
(docs/paper-notes.md, "Gains and vehicles").
"""

from __future__ import annotations

from pathlib import Path

from pyharness.fmu import FMUInstance

__all__ = ["small_signal_gains"]

EPS = 1e-5


def _torque(path: Path, inputs: dict[str, float]) -> float:
    fmu = FMUInstance(path, "gains")
    try:
        fmu.instantiate()
        fmu.setup_experiment(0.0)
        fmu.enter_initialization_mode()
        for name, value in {"z": 5.0, "z_d": 5.0, **inputs}.items():
            fmu.set_value(name, value, "gains")
        fmu.exit_initialization_mode()
        return fmu.get_values(["U2"])["U2"]
    finally:
        fmu.free()


def small_signal_gains(fmus: dict[str, Path]) -> dict[str, dict[str, float]]:
    gains = {}
    for name, path in fmus.items():
        zero = _torque(path, {})
        kp = (_torque(path, {"phi_d": EPS}) - zero) / EPS
        kd = -(_torque(path, {"phi_dot": EPS}) - zero) / EPS
        gains[name] = {"Kp [N m/rad]": kp, "Kd [N m s/rad]": kd}
    return gains
