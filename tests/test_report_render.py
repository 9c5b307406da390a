"""The report renders in a real browser: headless Chromium, driven by Playwright.

The report is written here from a fresh short run (Case 1, 3 s, like
``test_reproduction``): the claims that run supports are judged, the others are
reported as not computed, two figures are drawn and the controllers' gains are read
from their FMUs. That is the same HTML writer ``make report`` uses, at a few seconds'
cost instead of minutes. Debian's ``chromium`` is used as installed
(``apt-get install chromium``; ``.ci/run`` does it), never a browser downloaded by
``playwright install``; without it the test is skipped and says why.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from pyharness.runner import run_scenario
from pyharness.scenario import load_scenario
from reproduction.__main__ import controller_names
from reproduction.claims import judge_all
from reproduction.figures import case1_figures
from reproduction.gains import small_signal_gains
from reproduction.report import write_report
from reproduction.runs import Run

CHROMIUM = Path("/usr/bin/chromium")
# no network, no background services: the page must render from the file alone
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def small_report(hexlow_scenarios, hexlow_fmus, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report")
    scenario = load_scenario(hexlow_scenarios / "case1_takeoff.toml").with_overrides(["run.stop_time=3.0"])
    result = run_scenario(scenario)
    assert result.ok, result.error
    runs = {"case1_takeoff": Run("case1_takeoff", scenario, result.frame, result.metrics, True, None)}
    claims = judge_all(runs)
    gains = small_signal_gains({n: hexlow_fmus[n] for n in controller_names(hexlow_scenarios)})
    summary = {"case1_takeoff": {"status": "completed", "wall": result.metrics["wall_time_s"]}}
    return write_report(out, claims, case1_figures(runs["case1_takeoff"], out), gains, summary)


def test_report_renders_in_headless_chromium(small_report, tmp_path):
    if not CHROMIUM.exists() and shutil.which("chromium") is None:
        pytest.skip("Debian's chromium is not installed (apt-get install -y chromium; .ci/run installs it)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (requirements.txt)")
    executable = str(CHROMIUM if CHROMIUM.exists() else shutil.which("chromium"))
    with sync_api.sync_playwright() as p:
        # a persistent context on a fresh directory: no profile of anyone else's is read
        browser = p.chromium.launch_persistent_context(
            str(tmp_path / "user-data"), executable_path=executable, headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1200, "height": 900})
        try:
            page = browser.new_page()
            page.goto(small_report.resolve().as_uri(), wait_until="load")
            page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
            images = page.evaluate(
                "Array.from(document.images).map(i => ({alt: i.alt, complete: i.complete, width: i.naturalWidth}))")
            header = page.evaluate("Array.from(document.querySelectorAll('table')[0].rows[0].cells)"
                                   ".map(c => c.textContent)")
            ids = page.evaluate("Array.from(document.querySelectorAll('table')[0].rows).slice(1)"
                        ".map(r => r.cells[0].textContent)")
            title = page.title()
        finally:
            browser.close()
    assert title == "HexLow reproduction report"
    assert images, "the report has no figures"
    broken = [i["alt"] for i in images if not (i["complete"] and i["width"] > 0)]
    assert not broken, f"figures that did not load: {broken}"
    assert header[:3] == ["id", "kind", "claim"] and header[-1] == "result"
    claims = json.loads((small_report.parent / "claims.json").read_text())
    assert ids == [c["id"] for c in claims], "one row per claim, in the order of claims.json"
    assert ids[:23] == [f"C{k}" for k in range(1, 24)] and ids[23:] == ["A1"]
    assert (tmp_path / "report.png").stat().st_size > 10_000
