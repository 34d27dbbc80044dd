"""The singleton fast path: detection, and the corner cases of DESIGN section 3.

Each corner spec is decided three ways: by the decomposition (1 and 2 jobs),
by the general fixpoint, and by the verdict worked out by hand below.
"""

from __future__ import annotations

import pytest

import gr1split

pytestmark = pytest.mark.usefixtures("eager_pool")

HEADER = "env_vars: {x: bool}\nsys_vars: {y: bool}\n"

CORNERS = {
    # The goal state cannot be revisited, so the chain fails; the environment
    # is stuck at !x forever, so the blocking game wins from the initial states.
    "only the blocking game wins": (
        HEADER + 'env_init: "!x"\nenv_safety: "!x -> !x\'"\nenv_prog: ["x"]\n'
        'sys_safety: "!y\'"\nsys_prog: ["x & y"]\n',
        {"forall-exists": True, "all": True},
    ),
    # n = 1: the system must *return* to the goal, which y' = FALSE forbids.
    "n = 1 without return": (
        'env_vars: {}\nsys_vars: {y: bool}\nsys_init: "y"\nsys_safety: "!y\'"\n'
        'sys_prog: ["y"]\n',
        {"forall-exists": False, "all": False},
    ),
    "n = 1 with return": (
        'env_vars: {}\nsys_vars: {y: bool}\nsys_safety: "y -> !y\'"\nsys_prog: ["y"]\n',
        {"forall-exists": True, "all": True},
    ),
    # The same goal twice is one goal.
    "repeated goals, no assumptions": (
        HEADER + 'sys_safety: "y\' <-> !y"\nsys_prog: ["x & y", "!x & !y", "x & y"]\n',
        {"forall-exists": False, "all": False},
    ),
    "repeated goals, reachable": (
        HEADER + 'sys_prog: ["y & x", "!y & x", "x & y"]\nenv_prog: ["x"]\n',
        {"forall-exists": True, "all": True},
    ),
    # From x the environment has no legal move (the system wins there); from
    # !x it can stay at !x forever while the goal needs y, which never holds.
    "environment deadlock, initially stuck": (
        HEADER + 'env_init: "x"\nenv_safety: "!x"\nsys_safety: "!y\'"\nsys_init: "!y"\n'
        'sys_prog: ["x & y"]\n',
        {"forall-exists": True, "all": True},
    ),
    "environment deadlock, free start": (
        HEADER + 'env_safety: "!x"\nsys_safety: "!y\'"\nsys_prog: ["x & y"]\n',
        {"forall-exists": False, "all": False},
    ),
}


@pytest.mark.parametrize("name", list(CORNERS))
@pytest.mark.parametrize("init", ["forall-exists", "all"])
@pytest.mark.parametrize("jobs", [1, 2])
def test_corner(name, init, jobs):
    text, expected = CORNERS[name]
    spec = gr1split.parse_spec(text, "yaml", f"{name}.yaml")
    decomposed = gr1split.check(spec, method="decompose", init=init, jobs=jobs)
    monolithic = gr1split.check(spec, method="monolithic", init=init)
    assert decomposed.method == "decompose"
    assert decomposed.realizable == monolithic.realizable == expected[init]


def test_blocking_game_runs_only_when_the_chain_fails():
    text, _ = CORNERS["only the blocking game wins"]
    result = gr1split.check(gr1split.parse_spec(text, "yaml", "b.yaml"), jobs=1)
    assert [g["game"] for g in result.games] == ["chain 1", "blocking"]
    realizable = gr1split.check(
        gr1split.parse_spec(CORNERS["n = 1 with return"][0], "yaml", "r.yaml"), jobs=1
    )
    assert [g["game"] for g in realizable.games] == ["chain 1"]


def test_detection_counts_states_and_merges_repeats():
    text = (
        'env_vars: {n: "0..2"}\nsys_vars: {y: bool}\n'
        'sys_prog: ["n = 1 & y", "n >= 1", "y & n = 1", "n = 7", "y\' ^ y"]\n'
    )
    result = gr1split.check(gr1split.parse_spec(text, "yaml", "d.yaml"), method="auto")
    goals = {g["index"]: g for g in result.to_json()["guarantees"]}
    assert goals[1]["singleton"] and goals[1]["states"] == 1
    assert not goals[2]["singleton"] and goals[2]["states"] == 4
    assert goals[3]["singleton"] and goals[3]["same_as"] == 1
    assert goals[4]["states"] == 0  # outside the domain: no state at all
    assert goals[5]["states"] is None  # a transition goal
    assert result.method == "monolithic"
    assert any("not decomposable" in note for note in result.notes)


def test_decompose_json_reports_games():
    spec = gr1split.parse_spec(CORNERS["repeated goals, reachable"][0], "yaml", "g.yaml")
    data = gr1split.check(spec, method="decompose", jobs=2).to_json()
    assert data["method"] == "decompose" and data["games"] == 2 and data["workers"] == 2
    for game in data["game_results"]:
        assert game["seconds"] >= 0 and game["iterations"] > 0


def test_decompose_refuses_non_singleton(run_cli, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text('env_vars: {}\nsys_vars: {y: bool, z: bool}\nsys_prog: ["y"]\n')
    code, _, stderr = run_cli("check", "--method", "decompose", str(path))
    assert code == 2
    assert f"{path}:3:" in stderr and "not a singleton" in stderr and "2 states" in stderr


def test_small_games_stay_in_process(monkeypatch):
    from gr1split.run import pool

    monkeypatch.setattr(pool, "SERIAL_BUDGET_SECONDS", 60.0)
    spec = gr1split.parse_spec(CORNERS["repeated goals, reachable"][0], "yaml", "g.yaml")
    assert gr1split.check(spec, method="decompose", jobs=2).workers == 1
