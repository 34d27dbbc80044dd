"""Self-checks of the explicit reference solver and the random spec generator.

Hand-made games with known answers (the probes of
``/work/shared/conformance/probes`` translated by hand, and the example of
DESIGN section 3), then properties of the generator: the renderings exist and
agree with the trees, primes sit only where DESIGN allows them, both verdicts
occur, and the fixpoint agrees with DESIGN section 2's formula on state goals
and with the section 3 decomposition on singleton goals.
"""

from __future__ import annotations

import re
import time

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.explicit import (
    Arena,
    ExplicitGame,
    cpre,
    realizable,
    solve,
    state_dict,
    state_names,
    states,
    transition_table,
    winning_set,
)
from tests.randspec import (
    ARITH_OPS,
    BOOL_OPS,
    CMP_OPS,
    Arith,
    BinOp,
    BoolVar,
    Compare,
    Const,
    IntLit,
    IntVar,
    Not,
    RandomSpec,
    specs,
    to_structured_slugs,
    to_yaml,
    variables,
)

FE, ALL = "forall-exists", "all"


def verdicts(game: ExplicitGame) -> tuple[bool, bool]:
    return realizable(game, FE), realizable(game, ALL)


# ------------------------------------------------------ hand-made games

B = None  # a Boolean domain


def test_states_and_helpers():
    game = ExplicitGame(env_vars={"x": B, "n": (-1, 1)}, sys_vars={"y": B})
    assert state_names(game) == ["x", "n", "y"]
    all_states = states(game)
    assert len(all_states) == 12 and len(set(all_states)) == 12
    assert all_states[0] == (False, -1, False)
    assert state_dict(game, (True, 0, False)) == {"x": True, "n": 0, "y": False}


def test_p1_mealy_copy():
    # sys_safety y' <-> x': the system sees x' before choosing y'
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        sys_safety=lambda c, n: n["y"] == n["x"],
    )
    assert winning_set(game) == set(states(game))
    assert verdicts(game) == (True, True)


def test_p2_sys_init_false():
    game = ExplicitGame(env_vars={"x": B}, sys_vars={"y": B}, sys_init=lambda c: False)
    assert verdicts(game) == (False, True)


def test_p3_env_init_false():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_init=lambda c: False, sys_safety=lambda c, n: False,
    )
    assert winning_set(game) == set()
    assert verdicts(game) == (True, True)


def test_p4_env_deadlock():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_safety=lambda c, n: n["x"] and not n["x"],
        sys_safety=lambda c, n: n["y"] and not n["y"],
        sys_prog=[lambda c, n: False],
    )
    table = transition_table(game)
    assert all(moves == [] for moves in table.values())
    assert winning_set(game) == set(states(game))
    assert verdicts(game) == (True, True)


def test_p5_env_deadlock_later():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_init=lambda c: not c["x"],
        env_safety=lambda c, n: not c["x"] and n["x"],
        sys_prog=[lambda c, n: False],
    )
    assert winning_set(game) == set(states(game))
    assert verdicts(game) == (True, True)


def test_p6_sys_deadlock():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        sys_safety=lambda c, n: c["y"] and n["y"],
    )
    assert winning_set(game) == {(False, True), (True, True)}
    table = transition_table(game)
    assert table[(False, False)] == [((False,), []), ((True,), [])]
    assert verdicts(game) == (True, False)


def test_p7_sys_init_mentions_env():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        sys_init=lambda c: c["y"] == c["x"],
        sys_safety=lambda c, n: n["y"] == (not c["y"]),
    )
    assert verdicts(game) == (True, True)


def test_p8_range_enforcement():
    game = ExplicitGame(
        env_vars={"n": (0, 2)}, sys_vars={"y": B},
        sys_safety=lambda c, n: n["n"] != 3,
    )
    assert verdicts(game) == (True, True)


def test_p9_transition_goal():
    # env_prog x; sys_prog x & (y' <-> !y)
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_prog=[lambda c, n: c["x"]],
        sys_prog=[lambda c, n: c["x"] and n["y"] == (not c["y"])],
    )
    assert verdicts(game) == (True, True)


def test_transition_goals_need_the_transition():
    # []<> (x' != x) with x the env's: the env may keep x still...
    changes = lambda c, n: n["x"] != c["x"]  # noqa: E731
    game = ExplicitGame(env_vars={"x": B}, sys_vars={"y": B}, sys_prog=[changes])
    assert winning_set(game) == set()
    # ...unless it is assumed to change x infinitely often
    game.env_prog = [changes]
    assert winning_set(game) == set(states(game))
    # the system toggling its own y is a goal it can always meet
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        sys_prog=[lambda c, n: n["y"] != c["y"]],
    )
    assert verdicts(game) == (True, True)


def test_p10_unrealizable_goal():
    game = ExplicitGame(
        env_vars={"n": (0, 3)}, sys_vars={"y": (0, 3)},
        env_init=lambda c: c["n"] == 0,
        sys_safety=lambda c, n: n["y"] == n["n"],
        sys_prog=[lambda c, n: c["y"] == 3],
    )
    assert verdicts(game) == (False, False)
    # with the assumption []<> n = 3 it becomes realizable
    game.env_prog = [lambda c, n: c["n"] == 3]
    assert verdicts(game) == (True, True)


def test_p11_arith():
    game = ExplicitGame(
        env_vars={"c": (0, 7)}, sys_vars={"d": (2, 9)},
        env_init=lambda c: c["c"] == 0,
        env_safety=lambda c, n: (
            n["c"] == c["c"] + 1 or n["c"] == c["c"] or (c["c"] == 7 and n["c"] == 0)
        ),
        sys_safety=lambda c, n: n["d"] == n["c"] + 2,
        env_prog=[lambda c, n: c["c"] == 7],
        sys_prog=[lambda c, n: c["d"] == 9],
    )
    assert len(states(game)) == 64
    assert verdicts(game) == (True, True)


def test_p13_env_can_stall():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_init=lambda c: not c["x"],
        env_safety=lambda c, n: not c["x"],
        sys_prog=[lambda c, n: False],
    )
    # from x the env has no move (won by the system); from !x it can stay at !x
    assert winning_set(game) == {(True, False), (True, True)}
    assert verdicts(game) == (False, False)


def test_design_section_3_example():
    # env_prog e -> s; sys_prog !e & s, !e & !s; free moves: realizable
    game = ExplicitGame(
        env_vars={"e": B}, sys_vars={"s": B},
        env_prog=[lambda c, n: (not c["e"]) or c["s"]],
        sys_prog=[
            lambda c, n: not c["e"] and c["s"],
            lambda c, n: not c["e"] and not c["s"],
        ],
    )
    assert winning_set(game) == set(states(game))
    assert verdicts(game) == (True, True)
    # without the assumption the environment keeps e forever
    game.env_prog = []
    assert winning_set(game) == set()


def test_env_safety_must_not_read_next_sys_vars():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        env_safety=lambda c, n: n["y"],
    )
    with pytest.raises(ValueError, match="env_safety"):
        winning_set(game)


def test_cpre():
    game = ExplicitGame(
        env_vars={"x": B}, sys_vars={"y": B},
        sys_safety=lambda c, n: n["y"] == n["x"],
    )
    # the system can always copy x' into y'; it can never force x' = True
    assert cpre(game, {(False, False), (True, True)}) == set(states(game))
    assert cpre(game, {(True, True)}) == set()


# --------------------------------------------- generator and properties

# An independent reader of the generator's text: the formulas are fully
# parenthesised, so every binary operator comes with its own parentheses.
_TOKEN = re.compile(r"\s*(<->|->|!=|<=|>=|[()!&|^=<>+\-]|[A-Za-z_]\w*'?|\d+)")


def parse_back(text: str, decls: dict) -> object:
    tokens = _TOKEN.findall(text)
    assert "".join(tokens) == re.sub(r"\s+", "", text), text
    pos = 0

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def node():
        tok = take()
        if tok == "!":
            return Not(node())
        if tok == "(":
            left, op, right = node(), take(), node()
            assert take() == ")", text
            if op in BOOL_OPS:
                return BinOp(op, left, right)
            if op in CMP_OPS:
                return Compare(op, left, right)
            assert op in ARITH_OPS, text
            if op == "-" and left == IntLit(0):  # how a negative literal is written
                return IntLit(-right.value)
            return Arith(op, left, right)
        if tok in ("TRUE", "FALSE"):
            return Const(tok == "TRUE")
        if tok.isdigit():
            return IntLit(int(tok))
        name, primed = tok.rstrip("'"), tok.endswith("'")
        return (BoolVar if decls[name] is None else IntVar)(name, primed)

    result = node()
    assert pos == len(tokens), text
    return result


# what each section may read: (current vars, primed vars)
def allowed(spec: RandomSpec, section: str, transition_goals: bool):
    env = set(spec.game.env_vars)
    both = env | set(spec.game.sys_vars)
    return {
        "env_init": (env, set()),
        "sys_init": (both, set()),
        "env_safety": (both, env),
        "sys_safety": (both, both),
        "env_prog": (both, both if transition_goals else set()),
        "sys_prog": (both, both if transition_goals else set()),
    }[section]


QUICK = settings(
    max_examples=60, deadline=None, database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


@QUICK
@given(
    st.booleans().flatmap(
        lambda tg: st.tuples(st.just(tg), specs(transition_goals=tg))
    )
)
def test_generator_renderings(case):
    transition_goals, spec = case
    decls = {**spec.game.env_vars, **spec.game.sys_vars}
    assert 2 <= len(states(spec.game)) <= 64
    assert 1 <= len(spec.game.env_vars) <= 2 and 1 <= len(spec.game.sys_vars) <= 2
    # the text says what the tree says, and reads only what DESIGN allows
    for section, trees in spec.trees.items():
        assert [parse_back(text, decls) for text in spec.spec[section]] == trees
        cur_ok, next_ok = allowed(spec, section, transition_goals)
        for tree in trees:
            for name, primed in variables(tree):
                assert name in (next_ok if primed else cur_ok), (section, tree)
    # YAML: formulas quoted, round trip exact
    text = to_yaml(spec.spec)
    assert yaml.safe_load(text) == spec.spec
    for section in spec.trees:
        for formula in spec.spec[section]:
            assert f'"{formula}"' in text
    # structured slugs: every section, every variable, every formula
    slugs = to_structured_slugs(spec.spec)
    for header in ("INPUT", "OUTPUT", "ENV_INIT", "SYS_INIT", "ENV_TRANS",
                   "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS"):
        assert f"[{header}]\n" in slugs
    for name, dom in decls.items():
        line = name if dom is None else f"{name}:{dom[0]}...{dom[1]}"
        assert re.search(rf"^{re.escape(line)}$", slugs, re.M)
    for section in spec.trees:
        for formula in spec.spec[section]:
            assert f"\n{formula}\n" in slugs
    assert spec.yaml() == text and spec.structured_slugs() == slugs


def section2_winning(game: ExplicitGame) -> set:
    """DESIGN section 2 on plain sets, for state goals:
    νZ. AND_j μY. OR_i νX. (ψj ∧ cpre(Z)) ∨ cpre(Y) ∨ (¬φi ∧ cpre(X))."""
    table = transition_table(game)
    everything = set(table)

    def cpre_(Z):
        return {s for s, moves in table.items() if all(set(ys) & Z for _, ys in moves)}

    def holds(goal):
        return {s for s in everything if goal(state_dict(game, s), state_dict(game, s))}

    psis = [holds(p) for p in game.sys_prog] or [everything]
    phis = [holds(p) for p in game.env_prog] or [everything]
    Z = everything
    while True:
        Z_old, Z_new = Z, set(everything)
        for psi in psis:
            Y = set()
            while True:
                Y_old, Y = Y, set()
                for phi in phis:
                    X = everything
                    while True:
                        X_old = X
                        X = (
                            (psi & cpre_(Z_old))
                            | cpre_(Y_old)
                            | ((everything - phi) & cpre_(X_old))
                        )
                        if X == X_old:
                            break
                    Y |= X
                if Y == Y_old:
                    break
            Z_new &= Y
        Z = Z_new
        if Z == Z_old:
            return Z


@QUICK
@given(specs(max_states=32))
def test_state_goals_match_section_2(spec):
    assert winning_set(spec.game) == section2_winning(spec.game)


def with_goal_bits(game: ExplicitGame) -> ExplicitGame:
    """The same game with the liveness formulas moved onto state bits: a new
    sys Boolean per formula, forced by sys_safety to say whether the
    transition just taken satisfied it; each []<> formula becomes []<> bit.
    GR(1) winning is prefix-independent, so a state s wins the original game
    iff (s, bits) wins this one, whatever the bits."""
    env_bits = [f"_a{i}" for i in range(len(game.env_prog))]
    sys_bits = [f"_b{j}" for j in range(len(game.sys_prog))]
    forced = list(zip(env_bits, game.env_prog)) + list(zip(sys_bits, game.sys_prog))

    def sys_safety(c, n):
        return game.sys_safety(c, n) and all(n[b] == bool(f(c, n)) for b, f in forced)

    return ExplicitGame(
        env_vars=dict(game.env_vars),
        sys_vars={**game.sys_vars, **{b: None for b in env_bits + sys_bits}},
        env_safety=game.env_safety,
        sys_safety=sys_safety,
        env_prog=[lambda c, n, b=b: c[b] for b in env_bits],
        sys_prog=[lambda c, n, b=b: c[b] for b in sys_bits],
    )


@QUICK
@given(specs(max_states=16, transition_goals=True, max_env_prog=2, max_sys_prog=2))
def test_transition_goals_match_state_bits(spec):
    W = winning_set(spec.game)
    W_bits = section2_winning(with_goal_bits(spec.game))
    n = len(states(spec.game)[0])
    for s in states(with_goal_bits(spec.game)):
        assert (s in W_bits) == (s[:n] in W), s


def section3_winning(spec: RandomSpec) -> set:
    """DESIGN section 3: A(T) = μY. OR_i νX. T ∨ cpre(Y) ∨ (¬φi ∧ cpre(X));
    the chain s_k in cpre(A({s_k+1})) for all k gives W = A({s1}), else B = A(∅)."""
    arena = Arena(spec.game)
    not_phi = [
        arena.from_set(s for s in arena.states
                       if not phi(dict(zip(arena.names, s)), dict(zip(arena.names, s))))
        for phi in spec.game.env_prog
    ] or [0]

    def attractor(T):
        Y = 0
        while True:
            Y_old, Y = Y, 0
            for no_phi in not_phi:
                X = arena.all
                while True:
                    X_old = X
                    X = T | arena.cpre(Y_old) | (no_phi & arena.cpre(X))
                    if X == X_old:
                        break
                Y |= X
            if Y == Y_old:
                return Y

    goals = list(dict.fromkeys(spec.goal_states))  # merged, in spec order
    games = [attractor(arena.from_set([g])) for g in goals]
    chain = all(
        arena.from_set([g]) & arena.cpre(games[(k + 1) % len(goals)])
        for k, g in enumerate(goals)
    )
    return arena.to_set(games[0] if chain else attractor(0))


@QUICK
@given(specs(singleton_goals=True))
def test_singleton_goals_and_section_3(spec):
    arena = Arena(spec.game)
    for psi, goal in zip(spec.game.sys_prog, spec.goal_states):
        hits = [s for s, d in zip(arena.states, arena.dicts) if psi(d, d)]
        assert hits == [goal]
    assert winning_set(spec.game) == section3_winning(spec)


@pytest.mark.parametrize(
    "options",
    [{}, {"transition_goals": True}, {"singleton_goals": True}],
    ids=["state-goals", "transition-goals", "singleton-goals"],
)
def test_both_verdicts_occur(options):
    seen = {FE: [], ALL: []}
    timing = {}

    @settings(max_examples=200, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow])
    @given(specs(**options))
    def run(spec):
        _, verdict = solve(spec.game)
        for mode in (FE, ALL):
            seen[mode].append(verdict[mode])

    start = time.perf_counter()
    run()
    timing["seconds"] = time.perf_counter() - start
    print(f"\n{options}: {len(seen[FE])} specs in {timing['seconds']:.2f} s; "
          f"realizable (forall-exists) {sum(seen[FE])}, (all) {sum(seen[ALL])}")
    for mode in (FE, ALL):
        assert True in seen[mode] and False in seen[mode], (mode, options)
        share = sum(seen[mode]) / len(seen[mode])
        assert 0.15 <= share <= 0.85, (mode, options, share)
