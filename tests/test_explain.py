"""``gr1split check --explain`` on specs built to fail in one known way, and the
conformance suite's unrealizable specs each with a verifying counter-strategy."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings

import gr1split
from gr1split.explain import counter_strategy, explain
from gr1split.output.counter_automaton import to_json
from gr1split.output.verify_counter import verify_counter
from tests.conftest import CONFORMANCE, SPECS, conformance_rows
from tests.explicit import Arena
from tests.randspec import specs

WALLED = SPECS / "unrealizable" / "grid_5x5_n2_walled.yaml"
# goal 1 (robot at (0, 0), walled in, while the agent is at (3, 4)): its line in the file
GOAL_1 = next(k for k, line in enumerate(WALLED.read_text().splitlines(), 1)
              if '"rx = 0 & ry = 0 & ax = 3 & ay = 4"' in line)


def explained(run_cli, spec, *more):
    code, stdout, err = run_cli("check", "-q", "--explain", "--json", *more, str(spec))
    assert code == 1, err
    lines = [line for line in err.splitlines() if line.startswith("explanation: ")]
    return json.loads(stdout)["explanation"], lines


def write(tmp_path, text: str):
    path = tmp_path / "spec.yaml"
    path.write_text(text)
    return path


@pytest.mark.usefixtures("eager_pool")
def test_walled_gridworld_names_the_link_and_the_walled_guarantee(run_cli):
    data, lines = explained(run_cli, WALLED, "--jobs", "1")
    # goal 1's robot cell (0, 0) is walled in: no link into it holds
    assert data["chain"]["holds"] is False
    link = data["chain"]["link"]
    assert (link["from"]["index"], link["to"]["index"]) == (1, 0)
    assert link["to"]["line"] == GOAL_1 and link["to"]["state"] == {"ax": 3, "ay": 4, "rx": 0,
                                                                "ry": 0}
    assert data["initial_input"] == {"ax": 4, "ay": 3}
    assert [k["guarantee"]["index"] for k in data["kept_false"]] == [0]
    assert data["deadlock"] is None
    assert "the link 2 -> 1" in lines[0] and f"{WALLED}:{GOAL_1}:" in lines[0]
    assert "keeps guarantee 1" in lines[1] and f"{WALLED}:{GOAL_1}:" in lines[1]
    # the same account with the games in the pool
    assert explained(run_cli, WALLED, "--jobs", "2") == (data, lines)
    assert explained(run_cli, WALLED, "--method", "monolithic")[0]["kept_false"] == (
        data["kept_false"])


def test_chain_holds_but_the_start_is_outside_w(run_cli, tmp_path):
    spec = write(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_init: "y"
sys_safety: ["y -> y'"]
env_prog: ["!x"]
sys_prog: ["!x & !y"]
""")
    data, lines = explained(run_cli, spec)
    assert data["chain"] == {"holds": True, "initial_outside_w": True}
    assert "the goal chain holds, but the initial condition lies outside" in lines[0]
    assert data["kept_false"][0]["guarantee"]["line"] == 7
    assert f"{spec}:7" in lines[1]


def test_monolithic_spec_names_the_guarantee_kept_false(run_cli, tmp_path):
    spec = write(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety:
  - "y' -> !x'"
env_prog: ["x"]
sys_prog:
  - "TRUE"
  - "y"
""")
    data, lines = explained(run_cli, spec)
    assert "chain" not in data
    assert data["initial_input"] == {"x": False}
    assert [k["guarantee"] for k in data["kept_false"]] == [
        {"section": "sys_prog", "index": 1, "line": 9, "formula": "y"}] * 2
    assert len(lines) == 1 and f"keeps guarantee 2 ({spec}:9: \"y\")" in lines[0]


def test_the_guarantee_kept_false_can_depend_on_the_systems_start(run_cli, tmp_path):
    # y never changes: from y = false only guarantee 1 (x | y) can be kept
    # false (by x = false forever), from y = true only guarantee 2 (x | !y).
    spec = write(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["y' <-> y"]
sys_prog: ["x | y", "x | !y"]
""")
    data, lines = explained(run_cli, spec)
    assert data["initial_input"] == {"x": False}
    assert [(k["state"], k["guarantee"]["index"]) for k in data["kept_false"]] == [
        ({"x": False, "y": False}, 0), ({"x": False, "y": True}, 1)]
    assert len(lines) == 1 and "which one depending on the system's values (x=false, " \
        "y=false: guarantee 1; x=false, y=true: guarantee 2)" in lines[0]


@pytest.mark.parametrize("init", ["forall-exists", "all"])
def test_a_deadlock_of_the_system_is_a_run_into_it(run_cli, tmp_path, init):
    # Every answer must equal the input and be 0: the input 1 leaves none.
    spec = write(tmp_path, """
env_vars: {x: "0..1"}
sys_vars: {y: "0..1"}
sys_safety: ["y' = x'", "y' = 0"]
sys_prog: ["y = 0"]
""")
    data, _ = explained(run_cli, spec, "--init", init)
    assert data["deadlock"] == {"steps": 1, "run": [{"state": {"x": 0, "y": 0},
                                                     "input": {"x": 1}}]}


def test_a_realizable_spec_has_no_explanation(run_cli, tmp_path):
    spec = write(tmp_path, "env_vars: {x: bool}\nsys_vars: {y: bool}\nsys_prog: [\"y\"]\n")
    code, stdout, err = run_cli("check", "--explain", "--json", str(spec))
    assert code == 0 and "explanation" not in json.loads(stdout) and "explanation" not in err


def test_no_initial_output_is_said(run_cli, tmp_path):
    spec = write(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_init: "x & y"
""")
    data, lines = explained(run_cli, spec)
    assert data["initial_input"] == {"x": False} and data["initial_states"] == []
    assert "no initial system value satisfies sys_init for the initial input x=false" in lines[0]


def deadlock_ranks(arena: Arena) -> list[int | None]:
    """Brute force, per state: the least number of steps in which the environment
    forces a stuck system from it (None: it cannot)."""
    rank: list[int | None] = [None] * len(arena.states)
    forced, steps = 0, 0
    while True:
        steps += 1
        grown = forced
        for k, moves in enumerate(arena.moves):
            if rank[k] is None and any(ys & ~forced == 0 for ys in moves):
                rank[k] = steps
                grown |= 1 << k
        if grown == forced:
            return rank
        forced = grown


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(max_env_vars=1))
def test_deadlock_runs_are_shortest_and_forced(random_spec):
    """With --init all, the run starts at the state of least rank; it is as long as
    the brute-force forcing rank and ends where the input leaves no answer."""
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    check = gr1split.check(spec, init="all")
    if check.realizable:
        return
    data = explain(spec, check, init="all").data
    if data["deadlock"] is None:
        return
    arena = Arena(random_spec.game)
    game = random_spec.game
    rank = deadlock_ranks(arena)
    best = min(rank[k] for k, d in enumerate(arena.dicts)
               if game.env_init(d) and game.sys_init(d) and rank[k] is not None)
    run = data["deadlock"]["run"]
    assert data["deadlock"]["steps"] == len(run) == best
    for step, after in zip(run, run[1:]):
        assert after["state"] == {**after["state"], **step["input"]}
    last = run[-1]
    k = arena.index[tuple(last["state"].values())]
    x = tuple(last["input"].values())
    assert arena.moves[k][arena.move_inputs[k].index(x)] == 0  # no legal answer


@pytest.mark.conformance
def test_conformance_unrealizable_specs_get_verifying_counter_strategies():
    checked = 0
    for name, init, verdict in conformance_rows():
        if verdict != "unrealizable":
            continue
        spec = gr1split.load_spec(str(CONFORMANCE / name))
        result = counter_strategy(spec, init=init)
        assert not result.realizable, name
        data = json.loads(to_json(result.automaton))
        verdict = verify_counter(spec, data, init=init)
        assert verdict.ok, (name, init, verdict.problem)
        checked += 1
    assert checked > 0
