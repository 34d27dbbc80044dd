"""The counter-strategy check (DESIGN section 9) on hand-written specs and automata,
and the ``counter`` / ``verify --counter`` commands."""

from __future__ import annotations

import json

import pytest

import gr1split
from gr1split.errors import SpecError
from gr1split.output.verify import read_strategy
from gr1split.output.verify_counter import load_counter, read_counter, verify_counter

B = "bool"
F, T = False, True


def spec_of(tmp_path, text: str, name: str = "spec.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return gr1split.load_spec(str(path))


def counter(env_vars, sys_vars, initial_input, initial, nodes) -> dict:
    """Nodes given as (state, input, next)."""
    return {
        "format": "gr1split-counterstrategy", "version": 1,
        "env_vars": env_vars, "sys_vars": sys_vars,
        "initial_input": initial_input, "initial": initial,
        "nodes": [{"id": k, "state": s, "input": x, "memory": {"guarantee": 0},
                   "next": nxt} for k, (s, x, nxt) in enumerate(nodes)],
    }


def assert_fails(verdict, failed: str, *words: str):
    assert not verdict.ok
    assert verdict.failed == failed, verdict.problem
    for word in words:
        assert word in verdict.problem, verdict.problem


# The system may raise y only when the input is low; the environment must
# raise x infinitely often and wins by raising it always.
BLOCKED = """
env_vars: {x: bool}
sys_vars: {y: bool}
env_init: "!x"
sys_safety: ["y' -> !x'"]
env_prog: ["x"]
sys_prog: ["y"]
"""


def blocked_counter(second_input: bool = True) -> dict:
    """x0 = false; y0 free; then the environment plays x' = second_input forever."""
    nodes = [
        ({"x": F, "y": F}, {"x": T}, [2]),
        ({"x": F, "y": T}, {"x": T}, [2]),
        ({"x": T, "y": F}, {"x": second_input}, [2]),
    ]
    return counter({"x": B}, {"y": B}, {"x": F}, [0, 1], nodes)


@pytest.fixture
def blocked(tmp_path):
    return spec_of(tmp_path, BLOCKED)


def test_correct_counter_strategy_passes(blocked):
    verdict = verify_counter(blocked, blocked_counter())
    assert verdict.ok and verdict.problem is None
    assert (verdict.nodes, verdict.reachable) == (3, 3)


def test_a_cycle_where_the_guarantee_holds_is_caught(blocked):
    data = blocked_counter()
    # The environment now lowers x at node 2: the system may raise y there.
    data["nodes"][2]["input"] = {"x": F}
    data["nodes"].append({"id": 3, "state": {"x": F, "y": T}, "input": {"x": T},
                          "memory": {}, "next": [2]})
    data["nodes"].append({"id": 4, "state": {"x": F, "y": F}, "input": {"x": T},
                          "memory": {}, "next": [2]})
    data["nodes"][2]["next"] = [4, 3]
    assert_fails(verify_counter(blocked, data), "liveness", "every guarantee holds", "cycle")


def test_an_environment_that_breaks_its_assumption_is_caught(tmp_path):
    spec = spec_of(tmp_path, BLOCKED.replace('sys_prog: ["y"]', 'sys_prog: ["FALSE"]'))
    data = blocked_counter()
    data["nodes"][2]["input"] = {"x": F}
    data["nodes"].append({"id": 3, "state": {"x": F, "y": T}, "input": {"x": F},
                          "memory": {}, "next": [4, 3]})
    data["nodes"].append({"id": 4, "state": {"x": F, "y": F}, "input": {"x": F},
                          "memory": {}, "next": [4, 3]})
    data["nodes"][2]["next"] = [4, 3]
    assert_fails(verify_counter(spec, data), "liveness", "assumption", "\"x\"", "fails all along")


def test_a_missing_answer_is_caught(blocked):
    data = blocked_counter()
    data["nodes"][0]["next"] = []
    # after x' = true the answer y' = false is legal: it needs a successor
    assert_fails(verify_counter(blocked, data), "answers", "node 0", "y'=false",
                 "has no successor")


def test_a_forbidden_answer_is_caught(blocked):
    data = blocked_counter()
    data["nodes"].append({"id": 3, "state": {"x": T, "y": T}, "input": {"x": T},
                          "memory": {}, "next": [2]})
    data["nodes"][2]["next"] = [2, 3]
    assert_fails(verify_counter(blocked, data), "answers", "node 3", "forbids")


def test_two_successors_for_one_answer_are_caught(blocked):
    data = blocked_counter()
    data["nodes"].append({"id": 3, "state": {"x": T, "y": F}, "input": {"x": T},
                          "memory": {}, "next": [3]})
    data["nodes"][2]["next"] = [2, 3]
    assert_fails(verify_counter(blocked, data), "answers", "two successors", "nodes 2 and 3")


def test_a_successor_with_another_input_is_caught(blocked):
    data = blocked_counter()
    data["nodes"][0]["next"] = [1]
    assert_fails(verify_counter(blocked, data), "answers", "node 0", "another input")


def test_an_illegal_input_is_caught(tmp_path):
    spec = spec_of(tmp_path, BLOCKED.replace('sys_safety:', 'env_safety: ["x -> x\'"]\n'
                                             'sys_safety:'))
    assert verify_counter(spec, blocked_counter()).ok
    data = blocked_counter()
    data["nodes"][2]["input"] = {"x": F}
    assert_fails(verify_counter(spec, data), "inputs", "node 2", "x'=false", "env_safety")


def test_initial_conditions_are_checked(blocked):
    data = blocked_counter()
    data["initial"] = [0]
    assert_fails(verify_counter(blocked, data), "init", "y=true", "no initial node")
    data = blocked_counter()
    data["initial_input"] = {"x": T}
    assert_fails(verify_counter(blocked, data), "init", "x=true", "env_init")
    data = blocked_counter()
    data["initial"] = [0, 1, 2]
    assert_fails(verify_counter(blocked, data), "init", "node 2", "env_init")
    # --init all: one initial state allowed by both conditions is enough
    data = blocked_counter()
    data["initial"] = [1]
    assert verify_counter(blocked, data, init="all").ok
    data["initial"] = []
    assert_fails(verify_counter(blocked, data, init="all"), "init", "no initial node")


def test_a_stuck_system_is_a_win_for_the_environment(tmp_path):
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["x' -> FALSE"]
sys_prog: ["y"]
""")
    data = counter({"x": B}, {"y": B}, {"x": F}, [0, 1],
                   [({"x": F, "y": F}, {"x": T}, []), ({"x": F, "y": T}, {"x": T}, [])])
    assert verify_counter(spec, data).ok
    data["nodes"][0]["input"] = {"x": F}  # now the system has answers: none listed
    assert_fails(verify_counter(spec, data), "answers", "node 0", "has no successor")


def test_schema_problems_are_input_errors(blocked, tmp_path):
    data = blocked_counter()
    data["format"] = "gr1split-strategy"
    with pytest.raises(SpecError, match="expected \"gr1split-counterstrategy\""):
        verify_counter(blocked, data)
    data = blocked_counter()
    del data["initial_input"]
    with pytest.raises(SpecError, match="missing key 'initial_input'"):
        verify_counter(blocked, data)
    data = blocked_counter()
    data["nodes"][1]["input"] = {"x": 3}
    with pytest.raises(SpecError, match="node 1: input: x = 3 is not true or false"):
        verify_counter(blocked, data)
    data = blocked_counter()
    data["nodes"][1]["memory"] = 0
    with pytest.raises(SpecError, match="\"memory\" must be an object"):
        verify_counter(blocked, data)
    path = tmp_path / "c.json"
    path.write_text("{")
    with pytest.raises(SpecError, match="JSON syntax"):
        load_counter(str(path), blocked)


def test_a_counter_file_read_and_checked_is_verified_as_it_is(blocked, tmp_path):
    path = tmp_path / "c.json"
    path.write_text(json.dumps(blocked_counter()))
    checked = read_counter(str(path), blocked)
    assert checked.spec is blocked
    assert verify_counter(blocked, checked).ok
    path.write_text(json.dumps(blocked_counter(second_input=False)))
    assert not verify_counter(blocked, read_counter(str(path), blocked)).ok
    # A counter-strategy file is not a strategy file, nor the reverse.
    with pytest.raises(SpecError, match="expected \"gr1split-strategy\""):
        read_strategy(str(path), blocked)
    with pytest.raises(ValueError, match="another spec or schema"):
        verify_counter(blocked, read_counter(str(path)))


# ------------------------------------------------------------------ the CLI


def test_cli_counter_writes_a_file_that_verifies(run_cli, tmp_path):
    (tmp_path / "spec.yaml").write_text(BLOCKED)
    spec, out = str(tmp_path / "spec.yaml"), tmp_path / "c.json"
    code, stdout, err = run_cli("counter", "-q", spec, "-o", str(out))
    assert code == 0, err
    data = json.loads(out.read_text())
    assert data["format"] == "gr1split-counterstrategy" and data["version"] == 1
    assert data["initial_input"] == {"x": False}
    assert [data["nodes"][k]["state"] for k in data["initial"]] == [
        {"x": False, "y": False}, {"x": False, "y": True}]
    assert all(node["input"] == {"x": True} for node in data["nodes"])
    assert set(data["nodes"][0]["memory"]) == {"guarantee", "assumption", "ring"}
    code, stdout, err = run_cli("verify", "--counter", spec, str(out))
    assert (code, stdout) == (0, "ok\n"), err
    # the counter-strategy is no strategy, and the other way round
    code, _, err = run_cli("verify", spec, str(out))
    assert code == 2 and "gr1split-strategy" in err
    # a node the file breaks is named by its line (the writer's: one node a line)
    lines = out.read_text().splitlines()
    number = next(k for k, line in enumerate(lines, 1) if line.startswith('{"id": 1,'))
    lines[number - 1] = lines[number - 1].replace('"memory": {', '"memory": 0, "x": {')
    out.write_text("\n".join(lines) + "\n")
    code, _, err = run_cli("verify", "--counter", spec, str(out))
    assert code == 2 and f"{out}:{number}:1: " in err and '"memory" must be an object' in err, err
    for init in ("forall-exists", "all"):
        code, _, err = run_cli("counter", "-q", "--init", init, spec, "--format", "dot")
        assert code == 0, err


def test_cli_counter_on_a_realizable_spec_writes_nothing(run_cli, tmp_path):
    (tmp_path / "spec.yaml").write_text(BLOCKED.replace("y' -> !x'", "TRUE"))
    out = tmp_path / "c.json"
    code, stdout, err = run_cli("counter", str(tmp_path / "spec.yaml"), "-o", str(out))
    assert code == 1 and "realizable, no counter-strategy written" in err
    assert not out.exists() and stdout == ""


def test_cli_counter_bad_input_is_exit_2(run_cli, tmp_path):
    (tmp_path / "spec.yaml").write_text(BLOCKED.replace("y' -> !x'", "z'"))
    out = tmp_path / "c.json"
    code, _, err = run_cli("counter", str(tmp_path / "spec.yaml"), "-o", str(out))
    assert code == 2 and "unknown name 'z'" in err and not out.exists()


def test_cli_verify_counter_names_the_first_violation(run_cli, tmp_path):
    (tmp_path / "spec.yaml").write_text(BLOCKED)
    data = blocked_counter()
    data["nodes"][0]["next"] = []
    (tmp_path / "c.json").write_text(json.dumps(data))
    code, stdout, _ = run_cli("verify", "--counter", str(tmp_path / "spec.yaml"),
                              str(tmp_path / "c.json"))
    assert code == 1
    assert stdout.startswith("violation: node 0 (x=false, y=false) plays x'=true")


def test_cli_counter_is_the_same_for_any_backend_and_variable_order(run_cli, tmp_path):
    """Moves are chosen in value order, never by BDD order: the same bytes each way."""
    from tests.conftest import SPECS

    spec = str(SPECS / "unrealizable" / "grid_5x5_n2_walled.yaml")
    texts = set()
    for more in (["--bdd", "cudd", "--reorder", "never"], ["--bdd", "cudd", "--reorder", "always"],
                 ["--bdd", "autoref"]):
        out = tmp_path / "c.json"
        code, _, err = run_cli("counter", "-q", *more, spec, "-o", str(out))
        assert code == 0, err
        texts.add(out.read_text())
    assert len(texts) == 1
