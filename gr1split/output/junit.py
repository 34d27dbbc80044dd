"""JUnit XML reports: the test-result format CI services render.

There is no single standard. The report keeps to what both common readings
accept: Jenkins' (the xunit plugin's ``junit-10.xsd``) and Ant's (the JUnit
task's format as ``JUnit.xsd`` of windyroad describes it, the stricter one).
So: a ``testsuites`` root without attributes holding one ``testsuite`` with
``name tests failures errors skipped time timestamp hostname id package``,
whose children are, in order, ``properties``, the ``testcase`` elements,
``system-out`` and ``system-err``; a ``testcase`` has ``name classname time``
and at most one child, ``failure`` or ``error`` (each with ``type`` and
``message``, the details as text) or ``skipped``. Times are seconds with a
decimal point; the timestamp is local time without a zone, to the second.
Characters that XML 1.0 cannot hold are replaced by U+FFFD.
"""

from __future__ import annotations

import re
import socket
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass

OUTCOMES = ("passed", "failure", "error", "skipped")
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


@dataclass(frozen=True)
class Case:
    """One test case: its name, time and outcome (one of :data:`OUTCOMES`)."""

    name: str
    seconds: float
    outcome: str = "passed"
    kind: str = ""  # the type of a failure or error, e.g. "unexpected verdict"
    message: str = ""  # one line
    details: str = ""  # the full text, shown by CI under the message


def render(suite: str, classname: str, cases: list[Case], seconds: float,
           properties: dict[str, str], started: float | None = None) -> bytes:
    """The report as UTF-8 XML bytes.

    ``suite`` names the test suite, ``classname`` every case's class (CI tools
    group by it), ``seconds`` is the whole run, ``properties`` the settings it
    ran with, ``started`` its start (seconds since the epoch; None: now).
    """
    for case in cases:
        if case.outcome not in OUTCOMES:
            raise ValueError(f"unknown outcome {case.outcome!r}; expected one of {OUTCOMES}")
    counts = {outcome: sum(c.outcome == outcome for c in cases) for outcome in OUTCOMES}
    root = ET.Element("testsuites")
    element = ET.SubElement(root, "testsuite", {
        "name": _text(suite),
        "tests": str(len(cases)),
        "failures": str(counts["failure"]),
        "errors": str(counts["error"]),
        "skipped": str(counts["skipped"]),
        "time": _seconds(seconds),
        "timestamp": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
        "hostname": _text(socket.gethostname()) or "localhost",
        "id": "0",
        "package": _text(classname),
    })
    listed = ET.SubElement(element, "properties")
    for name, value in properties.items():
        ET.SubElement(listed, "property", {"name": _text(name), "value": _text(value)})
    for case in cases:
        testcase = ET.SubElement(element, "testcase", {
            "name": _text(case.name), "classname": _text(classname),
            "time": _seconds(case.seconds),
        })
        if case.outcome == "skipped":
            ET.SubElement(testcase, "skipped", {"message": _text(case.message)})
        elif case.outcome != "passed":
            child = ET.SubElement(testcase, case.outcome,
                                  {"type": _text(case.kind), "message": _text(case.message)})
            child.text = _text(case.details)
    ET.SubElement(element, "system-out")
    ET.SubElement(element, "system-err")
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _seconds(seconds: float) -> str:
    return f"{max(seconds, 0.0):.3f}"


def _text(text: str) -> str:
    return _NOT_XML.sub("\ufffd", text)
