"""The command line: exit status, what goes to stdout and stderr, help, version, stdin."""

from __future__ import annotations

import gc
import json
import re
import subprocess
import sys

import pytest

import gr1split
from gr1split.cli import main
from tests.conftest import SPECS

# y alternates, so it is true infinitely often whatever x does.
REALIZABLE = """\
env_vars:
  x: bool
sys_vars:
  y: bool
  n: "0..3"
sys_safety: ["y' <-> !y", "n' = n | n' = n + 1"]
sys_prog: ["y"]
"""
# y must copy x, and the environment may keep x false.
UNREALIZABLE = """\
env_vars:
  x: bool
sys_vars:
  y: bool
sys_safety: ["y' <-> x'"]
sys_prog: ["y"]
"""
REALIZABLE_SLUGS = """\
[INPUT]
x
[OUTPUT]
y
[SYS_TRANS]
y' <-> !y
[SYS_LIVENESS]
y
"""
# Singleton guarantees (each fixes x, y and n): the decomposed solver takes it.
SINGLETON = """\
env_vars:
  x: bool
sys_vars:
  y: bool
  n: "0..3"
sys_safety: ["y' -> n' != 1"]
sys_prog: ["y & n = 3 & x", "!y & n = 0 & !x"]
env_prog: ["x", "!x"]
"""

COMMANDS = sorted(main.commands)


@pytest.fixture
def spec(tmp_path):
    def write(text: str, name: str = "spec.yaml") -> str:
        path = tmp_path / name
        path.write_text(text)
        return str(path)

    return write


def test_version(run_cli):
    code, out, _ = run_cli("--version")
    assert code == 0
    assert out.strip() == f"gr1split, version {gr1split.__version__}"


@pytest.mark.parametrize("args", [[], *[[c] for c in COMMANDS]], ids=["gr1split", *COMMANDS])
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_help_on_every_command(run_cli, args, flag):
    code, out, err = run_cli(*args, flag)
    assert code == 0, err
    assert out.startswith("Usage: ")
    assert "Example" in out


def test_check_is_a_command():
    assert "check" in COMMANDS


@pytest.mark.parametrize(("text", "code", "verdict"), [
    (REALIZABLE, 0, "realizable"),
    (UNREALIZABLE, 1, "unrealizable"),
])
def test_exit_status_and_one_line(run_cli, spec, text, code, verdict):
    status, out, _ = run_cli("check", spec(text))
    assert status == code
    assert out == verdict + "\n"


@pytest.mark.parametrize("method", ["auto", "monolithic", "decompose"])
def test_methods_agree(run_cli, spec, method):
    status, out, _ = run_cli("check", "--method", method, "-j", "1", spec(SINGLETON))
    assert (status, out) == (0, "realizable\n")


def test_slugs_file(run_cli, spec):
    status, out, _ = run_cli("check", spec(REALIZABLE_SLUGS, "spec.structuredslugs"))
    assert (status, out) == (0, "realizable\n")


@pytest.mark.parametrize(("text", "realizable"), [(REALIZABLE, True), (UNREALIZABLE, False)])
def test_json(run_cli, spec, text, realizable):
    status, out, _ = run_cli("check", "--json", spec(text))
    assert status == (0 if realizable else 1)
    assert out.count("\n") == 1 and out.endswith("\n")
    result = json.loads(out)
    assert isinstance(result, dict)
    assert {"realizable", "method", "seconds", "variables", "bdd_nodes"} <= set(result)
    assert result["realizable"] is realizable
    assert result["method"] in ("monolithic", "decompose")
    assert isinstance(result["seconds"], float) and result["seconds"] >= 0
    assert isinstance(result["bdd_nodes"], int)


def test_json_variables(run_cli, spec):
    _, out, _ = run_cli("check", "--json", spec(REALIZABLE))
    assert json.loads(out)["variables"] == {"x": "bool", "y": "bool", "n": [0, 3]}


def test_json_decomposed(run_cli, spec):
    _, out, _ = run_cli("check", "--json", "-j", "1", spec(SINGLETON))
    assert json.loads(out)["method"] == "decompose"


@pytest.mark.parametrize("text", [REALIZABLE, UNREALIZABLE, SINGLETON])
def test_quiet_leaves_stderr_empty(run_cli, spec, text):
    _, out, err = run_cli("check", "-q", spec(text))
    assert err == ""
    assert out in ("realizable\n", "unrealizable\n")


def test_quiet_silences_warnings(run_cli, spec):
    _, out, err = run_cli("check", "-q", spec(REALIZABLE.replace('"y"]', '"y", "n = 9 | y"]')))
    assert (out, err) == ("realizable\n", "")


def test_progress_goes_to_stderr(run_cli, spec):
    _, out, err = run_cli("check", spec(REALIZABLE))
    assert out == "realizable\n"
    assert "realizable" in err


@pytest.mark.parametrize(("fmt", "text"), [("yaml", REALIZABLE), ("slugs", REALIZABLE_SLUGS)])
def test_stdin(run_cli, fmt, text):
    status, out, _ = run_cli("check", "--spec-format", fmt, "-", input=text)
    assert (status, out) == (0, "realizable\n")


def test_stdin_json(run_cli):
    status, out, _ = run_cli("check", "--json", "--spec-format", "yaml", "-", input=UNREALIZABLE)
    assert status == 1
    assert json.loads(out)["realizable"] is False


def test_spec_format_overrides_the_extension(run_cli, spec):
    status, out, _ = run_cli("check", "--spec-format", "slugs", spec(REALIZABLE_SLUGS, "s.txt"))
    assert (status, out) == (0, "realizable\n")


@pytest.mark.parametrize("args", [
    ["check"],
    ["check", "--method", "fastest", "x.yaml"],
    ["check", "--spec-format", "json", "x.yaml"],
    ["check", "--jobs", "0", "x.yaml"],
    ["no-such-command"],
])
def test_usage_errors_exit_2(run_cli, args):
    status, out, err = run_cli(*args)
    assert status == 2
    assert out == ""
    assert "Usage:" in err and "Traceback" not in err


def test_input_error_writes_nothing_to_stdout(run_cli, spec):
    status, out, err = run_cli("check", "--json", spec(REALIZABLE + "env_init: [zz]\n"))
    assert (status, out) == (2, "")
    assert ": error: unknown name 'zz'" in err


def test_a_check_loads_no_scratch_file_machinery():
    """Moving strategies between processes needs tempfile (bddio's DDDMP texts);
    a check never does, so its start-up must not pay for the import."""
    probe = ("import sys; from gr1split.cli import main\n"
             "try:\n"
             f"    main(['check', '-q', {str(SPECS / 'grid_5x5_n2.yaml')!r}])\n"
             "except SystemExit:\n"
             "    pass\n"
             "print('tempfile' in sys.modules, 'gr1split.outfile' in sys.modules)\n")
    shown = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                           check=True).stdout.split()
    assert shown[-2:] == ["False", "False"]


def test_verify_leaves_no_bdd_for_the_collector_to_free_in_the_wrong_order(run_cli, tmp_path,
                                                                            monkeypatch):
    """An exit's traceback (or its error's, as its context) held the command's frames, and
    with them a cycle through the controller's BDDs and their manager; collected, the
    manager went first, and dd said "Still N nodes referenced upon shutdown"."""
    path = tmp_path / "s.json"
    assert run_cli("synth", "-j", "1", str(SPECS / "grid_5x5_n2.yaml"), "--format", "bdd",
                   "-o", str(path))[0] == 0
    gc.collect()
    unraisable: list = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)
    # A dropped memory update (no state answers an input) exits 1 the same way.
    dropped = tmp_path / "dropped.json"
    dropped.write_text(re.sub(r'"memory_update": -?\d+', '"memory_update": "F"',
                              path.read_text()))
    # And a node that points forward exits 2 from inside the reader.
    forward = tmp_path / "forward.json"
    forward.write_text(re.sub(r'^"2": .*$', '"2": [0, "F", 99999999],', path.read_text(),
                              count=1, flags=re.M))
    codes = []
    for strategy in (path, dropped, forward):
        codes.append(run_cli("verify", str(SPECS / "grid_5x5_n2.yaml"), str(strategy))[0])
        gc.collect()
    assert codes == [0, 1, 2] and unraisable == []


@pytest.mark.parametrize(("args", "message"), [
    (["check", "--max-memory", "1K"], "the memory limit must be at least 16M"),
    (["check", "--max-memory", "lots"], "'lots' is not a size such as 512M or 4G"),
], ids=["too small", "not a size"])
def test_a_bad_memory_limit_is_a_usage_error(run_cli, args, message):
    code, out, err = run_cli(*args, str(SPECS / "grid_5x5_n2.yaml"))
    assert (code, out) == (2, "") and message in err, err


@pytest.mark.parametrize(("args", "message"), [
    (["check", "--explain"], "--explain takes one spec, not a batch"),
    (["synth", "--format", "bdd", "-o"], "a batch writes explicit strategies, not --format bdd"),
], ids=["explain", "symbolic synth"])
def test_what_a_batch_cannot_do_is_a_usage_error(run_cli, tmp_path, args, message):
    out_folder = tmp_path / "out"
    if args[-1] == "-o":
        args = [*args, str(out_folder)]
    code, out, err = run_cli(*args, str(SPECS))
    assert (code, out) == (2, "") and message in err, err
    assert not out_folder.exists()
