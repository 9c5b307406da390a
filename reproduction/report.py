"""``report/index.html`` (self-contained: figures inlined), ``report/claims.json`` and the PNGs."""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from reproduction.claims import TABLE2, Claim

__all__ = ["write_report"]

_STYLE = """body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:90%}td,th{border:1px solid #bbb;padding:4px 6px;vertical-align:top}
.pass{background:#e6f4e6}.fail{background:#fbe3e3}.depends{background:#fdf4dc}.na{background:#ececec}img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}
code{background:#f4f4f4}"""


def _image(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<figure><img alt="{path.stem}" src="data:image/png;base64,{data}"><figcaption>{path.stem}</figcaption></figure>'


def write_report(out: Path, claims: list[Claim], figures: list[Path], gains: dict, runs_summary: dict,
                 sections: list[str] = ()) -> Path:
    """``sections``: more HTML (the robustness campaign's), placed after the claims."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "claims.json").write_text(json.dumps(
        [{"id": c.id, "text": c.text, "paper": c.paper, "measured": c.measured, "rule": c.rule,
          "kind": c.kind, "pass": c.passed, "ordering": c.ordering, "note": c.note} for c in claims],
        indent=2) + "\n")
    passed = sum(c.passed for c in claims)
    rows = "\n".join(
        f'<tr class="{"pass" if c.passed else "fail"}"><td>{c.id}</td><td>{c.kind}</td><td>{html.escape(c.text)}</td>'
        f"<td>{html.escape(c.paper)}</td><td>{html.escape(c.measured)}</td><td>{html.escape(c.rule)}</td>"
        f'<td>{"pass" if c.passed else "FAIL"}{(" — " + html.escape(c.note)) if c.note else ""}</td></tr>'
        for c in claims)
    gain_rows = "\n".join(f"<tr><td>{name}</td>" + "".join(f"<td>{v:.4g}</td>" for v in g.values()) + "</tr>"
                          for name, g in gains.items())
    gain_head = "".join(f"<th>{html.escape(k)}</th>" for k in next(iter(gains.values()), {}))
    table2 = "\n".join(f"<tr><td>{c}</td>" + "".join(f"<td>{v}</td>" for v in TABLE2[c].values()) + "</tr>"
                       for c in TABLE2)
    cut_phi = 100 * (1 - TABLE2["SMC"]["phi"] / TABLE2["FLC"]["phi"])
    cut_theta = 100 * (1 - TABLE2["SMC"]["theta"] / TABLE2["FLC"]["theta"])
    run_rows = "\n".join(f"<tr><td>{k}</td><td>{v['status']}</td><td>{v['wall']:.1f} s</td></tr>"
                         for k, v in runs_summary.items())
    page = f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>HexLow reproduction report</title>
<style>{_STYLE}</style></head><body>
<h1>HexLow: reproduction of Chen et al., IEEE Access 2019</h1>
<p>Every number below was computed from simulations run for this report (co-simulation of the
FMUs by pyharness). {passed} of {len(claims)} claims pass (C1-C23 from the paper, A1 the ablation
that is its point).</p>
<h2>Claims</h2>
<table><tr><th>id</th><th>kind</th><th>claim</th><th>paper</th><th>measured</th><th>rule</th><th>result</th></tr>
{rows}</table>
{''.join(sections)}
<h2>Table 2 as printed</h2>
<table><tr><th></th><th>x [m]</th><th>y [m]</th><th>z [m]</th><th>phi [rad]</th><th>theta [rad]</th></tr>{table2}</table>
<p>The paper states RMS reductions of 15.48 % (roll) and 8.17 % (pitch); its own table gives
{cut_phi:.2f} % and {cut_theta:.2f} %. Both are compared in C22.</p>
<h2>Small-signal gains of the controllers (roll axis, at hover)</h2>
<table><tr><th>controller</th>{gain_head}</tr>{gain_rows}</table>
<h2>Figures</h2>
{''.join(_image(p) for p in figures)}
<h2>Runs</h2>
<table><tr><th>run</th><th>status</th><th>wall time</th></tr>{run_rows}</table>
</body></html>
"""
    path = out / "index.html"
    path.write_text(page, encoding="utf-8")
    return path
