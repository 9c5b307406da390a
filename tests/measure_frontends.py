"""Measure the two front-end candidates on the user-model collection (issue 14).

    python -m tests.measure_frontends [--rumoca PATH_TO_RUMOCA_PYTHON] [--only MODEL ...]
                                      [--json OUT.json] [--no-export] [--timeout S]

For every model of tests/models/UserModels (expected answers in tests/user_models.py):

* ``modelica`` (the pinned front end): does it flatten, does it causalize, what the
  System holds (when-clauses, initial equations, blocks without an explicit assignment,
  torn blocks, modes), wall times; and whether its own simulator (``modelica.sim``) gets
  the expected answer -- which says whether what it returns is enough to build on;
* our exporter today: ``python -m fmuexport export tests/models/UserModels --class
  UserModels.X --out DIR``; where it exports, the FMU is simulated with fmpy in Model
  Exchange and Co-Simulation and compared with the expected answer;
* ``rumoca`` (only with ``--rumoca``): the python of a throw-away venv holding the rumoca
  wheel, called as a subprocess so that nothing in the project imports it; whether it
  parses, flattens, compiles to its DAE, what the DAE keeps (arrays, functions, when
  clauses/event actions, initial equations, delays), and whether its own simulator gets
  the expected answer.

Every step runs in a subprocess with a timeout and a memory limit, so a hang or a
blow-up is recorded, not suffered. Prints a table and writes JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from tests.user_models import CASES, ROOT, USER_MODELS, Case, check

PY = sys.executable
MEMORY_LIMIT = 3 << 30  # bytes of address space for each step (the C compiler included)


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def _run(command: list[str], timeout: float, cwd: Path = ROOT) -> dict:
    started = time.perf_counter()
    try:
        p = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           preexec_fn=_limit, check=False)
    except subprocess.TimeoutExpired:
        return {"rc": None, "timeout": True, "seconds": round(time.perf_counter() - started, 2),
                "stdout": "", "stderr": ""}
    return {"rc": p.returncode, "timeout": False, "seconds": round(time.perf_counter() - started, 2),
            "stdout": p.stdout, "stderr": p.stderr}


def _json_tail(stdout: str) -> dict | None:
    for line in reversed(stdout.splitlines()):
        if line.startswith("{"):
            return json.loads(line)
    return None


def _cases_of(model: str) -> list[Case]:
    return [c for c in CASES if c.model == model]


def _requests(case: Case) -> dict[str, list[float]]:
    return {name: sorted(points) for name, points in case.expected.items()}


def _verdict(case: Case, values: dict | None) -> tuple[str, list[str]]:
    """pass / wrong from sampled values ``{var: {str(t): value}}``."""
    if values is None:
        return "no values", []
    problems = check(case, lambda n, t: (values.get(n) or {}).get(repr(float(t))))
    return ("pass" if not problems else "WRONG"), problems


# ---------------------------------------------------------------------------------------------
# probes, run as subprocesses of this module


def isolated(model: str, work: Path) -> Path:
    """A copy of the collection with only ``model``, the models it extends (``extends
    IntegerParameter(k = 3)``) and the shared packages.

    The exporter parses every file of a library directory, and one file the front end cannot
    parse (``xs[end]``) makes every class of the package unexportable; each feature is
    measured on its own in such a copy (the whole-package effect is measured separately).
    """
    import re
    import shutil

    root = work / model / "UserModels"
    if root.exists():
        return root
    root.mkdir(parents=True)
    shared = ["Blocks", "Constants", "Math"]
    for name in shared:
        shutil.copytree(USER_MODELS / name, root / name)
    shutil.copy(USER_MODELS / "package.mo", root / "package.mo")
    text = (USER_MODELS / f"{model}.mo").read_text()
    extended = [m for m in re.findall(r"\bextends\s+(\w+)", text) if (USER_MODELS / f"{m}.mo").exists()]
    for name in [*extended, model]:
        shutil.copy(USER_MODELS / f"{name}.mo", root / f"{name}.mo")
    (root / "package.order").write_text("\n".join([*shared, *extended, model]) + "\n")
    return root


def probe_modelica(model: str, library: Path) -> dict:
    """Flatten and causalize with ``modelica``; then its own simulator on the default case."""
    import numpy as np

    from fmuexport.legacy.library import load_files
    from modelica.ir.causalize import causalize
    from modelica.ir.flatten import flatten

    out: dict = {"model": model}
    t0 = time.perf_counter()
    try:
        program, _ = load_files([library])
    except Exception as error:  # noqa: BLE001 - recorded, that is the point
        out["parse"] = f"{type(error).__name__}: {error}"
        return out
    out["parse"] = "ok"
    out["parse_s"] = round(time.perf_counter() - t0, 3)
    t0 = time.perf_counter()
    try:
        flat = flatten(program, f"UserModels.{model}")
    except Exception as error:  # noqa: BLE001
        out["flatten"] = f"{type(error).__name__}: {error}"
        out["flatten_s"] = round(time.perf_counter() - t0, 3)
        return out
    out["flatten"] = "ok"
    out["flatten_s"] = round(time.perf_counter() - t0, 3)
    out["flat"] = {"variables": len(flat.variables), "equations": len(flat.equations),
                   "whens": len(flat.whens), "initial_equations": len(flat.initial_equations)}
    t0 = time.perf_counter()
    try:
        system = causalize(flat)
    except Exception as error:  # noqa: BLE001
        out["causalize"] = f"{type(error).__name__}: {error}"
        out["causalize_s"] = round(time.perf_counter() - t0, 3)
        assigned = _when_assigned(flat)
        if not assigned:
            return out
        # what a pre-pass of ours would do: the variables a when-clause assigns are
        # discrete, known between events; hide them from the continuous causalization
        import dataclasses

        flat = dataclasses.replace(flat, variables=tuple(
            dataclasses.replace(v, variability="parameter") if v.name in assigned else v
            for v in flat.variables))
        try:
            system = causalize(flat)
        except Exception as error2:  # noqa: BLE001
            out["prepass"] = f"{type(error2).__name__}: {error2}"
            return out
        out["prepass"] = f"ok: {sorted(assigned)} taken out of the continuous part"
    else:
        out["causalize"] = "ok"
        out["causalize_s"] = round(time.perf_counter() - t0, 3)
    implicit = [b for b in system.blocks if b.assignment is None or b.torn or len(b.unknowns) != 1]
    out["system"] = {
        "states": len(system.states), "blocks": len(system.blocks), "index": system.index,
        "modes": len(system.modes), "whens": len(system.whens),
        "initial_equations": len(system.initial_equations), "aliases": len(system.aliases),
        "implicit_blocks": [{"size": len(b), "iterated": len(b.unknowns), "torn": len(b.torn),
                             "assignment": b.assignment is not None} for b in implicit],
    }
    case = _cases_of(model)[0]
    t0 = time.perf_counter()
    try:
        from modelica.sim.solve import simulate

        times = sorted({t for points in case.expected.values() for t in points} | {case.stop})
        result = simulate(system, stop=case.stop, tolerance=1e-8, times=times)
        values = {}
        for name, ts in _requests(case).items():
            if name in result:
                values[name] = {repr(float(t)): float(np.interp(t, result.time, result[name])) for t in ts}
        out["sim_values"] = values
        out["sim"] = "ok"
        out["sim_events"] = len(result.events)
    except Exception as error:  # noqa: BLE001
        out["sim"] = f"{type(error).__name__}: {str(error)[:300]}"
    out["sim_s"] = round(time.perf_counter() - t0, 3)
    return out


def _when_assigned(flat) -> set[str]:
    """The variables assigned (``v = ...`` in a when body) by the flat model's when-clauses."""
    import dataclasses

    from modelica.ir import nodes as ir

    found: set[str] = set()

    def walk(node) -> None:
        if isinstance(node, ir.Assign) and isinstance(node.target, ir.Ref):
            found.add(".".join(node.target.parts))
        if dataclasses.is_dataclass(node) and not isinstance(node, type):
            for f in dataclasses.fields(node):
                walk(getattr(node, f.name))
        elif isinstance(node, (tuple, list)):
            for item in node:
                walk(item)

    walk(flat.whens)
    return found


def probe_fmu(fmu: str, index: int, fmi_type: str) -> dict:
    """Simulate ``fmu`` for CASES[index] with fmpy; values at the check times."""
    import numpy as np
    from fmpy import simulate_fmu

    case = CASES[index]
    t0 = time.perf_counter()
    kwargs = dict(fmi_type=fmi_type, stop_time=case.stop, output_interval=0.01,
                  start_values=dict(case.start_values), output=list(case.expected))
    # ME: CVode's tolerance; CS: the tolerance fmi2SetupExperiment hands the FMU's integrator
    kwargs["relative_tolerance"] = 1e-8
    try:
        result = simulate_fmu(fmu, **kwargs)
    except Exception as error:  # noqa: BLE001
        return {"error": f"{type(error).__name__}: {str(error)[:300]}",
                "seconds": round(time.perf_counter() - t0, 3)}
    values = {}
    for name, ts in _requests(case).items():
        if name in result.dtype.names:
            series = result[name].astype(float)
            values[name] = {repr(float(t)): float(np.interp(t, result["time"], series)) for t in ts}
    return {"values": values, "seconds": round(time.perf_counter() - t0, 3)}


#: run by the rumoca venv's python (``-c``): imports nothing of the project
RUMOCA_PROBE = r'''
import json, sys, time
import numpy as np
import rumoca as rm
package, model, stop = sys.argv[1], sys.argv[2], float(sys.argv[3])
requests, start_values = json.loads(sys.argv[4]), json.loads(sys.argv[5])
out = {"version": rm.version()}
t0 = time.perf_counter()
try:
    m = rm.Session().load(package, model=model)
except rm.RumocaError as error:
    text = str(error)
    out["compile_s"] = round(time.perf_counter() - t0, 3)
    out["error"] = " | ".join(text.splitlines())[:400]
    low = text.lower()
    if isinstance(error, rm.ParseError) or "parse failed" in low and "resolve" not in low:
        out["stage"] = "parse"
    elif "todae" in low:
        out["stage"] = "dae"
    else:
        out["stage"] = "flatten"
    print(json.dumps(out)); sys.exit(0)
out["compile_s"] = round(time.perf_counter() - t0, 3)
flat = m.to_dict("flat")
dae = m.to_dict("dae")["storage"]
types = dae["value_types"]
arrays = [v["name"] for v in dae["variables"] if types[v["value_type"]]["dimensions"]]
out["flat"] = {k: len(flat[k]) for k in ("equations", "initial_equations", "algorithms", "when_chains", "functions")}
out["dae"] = {"variables": len(dae["variables"]), "array_variables": len(arrays),
              "functions": len(dae["functions"]),
              **{k: len(dae[k]) for k in ("continuous_equation_operations", "initialization_equation_operations",
                 "initial_parameter_values", "discrete_real_equations", "relations", "roots", "time_events",
                 "event_actions", "previous_values", "clocks", "delays")}}
s = m.structure()
out["structure"] = {"states": s.n_states, "algebraic": s.n_algebraic, "blocks": s.n_blocks,
                    "loops": s.n_algebraic_loops, "largest_loop": s.largest_algebraic_loop,
                    "balanced": s.is_balanced}
t0 = time.perf_counter()
try:
    kwargs = {"params": start_values} if start_values else {}
    r = m.simulate(t=(0.0, stop), dt=0.01, **kwargs)
    values = {}
    for name, ts in requests.items():
        if name in r.names:
            series = np.asarray(r[name], dtype=float)
            values[name] = {repr(float(t)): float(np.interp(t, np.asarray(r.time), series)) for t in ts}
    out["sim_values"] = values
    out["stage"] = "sim"
    if start_values:
        # the parameters report kind "tunable", but simulate(params=...) may not apply a
        # structural one; with_params(recompile=True) rebuilds the model with the value
        r = m.with_params(recompile=True, **start_values).simulate(t=(0.0, stop), dt=0.01)
        out["recompiled_values"] = {
            name: {repr(float(t)): float(np.interp(t, np.asarray(r.time), np.asarray(r[name], dtype=float)))
                   for t in ts}
            for name, ts in requests.items() if name in r.names}
        out["kinds"] = {name: m.parameters[name].kind for name in start_values if name in m.parameters}
except Exception as error:
    out["stage"] = "sim-error"
    out["error"] = (type(error).__name__ + ": " + " | ".join(str(error).splitlines()))[:400]
out["sim_s"] = round(time.perf_counter() - t0, 3)
print(json.dumps(out))
'''


def probe_rumoca(python: str, case: Case, timeout: float) -> dict:
    r = _run([python, "-c", RUMOCA_PROBE, str(USER_MODELS / "package.mo"), case.class_name,
              repr(case.stop), json.dumps(_requests(case)), json.dumps(case.start_values)], timeout)
    if r["timeout"]:
        return {"stage": "timeout", "seconds": r["seconds"]}
    data = _json_tail(r["stdout"])
    if data is None:
        return {"stage": "crash", "error": (r["stderr"].strip().splitlines() or ["?"])[-1][:300]}
    return data


# ---------------------------------------------------------------------------------------------
# the measurement


def export(model: str, library: Path, out: Path, timeout: float) -> dict:
    r = _run([PY, "-m", "fmuexport", "export", str(library), "--class", f"UserModels.{model}",
              "--out", str(out)], timeout)
    result = {"seconds": r["seconds"]}
    fmu = out / f"{model}.fmu"
    if r["timeout"]:
        result["status"] = "timeout"
    elif r["rc"] == 0 and fmu.exists():
        result["status"] = "exported"
        result["fmu"] = str(fmu)
        with zipfile.ZipFile(fmu) as z:
            result["model_c_bytes"] = z.getinfo("sources/model.c").file_size
    elif "Traceback" in r["stderr"]:
        result["status"] = "traceback"
        result["message"] = r["stderr"].strip().splitlines()[-1][:300]
    elif r["rc"] not in (0, 1, 2):
        result["status"] = f"killed (rc {r['rc']})"
        result["message"] = (r["stderr"].strip().splitlines() or [""])[-1][:300]
    else:
        result["status"] = "refused"
        lines = [line for line in r["stderr"].strip().splitlines() if line.strip()]
        result["message"] = (lines[0] if lines else f"rc {r['rc']}")[:300]
    return result


def measure(models: list[str], rumoca: str | None, do_export: bool, timeout: float) -> list[dict]:
    import shutil

    work = Path(tempfile.mkdtemp(prefix="measure-frontends-"))
    try:
        return _measure(models, rumoca, do_export, timeout, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _measure(models: list[str], rumoca: str | None, do_export: bool, timeout: float, work: Path) -> list[dict]:
    rows = []
    for model in models:
        print(f"... {model}", file=sys.stderr, flush=True)
        row: dict = {"model": model, "feature": _cases_of(model)[0].feature}
        library = isolated(model, work)
        r = _run([PY, "-m", "tests.measure_frontends", "--probe-modelica", model, str(library)], timeout)
        if r["timeout"]:
            row["modelica"] = {"flatten": "timeout", "seconds": r["seconds"]}
        else:
            row["modelica"] = _json_tail(r["stdout"]) or {
                "flatten": "crash: " + ((r["stderr"].strip().splitlines() or ["?"])[-1])[:300]}
        row["exporter"] = (export(model, library, work / model, timeout) if do_export
                           else {"status": "not run"})
        row["cases"] = []
        for case in _cases_of(model):
            entry: dict = {"id": case.id, "feature": case.feature}
            if case is _cases_of(model)[0] and "sim_values" in row["modelica"]:
                entry["modelica_sim"], entry["modelica_sim_problems"] = _verdict(case, row["modelica"]["sim_values"])
            elif case is _cases_of(model)[0]:
                entry["modelica_sim"] = row["modelica"].get("sim", "not reached")
            else:
                entry["modelica_sim"] = "not tried (start values)"
            for fmi_type, key in (("ModelExchange", "me"), ("CoSimulation", "cs")):
                if row["exporter"].get("status") != "exported":
                    entry[key] = row["exporter"].get("status")
                    continue
                p = _run([PY, "-m", "tests.measure_frontends", "--probe-fmu", row["exporter"]["fmu"],
                          str(CASES.index(case)), fmi_type], timeout)
                data = None if p["timeout"] else _json_tail(p["stdout"])
                if p["timeout"]:
                    entry[key] = "sim timeout"
                elif data is None:
                    entry[key] = "sim crash"
                    entry[key + "_error"] = ((p["stderr"].strip().splitlines() or ["?"])[-1])[:300]
                elif "error" in data:
                    entry[key] = "sim error"
                    entry[key + "_error"] = data["error"]
                else:
                    entry[key], entry[key + "_problems"] = _verdict(case, data["values"])
                    entry[key + "_s"] = data["seconds"]
            if rumoca:
                rr = probe_rumoca(rumoca, case, timeout)
                entry["rumoca_probe"] = rr
                if rr.get("stage") == "sim":
                    entry["rumoca"], entry["rumoca_problems"] = _verdict(case, rr.get("sim_values"))
                    if "recompiled_values" in rr:
                        entry["rumoca_recompiled"], _ = _verdict(case, rr["recompiled_values"])
                else:
                    entry["rumoca"] = f"fails at {rr.get('stage')}"
            row["cases"].append(entry)
        rows.append(row)
    return rows


def _short(text: str, n: int = 60) -> str:
    text = str(text).replace("\n", " ")
    return text if len(text) <= n else text[: n - 1] + "…"


def _modelica_cell(m: dict) -> str:
    if m.get("flatten") != "ok":
        return "flatten: " + _short(m.get("flatten", m.get("parse", "?")), 50)
    if m.get("causalize") != "ok":
        cell = "causalize: " + _short(m["causalize"], 50)
        if "prepass" in m:
            cell += "; with when-assigned variables taken out: " + _short(m["prepass"], 40)
        return cell
    s = m["system"]
    bits = []
    if s["whens"]:
        bits.append(f"{s['whens']} when")
    if s["initial_equations"]:
        bits.append(f"{s['initial_equations']} init eq")
    if s["implicit_blocks"]:
        bits.append("blocks " + "+".join(
            f"{b['size']}{'t' if b['torn'] else ''}{'' if b['assignment'] else '*'}" for b in s["implicit_blocks"]))
    if s["modes"] > 1:
        bits.append(f"{s['modes']} modes")
    return "ok" + (" (" + ", ".join(bits) + ")" if bits else "")


def table(rows: list[dict]) -> str:
    lines = ["| case | modelica flatten/causalize | modelica sim | exporter | ME | CS | rumoca |",
             "|---|---|---|---|---|---|---|"]
    for row in rows:
        ex = row["exporter"]
        ex_cell = ex.get("status", "?")
        if ex.get("message"):
            ex_cell += ": " + _short(ex["message"].split(": ", 2)[-1], 70)
        for case in row["cases"]:
            lines.append(f"| {case['id']} | {_modelica_cell(row['modelica'])} | {case['modelica_sim']} | "
                         f"{ex_cell} | {case['me']} | {case['cs']} | {case.get('rumoca', '-')} |")
    return "\n".join(lines)


def summary(rows: list[dict]) -> dict:
    cases = [c for r in rows for c in r["cases"]]
    models = len(rows)
    return {
        "models": models,
        "cases": len(cases),
        "modelica_flatten": sum(r["modelica"].get("flatten") == "ok" for r in rows),
        "modelica_causalize": sum(r["modelica"].get("causalize") == "ok" for r in rows),
        "modelica_causalize_with_prepass": sum(r["modelica"].get("causalize") == "ok"
                                               or str(r["modelica"].get("prepass", "")).startswith("ok")
                                               for r in rows),
        "modelica_sim_pass": sum(c["modelica_sim"] == "pass" for c in cases),
        "exported_models": sum(r["exporter"].get("status") == "exported" for r in rows),
        "tracebacks": sum(r["exporter"].get("status") == "traceback" for r in rows),
        "cases_pass_me_and_cs": sum(c["me"] == "pass" and c["cs"] == "pass" for c in cases),
        "cases_wrong": sum("WRONG" in (c["me"], c["cs"]) for c in cases),
        "models_pass_me_and_cs": sum(all(c["me"] == "pass" and c["cs"] == "pass" for c in r["cases"]) for r in rows),
        "rumoca_dae": sum(r["cases"][0].get("rumoca_probe", {}).get("stage") in ("sim", "sim-error") for r in rows),
        "rumoca_pass_cases": sum(c.get("rumoca") == "pass" for c in cases),
        "rumoca_wrong_cases": sum(c.get("rumoca") == "WRONG" for c in cases),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rumoca", help="python of a venv with rumoca installed (skipped when absent)")
    parser.add_argument("--only", nargs="*", help="only these models")
    parser.add_argument("--json", type=Path, default=ROOT / "tests" / "frontends.json")
    parser.add_argument("--no-export", action="store_true", help="measure the front ends only")
    parser.add_argument("--timeout", type=float, default=240.0, help="seconds per step")
    parser.add_argument("--probe-modelica", nargs=2, help=argparse.SUPPRESS)
    parser.add_argument("--probe-fmu", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.probe_modelica:
        print(json.dumps(probe_modelica(args.probe_modelica[0], Path(args.probe_modelica[1]))))
        return 0
    if args.probe_fmu:
        fmu, index, fmi_type = args.probe_fmu
        print(json.dumps(probe_fmu(fmu, int(index), fmi_type)))
        return 0
    rumoca = args.rumoca
    if rumoca and not Path(rumoca).exists():
        print(f"rumoca python {rumoca} not found: rumoca skipped", file=sys.stderr)
        rumoca = None
    from tests.user_models import models as all_models

    models = args.only or all_models()
    rows = measure(models, rumoca, not args.no_export, args.timeout)
    whole = None
    if not args.no_export:
        # the exporter on the collection as it is (one directory, every file parsed)
        with tempfile.TemporaryDirectory() as out:
            whole = export(models[0], USER_MODELS, Path(out), args.timeout)
            whole.pop("fmu", None)
    info = {"date": time.strftime("%Y-%m-%d %H:%M:%S"), "python": sys.version.split()[0],
            "cpus": os.cpu_count(), "summary": summary(rows), "whole_collection_export": whole,
            "rows": rows}
    args.json.write_text(json.dumps(info, indent=1) + "\n")
    print(table(rows))
    print(json.dumps(info["summary"], indent=1))
    if whole is not None:
        print(f"export of UserModels.{models[0]} from the whole collection directory: {whole}")
    print(f"written {args.json}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
