"""JUnit XML, the test report CI servers read: one test suite per run, one test case per check.

The layout is the one pytest's ``--junitxml`` writes (and Jenkins, GitLab and
GitHub Actions read)::

    <testsuites name="pyharness" tests=".." failures=".." errors=".." skipped=".." time="..">
      <testsuite name="case2_landing.pid" tests=".." failures=".." errors=".." skipped=".."
                 time=".." timestamp="2026-12-15T20:00:00+00:00" hostname="..">
        <properties><property name="scenario" value="scenarios/case2_landing.toml"/></properties>
        <testcase classname="case2_landing.pid" name="no_overturn" time="0.000"/>
        <testcase classname="case2_landing.pid" name="touchdown_near_target" time="0.000">
          <failure message="... = 0.4228 at t = 26.76 s, above max 0.3">criterion and message</failure>
        </testcase>
        <testcase ... name="compare plant.z"><skipped message="..." type="pyharness.skip"/></testcase>
      </testsuite>
    </testsuites>

A case's outcome is ``pass``, ``fail`` (``<failure>``: a check or comparison failed),
``error`` (``<error>``: the simulation itself failed) or ``skipped``.
"""

from __future__ import annotations

import datetime
import socket
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from sspsystem.files import write_atomic

__all__ = ["Case", "Suite", "junit_tree", "write_junit"]

OUTCOMES = ("pass", "fail", "error", "skipped")


@dataclass
class Case:
    """One test case: ``classname`` is the run (scenario or scenario.variant), ``name`` the check."""

    classname: str
    name: str
    outcome: str = "pass"
    seconds: float = 0.0
    message: str = ""
    text: str = ""

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome {self.outcome!r} is not one of {', '.join(OUTCOMES)}")


@dataclass
class Suite:
    """The test cases of one run."""

    name: str
    cases: list[Case] = field(default_factory=list)
    properties: dict[str, str] = field(default_factory=dict)
    timestamp: datetime.datetime = field(default_factory=lambda: datetime.datetime.now(datetime.UTC))
    hostname: str = field(default_factory=socket.gethostname)

    def counts(self) -> dict[str, int]:
        return {"tests": len(self.cases),
                "failures": sum(c.outcome == "fail" for c in self.cases),
                "errors": sum(c.outcome == "error" for c in self.cases),
                "skipped": sum(c.outcome == "skipped" for c in self.cases)}

    @property
    def seconds(self) -> float:
        return sum(c.seconds for c in self.cases)


def _attributes(counts: dict[str, int], seconds: float) -> dict[str, str]:
    return {k: str(v) for k, v in counts.items()} | {"time": f"{seconds:.3f}"}


def junit_tree(suites: list[Suite], name: str = "pyharness") -> ET.ElementTree:
    """The ``<testsuites>`` document of ``suites``."""
    total = {k: sum(s.counts()[k] for s in suites) for k in ("tests", "failures", "errors", "skipped")}
    root = ET.Element("testsuites", {"name": name, **_attributes(total, sum(s.seconds for s in suites))})
    for suite in suites:
        element = ET.SubElement(root, "testsuite", {
            "name": suite.name, **_attributes(suite.counts(), suite.seconds),
            "timestamp": suite.timestamp.isoformat(timespec="seconds"), "hostname": suite.hostname})
        if suite.properties:
            properties = ET.SubElement(element, "properties")
            for key, value in suite.properties.items():
                ET.SubElement(properties, "property", {"name": key, "value": str(value)})
        for case in suite.cases:
            testcase = ET.SubElement(element, "testcase", {"classname": case.classname, "name": case.name,
                                                           "time": f"{case.seconds:.3f}"})
            if case.outcome == "pass":
                continue
            tag = {"fail": "failure", "error": "error", "skipped": "skipped"}[case.outcome]
            attributes = {"message": case.message}
            if case.outcome == "skipped":
                attributes["type"] = "pyharness.skip"
            child = ET.SubElement(testcase, tag, attributes)
            child.text = case.text or case.message
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(path: Path, suites: list[Suite]) -> None:
    """Write ``suites`` as JUnit XML to ``path`` (atomically)."""
    tree = junit_tree(suites)
    write_atomic(Path(path), lambda p: tree.write(p, encoding="utf-8", xml_declaration=True))
