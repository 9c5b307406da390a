"""A robustness campaign on 1 and on 2 local dask workers: the speed-up of the sweep.

The campaign is Case 2's ``[sweep]`` (every sample with SMC, PID and FLC), each run
shortened to ``span`` seconds.  In each repetition a ``LocalCluster`` of one worker,
then one of two, is started and warmed up before the clock starts (every worker has
imported the harness and the claim metrics), and ``pyharness.sweep.sweep`` is timed
against it into a fresh directory: drawing the samples, the check of the scenario
(once, in this process), every run, writing the rows and the table.  The speed-up is
the ratio of the two times within a repetition, then the median.

The sum of the tasks' own wall times is kept too: on two idle cores it is the same
with one worker and with two; when it grows with two, the second core was busy with
something else (the machine is shared), and the speed-up says so, not dask.
"""

from __future__ import annotations

import logging
from pathlib import Path

from bench.common import SCENARIOS, Timer, median, shortened, spread
from pyharness.scenario import load_scenario

__all__ = ["measure_sweep"]


def _timed(scenario, samples: int, workers: int, out: Path) -> tuple[float, float]:
    from dask.distributed import Client, LocalCluster

    from pyharness.sweep import sweep

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.wait_for_workers(workers)
        client.run(__import__, "reproduction.run_metrics")
        client.run(__import__, "pyharness.runner")
        with Timer() as t:
            table = sweep(scenario, samples, 0, out, scheduler=cluster.scheduler_address, progress=False,
                          log=lambda _: None)
    if not table["ok"].all():
        raise RuntimeError(f"campaign runs failed: {table.loc[~table['ok'], 'error'].iloc[0]}")
    return t.seconds, float(table["wall_time_s"].sum())


def measure_sweep(work: Path, samples: int, span: float, repeats: int, log=print) -> dict:
    scenario = shortened(load_scenario(SCENARIOS / "case2_landing.toml"), span)
    one, two, ratios, slowdown = [], [], [], []
    for k in range(repeats):
        t1, tasks1 = _timed(scenario, samples, 1, work / f"sweep-{k}-1")
        t2, tasks2 = _timed(scenario, samples, 2, work / f"sweep-{k}-2")
        one.append(t1)
        two.append(t2)
        ratios.append(t1 / t2)
        slowdown.append(tasks2 / tasks1)
        log(f"  campaign {samples} samples x 3 runs of {span:g} s: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s "
            f"({t1 / t2:.2f}x); the tasks' own time {tasks1:.1f} s and {tasks2:.1f} s")
    return {"scenario": "case2_landing", "samples": samples, "runs": 3 * samples, "span_s": span,
            "one_worker_s": spread(one), "two_workers_s": spread(two), "speedup": spread(ratios),
            "speedup_median": median(ratios),
            "task_time_two_over_one": spread(slowdown)}  # > 1: the second core was not free
