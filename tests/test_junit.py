"""JUnit XML (pyharness.junit): the structure pytest's own ``--junitxml`` writer produces (read
here with xml.etree: junitparser is not a dependency) and validity against the JUnit format's
schema (tests/schemas/junit.xsd, with lxml), from ``pyharness check`` over a scenario and its
variant with a broken gain."""

from __future__ import annotations

import datetime
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from pyharness.cli import main
from pyharness.errors import EXIT_CHECKS_FAILED
from pyharness.junit import Case, Suite, junit_tree
from tests.conftest import ROOT

HOVER = ROOT / "scenarios" / "hover_disturbed.toml"
COUNTS = ("tests", "failures", "errors", "skipped")


@pytest.fixture(scope="module")
def pytest_junit(tmp_path_factory):
    """What pytest itself writes for a passing, a failing and a skipped test."""
    base = tmp_path_factory.mktemp("pytest-junit")
    (base / "test_sample.py").write_text(
        "import pytest\n"
        "def test_pass():\n    pass\n"
        "def test_fail():\n    assert 1 == 2, 'measured 2'\n"
        "def test_skip():\n    pytest.skip('not reached')\n")
    xml = base / "pytest.xml"
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(base / "test_sample.py"),
                    f"--junitxml={xml}", "-o", "junit_family=xunit2"], cwd=base, capture_output=True)
    return ET.parse(xml).getroot()


@pytest.fixture(scope="module")
def check_junit(tmp_path_factory):
    """``pyharness check`` of hover_disturbed (as declared and its variant), 3 s, roll lambda 2
    (it overturns at 2.27 s)."""
    base = tmp_path_factory.mktemp("check")
    junit = base / "junit.xml"
    code = main(["check", str(HOVER), "--out", str(base / "runs"), "--junit", str(junit), "--jobs", "1",
                 "--set", "run.stop_time=3", "--set", "ctrl.lambda[1]=2.0"])
    assert code == EXIT_CHECKS_FAILED
    return ET.parse(junit).getroot()


def _shape(root: ET.Element) -> dict[str, set[str]]:
    """Tag -> the attribute names it carries, over the document."""
    shape: dict[str, set[str]] = {}
    for element in root.iter():
        shape.setdefault(element.tag, set()).update(element.attrib)
    return shape


def test_same_elements_and_attributes_as_pytest(pytest_junit, check_junit):
    ours, theirs = _shape(check_junit), _shape(pytest_junit)
    assert check_junit.tag == pytest_junit.tag == "testsuites"
    assert [c.tag for c in check_junit] == ["testsuite", "testsuite"]
    for tag in ("testsuite", "testcase", "failure", "skipped"):
        assert tag in ours, tag
        assert theirs[tag] <= ours[tag], f"{tag}: pytest writes {theirs[tag] - ours[tag]} too"


def test_counts_types_and_nesting(check_junit):
    for suite in check_junit.iter("testsuite"):
        cases = suite.findall("testcase")
        assert int(suite.get("tests")) == len(cases)
        assert int(suite.get("failures")) == sum(c.find("failure") is not None for c in cases)
        assert int(suite.get("errors")) == sum(c.find("error") is not None for c in cases)
        assert int(suite.get("skipped")) == sum(c.find("skipped") is not None for c in cases)
        float(suite.get("time"))
        assert datetime.datetime.fromisoformat(suite.get("timestamp")).tzinfo is not None
        for case in cases:
            assert case.get("classname") == suite.get("name") and case.get("name")
            assert float(case.get("time")) >= 0
            assert len(case) <= 1  # at most one outcome element
    assert int(check_junit.get("tests")) == sum(int(s.get("tests")) for s in check_junit.iter("testsuite"))


def test_one_suite_per_run_one_case_per_check_failure_names_the_value(check_junit):
    suites = {s.get("name"): s for s in check_junit.iter("testsuite")}
    assert set(suites) == {"hover_disturbed", "hover_disturbed.lambda_below_dmax"}
    base = {c.get("name"): c for c in suites["hover_disturbed"].iter("testcase")}
    assert list(base) == ["simulation", "no_overturn", "altitude_error_hover", "roll_error_hover",
                          "pitch_error_hover", "roll_error_rms"]
    failure = base["no_overturn"].find("failure")
    assert failure is not None and "plant.overturned is true at t = 2." in failure.get("message")
    assert "plant.overturned never true" in failure.text  # the criterion
    assert base["roll_error_hover"].find("skipped").get("message").startswith("not reached")
    assert base["simulation"].find("*") is None
    variant = [c.get("name") for c in suites["hover_disturbed.lambda_below_dmax"].iter("testcase")]
    assert variant == ["simulation", "overturns_with_lambda_below_dmax"]


def test_error_outcome_and_escaping():
    tree = junit_tree([Suite("s", [Case("s", "simulation", "error", 1.0, "plant: NaN at t = 1 <&>")])])
    case = tree.getroot().find("testsuite/testcase")
    assert case.find("error").get("message") == "plant: NaN at t = 1 <&>"
    assert tree.getroot().get("errors") == "1"
    with pytest.raises(ValueError, match="outcome"):
        Case("s", "x", "broken")


def _schema():
    from lxml import etree  # pinned in requirements.txt

    return etree, etree.XMLSchema(etree.parse(str(ROOT / "tests" / "schemas" / "junit.xsd")))


def test_ours_and_pytests_validate_against_the_junit_schema(pytest_junit, check_junit):
    etree, schema = _schema()
    for root in (check_junit, pytest_junit):
        document = etree.fromstring(ET.tostring(root))
        assert schema.validate(document), schema.error_log


def test_the_schema_rejects_a_malformed_report(check_junit):
    """The schema can fail: a case without a name, a count that is not a number."""
    etree, schema = _schema()
    broken = ET.fromstring(ET.tostring(check_junit))
    del broken.find("testsuite/testcase").attrib["name"]
    assert not schema.validate(etree.fromstring(ET.tostring(broken)))
    broken = ET.fromstring(ET.tostring(check_junit))
    broken.find("testsuite").set("failures", "one")
    assert not schema.validate(etree.fromstring(ET.tostring(broken)))


def test_a_failed_simulation_is_an_error_case_and_unreached_checks_are_skipped(tmp_path):
    import pandas as pd

    from pyharness.results import RunResult
    from pyharness.scenario import load_scenario
    from pyharness.verdict import judge_run

    frame = pd.DataFrame({"time": [0.0, 0.001], "plant.overturned": [0.0, 0.0], "planner.z_d": [0.0, 0.0],
                          "plant.z": [0.0, 0.0], "planner.phi_d": [0.0, 0.0], "plant.phi": [0.0, 0.0],
                          "planner.theta_d": [0.0, 0.0], "plant.theta": [0.0, 0.0]})
    result = RunResult(frame, "failed", error="plant: fmi2DoStep returned fmi2Error at t = 0.001",
                       metrics={"wall_time_s": 0.1, "errors": {"phi": {"rms": None}}})
    junit = tmp_path / "junit.xml"
    assert judge_run(load_scenario(HOVER), result, tmp_path, junit=junit, log=lambda _: None) == 0
    cases = {c.get("name"): c for c in ET.parse(junit).getroot().iter("testcase")}
    assert "fmi2Error" in cases["simulation"].find("error").get("message")
    assert cases["no_overturn"].find("*") is None  # passed up to where the run got
    assert all(cases[n].find("skipped") is not None for n in ("roll_error_hover", "roll_error_rms"))
