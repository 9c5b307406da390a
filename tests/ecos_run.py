"""Run an SSP package in ecos (``ecospy``, the Ecos co-simulation engine): a third importer for tests.

ecos applies a package's parameter values set by set name (``init(parameter_set=NAME)``,
``ecos simulate --parameterSet NAME``), collecting every component's ``ssv:ParameterSet`` of that
name; its fixed-step algorithm is a Jacobi master whose time is accumulated (t += h).  Its
library needs Intel TBB's ``libtbb.so.12`` (Debian's ``libtbb12``, ``make libtbb``): without it
:func:`ecos_available` says why, and the tests skip.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["ecos_available", "run_ssp_in_ecos"]


def ecos_available() -> str | None:
    """None when ecospy loads, else the reason it does not."""
    try:
        import ecospy  # noqa: F401  (loads libecosc.so)
    except ImportError:
        return "ecospy is not installed (requirements.txt pins it)"
    except OSError as error:  # its library's dependencies: libtbb.so.12
        return f"ecospy's library does not load ({error}); install Debian's libtbb12 (make libtbb)"
    return None


def run_ssp_in_ecos(ssp: Path, step: float, stop: float, reals: list[str], booleans: list[str] = (),
                    every: int = 1, parameter_set: str | None = "initialValues") -> dict[str, np.ndarray]:
    """``instance.variable`` signals of ``ssp`` run in ecos at ``step`` to ``stop``, every ``every``-th
    step and at the start: ``{"time": ..., signal: values}``."""
    from ecospy import EcosSimulation, SimulationListener

    sim = EcosSimulation(step_size=step, ssp_path=str(ssp))
    ids = [s.replace(".", "::", 1) for s in reals]
    flags = [s.replace(".", "::", 1) for s in booleans]
    rows: list[list[float]] = []

    def sample(time: float) -> None:
        rows.append([time, *(sim.get_real(i) for i in ids), *(float(sim.get_bool(i)) for i in flags)])

    class Recorder(SimulationListener):
        def post(self, info):
            if info.iterations % every == 0:
                sample(info.time)

    try:
        if not sim.init(parameter_set=parameter_set):
            raise RuntimeError(f"ecos could not initialize {ssp}")
        sample(0.0)
        sim.add_listener("recorder", Recorder())
        sim.step(round(stop / step))
        sim.terminate()
    finally:
        sim.free()
    table = np.array(rows)
    return {"time": table[:, 0], **{s: table[:, k + 1] for k, s in enumerate([*reals, *booleans])}}
