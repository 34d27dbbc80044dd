"""Vacuity warnings (gr1split/game/vacuity.py) fire exactly where they should.

Three routes: hand-built specs, one a kind, each raising exactly its
warnings; random specs, whose warnings must equal those computed by brute
force on the explicit game (tests/explicit.py, sharing no code with
gr1split); and the conformance suite's realizable specs, which raise none but
the flaws listed in :data:`FLAWED` with the reason.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings

import gr1split
from gr1split.game import vacuity
from tests.conftest import CONFORMANCE, conformance_rows
from tests.explicit import Arena, domain_values, solve
from tests.randspec import specs

BOOLS = "env_vars: {e: bool}\nsys_vars: {s: bool}\n"

# spec text -> the warnings (kind, section, index) it must raise, both init modes
# unless the key names one.
BUILT = {
    "env_init_empty": (BOOLS + "env_init: ['e & !e']\nsys_prog: ['s']\n",
                       {("env_init_empty", None, None)}),
    # θe ∧ θs is empty: unrealizable under forall-exists, vacuous under --init all.
    "no_initial_state": (BOOLS + "env_init: ['!e']\nsys_init: ['e']\n", set()),
    # With s and e both on the environment has no input; the system cannot force it.
    "env_deadlock": (BOOLS + "env_safety: ['!(s & e)']\nsys_prog: ['s']\n",
                     {("env_deadlock", None, None)}),
    "assumption_false": (BOOLS + "env_prog: ['e & !e']\nsys_prog: ['s']\n",
                         {("assumption_false", "env_prog", 0)}),
    "guarantee_true": (BOOLS + "sys_safety: ['s | !s', \"s' <-> e'\"]\nsys_prog: ['e | !e']\n",
                       {("guarantee_true", "sys_safety", 0), ("guarantee_true", "sys_prog", 0)}),
    "guarantee_false": (BOOLS + "sys_prog: ['s & !s', 'TRUE']\n",
                        {("guarantee_false", "sys_prog", 0)}),
    # The robot is to be at 1 infinitely often, and may sit on the agent's only
    # goal cell (1) when it is there first, which keeps the agent from it.
    "not_well_separated": (
        "env_vars: {a: '0..1'}\nsys_vars: {r: '0..1'}\n"
        "env_init: ['a = 0']\nsys_init: ['r = 1']\n"
        "env_safety: [\"r = 1 -> a' = 0\"]\nenv_prog: ['a = 1']\nsys_prog: ['r = a']\n",
        {("not_well_separated", None, None)}),
}


def test_every_kind_has_a_built_spec():
    assert sorted(BUILT) == sorted(vacuity.KINDS)


def kinds(spec, init: str) -> set[tuple]:
    result = gr1split.check(spec, init=init, method="monolithic", jobs=1)
    return {(w.kind, w.section, w.index) for w in result.warnings}


@pytest.mark.parametrize("name", sorted(BUILT))
def test_built_specs_raise_exactly_their_warnings(name):
    text, expected = BUILT[name]
    spec = gr1split.parse_spec(text, "yaml", f"{name}.yaml")
    assert kinds(spec, "forall-exists") == expected
    if name == "no_initial_state":
        expected = expected | {("no_initial_state", None, None)}
    assert kinds(spec, "all") == expected


def test_not_well_separated_needs_the_blocking_move():
    # Without the environment's rule the robot cannot block: no warning.
    text = BUILT["not_well_separated"][0].replace("env_safety: [\"r = 1 -> a' = 0\"]\n", "")
    spec = gr1split.parse_spec(text, "yaml", "separated.yaml")
    assert gr1split.check(spec).realizable
    assert kinds(spec, "forall-exists") == set()


@pytest.mark.parametrize(("goal", "sys_safety"), [
    ("r = 1 & a = 1", "[]"),
    # The goal state deadlocks the system: the chain fails, and the decomposed
    # solver's blocking game decides (its answer is reused).
    ("r = 0 & a = 1", "['!(a = 1 & r = 0)']"),
], ids=["chain holds", "chain fails"])
def test_decomposed_and_monolithic_agree_on_well_separation(goal, sys_safety):
    text = (BUILT["not_well_separated"][0].replace("r = a", goal)
            + f"sys_safety: {sys_safety}\n")
    spec = gr1split.parse_spec(text, "yaml", "blocking.yaml")
    expected = {("not_well_separated", None, None)}
    for method in ("decompose", "monolithic"):
        result = gr1split.check(spec, method=method, jobs=1)
        assert result.realizable and result.method == method
        assert {(w.kind, w.section, w.index) for w in result.warnings} == expected
        chain_fails = any("chain fails" in note for note in result.notes)
        assert chain_fails == (method == "decompose" and sys_safety != "[]")


def test_cli_prints_and_lists_warnings(tmp_path, run_cli):
    path = tmp_path / "deadlock.yaml"
    path.write_text(BUILT["env_deadlock"][0])
    status, out, err = run_cli("check", "--json", str(path))
    assert status == 0
    assert f"{path}:3:" in err and "warning: the environment has no legal input" in err
    warnings = json.loads(out)["warnings"]
    assert [w["kind"] for w in warnings] == ["env_deadlock"]
    assert warnings[0]["where"].startswith(f"{path}:3:")
    status, out, err = run_cli("check", "--json", "--no-vacuity", str(path))
    assert json.loads(out)["warnings"] == [] and "warning" not in err
    status, _, err = run_cli("synth", str(path), "-o", str(tmp_path / "s.json"))
    assert status == 0 and "warning: the environment has no legal input" in err


# ------------------------------------------------ against brute force


def expected_warnings(random_spec, init: str, realizable: bool) -> set[tuple]:
    """The module's warnings, computed on the explicit game."""
    game = random_spec.game
    arena = Arena(game)
    trees = random_spec.trees
    found = set()
    env_names = list(game.env_vars)
    inputs = [dict(zip(env_names, values)) for values in
              itertools.product(*(domain_values(d) for d in game.env_vars.values()))]
    initial = [k for k, cur in enumerate(arena.dicts)
               if game.env_init(cur) and game.sys_init(cur)]
    if not any(game.env_init(x) for x in inputs):
        found.add(("env_init_empty", None, None))
    elif init == "all" and not initial:
        found.add(("no_initial_state", None, None))
    # env deadlock: breadth-first over moves legal for both players
    seen, frontier = set(initial), list(initial)
    while frontier:
        k = frontier.pop()
        for ys in arena.moves[k]:
            for t in range(len(arena.states)):
                if ys >> t & 1 and t not in seen:
                    seen.add(t)
                    frontier.append(t)
    if any(not arena.moves[k] for k in seen):
        found.add(("env_deadlock", None, None))
    pairs = list(itertools.product(arena.dicts, repeat=2))
    from tests.randspec import evaluator

    for index, tree in enumerate(trees["env_prog"]):
        phi = evaluator(tree)
        if not any(phi(c, n) for c, n in pairs):
            found.add(("assumption_false", "env_prog", index))
    for section in ("sys_init", "sys_safety", "sys_prog"):
        for index, tree in enumerate(trees[section]):
            holds = evaluator(tree)
            values = ([holds(c, c) for c in arena.dicts] if section == "sys_init"
                      else [holds(c, n) for c, n in pairs])
            if not any(values):
                found.add(("guarantee_false", section, index))
            elif all(values) and random_spec.spec[section][index] != "TRUE":
                found.add(("guarantee_true", section, index))
    implied = {"env_init_empty", "no_initial_state", "assumption_false"}
    if realizable and not {kind for kind, _, _ in found} & implied:
        blocking = Arena(replace(game, sys_prog=[lambda c, n: False]))
        if blocking.realizable(blocking.winning(), init):
            found.add(("not_well_separated", None, None))
    return found


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs())
def test_random_specs_warn_as_brute_force_says(random_spec):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, init=init, method="monolithic", jobs=1)
        got = {(w.kind, w.section, w.index) for w in result.warnings}
        assert got == expected_warnings(random_spec, init, result.realizable), init


@pytest.mark.usefixtures("eager_pool")
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(specs(singleton_goals=True))
def test_decomposed_in_the_pool_warns_as_brute_force_says(random_spec):
    """With 2 jobs the pool plays the blocking game beside the chain for the vacuity test."""
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    _, verdicts = solve(random_spec.game)
    for init in ("forall-exists", "all"):
        result = gr1split.check(spec, init=init, method="decompose", jobs=2)
        assert result.realizable == verdicts[init], init
        got = {(w.kind, w.section, w.index) for w in result.warnings}
        assert got == expected_warnings(random_spec, init, result.realizable), init


# ------------------------------------------------ the conformance suite

# Realizable conformance specs that do have a flaw the warnings name: (file,
# init) -> (the kinds raised, why).
FLAWED = {
    "gr1c/counter3.yaml": ({"guarantee_true"},
                           "sys_safety 'y = 1 -> y' in {0, 1, 2}' holds for every y' in 0..2"),
    "gr1c/tests_trivial_mustblock.yaml": (
        {"guarantee_false", "not_well_separated"},
        "sys_prog is FALSE: the system wins only by blocking (that is the test)"),
    "slugs/error_resilience_exampleA.structuredslugs": (
        {"env_deadlock"},
        "env_trans 'ready | !moveit' leaves no input once the system sets moveit "
        "while ready is off"),
    "slugs/fastslow_ICRA.structuredslugs": (
        {"not_well_separated"},
        "the robot can keep the environment from its liveness; the spec with "
        "sys_prog FALSE is realizable too"),
    "probes/p2_sysinit_false.structuredslugs": (
        {"guarantee_false", "no_initial_state"},
        "sys_init FALSE, the probe of a vacuous --init all"),
    "probes/p3_envinit_false.structuredslugs": (
        {"env_init_empty", "guarantee_false"}, "env_init FALSE, the probe of it"),
    "probes/p4_env_deadlock.structuredslugs": (
        {"env_deadlock", "guarantee_false", "not_well_separated"},
        "env_trans FALSE, the probe of an environment deadlock"),
    "probes/p5_env_deadlock_later.structuredslugs": (
        {"env_deadlock", "guarantee_false", "not_well_separated"},
        "an environment deadlock after one step, the probe of it"),
    "probes/p8_range_enforcement.structuredslugs": (
        {"guarantee_true"}, "sys_trans n' != 3 with n in 0..2, the range probe"),
}

ROWS = ([r for r in conformance_rows() if r[2] == "realizable"]
        if CONFORMANCE.is_dir() else [])


@pytest.mark.conformance
@pytest.mark.parametrize(("name", "init", "verdict"), ROWS,
                         ids=[f"{r[0]}[{r[1]}]" for r in ROWS])
def test_conformance_realizable_specs_raise_only_their_flaws(name, init, verdict):
    spec = gr1split.load_spec(CONFORMANCE / name)
    result = gr1split.check(spec, init=init, jobs=1)
    assert result.realizable
    expected = FLAWED.get(name, (set(), ""))[0]
    assert {w.kind for w in result.warnings} == expected
