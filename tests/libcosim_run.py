"""Run one FMU in OSP libcosim (FMI Library inside): a strict second importer for tests."""

from __future__ import annotations

from pathlib import Path

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

__all__ = ["run_in_libcosim"]

log_output_level(CosimLogLevel.ERROR)


def _name(v) -> str:
    return v.name.decode() if isinstance(v.name, bytes) else v.name


def run_in_libcosim(fmu: Path, stop_time: float, step: float, outputs: list[str]) -> dict[str, float]:
    """Final values of the Real ``outputs`` after a run to ``stop_time`` at macro step ``step``."""
    execution = CosimExecution.from_step_size(step_size=round(step * 1e9))
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu), instance_name="fmu"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    refs = {_name(v): v.reference for v in execution.slave_variables(index)
            if v.type == CosimVariableType.REAL.value}
    if not execution.simulate_until(target_time=round(stop_time * 1e9)):
        raise RuntimeError(f"libcosim failed to run {fmu}")
    values = observer.last_real_values(slave_index=index, variable_references=[refs[o] for o in outputs])
    return dict(zip(outputs, values))


def run_ssp_in_libcosim(ssp: Path, step: float, stop_time: float, signals: list[str]) -> dict:
    """Trajectories of ``instance.variable`` signals of an SSP run in libcosim at ``step``."""
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=round(step * 1e9))
    slaves = {_name(s): s.index for s in execution.slave_infos()}
    n = round(stop_time / step)
    # the default buffer keeps the last 10 000 samples only: size it for the whole run
    observer = CosimObserver.create_time_series(buffer_size=n + 1)
    execution.add_observer(observer=observer)
    refs = {}
    for signal in signals:
        instance, _, variable = signal.partition(".")
        index = slaves[instance]
        variables = {_name(v): v.reference for v in execution.slave_variables(index)}
        refs[signal] = (index, variables[variable])
        observer.start_time_series(slave_index=index, value_reference=variables[variable],
                                   variable_type=CosimVariableType.REAL)
    if not execution.simulate_until(target_time=round(stop_time * 1e9)):
        raise RuntimeError(f"libcosim failed to run {ssp}")
    out = {}
    for signal, (index, ref) in refs.items():
        times, _steps, values = observer.time_series_real_samples(
            slave_index=index, value_reference=ref, from_step=0, sample_count=n + 1)
        out[signal] = list(values)
        out["time"] = [t * 1e-9 for t in times]
    return out
