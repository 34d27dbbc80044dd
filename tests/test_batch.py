"""Batches of specs (gr1split/batch.py): lines, JSON Lines, JUnit XML, exit status.

``tests/batch_specs/`` is a folder of mixed specs: realizable, unrealizable
with and without an expectation, a wrong expectation, malformed ones, and
files a directory search must pass over. Every verdict the tests expect is
the brute-force solver's (tests/explicit.py) on the same game, and every
strategy a batch writes is checked by the verifier.
"""

from __future__ import annotations

import json
import os
import signal
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from gr1split import batch, solve
from gr1split.errors import SpecError
from gr1split.lang import loader
from tests import explicit
from tests.conftest import ROOT

FOLDER = ROOT / "tests" / "batch_specs"
SCHEMA = ROOT / "tests" / "data" / "junit-ci.xsd"
SHOWN = os.path.relpath(FOLDER)  # how the batch names the folder's files: as given

# The games of the folder's well-formed specs, for the brute-force solver.
COPY = explicit.ExplicitGame({"x": None}, {"y": None},
                             sys_safety=lambda c, n: n["y"] == n["x"],
                             env_prog=[lambda c, n: c["x"]], sys_prog=[lambda c, n: c["y"]])
UNREAL = explicit.ExplicitGame({"x": None}, {"y": None},
                               sys_prog=[lambda c, n: c["x"] and c["y"]])
TOGGLE = explicit.ExplicitGame({}, {"y": None, "z": None},
                               sys_prog=[lambda c, n: c["y"] and c["z"],
                                         lambda c, n: not c["y"] and not c["z"]])
GAMES = {"copy.yaml": COPY, "wrong_expect.yaml": COPY, "sub/toggle.structuredslugs": TOGGLE,
         "unreal.structuredslugs": UNREAL, "unreal_expected.structuredslugs": UNREAL,
         "unreal_expected.yaml": UNREAL}
# What each file expects of itself; a file not listed expects realizable.
EXPECTS = {"wrong_expect.yaml": "unrealizable", "unreal_expected.structuredslugs": "unrealizable",
           "unreal_expected.yaml": "unrealizable"}
ERRORS = {
    "bad_expect.structuredslugs": "3:11: error: expect must be realizable or unrealizable, "
                                  "not 'perhaps'",
    "malformed.yaml": "3:17: error: unknown name 'zz'",
}
ORDER = ["bad_expect.structuredslugs", "copy.yaml", "malformed.yaml",
         "sub/toggle.structuredslugs", "unreal.structuredslugs",
         "unreal_expected.structuredslugs", "unreal_expected.yaml", "wrong_expect.yaml"]


def verdict(name: str) -> str:
    return "realizable" if explicit.realizable(GAMES[name]) else "unrealizable"


def expected_line(name: str, manifest: dict | None = None) -> str:
    path = f"{SHOWN}/{name}"
    if name in ERRORS:
        return f"{path}:{ERRORS[name]}"
    expected = (manifest or {}).get(name) or EXPECTS.get(name, "realizable")
    found = verdict(name)
    return f"{path}: {found}" + ("" if found == expected else f" (expected {expected}): FAIL")


def test_the_oracle_sees_what_the_folder_is_meant_to_hold():
    assert [verdict(n) for n in ("copy.yaml", "sub/toggle.structuredslugs",
                                 "unreal.structuredslugs")] == ["realizable", "realizable",
                                                                "unrealizable"]


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_one_line_a_spec_in_sorted_order(run_cli, jobs):
    code, out, err = run_cli("check", "-q", "--jobs", jobs, SHOWN)
    assert out.splitlines() == [expected_line(name) for name in ORDER]
    assert code == 2, err  # bad input outranks the failures
    assert err == ""


def test_the_order_given_is_kept_and_files_may_repeat(run_cli):
    names = ["unreal.structuredslugs", "copy.yaml", "sub/toggle.structuredslugs", "copy.yaml"]
    code, out, _ = run_cli("check", "-q", "--jobs", "2", *(f"{SHOWN}/{n}" for n in names))
    assert out.splitlines() == [expected_line(name) for name in names]
    assert code == 1


@pytest.mark.parametrize(("names", "status"), [
    (["copy.yaml", "unreal_expected.yaml", "sub/toggle.structuredslugs"], 0),
    (["copy.yaml", "wrong_expect.yaml"], 1),
    (["unreal.structuredslugs", "malformed.yaml"], 2),
])
def test_exit_status_of_a_batch(run_cli, names, status):
    code, out, _ = run_cli("check", "-q", *(f"{SHOWN}/{n}" for n in names))
    assert out.splitlines() == [expected_line(name) for name in names]
    assert code == status


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_json_lines_carry_the_single_objects(run_cli, jobs):
    code, out, _ = run_cli("check", "-q", "--json", "--jobs", jobs, SHOWN)
    assert code == 2
    objects = [json.loads(line) for line in out.splitlines()]
    assert [o["path"] for o in objects] == [f"{SHOWN}/{n}" for n in ORDER]
    for name, found in zip(ORDER, objects):
        if name in ERRORS:
            line, column = (int(k) for k in ERRORS[name].split(":")[:2])
            assert found["status"] == "error"
            assert (found["error"]["kind"], found["error"]["line"], found["error"]["column"]) \
                == ("input", line, column)
            continue
        _, single, _ = run_cli("check", "--json", "--jobs", "1", f"{SHOWN}/{name}")
        alone = json.loads(single)
        assert set(found) == set(alone) | {"path", "expected", "status"}
        assert found["realizable"] == alone["realizable"] == (verdict(name) == "realizable")
        assert found["guarantees"] == alone["guarantees"]
        expected = EXPECTS.get(name, "realizable")
        assert (found["expected"], found["status"]) == (
            expected, "pass" if verdict(name) == expected else "fail")


def junit_cases(path: Path) -> list[ET.Element]:
    """The report's test cases, after checking it against the CI schema."""
    xmlschema = pytest.importorskip("xmlschema", reason="the test extra xmlschema validates XML")
    xmlschema.XMLSchema(str(SCHEMA)).validate(str(path))
    root = ET.parse(path).getroot()
    (suite,) = root.findall("testsuite")
    cases = suite.findall("testcase")
    outcomes = [[child.tag for child in case] for case in cases]
    assert int(suite.get("tests")) == len(cases)
    assert int(suite.get("failures")) == outcomes.count(["failure"])
    assert int(suite.get("errors")) == outcomes.count(["error"])
    return cases


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_junit_report(run_cli, tmp_path, jobs):
    report = tmp_path / "report.xml"
    code, out, _ = run_cli("check", "-q", "--jobs", jobs, "--junit", str(report), SHOWN)
    assert code == 2
    cases = junit_cases(report)
    assert [case.get("name") for case in cases] == [f"{SHOWN}/{n}" for n in ORDER]
    for name, case, line in zip(ORDER, cases, out.splitlines()):
        assert float(case.get("time")) >= 0
        children = list(case)
        if name in ERRORS:
            assert [c.tag for c in children] == ["error"]
            assert children[0].get("type") == "input error"
            assert children[0].get("message") == line
        elif line.endswith("FAIL"):
            assert [(c.tag, c.get("message")) for c in children] == [
                ("failure", f"{verdict(name)}, expected {EXPECTS.get(name, 'realizable')}")]
        else:
            assert children == []


def test_junit_holds_any_text_as_xml(tmp_path):
    entry = batch.Entry("odd\x0bname.yaml", None, "odd")
    reports = [batch.Report(entry, "error", 0.5, error={"kind": "input", "message": "a\x00b <&>"})]
    report = tmp_path / "report.xml"
    report.write_bytes(batch.junit_report(reports, "check", 1.0, 0.0, {"init": "all"}))
    (case,) = junit_cases(report)
    assert case.get("name") == "odd\ufffdname.yaml"
    assert case[0].get("message") == "odd\ufffdname.yaml: error: a\ufffdb <&>"


def test_manifest_takes_the_place_of_the_specs_own(run_cli, tmp_path):
    manifest = tmp_path / "expected.tsv"
    listed = {"copy.yaml": "unrealizable", "unreal.structuredslugs": "unrealizable",
              "unreal_expected.yaml": "realizable"}
    relative = os.path.relpath(FOLDER, tmp_path)
    manifest.write_text("file\tverdict\tnote\n# a comment\n\n" + "".join(
        f"{relative}/{name}\t{v}\tany further field\n" for name, v in listed.items()))
    names = ["copy.yaml", "unreal.structuredslugs", "unreal_expected.yaml",
             "unreal_expected.structuredslugs"]
    code, out, _ = run_cli("check", "-q", "--expect-from", str(manifest),
                           *(f"{SHOWN}/{n}" for n in names))
    assert out.splitlines() == [expected_line(name, listed) for name in names]
    assert code == 1


@pytest.mark.parametrize(("text", "place", "message"), [
    ("a.yaml\tmaybe\n", "2:8", "expect must be realizable or unrealizable, not 'maybe'"),
    ("a.yaml realizable\n", "2:1", "a manifest line is path<TAB>verdict"),
    ("a.yaml\trealizable\n./a.yaml\trealizable\n", "3:1", "is listed twice"),
])
def test_a_bad_manifest_is_bad_input(run_cli, tmp_path, text, place, message):
    manifest = tmp_path / "m.tsv"
    manifest.write_text("# first line\n" + text)
    code, out, err = run_cli("check", "--expect-from", str(manifest), f"{SHOWN}/copy.yaml")
    assert (code, out) == (2, "")
    assert err.startswith(f"{manifest}:{place}: error: ") and message in err


def test_fail_fast_stops_at_the_first_failure(run_cli, tmp_path):
    names = ["copy.yaml", "unreal.structuredslugs", "sub/toggle.structuredslugs", "copy.yaml"]
    out_dir = tmp_path / "strategies"
    code, out, _ = run_cli("synth", "-q", "--jobs", "1", "--fail-fast", "-o", f"{out_dir}/",
                           *(f"{SHOWN}/{n}" for n in names[:3]))
    assert out.splitlines() == [
        f"{SHOWN}/copy.yaml: realizable -> {out_dir}/copy.json",
        expected_line("unreal.structuredslugs"),
        f"{SHOWN}/sub/toggle.structuredslugs: skipped (--fail-fast)",
    ]
    assert code == 1
    assert sorted(p.name for p in out_dir.iterdir()) == ["copy.json"]  # none for the rest


def test_synth_writes_one_verified_strategy_per_realizable_spec(run_cli, tmp_path):
    out_dir = tmp_path / "out"
    report = tmp_path / "synth.xml"
    code, out, _ = run_cli("synth", "-q", "--jobs", "2", "--junit", str(report),
                           "-o", f"{out_dir}/", SHOWN)
    assert code == 2
    written = {}
    for name, line in zip(ORDER, out.splitlines()):
        if name in GAMES and verdict(name) == "realizable":
            target = f"{out_dir}/{name.rsplit('.', 1)[0]}.json"
            assert line == expected_line(name) + f" -> {target}"
            written[name] = target
        else:
            assert line == expected_line(name)
    assert sorted(str(p) for p in out_dir.rglob("*.json")) == sorted(written.values())
    for name, target in written.items():
        code, answer, err = run_cli("verify", "-q", f"{SHOWN}/{name}", target)
        assert (code, answer) == (0, "ok\n"), err
    assert len(junit_cases(report)) == len(ORDER)


def test_synth_dot_and_a_batch_needs_a_directory(run_cli, tmp_path):
    code, out, _ = run_cli("synth", "-q", "--format", "dot", "-o", f"{tmp_path}/",
                           f"{SHOWN}/copy.yaml")
    assert code == 0 and out.endswith(f"-> {tmp_path}/copy.dot\n")
    assert (tmp_path / "copy.dot").read_text().startswith("digraph strategy {")
    code, _, err = run_cli("synth", f"{SHOWN}/copy.yaml", f"{SHOWN}/sub/toggle.structuredslugs")
    assert code == 2 and "give -o DIR/" in err
    code, _, err = run_cli("synth", "-o", f"{tmp_path}/", f"{SHOWN}/copy.yaml",
                           f"{SHOWN}/wrong_expect.yaml", f"{SHOWN}/copy.yaml")
    assert code == 2 and "would both write" in err


def test_specs_that_share_a_name_keep_their_extensions(run_cli, tmp_path):
    (tmp_path / "copy.yaml").write_text((FOLDER / "copy.yaml").read_text())
    (tmp_path / "copy.structuredslugs").write_text(
        "[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\ny' <-> x'\n[ENV_LIVENESS]\nx\n[SYS_LIVENESS]\ny\n")
    out_dir = tmp_path / "out"
    code, _, err = run_cli("synth", "-q", "-o", str(out_dir), str(tmp_path))
    assert code == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == ["copy.structuredslugs.json",
                                                         "copy.yaml.json"]


def test_a_crashed_worker_fails_its_spec_only(run_cli, monkeypatch):
    real = solve.check

    def crashing(spec, **options):
        if spec.source.endswith("toggle.structuredslugs"):
            os.kill(os.getpid(), signal.SIGKILL)
        return real(spec, **options)

    monkeypatch.setattr(solve, "check", crashing)
    code, out, _ = run_cli("check", "-q", "--jobs", "2", SHOWN)
    lines = out.splitlines()
    crashed = ORDER.index("sub/toggle.structuredslugs")
    assert lines[crashed] == (f"{SHOWN}/sub/toggle.structuredslugs: error: its worker process "
                              "was killed by SIGKILL (killed, or out of memory)")
    assert lines[:crashed] + lines[crashed + 1:] == [
        expected_line(name) for name in ORDER if name != "sub/toggle.structuredslugs"]
    assert code == 3


def test_an_internal_error_fails_its_spec_only(run_cli, monkeypatch):
    def broken(spec, **options):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(solve, "check", broken)
    code, out, _ = run_cli("check", "-q", "--json", f"{SHOWN}/copy.yaml", f"{SHOWN}/malformed.yaml")
    first, second = (json.loads(line) for line in out.splitlines())
    assert first["error"]["message"].endswith("ZeroDivisionError: a bug")
    assert "Traceback" in first["error"]["text"]
    assert second["error"]["kind"] == "input"
    assert code == 3


def test_standard_input_once_in_a_batch(run_cli):
    text = (FOLDER / "unreal_expected.yaml").read_text()
    code, out, _ = run_cli("check", "-q", "--spec-format", "yaml", "-", f"{SHOWN}/copy.yaml",
                           input=text)
    assert out.splitlines() == ["<stdin>: unrealizable", expected_line("copy.yaml")]
    assert code == 0
    code, _, err = run_cli("check", "-", "-", input=text)
    assert code == 2 and "only once" in err


def test_one_spec_runs_as_before(run_cli):
    """A lone spec is no batch: the expectation plays no part in its status."""
    code, out, _ = run_cli("check", f"{SHOWN}/unreal_expected.yaml")
    assert (code, out) == (1, "unrealizable\n")
    code, out, _ = run_cli("check", "--jobs", "1", f"{SHOWN}/unreal_expected.yaml",
                           "--junit", os.devnull)
    assert (code, out) == (0, f"{SHOWN}/unreal_expected.yaml: unrealizable\n")
    code, out, err = run_cli("synth", f"{SHOWN}/copy.yaml", "-o", SHOWN)  # no slash: a file
    assert (code, out) == (2, "") and "is a directory" in err


def test_the_search_uses_the_loaders_extensions(run_cli, tmp_path, monkeypatch):
    (tmp_path / "x.gr1").write_text((FOLDER / "copy.yaml").read_text())
    (tmp_path / "y.yaml").write_text((FOLDER / "copy.yaml").read_text())
    monkeypatch.setitem(loader._EXTENSIONS, ".gr1", "yaml")
    code, out, _ = run_cli("check", "-q", str(tmp_path))
    assert out.splitlines() == [f"{tmp_path}/x.gr1: realizable", f"{tmp_path}/y.yaml: realizable"]
    empty = tmp_path / "empty"
    empty.mkdir()
    code, _, err = run_cli("check", str(empty))
    assert code == 2 and "no spec file" in err


def test_live_lines_for_running_specs():
    from io import StringIO

    from rich.console import Console

    from gr1split.run.progress import LiveBatchProgress

    console = Console(file=StringIO(), width=100)
    view = LiveBatchProgress(console, total=3)
    view.started(0, "a.yaml")
    view.started(1, "b.yaml")
    view.game(1, "2", "running", 7, 1234)
    view.finished(0, failed=True)
    console.print(view._view())
    shown = console.file.getvalue()
    assert "a.yaml" not in shown
    assert "b.yaml" in shown and "game 2 running, ring 7, 1,234 nodes" in shown
    assert "1/3 done, 1 failed" in shown


@pytest.mark.parametrize(("text", "place", "message"), [
    ("expect: maybe\n", "4:9", "not 'maybe'"),
    ("expect: [realizable]\n", "4:9", "not a list"),
    ("expect:\n", "4:8", "not ''"),
])
def test_yaml_expect_must_be_a_verdict(text, place, message):
    base = 'env_vars: {x: bool}\nsys_vars: {y: bool}\nsys_prog: ["y"]\n'
    with pytest.raises(SpecError) as caught:
        loader.parse_spec(base + text, "yaml", "s.yaml")
    assert f"{caught.value.where.line}:{caught.value.where.column}" == place
    assert message in caught.value.message


def test_slugs_expect_once():
    text = "# expect: unrealizable\n[OUTPUT]\ny\n[SYS_LIVENESS]\ny\n"
    assert loader.parse_spec(text, "slugs", "s.structuredslugs").expect == "unrealizable"
    assert loader.parse_spec(text.replace("# expect: un", "#   expect:   "), "slugs",
                             "s.structuredslugs").expect == "realizable"
    with pytest.raises(SpecError, match="a second expect line"):
        loader.parse_spec(text + "# expect: realizable\n", "slugs", "s.structuredslugs")


@pytest.fixture(scope="module")
def grid(tmp_path_factory) -> Path:
    """A gridworld whose decomposed games take a second or more: a spec still running."""
    from tests.test_reliability import gridworld, to_yaml

    path = tmp_path_factory.mktemp("batch_grid") / "grid_30.yaml"
    path.write_text(to_yaml(gridworld(30, 0.1, 6, 1)))
    return path


def test_a_worker_killed_from_outside_fails_its_spec_only(grid):
    from tests.test_reliability import assert_no_orphans, run_and_strike

    def kill_the_first(process, workers):
        os.kill(workers[0], signal.SIGKILL)  # the oldest: the first grid's

    code, out, err, workers = run_and_strike(
        ["check", "-q", "--jobs", "2", str(grid), f"{SHOWN}/copy.yaml", str(grid)],
        kill_the_first)
    killed, copied, other = out.splitlines()
    assert killed == (f"{grid}: error: its worker process was killed by SIGKILL "
                      "(killed, or out of memory)")
    assert copied == expected_line("copy.yaml")
    assert other.startswith(f"{grid}: ") and ": error:" not in other  # ran to its verdict
    assert code == 3 and "Traceback" not in err
    assert_no_orphans(workers)


def test_ctrl_c_stops_a_batch_without_orphans(grid):
    from tests.test_reliability import assert_no_orphans, run_and_strike

    code, out, err, workers = run_and_strike(
        ["check", "--jobs", "2", str(grid), str(grid), str(grid)],
        lambda process, workers: os.killpg(process.pid, signal.SIGINT))
    assert code == 130 and "interrupted" in err and "Traceback" not in err
    assert_no_orphans(workers)
