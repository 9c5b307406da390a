"""An FMU simulated with fmpy with a reference's settings, in a child process with a time limit.

* Model Exchange: fmpy's CVode, relative tolerance = the reference's ``Tolerance``, output
  interval = its ``Interval`` (with the events' rows);
* Co-Simulation: communication step = ``Interval``, the FMU's own integrator, the reference's
  ``Tolerance`` given to ``fmi2SetupExperiment``.

Start and stop time are the reference's.  Only the compared signals are recorded (those the FMU
has: the others are reported missing); Booleans and Integers as numbers.  The child
(``python -m regression.simulate SPEC.json``) writes the result CSV and a JSON report; an FMU
that crashes the process or hangs is a failed simulation, not a failed run.

A simulation fails (:attr:`Simulation.ok` is false) on an error of the FMU or of fmpy (the
message, and the FMU's last log message), on a value that is not finite, and when it ends before
the stop time.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from regression.process import run_command
from regression.references import Experiment

__all__ = ["INTERFACES", "Simulation", "judge_report", "simulate"]

_ROOT = Path(__file__).resolve().parents[1]  # where ``python -m regression.simulate`` is found

#: the FMI interfaces, and the short names used in results
INTERFACES = {"me": "ModelExchange", "cs": "CoSimulation"}


@dataclass
class Simulation:
    """One simulation: ``status`` ``ok``, ``failed`` (an error, a value not finite, an early end),
    ``timeout`` or ``crashed``; ``seconds`` the time fmpy took (instantiation included)."""

    interface: str  # me or cs
    status: str
    message: str = ""
    seconds: float = 0.0
    csv: Path | None = None
    end_time: float | None = None
    missing: list[str] = field(default_factory=list)
    log: list[str] = field(default_factory=list)  # the FMU's last log messages

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def simulate(fmu: Path, interface: str, experiment: Experiment, signals: tuple[str, ...] | list[str],
             work: Path, timeout: float, python: str = sys.executable) -> Simulation:
    """Simulate ``fmu`` (``interface`` ``me`` or ``cs``) in a child process; the result is
    ``work/<interface>.csv``."""
    work = work.resolve()
    work.mkdir(parents=True, exist_ok=True)
    spec = {"fmu": str(fmu.resolve()), "interface": interface, "start": experiment.start_time,
            "stop": experiment.stop_time, "interval": experiment.interval, "tolerance": experiment.tolerance,
            "signals": list(signals), "csv": str(work / f"{interface}.csv"), "report": str(work / f"{interface}.json")}
    spec_path = work / f"{interface}.spec.json"
    spec_path.write_text(json.dumps(spec, indent=1))
    report_path = Path(spec["report"])
    report_path.unlink(missing_ok=True)
    done = run_command([python, "-m", "regression.simulate", str(spec_path)], timeout, cwd=_ROOT)
    tail = [line for line in done.stderr.splitlines() if line.strip()][-1:]
    if done.timed_out:
        return Simulation(interface, "timeout", f"no end within {timeout:g} s (killed)", done.seconds)
    if not report_path.exists():
        why = f"killed by {done.signal_name}" if done.signal_name else f"exit {done.returncode} without a report"
        return Simulation(interface, "crashed", why + (f": {tail[0].strip()}" if tail else ""), done.seconds)
    report = json.loads(report_path.read_text())
    status, message = judge_report(report, experiment)
    csv = Path(spec["csv"])
    return Simulation(interface, status, message, report["seconds"], csv if csv.exists() else None,
                      report.get("end_time"), report.get("missing", []), report.get("log", []))


def judge_report(report: dict, experiment: Experiment) -> tuple[str, str]:
    """The status and message of a simulation from the child's report: ``failed`` if fmpy or the
    FMU failed, if the result ends before the stop time (by more than a thousandth of the
    interval) or holds a value that is not finite; ``ok`` otherwise."""
    if report["status"] != "ok":
        return "failed", report["message"]
    end = report.get("end_time")
    if end is None or end < experiment.stop_time - 1e-3 * experiment.interval:
        at = "no point" if end is None else f"t = {end:.6g} s"
        return "failed", f"ended at {at}, before the stop time {experiment.stop_time:g} s"
    if report.get("nonfinite"):
        name, at = report["nonfinite"]
        return "failed", f"{name} is not finite at t = {at:.6g} s"
    return "ok", ""


def _child(spec_path: Path) -> int:
    """The child's work: simulate, write the CSV and the report."""
    spec = json.loads(spec_path.read_text())
    report: dict = {"status": "failed", "message": "", "seconds": 0.0, "missing": [], "log": []}
    messages: list[str] = []
    first_error = None

    def logger(component, instance, status, category, message) -> None:
        nonlocal first_error
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        label = ["ok", "warning", "discard", "error", "fatal", "pending"][status] if 0 <= status < 6 else status
        messages.append(f"[{label}] {text}")
        if first_error is None and label in ("error", "fatal", "discard"):
            first_error = messages[-1]
        del messages[:-20]

    began = time.perf_counter()
    try:
        import numpy as np
        import pandas as pd
        from fmpy import read_model_description, simulate_fmu

        description = read_model_description(spec["fmu"], validate=False)
        names = {v.name for v in description.modelVariables}
        outputs = [s for s in spec["signals"] if s in names]
        report["missing"] = [s for s in spec["signals"] if s not in names]
        began = time.perf_counter()
        result = simulate_fmu(spec["fmu"], fmi_type=INTERFACES[spec["interface"]], solver="CVode",
                              start_time=spec["start"], stop_time=spec["stop"], output_interval=spec["interval"],
                              relative_tolerance=spec["tolerance"], output=outputs, logger=logger)
        report["seconds"] = time.perf_counter() - began
        columns = {"time": result["time"].astype(float)}
        columns.update((n, result[n].astype(float)) for n in outputs if n in result.dtype.names)
        frame = pd.DataFrame(columns)
        frame.to_csv(spec["csv"], index=False, float_format="%.17g")
        report["end_time"] = float(frame["time"].iloc[-1]) if len(frame) else None
        for name in frame.columns:
            bad = np.flatnonzero(~np.isfinite(frame[name].to_numpy()))
            if bad.size:
                report["nonfinite"] = [name, float(frame["time"].iloc[bad[0]])]
                break
        report["status"] = "ok"
    except Exception as error:  # the FMU's or fmpy's failure is this simulation's verdict
        report["seconds"] = time.perf_counter() - began
        text = str(error).strip().splitlines()
        report["message"] = f"{type(error).__name__}: {text[0] if text else ''}".rstrip(": ")
        if first_error or messages:  # the first error says why; those after it, that it was an error
            report["message"] += f" (FMU: {first_error or messages[-1]})"
    report["log"] = ([first_error] if first_error and first_error not in messages[-5:] else []) + messages[-5:]
    Path(spec["report"]).write_text(json.dumps(report, indent=1, default=_json_number))
    return 0


def _json_number(value):
    value = float(value)
    return value if math.isfinite(value) else None


if __name__ == "__main__":
    sys.exit(_child(Path(sys.argv[1])))
