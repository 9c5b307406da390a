"""A PNG of a signal that failed: the reference, its csv-compare tube, the result, the points
outside, over the whole run and around the worst point (``python -m regression -v``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from regression.tube import SignalComparison

__all__ = ["file_name", "plot_signal"]


def file_name(interface: str, signal: str) -> str:
    """``me-inertia1.w.png``: a file name for a signal's plot."""
    return f"{interface}-" + "".join(c if c.isalnum() or c in "._-" else "_" for c in signal) + ".png"


def plot_signal(path: Path, title: str, verdict: SignalComparison, data: dict) -> Path:
    """Write the plot of one compared signal (``data``: the arrays :func:`regression.tube.compare`
    put in its ``arrays``) to ``path``."""
    from matplotlib.figure import Figure  # not pyplot: examples are plotted on several threads

    t, y, lower, upper, bad = data["t"], data["y"], data["lower"], data["upper"], data["bad"]
    t_ref, y_ref = data["t_ref"], data["y_ref"]
    fig = Figure(figsize=(9, 7))
    axes = fig.subplots(2, 1)
    centre = verdict.worst_time if verdict.worst_time is not None else float(t[len(t) // 2])
    half = max(20 * verdict.width, 0.01 * float(t_ref[-1] - t_ref[0]))
    for ax, (a, b) in zip(axes, ((t_ref[0], t_ref[-1]), (centre - half, centre + half))):
        near = (t >= a) & (t <= b)
        near_ref = (t_ref >= a) & (t_ref <= b)
        ax.fill_between(t[near], lower[near], upper[near], color="tab:green", alpha=0.25, lw=0,
                        label="tube (csv-compare)")
        ax.plot(t_ref[near_ref], y_ref[near_ref], color="tab:green", lw=1, label="reference")
        ax.plot(t[near], y[near], color="tab:blue", lw=1, label="result")
        out = bad[near[bad]]
        if out.size:
            ax.plot(t[out], np.where(np.isfinite(y[out]), y[out], np.nan), "x", color="tab:red", ms=4,
                    label=f"outside ({verdict.outside})")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(verdict.signal)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")
    axes[0].set_title(f"{title}\n{verdict.summary()}", fontsize=8)
    axes[1].set_title(f"around t = {centre:.6g} s", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    return path
