"""The issue's targets, judged from the measurements, and the printed table."""

from __future__ import annotations

__all__ = ["judge", "table"]

COMPILED = ("compiled_gauss_seidel", "compiled_jacobi")
LABEL = {"compiled_gauss_seidel": "compiled GS", "compiled_jacobi": "compiled Jacobi",
         "python_gauss_seidel": "python GS"}


def _m(x):
    return x.get("median") if isinstance(x, dict) else x


def judge(results: dict) -> list[dict]:
    targets = []
    scenarios = results.get("scenarios", {})
    if scenarios:
        speedups = [(name, key, _m(s["harness"][key]["speedup_vs_libcosim"]))
                    for name, s in scenarios.items() for key in COMPILED if key in s["harness"]]
        speedups = [x for x in speedups if x[2] is not None]
        if speedups:
            worst = min(speedups, key=lambda x: x[2])
            targets.append({"target": "closed loop: harness >= 3x faster than libcosim (same .ssp, step, run)",
                            "value": worst[2], "limit": 3.0, "met": worst[2] >= 3.0,
                            "detail": f"worst: {worst[0]}, {LABEL[worst[1]]} "
                                      f"(median of per-repetition ratios)"})
        overheads = [(name, key, _m(s["harness"][key]["overhead_us_per_fmu_step"]))
                     for name, s in scenarios.items() for key in COMPILED if key in s["harness"]]
        worst = max(overheads, key=lambda x: x[2])
        python = [_m(s["harness"]["python_gauss_seidel"]["overhead_us_per_fmu_step"])
                  for s in scenarios.values() if "python_gauss_seidel" in s["harness"]]
        targets.append({"target": "master overhead <= 3 us per FMU per macro step",
                        "value": worst[2], "limit": 3.0, "met": worst[2] <= 3.0,
                        "detail": f"worst: {worst[0]}, {LABEL[worst[1]]}"
                                  + (f"; the Python engine (fallback): {max(python):.1f} us" if python else "")})
    isolation = results.get("isolation")
    if isolation:
        worst = max(isolation.items(), key=lambda x: x[1]["ratio_median"])
        targets.append({"target": "a run in its own process (--isolate) costs < 2x one in process",
                        "value": worst[1]["ratio_median"], "limit": 2.0, "met": worst[1]["ratio_median"] < 2.0,
                        "detail": "case2_landing, whole command; worst span: " + worst[0]})
    clean = results.get("clean_clone")
    if clean and "minimal_total_s" in clean:
        build, report = clean["minimal_build"], clean["report"]
        ok = build["ok"] and report["returncode"] == 0 and report["report_written"]
        targets.append({"target": "clean clone: build what the scenarios need, every paper scenario, "
                                  "the report (the campaign apart, see sweep): < 60 s on 2 cores",
                        "value": clean["minimal_total_s"], "limit": 60.0,
                        "met": ok and clean["minimal_total_s"] < 60.0,
                        "detail": f"build {build['wall_s']:.1f} s + python -m reproduction {report['wall_s']:.1f} s "
                                  f"({report['jobs']} at a time); CPU {build['cpu_s']:.1f} + {report['cpu_s']:.1f} s"
                                  + ("" if ok else " (something FAILED, see results.json)")})
    main_job = results.get("main_job")
    if main_job:
        steps = ", ".join(f"{k} {v['wall_s']:.0f} s" for k, v in main_job["steps"].items())
        targets.append({"target": "main job (make all) from a fresh clone: < 5 min on 2 cores",
                        "value": main_job["wall_s"] / 60, "limit": 5.0,
                        "met": main_job["ok"] and main_job["wall_s"] < 300,
                        "detail": f"minutes; {steps}" + ("" if main_job["ok"] else " (a step FAILED)")})
    front_end = results.get("front_end") or {}
    parse = front_end.get("parse")
    if parse:
        targets.append({"target": "parser: the MSL at >= 0.5 MB/s of CPU",
                        "value": parse["parse_mb_per_s"], "limit": 0.5, "met": parse["parse_mb_per_s"] >= 0.5,
                        "detail": f"{parse['files']} files, {parse['bytes'] / 1e6:.1f} MB in "
                                  f"{parse['parsed_cpu_s']:.1f} s (median of {parse['repeats']})"})
        targets.append({"target": "parse cache: the MSL's files read from the cache in < 1/2 the CPU of parsing",
                        "value": parse["ratio"], "limit": 0.5, "met": parse["ratio"] < 0.5,
                        "detail": f"parsed {parse['parsed_cpu_s']:.1f} s, from the cache "
                                  f"{parse['cached_cpu_s']:.1f} s (CPU, median of per-repetition ratios)"})
    chain = front_end.get("chain")
    if chain:
        targets.append({"target": f"a connect() chain of {chain['blocks']} blocks: front end to C < 10 s",
                        "value": chain["cpu_s"], "limit": 10.0, "met": chain["cpu_s"] < 10.0,
                        "detail": f"CPU s, median of {chain['repeats']}"})
    memory = results.get("memory")
    if memory and "peak_rss_bytes" in memory:
        targets.append({"target": f"memory: {memory['steps']} steps recording every signal <= 1 GiB",
                        "value": memory["peak_rss_gib"], "limit": 1.0,
                        "met": memory["returncode"] == 0 and memory["peak_rss_gib"] <= 1.0,
                        "detail": f"{memory['recorded_signals']} signals, peak RSS of the run's process"
                                  + ("" if memory["returncode"] == 0 else " (the run FAILED)")})
    campaign = results.get("sweep")
    if campaign and campaign.get("speedup_median") is not None:
        speedup = campaign["speedup_median"]
        targets.append({"target": "campaign: 2 local dask workers ~2x faster than 1 (2 cores)",
                        "value": speedup, "limit": 1.7, "met": speedup >= 1.7,
                        "detail": f"{campaign['runs']} runs of {campaign['span_s']:g} s of case2_landing: "
                                  f"{_f(campaign['one_worker_s'], 1)} s on 1 worker, "
                                  f"{_f(campaign['two_workers_s'], 1)} s on 2 (median of per-repetition ratios); "
                                  f"each task took {_f(campaign['task_time_two_over_one'], 2)}x as long on 2 "
                                  "workers (1.0: both cores free)"})
    recorded = results.get("tune_recorded")
    if recorded:
        minutes = recorded["all_s"] / 60
        each = ", ".join(f"{k} {r['wall_time_s'] / 60:.1f} min ({r['evaluations']} evaluations)"
                         for k, r in recorded["runs"].items())
        targets.append({"target": "tuning: every controller, both vehicles, default budget < 30 min on 2 cores",
                        "value": minutes, "limit": 30.0, "met": minutes < 30.0 and recorded["vehicles"] >= 2,
                        "detail": f"MEASURED: the make tune the shipped gains came from (tuned/): {each}"})
    tuning = results.get("tune")
    if tuning:
        minutes = tuning["extrapolated_all_controllers_s"] / 60
        each = ", ".join(f"{c} {m['per_evaluation_s']:.1f} s" for c, m in tuning["controllers"].items())
        targets.append({"target": "tuning (live): every controller at the default budget, one vehicle, < 30 min",
                        "value": minutes, "limit": 30.0, "met": minutes < 30.0,
                        "detail": f"EXTRAPOLATED from {tuning['budget']} evaluations per controller "
                                  f"({tuning['samples']} runs of {tuning['horizon_s']:g} s each; per evaluation "
                                  f"{each}) to budget {tuning['default_budget']}; two vehicles: twice"})
    return targets


def _f(x, digits=2):
    x = _m(x)
    if x is None:
        return "-"
    return f"{x:.{digits}f}"


def table(results: dict) -> str:
    out = []
    m = results["machine"]
    s = results["settings"]
    out.append(f"HexLow benchmark  {m['date']}  {m['cpus']} CPUs ({m['processor']})  "
               f"load average at start {m['load_average'][0]:.2f}")
    default = results.get("default_experiment") or {}
    if default:
        out.append("")
        out.append("Closed-loop FMUs in Co-Simulation as another tool opens them: CPU s per simulated s")
        out.append(f"{'FMU':<28} {'TR-BDF2 at 1e-4 s (default)':>28} {'TR-BDF2 at 10 ms':>17} "
                   f"{'RK4 1 ms at 10 ms (before, unstable)':>37}")
        for name, row in default.items():
            out.append(f"{name:<28} {row['adaptive_default']['cpu_per_simulated_s']:>28.4f} "
                       f"{row['adaptive_10ms']['cpu_per_simulated_s']:>17.4f} "
                       f"{row['rk4_before']['cpu_per_simulated_s']:>37.4f}")
    scenarios = results.get("scenarios", {})
    if scenarios:
        out.append("")
        out.append(f"Closed loop: {s['span_s']:g} s of each scenario at its step, {s['repeats']} repetitions, "
                   "medians (ratios: per repetition, then the median)")
        out.append(f"{'scenario':<22} {'run':<16} {'wall s':>7} {'RTF':>6} {'us/step':>8} "
                   f"{'FMU us/step':>11} {'overhead us/FMU/step':>21} {'x libcosim':>10} {'/floor':>7}")
        for name, r in scenarios.items():
            for key, h in r["harness"].items():
                out.append(f"{name:<22} {LABEL[key]:<16} {_f(h['wall_s'], 3):>7} {_f(h['real_time_factor'], 1):>6} "
                           f"{_f(h['us_per_step'], 1):>8} {_f(h['fmu_us_per_step'], 1):>11} "
                           f"{_f(h['overhead_us_per_fmu_step'], 2):>21} {_f(h['speedup_vs_libcosim'], 1):>10} "
                           f"{_f(h['wall_vs_floor_fmpy'], 2):>7}")
                name = ""
            lc = r["libcosim"]
            if "wall_s" in lc:
                out.append(f"{'':<22} {'libcosim':<16} {_f(lc['wall_s'], 3):>7} "
                           f"{_f(r['span_s'] / _m(lc['wall_s']), 1):>6} {_f(lc['us_per_step'], 1):>8}")
            fl = r["floor"]
            if "fmpy_wall_s" in fl:
                out.append(f"{'':<22} {'floor (fmpy)':<16} {_f(fl['fmpy_wall_s'], 3):>7} "
                           f"{_f(r['span_s'] / _m(fl['fmpy_wall_s']), 1):>6} {_f(fl['fmpy_us_per_step'], 1):>8}"
                           f"   {fl['fmu']} alone")
                out.append(f"{'':<22} {'floor (core)':<16} {_f(fl['core_wall_s'], 3):>7} "
                           f"{_f(r['span_s'] / _m(fl['core_wall_s']), 1):>6} {'':>8} "
                           f"{_f(fl['core_fmu_us_per_step'], 1):>11}")
            by = r["harness"].get("compiled_gauss_seidel", {}).get("fmu_us_per_step_by_instance", {})
            if by:
                out.append(f"{'':<22} doStep us/step by FMU: "
                           + ", ".join(f"{k} {v:.2f}" for k, v in by.items()))
    isolation = results.get("isolation")
    if isolation:
        out.append("")
        out.append("case2_landing, the whole command: in process vs in its own process (--isolate), wall s")
        for label, r in isolation.items():
            out.append(f"  {label:<6} {_f(r['in_process_s'], 2):>7} {_f(r['isolated_s'], 2):>7}   "
                       f"{_f(r['ratio_median'], 2)}x")
    trivial = results.get("trivial")
    if trivial:
        out.append("")
        out.append(f"Trivial system ({trivial['system']}): us per FMU per macro step")
        per = trivial["us_per_fmu_step"]
        out.append("  " + "   ".join(f"{k} {_f(v, 2)}" for k, v in per.items()))
        out.append("  faster than libcosim: " + "   ".join(f"{k} {_f(v, 1)}x"
                                                        for k, v in trivial["speedup_vs_libcosim"].items()))
    build = results.get("build")
    if build:
        out.append("")
        out.append("FMU build time (one at a time): front end + codegen + compile/zip")
        for name, b in build["fmus"].items():
            if "error" in b:
                out.append(f"  {name:<26} FAILED: {b['error'][:80]}")
                continue
            out.append(f"  {name:<26} {b['total_s']:6.1f} s  = {b['front_end_s']:5.1f} + {b['codegen_s']:4.1f} "
                       f"+ {b['compile_zip_s']:5.1f}   ({b['kind']}, model.c {b['model_c_bytes'] // 1024} KiB)")
        if build.get("monolithic_not_measured"):
            out.append(f"  not measured: {', '.join(build['monolithic_not_measured'])}")
    clean = results.get("clean_clone")
    if clean:
        out.append("")
        out.append(f"Clean clone ({clean['jobs']} build jobs)")
        mb, rep = clean["minimal_build"], clean["report"]
        out.append(f"  make blocks {mb['wall_s']:6.1f} s (CPU {mb['cpu_s']:.1f} s)   python -m reproduction "
                   f"{rep['wall_s']:6.1f} s (CPU {rep['cpu_s']:.1f} s; {len(rep['runs'])} runs, {rep['jobs']} at a "
                   f"time, {rep['runs_simulating_s']:.1f} s simulating in all)   "
                    f"total {clean['minimal_total_s']:6.1f} s")
        out.append("    " + ", ".join(f"{k} {v:.1f}" for k, v in rep["runs"].items() if v is not None))
        if "full_build" in clean:
            fb = clean["full_build"]
            out.append(f"  not in the target: make fmus (every FMU, the monolithic examples too, --force) "
                       f"{fb['wall_s']:6.1f} s (CPU {fb['cpu_s']:.1f} s)")
    main_job = results.get("main_job")
    if main_job:
        out.append("")
        cpu = f", CPU {main_job['cpu_s']:.0f} s" if "cpu_s" in main_job else ""
        out.append(f"Main job from a fresh clone (make all, {main_job['cpus']} CPUs): {main_job['wall_s']:.0f} s{cpu}")
        out.append("  " + ", ".join(f"make {k} {v['wall_s']:.1f} s"
                                    + (f" (CPU {v['cpu_s']:.0f} s)" if "cpu_s" in v else "")
                                    for k, v in main_job["steps"].items()))
    memory = results.get("memory")
    if memory and "peak_rss_bytes" in memory:
        out.append("")
        out.append(f"Memory: {memory['steps']} steps of {memory['system']}, {memory['recorded_signals']} signals "
                   f"every step: peak RSS {memory['peak_rss_gib']:.3f} GiB (recorder "
                   f"{memory['recorder_bytes'] / 1024 ** 3:.3f} GiB); process {memory['process_wall_s']:.0f} s, "
                   f"of which simulating {_f(memory['simulate_wall_s'], 1)} s")
        out.append(f"  every variable ({memory['all_variables']}) would need a "
                   f"{memory['all_variables_recorder_gib']:.2f} GiB recorder (not run)")
    campaign = results.get("sweep")
    if campaign:
        out.append("")
        out.append(f"Campaign ({campaign['scenario']}, {campaign['runs']} runs of {campaign['span_s']:g} s): "
                   f"1 worker {_f(campaign['one_worker_s'], 1)} s, 2 workers {_f(campaign['two_workers_s'], 1)} s, "
                   f"speed-up {_f(campaign['speedup'], 2)}x")
    tuning = results.get("tune")
    if tuning:
        out.append("")
        out.append(f"Tuning ({tuning['scenario']}, {tuning['samples']} runs of {tuning['horizon_s']:g} s per "
                   f"evaluation, {tuning['budget']} evaluations each): "
                   + ", ".join(f"{c} {m['per_evaluation_s']:.1f} s per evaluation"
                               for c, m in tuning["controllers"].items())
                   + f"; every controller at budget {tuning['default_budget']}: "
                   f"{tuning['extrapolated_all_controllers_s'] / 60:.1f} min (extrapolated)")
    out.append("")
    out.append("Targets")
    for t in results.get("targets", []):
        out.append(f"  [{'met' if t['met'] else 'MISSED':>6}] {t['target']}: {t['value']:.2f} "
                   f"(limit {t['limit']:g})  {t['detail']}")
    return "\n".join(out)
