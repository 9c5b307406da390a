"""``python -m pyharness plot DIR``: one PNG per component from a run's ``results.csv``."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from pyharness.errors import InputError  # noqa: E402

__all__ = ["plot_run"]


def plot_run(directory: Path, max_signals: int = 12) -> list[Path]:
    """Plot every recorded signal, grouped by instance, into ``directory/plots/``."""
    csv = Path(directory) / "results.csv"
    if not csv.exists():
        raise InputError(f"{csv}: no such file (is {directory} a run directory?)")
    frame = pd.read_csv(csv)
    if "time" not in frame:
        raise InputError(f"{csv}: no 'time' column")
    out = Path(directory) / "plots"
    out.mkdir(exist_ok=True)
    groups: dict[str, list[str]] = {}
    for column in frame.columns[1:]:
        groups.setdefault(column.split(".", 1)[0], []).append(column)
    written = []
    for instance, columns in groups.items():
        columns = columns[:max_signals]
        fig, axes = plt.subplots(len(columns), 1, sharex=True, figsize=(8, 1.6 * len(columns) + 0.6),
                                 squeeze=False)
        for ax, column in zip(axes[:, 0], columns):
            ax.plot(frame["time"], frame[column], lw=1)
            ax.set_ylabel(column.split(".", 1)[1], rotation=0, ha="right", fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("time [s]")
        fig.suptitle(instance)
        fig.tight_layout()
        path = out / f"{instance}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written
