"""A run in its own process (``run --isolate``): an FMU that crashes, aborts or calls ``exit()``
ends that process, and the harness reports it as a failed run naming the FMU and the time.

The harness checks the scenario (exit 2 on bad input, as always), then starts
the same ``run`` command in a child process, which steps the whole system with
the compiled core as usual (no call crosses a process boundary: the cost is
one process start and one extra load of the FMUs, not a cost per step).  The
child records into a file both processes map (:class:`SharedRecording`): the
rows, and three counters the core keeps up to date as it steps (the step, the
component being stepped, the rows recorded).  When the child ends normally it
has written every file and its exit code is the run's.  When it dies (a
signal, or an exit code the harness never uses), the parent reads the
recording: ``results.csv`` gets every row recorded up to the last good step,
``run.json`` says ``failed`` with the instance that was stepping and the time
its step started, and the exit code is 3.  SIGINT and SIGTERM are passed on to
the child, which ends the run cleanly (130, 143).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from pyharness.errors import EXIT_BAD_INPUT, EXIT_CHECKS_FAILED, EXIT_OK, EXIT_SIMULATION_FAILED
from pyharness.results import SharedRecording, check_out, write_csv
from pyharness.runner import prepare, recording_rows
from pyharness.scenario import Scenario
from sspsystem.files import write_atomic

__all__ = ["run_isolated"]

#: exit codes with which a child run ended by itself, having written its files
_OWN_CODES = {EXIT_OK, EXIT_BAD_INPUT, EXIT_SIMULATION_FAILED, EXIT_CHECKS_FAILED,
              128 + signal.SIGINT, 128 + signal.SIGTERM}


def _describe_death(code: int) -> str:
    if code < 0:
        try:
            return f"died of {signal.Signals(-code).name}"
        except ValueError:
            return f"died of signal {-code}"
    return f"exited with status {code}"


def run_isolated(argv: list[str], scenario: Scenario, out: Path) -> int:
    """Check ``scenario``, run ``python -m pyharness run`` with ``argv`` (the command line without
    ``--isolate``) in a child process, and report its death if it dies; returns the exit code."""
    prepared = prepare(scenario)  # bad input is found here, before any process is started
    try:
        order, recorded = list(prepared.ordering.order), list(prepared.recorded)
        # an FMI 3.0 Int64/UInt64 column holds its integers' bits (pyharness.bus.Bus.kinds)
        kinds = [_kind(prepared.fmus, signal_) for signal_ in recorded]
        # the experiment as the child resolves it (an FMU's or a package's DefaultExperiment included)
        scenario = prepared.scenario
    finally:
        prepared.close()
    out = check_out(out)
    _, rows = recording_rows(scenario)
    # the child's own temporary directory (its FMUs are extracted there): removed even if it dies
    scratch = Path(tempfile.mkdtemp(prefix="pyharness-isolated-"))
    path = scratch / "recording"
    path.touch()
    try:
        shared = SharedRecording(path, rows, len(recorded), create=True)
        child = subprocess.Popen([sys.executable, "-m", "pyharness", *argv, "--isolated-child", str(path)],
                                 env={**os.environ, "TMPDIR": str(scratch)}, preexec_fn=_end_with_parent)

        def forward(signum, frame):
            child.send_signal(signum)

        previous = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            code = child.wait()
        finally:
            for s, h in previous.items():
                signal.signal(s, h)
        if code in _OWN_CODES:
            return code
        return _report(scenario, out, shared, order, recorded, code, kinds)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _end_with_parent() -> None:
    """In the child, before it starts: on Linux, a SIGTERM when the parent dies (even of SIGKILL),
    so that the child ends its run as interrupted instead of running on, unwatched."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def _kind(fmus: dict, signal_: str) -> str:
    instance, _, variable = signal_.partition(".")
    info = fmus[instance].variables[variable]
    return ("u" if info.fmi_type == "UInt64" else "i") if info.wide else "f"


def _report(scenario: Scenario, out: Path, shared: SharedRecording, order: list[str],
            recorded: list[str], code: int, kinds: list[str] | None = None) -> int:
    step, component, rows = (int(v) for v in shared.live)
    run = scenario.run
    death = _describe_death(code)
    if component >= 0:
        instance = order[component]
        time = run.start_time + step * run.step
        message = (f"{instance}: the run's process {death} in {instance}'s step from t = {time:.16g} "
                   "(run --isolate)")
    else:
        instance, time = None, run.start_time
        message = f"the run's process {death} before its first step or after its last (run --isolate)"
    recorder = shared.recorder(recorded)
    if kinds is not None:
        recorder.kinds = list(kinds)
    recorder.commit(max(0, min(rows, shared.rows)))
    frame = recorder.frame()
    write_atomic(out / "results.csv", lambda p: write_csv(frame, p))
    try:
        info = json.loads((out / "run.json").read_text())
    except (OSError, ValueError):
        info = {"scenario": {"name": scenario.name, "path": str(scenario.path)}, "order": order}
    info.update(status="failed", error={"message": message, "time": time, "instance": instance,
                                        "variable": None})
    text = json.dumps(info, indent=2) + "\n"
    write_atomic(out / "run.json", lambda p: p.write_text(text))
    print(f"error: {message}", file=sys.stderr)
    if len(frame):
        print(f"results up to t = {frame['time'].iloc[-1]:.16g} written to {out}", file=sys.stderr)
    return EXIT_SIMULATION_FAILED
