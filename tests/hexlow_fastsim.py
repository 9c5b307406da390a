"""A fixed-step RK4 of a causalized model, compiled to C (rhs and observe only).

The front end's own kernels also differentiate the model (for Radau), which for a closed loop
of several hundred variables takes minutes to emit. The closed-loop checks only need the
right-hand side, so this emits ``rhs`` and ``observe`` through the front end's C dialect,
adds an RK4 driver, compiles with the system C compiler and runs the whole loop natively.
Parameters and initial states come from the front end's Python emitter. Time is
``start + n*h``.
"""

from __future__ import annotations

import ctypes
import hashlib
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from modelica.sim import cgen
from modelica.sim.dialect import C
from modelica.sim.emit import Emitter

__all__ = ["FastModel"]

_DRIVER = r"""
void md_rk4(double t0, double h, long steps, long every, double *y, const double *p, double *w,
            double *obs, long nobs, long n, double *k1, double *k2, double *k3, double *k4,
            double *tmp) {
    long row = 0;
    rhs(t0, y, p, w, k1);
    observe(t0, y, p, w, obs);
    row = 1;
    for (long s = 0; s < steps; ++s) {
        double t = t0 + s * h;
        rhs(t, y, p, w, k1);
        for (long i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
        rhs(t + 0.5 * h, tmp, p, w, k2);
        for (long i = 0; i < n; ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
        rhs(t + 0.5 * h, tmp, p, w, k3);
        for (long i = 0; i < n; ++i) tmp[i] = y[i] + h * k3[i];
        rhs(t + h, tmp, p, w, k4);
        for (long i = 0; i < n; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        if ((s + 1) % every == 0) {
            observe(t0 + (s + 1) * h, y, p, w, obs + row * nobs);
            ++row;
        }
    }
}
"""

_CACHE = Path(tempfile.gettempdir()) / "hexlow_fastsim"


class FastModel:
    """Compile ``system`` once; ``run`` integrates it with RK4."""

    def __init__(self, system) -> None:
        mode = system.modes[0]
        py = Emitter(system)
        namespace: dict = {"np": np}
        exec(compile("import numpy as np\n" + py.parameters() + "\n" + py.initial(), "<hexlow>", "exec"),
             namespace)
        self.states = tuple(mode.states)
        self.observed = tuple(py.observed)
        self.nparam = len(system.parameters)
        self._parameters = namespace["parameters"]
        self._initial = namespace["initial"]
        self.workspace = _workspace(py)
        em = Emitter(system, dialect=C)
        declared = sorted({s for s in em.symbols.values() if cgen._LOCAL.match(s) and s != "t"})
        rhs_rest = [*cgen._blocks(em, mode),
                    *(f"dy[{k}] = {em.symbols[mode.derivative[s]]}" for k, s in enumerate(mode.states))]
        obs_rest = [*cgen._blocks(em, mode),
                    *(f"{em.symbols[n]} = {em.expr(e)}" for n, e in system.aliases.items()),
                    *(f"out[{k}] = {em.symbols[n]}" for k, n in enumerate(em.observed))]
        lines = [*C.preamble]
        lines += cgen._function("rhs", "double t, const double *y, const double *p, double *w, double *dy",
                                cgen._live([*em.unpack(mode), *rhs_rest]), declared)
        lines += cgen._function("observe", "double t, const double *y, const double *p, double *w, double *out",
                                cgen._live([*em.unpack(mode), *obs_rest]), declared)
        source = "\n".join(lines) + "\n" + _DRIVER
        key = hashlib.sha256(source.encode()).hexdigest()[:20]
        _CACHE.mkdir(exist_ok=True)
        so = _CACHE / f"m{key}.so"
        if not so.exists():
            c = _CACHE / f"m{key}.c"
            c.write_text(source)
            subprocess.run(["gcc", "-O1", "-shared", "-fPIC", "-o", str(so), str(c), "-lm"], check=True)
        self._lib = ctypes.CDLL(str(so))

    def start(self, overrides: dict[str, float] | None = None):
        p = self._parameters(np.zeros(self.nparam))
        y = np.zeros(len(self.states))
        w = np.zeros(self.workspace)
        self._initial(p, y, w)
        return p, y, w

    def run(self, stop: float, h: float, every: int = 100, start: float = 0.0):
        """Integrate to ``stop``; returns (time, {observed name: array}) sampled every ``every`` steps."""
        p, y, w = self.start()
        steps = int(round((stop - start) / h))
        rows = steps // every + 1
        obs = np.zeros((rows, len(self.observed)))
        n = len(self.states)
        scratch = [np.zeros(max(n, 1)) for _ in range(5)]
        dp = ctypes.POINTER(ctypes.c_double)
        ptr = lambda a: a.ctypes.data_as(dp)  # noqa: E731
        f = self._lib.md_rk4
        f.restype = None
        f.argtypes = [ctypes.c_double, ctypes.c_double, ctypes.c_long, ctypes.c_long, dp, dp, dp, dp,
                      ctypes.c_long, ctypes.c_long, dp, dp, dp, dp, dp]
        f(start, h, steps, every, ptr(y), ptr(p), ptr(w), ptr(obs), len(self.observed), n,
          *(ptr(a) for a in scratch))
        t = start + h * every * np.arange(rows)
        return t, {name: obs[:, i] for i, name in enumerate(self.observed)}


def _workspace(py: Emitter) -> int:
    """One slot per observed variable, plus room for latches and the mode slot.

    HexLow's models have no event relations (the tests assert it), so no latch is ever read;
    the margin only keeps a model that does from writing out of bounds.
    """
    return len(py.observed) + 64
