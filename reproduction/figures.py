"""The analogues of the paper's figures, drawn from fresh runs, as PNG files.

Each figure is drawn once the runs it shows are in (:class:`Drawing`): while the
reproduction's other runs go on in worker processes, not after all of them."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from reproduction.runs import MACRO_STEPS, STEP_STUDY, Run  # noqa: E402
from reproduction.signals import between, rms, series  # noqa: E402

__all__ = ["FIGURES", "Drawing", "case1_figures"]

DEG = 180 / math.pi
CONTROLLERS = (("PID", "case2_landing.pid"), ("FLC", "case2_landing.flc"), ("SMC", "case2_landing"))


def _save(fig, out: Path, name: str) -> Path:
    path = out / f"{name}.png"
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def _desired(run: Run, out: Path, name: str, title: str) -> Path:
    f, t = run.frame, run.frame["time"]
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 8))
    axes[0].plot(t, series(f, "ref.z_ref"), "--", label="z_ref (raw)")
    axes[0].plot(t, series(f, "planner.z_d"), label="z_d (planned, ALCGP)")
    axes[0].set_ylabel("z [m]")
    for ax, a in zip(axes[1:], ("phi", "theta", "psi")):
        ax.plot(t, series(f, f"planner.{a}_acm") * DEG, "--", label=f"{a} ACM (raw)")
        ax.plot(t, series(f, f"planner.{a}_d") * DEG, label=f"{a}_d (planned, ATCGP)")
        ax.set_ylabel(f"{a} [deg]")
    for ax in axes:
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, out, name)


def _outputs(runs: list[tuple[str, Run]], out: Path, name: str, title: str, errors: bool = False) -> Path:
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 8))
    for label, run in runs:
        f, t = run.frame, run.frame["time"]
        if errors:
            axes[0].plot(t, series(f, "planner.z_d") - series(f, "plant.z"), label=label, lw=0.8)
        else:
            axes[0].plot(t, series(f, "plant.z"), label=label, lw=0.8)
        for ax, a in zip(axes[1:], ("phi", "theta", "psi")):
            x = series(f, f"planner.{a}_d") - series(f, f"plant.{a}") if errors else series(f, f"plant.{a}")
            ax.plot(t, x * DEG, label=label, lw=0.8)
    if not errors and len(runs) == 1:
        f, t = runs[0][1].frame, runs[0][1].frame["time"]
        axes[0].plot(t, series(f, "planner.z_d"), "k--", lw=0.8, label="z_d")
        for ax, a in zip(axes[1:], ("phi", "theta", "psi")):
            ax.plot(t, series(f, f"planner.{a}_d") * DEG, "k--", lw=0.8, label=f"{a}_d")
    prefix = "e_" if errors else ""
    for ax, label in zip(axes, (f"{prefix}z [m]", f"{prefix}phi [deg]", f"{prefix}theta [deg]", f"{prefix}psi [deg]")):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, out, name)


def _time_panels(curves, panels, title: str, name: str, out: Path, lw: float | None = None) -> Path:
    """One panel per (signal, factor, y label), every (label, run) of ``curves`` on each."""
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 1 + 2 * len(panels)))
    style = {} if lw is None else {"lw": lw}
    for label, run in curves:
        f, t = run.frame, run.frame["time"]
        for ax, (signal, factor, _) in zip(axes, panels):
            ax.plot(t, series(f, signal) * factor, label=label, **style)
    for ax, (_, _, ylabel) in zip(axes, panels):
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, out, name)


def _flight(runs: dict[str, Run], out: Path) -> Path:
    return _time_panels(_flight_pair(runs), (("plant.z", 1.0, "z [m]"), ("plant.phi", DEG, "phi [deg]"),
                                            ("plant.theta", DEG, "theta [deg]")),
                        "Fig. 11 analogue: flight, altitude and attitude, FLC and SMC", "fig11_flight", out, lw=0.8)


def _rates(runs: dict[str, Run], out: Path) -> Path:
    return _time_panels(_flight_pair(runs), (("plant.p", 1.0, "p [rad/s]"), ("plant.q", 1.0, "q [rad/s]")),
                        "Fig. 12 analogue: body rates, FLC and SMC", "fig12_rates", out, lw=0.8)


def _flight_pair(runs: dict[str, Run]) -> tuple[tuple[str, Run], ...]:
    return ("FLC", runs["flight60.flc"]), ("SMC", runs["flight60"])


def _ablation(runs: dict[str, Run], out: Path) -> Path:
    curves = (("planners on", runs["ablation_misoperation"]),
              ("planners off", runs["ablation_misoperation.planners_off"]))
    return _time_panels(curves, (("plant.phi", DEG, "phi [deg]"), ("plant.tipHeight", 1.0, "lowest tip [m]"),
                                 ("plant.overturned", 1.0, "overturned")),
                        "Ablation: 1.5 rad roll misoperation at 0.5 m, CG planners on and off", "ablation", out)


def _macro_step(runs: dict[str, Run], out: Path) -> Path:
    steps, errors = [], []
    for h in MACRO_STEPS:
        key = f"{STEP_STUDY}.h{h:g}"
        if key in runs and runs[key].ok:
            f = runs[key].frame
            w = between(f, 8.0, math.inf)
            steps.append(h)
            errors.append(rms((series(f, "planner.phi_d") - series(f, "plant.phi"))[w]) * DEG)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(steps, errors, "o-")
    ax.set_xlabel("macro step h [s]")
    ax.set_ylabel("RMS roll error, hover with disturbances [deg]")
    ax.grid(alpha=0.3, which="both")
    ax.set_title("Tracking error against macro step (SMC)")
    return _save(fig, out, "macro_step")


@dataclass(frozen=True)
class Figure:
    runs: tuple[str, ...]  # the keys of the runs it is drawn from
    draw: Callable[[dict[str, Run], Path], Path]


_CASE2 = tuple(k for _, k in CONTROLLERS)

#: Every figure, in the report's order.
FIGURES = (
    Figure(("case1_takeoff",), lambda r, out: _desired(
        r["case1_takeoff"], out, "fig4_case1_desired", "Fig. 4 analogue: Case 1 desired (raw ACM and planned)")),
    Figure(("case1_takeoff",), lambda r, out: _outputs(
        [("SMC", r["case1_takeoff"])], out, "fig5_case1_outputs", "Fig. 5 analogue: Case 1 outputs")),
    Figure(("case1_takeoff",), lambda r, out: _outputs(
        [("SMC", r["case1_takeoff"])], out, "fig6_case1_errors", "Fig. 6 analogue: Case 1 errors", True)),
    Figure(("case2_landing",), lambda r, out: _desired(
        r["case2_landing"], out, "fig7_case2_desired", "Fig. 7 analogue: Case 2 desired (raw ACM and planned)")),
    Figure(_CASE2, lambda r, out: _outputs(
        [(c, r[k]) for c, k in CONTROLLERS], out, "fig8_case2_outputs",
        "Fig. 8 analogue: Case 2 outputs, PID vs FLC vs SMC")),
    Figure(_CASE2, lambda r, out: _outputs(
        [(c, r[k]) for c, k in CONTROLLERS], out, "fig9_case2_errors",
        "Fig. 9 analogue: Case 2 errors, PID vs FLC vs SMC", True)),
    Figure(("flight60", "flight60.flc"), _flight),
    Figure(("flight60", "flight60.flc"), _rates),
    Figure(("ablation_misoperation", "ablation_misoperation.planners_off"), _ablation),
    Figure(tuple(f"{STEP_STUDY}.h{h:g}" for h in MACRO_STEPS), _macro_step),
)


class Drawing:
    """Draws each figure as soon as the runs it needs are in (:meth:`add`), so that the
    figures are drawn while the other runs go on; :meth:`finish` draws the rest."""

    def __init__(self, out: Path) -> None:
        out.mkdir(parents=True, exist_ok=True)
        self.out = out
        self.runs: dict[str, Run] = {}
        self.paths: dict[int, Path] = {}

    def add(self, run: Run) -> None:
        self.runs[run.key] = run
        for k, figure in enumerate(FIGURES):
            if k not in self.paths and all(key in self.runs for key in figure.runs):
                self.paths[k] = figure.draw(self.runs, self.out)

    def finish(self) -> list[Path]:
        """Every figure's PNG, in the report's order (those whose runs are missing drawn with what there is)."""
        for k, figure in enumerate(FIGURES):
            if k not in self.paths:
                self.paths[k] = figure.draw(self.runs, self.out)
        return [self.paths[k] for k in range(len(FIGURES))]


def case1_figures(run: Run, out: Path) -> list[Path]:
    """Figs 4-6 of Case 1 from one run (also what the browser test draws from a short run)."""
    out.mkdir(parents=True, exist_ok=True)
    runs = {"case1_takeoff": run}
    return [f.draw(runs, out) for f in FIGURES if f.runs == ("case1_takeoff",)]
