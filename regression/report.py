"""The table of ``docs/msl.md``, kept current: counts per package, one row per example.

The rows are kept in ``docs/msl.json`` beside the Markdown (the table's data) and merged by
example name, so that a run of a few examples (``--only``) replaces their rows and leaves the
others as they were.  Each row says when and with which compiler commit it was measured, and
the counts say how many rows come from the newest commit, so a partial run cannot pass for a
full one.  The generated part of the Markdown lies between :data:`BEGIN` and :data:`END`; the
text around it (the introduction) is left as it is.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from regression.errors import RegressionError
from regression.references import Example
from sspsystem.files import write_atomic

__all__ = ["BEGIN", "END", "PACKAGES", "counts", "load_rows", "render", "row", "write_docs"]

BEGIN = "<!-- BEGIN msl-results: written by python -m regression, do not edit by hand -->"
END = "<!-- END msl-results -->"

#: the packages in the order the table gives them (others after them, sorted)
PACKAGES = ("Blocks", "Mechanics.Rotational", "Mechanics.Translational", "Electrical.Analog", "Thermal.HeatTransfer")

_CELL_CHARS = 180


def row(record: dict) -> dict:
    """The row of the table for one example's record (:func:`regression.results.record`)."""
    export = record["export"]
    return {
        "name": record["name"], "package": record["package"], "compared": record["compared"],
        "verdict": record["verdict"], "cs_verdict": record["cs_verdict"],
        "export": {"status": export["status"], "message": export["message"], "where": export["where"],
                   "seconds": export["seconds"], "warnings": export.get("warnings", [])},
        "me": {k: record["me"][k] for k in ("verdict", "summary", "seconds")} if record["me"] else None,
        "cs": {k: record["cs"][k] for k in ("verdict", "summary", "seconds")} if record["cs"] else None,
        "measured": {k: record["measured"][k] for k in ("date", "commit")},
    }


def load_rows(path: Path) -> dict[str, dict]:
    """The rows kept in ``path`` (``docs/msl.json``), by example name; none if it does not exist."""
    if not path.exists():
        return {}
    try:
        return {r["name"]: r for r in json.loads(path.read_text())["rows"]}
    except (ValueError, KeyError, TypeError) as error:
        raise RegressionError(f"{path}: not the table data of python -m regression ({error}); "
                              "move it away to start the table afresh") from None


def counts(rows: list[dict]) -> Counter:
    """How many examples, exported, of each verdict (``cs:<verdict>`` for Co-Simulation)."""
    count: Counter = Counter()
    for r in rows:
        count["examples"] += 1
        count["with reference"] += r["compared"]
        count["exported"] += r["export"]["status"] == "exported"
        count[r["verdict"]] += 1
        if r["cs_verdict"]:
            count[f"cs:{r['cs_verdict']}"] += 1
    return count


def _cell(text: str | None) -> str:
    text = " ".join((text or "").split()).replace("|", "\\|")
    return text if len(text) <= _CELL_CHARS else text[:_CELL_CHARS - 1] + "…"


def _seconds(value) -> str:
    return f"{value:.1f}" if isinstance(value, int | float) else "—"


def _verdict(verdict: str | None) -> str:
    if verdict is None:
        return "—"
    return "**WRONG ANSWER**" if verdict == "wrong answer" else verdict


def _export(export: dict) -> str:
    if export["status"] == "exported":
        if export.get("warnings"):  # said at export that its result may be wrong
            return _cell("exported, with a warning: " + export["warnings"][0])
        return "exported"
    return _cell(f"{export['status']}: {export['message']}")


def _interface(entry: dict | None) -> str:
    if entry is None:
        return "—"
    text = _cell(entry["summary"])
    return f"**WRONG ANSWER**: {text}" if entry["verdict"] == "wrong answer" else text


def _packages(rows: list[dict]) -> list[str]:
    present = {r["package"] for r in rows}
    return [p for p in PACKAGES if p in present] + sorted(present - set(PACKAGES))


def render(rows: list[dict]) -> str:
    """The generated part of ``docs/msl.md``: what was measured when, the counts, the tables."""
    rows = sorted(rows, key=lambda r: r["name"])
    commits = Counter(r["measured"]["commit"] for r in rows)
    newest = max(rows, key=lambda r: r["measured"]["date"])["measured"] if rows else None
    lines = [BEGIN, ""]
    if not rows:
        return "\n".join([*lines, "No example has been run yet.", "", END, ""])
    at_newest = commits[newest["commit"]]
    lines.append(f"{len(rows)} examples; the newest row was measured on {newest['date'][:10]} with the "
                 f"compiler at `{newest['commit']}`, and {at_newest} of the {len(rows)} rows with that commit"
                 + (" (the other rows are older: see their Measured column)." if at_newest < len(rows) else "."))
    lines += ["", "| Package | Examples | With reference | Exported | Pass | Wrong answer | Other failure | Refused "
              "| Export failed | Not compared | CS pass | CS wrong answer |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for package in [*_packages(rows), None]:
        selected = [r for r in rows if package is None or r["package"] == package]
        c = counts(selected)
        other = c["missing signals"] + c["simulation failed"] + c["reference error"]
        wrong = f"**{c['wrong answer']}**" if c["wrong answer"] else "0"
        cs_wrong = f"**{c['cs:wrong answer']}**" if c["cs:wrong answer"] else "0"
        name = "**Total**" if package is None else package
        lines.append(f"| {name} | {c['examples']} | {c['with reference']} | {c['exported']} | {c['pass']} | "
                     f"{wrong} | {other} | "
                     f"{c['refused']} | {c['export failed']} | {c['not compared']} | {c['cs:pass']} | {cs_wrong} |")
    lines += ["", "Pass: exported, simulated to the end in Model Exchange, every compared signal in the tube. "
              "**Wrong answer**: exported and simulated to the end, a compared signal outside the tube. "
              "Other failure: the simulation failed (an FMU error, a value not finite, an early end, a hang or "
              "a crash) or a compared signal is missing from the FMU. Refused: the exporter said why it cannot. "
              "Export failed: the exporter crashed, hung or its command line was rejected. Not compared: no "
              "reference CSV. CS: the same verdict in Co-Simulation.", ""]
    for package in _packages(rows):
        lines += [f"### {package}", "", "| Example | Verdict | Export | Model Exchange | Co-Simulation | "
                  "Export [s] | ME [s] | CS [s] | Measured |", "|---|---|---|---|---|---:|---:|---:|---|"]
        for r in (r for r in rows if r["package"] == package):
            short = r["name"].removeprefix(f"Modelica.{package}.Examples.")
            measured = f"{r['measured']['date'][:10]} `{r['measured']['commit']}`"
            if r["measured"]["commit"] != newest["commit"]:
                measured += " (older)"
            lines.append(f"| {short} | {_verdict(r['verdict'])} | {_export(r['export'])} | {_interface(r['me'])} | "
                         f"{_interface(r['cs'])} | {_seconds(r['export']['seconds'])} | "
                         f"{_seconds((r['me'] or {}).get('seconds'))} | {_seconds((r['cs'] or {}).get('seconds'))} "
                         f"| {measured} |")
        lines.append("")
    return "\n".join([*lines, END, ""])


def write_docs(markdown: Path, records: dict[str, dict], examples: list[Example]) -> dict[str, dict]:
    """Merge the rows of ``records`` into ``markdown``'s table data (``.json`` beside it; rows of
    examples no longer among ``examples`` dropped) and rewrite the generated part of
    ``markdown``.  Returns the merged rows."""
    data = markdown.with_suffix(".json")
    known = {e.name for e in examples}
    rows = {**load_rows(data), **{name: row(r) for name, r in records.items()}}
    rows = {name: rows[name] for name in sorted(rows) if name in known}
    text = json.dumps({"about": "the rows of msl.md, written by python -m regression", "rows": list(rows.values())},
                      indent=1)
    write_atomic(data, lambda p: p.write_text(text + "\n"))
    block = render(list(rows.values()))
    old = markdown.read_text() if markdown.exists() else ""
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        new = head + block.rstrip("\n") + rest.split(END, 1)[1]
    else:
        new = (old.rstrip("\n") + "\n\n" if old else "# MSL regression\n\n") + block
    write_atomic(markdown, lambda p: p.write_text(new))
    return rows
