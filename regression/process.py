"""Child processes with a time limit: the exporter and the simulations run in them.

Each command runs in its own session (process group), so that a timeout kills it with its
children (the C compiler the exporter calls), and :func:`stop_all` ends every command still
running when the run is interrupted (they do not see the terminal's Ctrl-C).
"""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Completed", "resume", "run_command", "stop_all"]

_running: set[subprocess.Popen] = set()
_lock = threading.Lock()
_stopping = threading.Event()


@dataclass
class Completed:
    """A finished command: its exit code (negative: the signal that ended it), output, wall time,
    and whether it was stopped at its time limit."""

    command: list[str]
    returncode: int | None
    stdout: str
    stderr: str
    seconds: float
    timed_out: bool = False

    @property
    def signal_name(self) -> str | None:
        """``SIGSEGV`` for a command ended by that signal (None otherwise)."""
        if self.returncode is None or self.returncode >= 0:
            return None
        try:
            return signal.Signals(-self.returncode).name
        except ValueError:
            return f"signal {-self.returncode}"


def _kill(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_command(command: list[str], timeout: float, cwd: Path | None = None,
                env: dict[str, str] | None = None) -> Completed:
    """Run ``command`` for at most ``timeout`` seconds; past that, kill it and its children."""
    began = time.perf_counter()
    if _stopping.is_set():  # the run was interrupted: nothing new starts
        return Completed(command, None, "", "interrupted", 0.0, timed_out=True)
    process = subprocess.Popen(command, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               stdin=subprocess.DEVNULL, text=True, errors="replace", start_new_session=True)
    with _lock:
        _running.add(process)
    try:
        stdout, stderr = process.communicate(timeout=max(timeout, 0.0))
        timed_out = False
    except subprocess.TimeoutExpired:
        _kill(process)
        stdout, stderr = process.communicate()
        timed_out = True
    finally:
        with _lock:
            _running.discard(process)
    return Completed(command, process.returncode, stdout, stderr, time.perf_counter() - began, timed_out)


def stop_all() -> None:
    """Kill every command :func:`run_command` is running (with its children), and start no other."""
    _stopping.set()
    with _lock:
        running = list(_running)
    for process in running:
        _kill(process)


def resume() -> None:
    """Let :func:`run_command` start commands again after :func:`stop_all` (a new run)."""
    _stopping.clear()
