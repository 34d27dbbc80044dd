"""The strategy verifier (DESIGN section 5) on hand-written specs and automata."""

from __future__ import annotations

import copy
import itertools
import json

import pytest

import gr1split
from gr1split.errors import SpecError
from gr1split.output.verify import load_strategy, read_strategy, verify


def spec_of(tmp_path, text: str, name: str = "spec.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return gr1split.load_spec(str(path))


def strategy(env_vars: dict, sys_vars: dict, initial: list[int], nodes: list[tuple]) -> dict:
    """Nodes given as (state, next) or (state, next, memory)."""
    return {
        "format": "gr1split-strategy",
        "version": 1,
        "env_vars": env_vars,
        "sys_vars": sys_vars,
        "initial": initial,
        "nodes": [
            {"id": k, "state": node[0], "memory": node[2] if len(node) > 2 else 0, "next": node[1]}
            for k, node in enumerate(nodes)
        ],
    }


B = "bool"
F, T = False, True

# y must copy x; the environment plays x infinitely often, so y holds
# infinitely often.
COPY = """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_init: "y <-> x"
sys_safety: ["y' <-> x'"]
env_prog: ["x"]
sys_prog: ["y"]
"""


def copy_strategy() -> dict:
    return strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": T}, [0, 1])],
    )


@pytest.fixture
def copy_spec(tmp_path):
    return spec_of(tmp_path, COPY)


def assert_fails(verdict, failed: str, *words: str):
    assert not verdict.ok
    assert verdict.failed == failed, verdict.problem
    for word in words:
        assert word in verdict.problem, verdict.problem


# ------------------------------------------------------------------ accepted


def test_correct_strategy_passes(copy_spec):
    verdict = verify(copy_spec, copy_strategy())
    assert verdict.ok and verdict.problem is None and verdict.failed is None
    assert (verdict.nodes, verdict.edges, verdict.initial) == (2, 4, 2)


def test_correct_strategy_passes_init_all(copy_spec):
    assert verify(copy_spec, copy_strategy(), init="all").ok


def test_unknown_init_mode_is_an_error(copy_spec):
    with pytest.raises(ValueError):
        verify(copy_spec, copy_strategy(), init="some")


def test_load_strategy_reads_our_schema(tmp_path, copy_spec):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(copy_strategy()))
    data = load_strategy(str(path), copy_spec)
    assert data == copy_strategy()
    assert verify(copy_spec, data, source=str(path)).ok


def test_a_file_read_and_checked_is_verified_without_a_second_check(tmp_path, copy_spec,
                                                                   monkeypatch):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(copy_strategy()))
    checked = read_strategy(str(path), copy_spec)
    assert checked.spec is copy_spec and checked.text is None  # the text is let go
    calls = []
    monkeypatch.setattr(type(checked), "read_nodes",
                        lambda self, nodes: calls.append(nodes))
    verdict = verify(copy_spec, checked, source=str(path))
    assert verdict.ok and calls == []
    assert (verdict.nodes, verdict.edges, verdict.initial) == (2, 4, 2)
    broken = copy_strategy()
    broken["nodes"][1]["state"]["y"] = F  # y no longer copies x
    path.write_text(json.dumps(broken))
    monkeypatch.undo()
    assert_fails(verify(copy_spec, read_strategy(str(path), copy_spec)), "init", "sys_init")


def test_a_file_checked_against_another_spec_is_refused(tmp_path, copy_spec):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(copy_strategy()))
    other = spec_of(tmp_path, COPY, "other.yaml")
    for checked in (read_strategy(str(path)), read_strategy(str(path), other)):
        with pytest.raises(ValueError, match="another spec"):
            verify(copy_spec, checked)


# ------------------------------------------------------------------ 1. initial


def test_missing_initial_node(copy_spec):
    data = copy_strategy()
    data["initial"] = [0]
    assert_fails(verify(copy_spec, data), "init", "x=true", "no initial node")


def test_initial_node_violating_sys_init(copy_spec):
    data = copy_strategy()
    data["nodes"].append({"id": 2, "state": {"x": T, "y": F}, "memory": 0, "next": [0, 1]})
    data["initial"] = [0, 2]
    assert_fails(
        verify(copy_spec, data), "init", "node 2", "x=true, y=false", "sys_init", "y <-> x"
    )


def test_initial_node_violating_env_init(tmp_path):
    spec = spec_of(tmp_path, COPY + 'env_init: "!x"\n')
    data = copy_strategy()  # node 1 (x true) is initial
    assert_fails(verify(spec, data), "init", "initial node 1", "env_init")
    data["initial"] = [0]
    assert verify(spec, data).ok


def test_init_all_needs_every_initial_state(tmp_path):
    # sys_init is free: forall-exists needs one y per x, "all" needs every (x, y).
    spec = spec_of(tmp_path, "env_vars: {x: bool}\nsys_vars: {y: bool}\n")
    nodes = [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": F}, [0, 1])]
    data = strategy({"x": B}, {"y": B}, [0, 1], nodes)
    assert verify(spec, data).ok
    assert_fails(verify(spec, data, init="all"), "init", "x=false, y=true", "--init all")


def test_unsatisfiable_env_init_is_vacuous(tmp_path):
    spec = spec_of(tmp_path, COPY + 'env_init: "x & !x"\n')
    data = copy_strategy()
    data["initial"] = []
    assert verify(spec, data).ok
    assert verify(spec, data, init="all").ok


# ------------------------------------------------------------------ 2. inputs


def test_dropped_edge(copy_spec):
    data = copy_strategy()
    data["nodes"][1]["next"] = [1]
    assert_fails(verify(copy_spec, data), "inputs", "node 1", "x=true, y=true", "x'=false")


def test_nondeterministic_node(copy_spec):
    data = copy_strategy()
    data["nodes"].append({"id": 2, "state": {"x": T, "y": T}, "memory": 1, "next": [0, 1]})
    data["nodes"][0]["next"] = [0, 1, 2]
    assert_fails(
        verify(copy_spec, data), "inputs", "node 0", "x'=true", "nodes 1 and 2", "deterministic"
    )


DEADLOCK = """
env_vars: {x: bool}
sys_vars: {y: bool}
env_safety: ["!x"]
sys_prog: ["y"]
"""


def deadlock_strategy() -> dict:
    # Where x holds the environment has no legal move: node 1 ends the play.
    return strategy(
        {"x": B}, {"y": B}, [0, 1],
        [
            ({"x": F, "y": F}, [2, 1]),
            ({"x": T, "y": F}, []),
            ({"x": F, "y": T}, [0, 1]),
        ],
    )


def test_env_deadlock_node_without_successors_passes(tmp_path):
    assert verify(spec_of(tmp_path, DEADLOCK), deadlock_strategy()).ok


def test_node_without_successors_fails_when_env_can_move(tmp_path):
    spec = spec_of(tmp_path, DEADLOCK.replace('env_safety: ["!x"]', "env_safety: []"))
    assert_fails(verify(spec, deadlock_strategy()), "inputs", "node 1", "x'=false")


def test_edges_on_illegal_inputs_are_not_played(tmp_path):
    # From node 0 the input x'=true is illegal; an edge on it to a state
    # without y would close a goal-free cycle, but the environment never
    # plays it.
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
env_safety: ["x' <-> y"]
sys_prog: ["y"]
""")
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": T}, [0, 1])],
    )
    # node 0 (y false) allows only x'=false: the self-loop 0 -> 0 is a goal-free cycle.
    assert_fails(verify(spec, data), "liveness", "node 0")
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": T}, [1, 2]), ({"x": T, "y": F}, [2]), ({"x": F, "y": T}, [1, 0])],
    )
    # node 0 and 2: y true, only x'=true legal; node 1: y false, only x'=false.
    # The edges 0 -> 2 and 2 -> 0 (input x'=false, illegal there) are ignored.
    assert verify(spec, data).ok


def test_env_domain_bounds_are_assumptions(tmp_path):
    # The environment cannot play n' = 4: no successor is needed for it.
    spec = spec_of(tmp_path, """
env_vars: {n: "0..3"}
sys_vars: {m: "0..3"}
env_safety: ["n' = n + 1 | n = 3 & n' = 0"]
sys_safety: ["m' = n'"]
sys_init: ["m = n"]
""")
    nodes = [({"n": k, "m": k}, [(k + 1) % 4]) for k in range(4)]
    data = strategy({"n": [0, 3]}, {"m": [0, 3]}, [0, 1, 2, 3], nodes)
    assert verify(spec, data).ok
    data["nodes"][3]["next"] = [3]
    assert_fails(verify(spec, data), "inputs", "node 3", "n=3, m=3", "n'=0")


def test_missing_input_among_several_variables(tmp_path):
    spec = spec_of(tmp_path, """
env_vars: {a: bool, k: "-1..1", b: bool}
sys_vars: {y: bool}
env_init: "!(a & b)"
env_safety: ["!(a' & b')", "k' != 0 | !a"]
""")
    # From a state with a false every input but a' & b' is legal: 2 * 3 * 2 - 3 = 9.
    legal = [(a, k, b) for a in (F, T) for k in (-1, 0, 1) for b in (F, T) if not (a and b)]
    nodes = [({"a": a, "k": k, "b": b, "y": F}, list(range(len(legal)))) for a, k, b in legal]
    data = strategy({"a": B, "k": [-1, 1], "b": B}, {"y": B}, list(range(len(legal))), nodes)
    verdict = verify(spec, data)
    # Nodes with a true forbid k' = 0 and have edges on it: those are ignored.
    assert verdict.ok, verdict.problem
    assert_fails(verify(spec, data, init="all"), "init", "a=false, k=-1, b=false, y=true")
    data["nodes"][0]["next"].remove(3)  # (a=F, k=0, b=T) is node 3
    assert_fails(verify(spec, data), "inputs", "node 0", "a'=false, k'=0, b'=true")


def test_input_sets_match_enumeration():
    from gr1split.output.predicates import InputSpace as _Inputs

    domains = [[False, True], [-1, 0, 1], [0, 1, 2, 3], [False, True]]
    inputs = _Inputs(domains)
    every = list(itertools.product(*domains))
    assert inputs.size == len(every)
    for k, x in enumerate(every):
        assert inputs.number(x) == k and inputs.decode(k) == x
    for i, d in enumerate(domains):
        for a, value in enumerate(d):
            mask = inputs.having(i, a)
            expected = [k for k, x in enumerate(every) if x[i] == value]
            assert list(inputs.numbers(mask)) == expected
    tests = [lambda v: v[0] and v[1] > 0, lambda v: v[1] != 2, lambda v: True, lambda v: False,
             lambda v: not v[0] or v[1] == 0]
    for indices in [(0, 2), (1, 3), (3, 1), (2, 0)]:
        for test in tests:
            mask = inputs.where(indices, test)
            want = [k for k, x in enumerate(every) if test(tuple(x[i] for i in indices))]
            assert list(inputs.numbers(mask)) == want


# ------------------------------------------------------------------ 3. safety


def test_wrong_output(copy_spec):
    data = copy_strategy()
    data["nodes"].append({"id": 2, "state": {"x": T, "y": F}, "memory": 0, "next": [0, 1]})
    data["nodes"][0]["next"] = [0, 2]
    assert_fails(
        verify(copy_spec, data), "safety", "from node 0", "to node 2", "x'=true", "y' <-> x'"
    )


def test_safety_reports_the_first_edge_in_node_order(tmp_path):
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["y'", "!x' | y"]
""")
    # Edge 0 -> 1 breaks the second formula, edge 1 -> 0 the first one.
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [2, 1]), ({"x": T, "y": T}, [0, 1]), ({"x": F, "y": T}, [2, 1])],
    )
    assert_fails(verify(spec, data), "safety", "from node 0", "to node 1", "!x' | y")


def test_safety_reads_both_states(tmp_path):
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["!(y & y')"]
""")
    ok = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [2, 3]), ({"x": T, "y": F}, [2, 3]),
         ({"x": F, "y": T}, [0, 1]), ({"x": T, "y": T}, [0, 1])],
    )
    assert verify(spec, ok).ok
    bad = copy.deepcopy(ok)
    bad["nodes"][3]["next"] = [0, 3]
    assert_fails(verify(spec, bad), "safety", "from node 3", "to node 3", "!(y & y')")


# Rules written cell by cell, as gr1c specs do: one formula a value, each
# reading the same variables (so tested together, as one group).
CELLS = """
env_vars: {e: "0..2"}
sys_vars: {n: "0..2"}
env_init: "e = 0"
sys_init: "n = 0"
env_safety: ["e = 0 -> e' != 2", "e = 1 -> e' = 1 | e' = 2", "e = 2 -> e' = 0"]
sys_safety: ["n = 0 -> n' != 0", "n = 1 -> n' != 1", "n = 2 -> n' != 2", "n' != e'"]
"""
CELL_INPUTS = {0: [0, 1], 1: [1, 2], 2: [0]}  # the inputs env_safety allows after e


def cells_strategy() -> tuple[dict, dict]:
    """A node for every (e, n): n moves to the least value that is neither n nor
    the input. The automaton, and its node ids by (e, n)."""
    states = [(e, n) for e in range(3) for n in range(3)]
    ids = {state: k for k, state in enumerate(states)}
    nodes = [({"e": e, "n": n}, [ids[(e2, min({0, 1, 2} - {n, e2}))] for e2 in CELL_INPUTS[e]])
             for e, n in states]
    return strategy({"e": [0, 2]}, {"n": [0, 2]}, [ids[(0, 0)]], nodes), ids


def redirect(data: dict, ids: dict, source: tuple, state: tuple) -> None:
    """Make node ``source``'s successor for the input state[0] the node of ``state``."""
    succ = data["nodes"][ids[source]]["next"]
    k = next(k for k, v in enumerate(succ) if data["nodes"][v]["state"]["e"] == state[0])
    succ[k] = ids[state]


def test_formulas_cell_by_cell_are_checked_together(tmp_path):
    spec = spec_of(tmp_path, CELLS)
    good, ids = cells_strategy()
    assert verify(spec, good).ok
    # Staying at n = 1 breaks only the rule of that cell.
    source = (1, 1)
    stay = copy.deepcopy(good)
    e2 = next(e2 for e2 in CELL_INPUTS[source[0]] if e2 != 1)
    redirect(stay, ids, source, (e2, 1))
    assert_fails(verify(spec, stay), "safety", f"from node {ids[source]}", "\"n = 1 -> n' != 1\"")
    # Answering with the input's value breaks only the last formula.
    onto = copy.deepcopy(good)
    e2 = next(e2 for e2 in CELL_INPUTS[source[0]] if e2 != source[1])
    redirect(onto, ids, source, (e2, e2))
    verdict = verify(spec, onto)
    assert_fails(verdict, "safety", f"from node {ids[source]}", "\"n' != e'\"")
    assert "n = " not in verdict.problem.split("violates")[1]
    # A legal input left unanswered is caught (e = 0 allows 0 and 1).
    short = copy.deepcopy(good)
    short["nodes"][ids[(0, 0)]]["next"].pop()
    assert_fails(verify(spec, short), "inputs", f"node {ids[(0, 0)]}", "does not answer", "e'=1")


# ------------------------------------------------------------------ 4. liveness


FREE = """
env_vars: {x: bool}
sys_vars: {y: bool}
env_prog: ["x"]
sys_prog: ["y"]
"""


def test_fair_cycle_that_skips_the_goal(tmp_path):
    # y is never set: the play 0 -> 1 -> 0 -> ... is fair (x at node 1) and goal-free.
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": F}, [0, 1])],
    )
    assert_fails(verify(spec_of(tmp_path, FREE), data), "liveness", "sys_prog", '"y"', "node 0")


def test_unfair_goal_free_cycle_passes(tmp_path):
    # y copies x: the only goal-free cycle is the self-loop at node 0, where x
    # never holds (the environment's liveness fails there).
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": T}, [0, 1])],
    )
    assert verify(spec_of(tmp_path, FREE), data).ok


def test_unfair_cycle_when_env_liveness_never_holds(tmp_path):
    spec = spec_of(tmp_path, FREE + 'env_init: "!x"\nenv_safety: ["!x\'"]\n')
    data = strategy({"x": B}, {"y": B}, [0], [({"x": F, "y": F}, [0])])
    assert verify(spec, data).ok


def test_goal_free_fair_cycle_inside_a_part_that_has_the_goal(tmp_path):
    # {0, 1, 2} is strongly connected and y holds at node 2, but the cycle
    # 0 -> 1 -> 0 is fair (x at node 1) and never visits node 2.
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [
            ({"x": F, "y": F}, [2, 1]),
            ({"x": T, "y": F}, [0, 1]),
            ({"x": F, "y": T}, [0, 1], 1),
        ],
    )
    verdict = verify(spec_of(tmp_path, FREE), data)
    assert_fails(verdict, "liveness", "node 0", "0 -> 1 -> 0")


def three_goals(tmp_path):
    """A spec with three goals y = 0, 1, 2; the strategy that visits them in
    turn, and one that skips y = 2 (from y = 1 back to y = 0)."""
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: "0..2"}
sys_prog: ["y = 0", "y = 1", "y = 2"]
""")
    cycle = [({"x": x, "y": k}, [2 * ((k + 1) % 3), 2 * ((k + 1) % 3) + 1])
             for k in range(3) for x in (F, T)]
    data = strategy({"x": B}, {"y": [0, 2]}, [0, 1], cycle)
    short = copy.deepcopy(data)
    for k in (2, 3):
        short["nodes"][k]["next"] = [0, 1]
    return spec, data, short


def test_every_guarantee_is_checked(tmp_path):
    spec, data, short = three_goals(tmp_path)
    assert verify(spec, data).ok
    assert_fails(verify(spec, short), "liveness", '"y = 2"')


def test_the_searches_per_guarantee_fanned_out_give_the_same_verdicts(tmp_path, monkeypatch,
                                                                      run_cli):
    from gr1split.output import verify as verifier

    monkeypatch.setattr(verifier, "FAN_OUT_NODES", 0)
    spec, data, short = three_goals(tmp_path)
    asked = []

    def fan_out(task, items, names):
        asked.append(list(items))
        return [task(item) for item in reversed(items)][::-1]

    for automaton in (data, short):
        alone = verify(spec, automaton)
        assert verify(spec, automaton, fan_out=fan_out) == alone
    # One part, three guarantees; without y = 2 its part has two to search.
    assert asked == [[(0, 0), (0, 1), (0, 2)], [(0, 0), (0, 1)]]
    # A violation that only a search finds: the fair cycle 0 -> 1 -> 0 inside
    # the part {0, 1, 2}, where y holds at node 2 alone.
    inside = spec_of(tmp_path, FREE.replace('sys_prog: ["y"]', 'sys_prog: ["y", "x | !x"]'),
                     "inside.yaml")
    skips = strategy({"x": B}, {"y": B}, [0, 1],
                     [({"x": F, "y": F}, [2, 1]), ({"x": T, "y": F}, [0, 1]),
                      ({"x": F, "y": T}, [0, 1], 1)])
    fanned = verify(inside, skips, fan_out=fan_out)
    assert fanned == verify(inside, skips) and asked[-1] == [(0, 1), (0, 2)]
    assert_fails(fanned, "liveness", "node 0", "0 -> 1 -> 0")
    assert not verify(spec, short).ok
    # The CLI's fan-out: two forked workers.
    path = tmp_path / "spec.yaml"
    for automaton, code in ((data, 0), (short, 1)):
        (tmp_path / "s.json").write_text(json.dumps(automaton))
        got, out, err = run_cli("verify", "-q", "-j", "2", str(path), str(tmp_path / "s.json"))
        assert got == code, err
        assert ('"y = 2"' in out) == (code == 1)


def test_empty_env_prog_makes_every_cycle_fair(tmp_path):
    spec = spec_of(tmp_path, 'env_vars: {x: bool}\nsys_vars: {y: bool}\nsys_prog: ["y"]\n')
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": F}, [0, 1])],
    )
    assert_fails(verify(spec, data), "liveness", "env_prog is empty")


def test_empty_sys_prog_is_true(tmp_path):
    spec = spec_of(tmp_path, "env_vars: {x: bool}\nsys_vars: {y: bool}\n")
    data = strategy(
        {"x": B}, {"y": B}, [0, 1],
        [({"x": F, "y": F}, [0, 1]), ({"x": T, "y": F}, [0, 1])],
    )
    assert verify(spec, data).ok


TOGGLE = """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_prog: ["y' ^ y"]
"""


def all_states_strategy(answer) -> dict:
    """Nodes for every (x, y) (id 2*x + y); input x' gets output answer(x, y, x')."""
    nodes = []
    for x in (F, T):
        for y in (F, T):
            nxt = [2 * int(x2) + int(answer(x, y, x2)) for x2 in (F, T)]
            nodes.append(({"x": x, "y": y}, nxt))
    return strategy({"x": B}, {"y": B}, [0, 2], nodes)


def test_transition_goal_holds_on_edges(tmp_path):
    spec = spec_of(tmp_path, TOGGLE)
    assert verify(spec, all_states_strategy(lambda x, y, x2: not y)).ok


def test_transition_goal_missed_by_a_constant_output(tmp_path):
    spec = spec_of(tmp_path, TOGGLE)
    verdict = verify(spec, all_states_strategy(lambda x, y, x2: y))
    assert_fails(verdict, "liveness", "y' ^ y")


def test_transition_goal_is_not_a_state_goal(tmp_path):
    # y toggles exactly when x does: while the environment keeps x, the play
    # loops on one node, and a self-loop never changes y.
    spec = spec_of(tmp_path, TOGGLE)
    verdict = verify(spec, all_states_strategy(lambda x, y, x2: y != (x != x2)))
    assert_fails(verdict, "liveness", "node 0", "0 -> 0")


def test_integer_transition_goal(tmp_path):
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {m: "0..2"}
sys_safety: ["m' = m | m' = m + 1 | m = 2 & m' = 0"]
sys_prog: ["m' != m"]
""")
    def build(step):
        nodes = [({"x": x, "m": m}, [2 * ((m + step) % 3), 2 * ((m + step) % 3) + 1])
                 for m in range(3) for x in (F, T)]
        return strategy({"x": B}, {"m": [0, 2]}, [0, 1], nodes)
    assert verify(spec, build(1)).ok
    assert_fails(verify(spec, build(0)), "liveness", "m' != m", "node 0")


def test_transition_assumption(tmp_path):
    # The environment must toggle x infinitely often; y marks a toggle.
    spec = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["y' <-> (x' ^ x)"]
env_prog: ["x' ^ x"]
sys_prog: ["y"]
""")
    good = all_states_strategy(lambda x, y, x2: x != x2)
    assert verify(spec, good).ok
    # Same game without sys_safety: never setting y loses on the toggling cycle
    # 0 -> 2 -> 0, while the goal-free self-loops are unfair.
    free = spec_of(tmp_path, """
env_vars: {x: bool}
sys_vars: {y: bool}
env_prog: ["x' ^ x"]
sys_prog: ["y"]
""", "free.yaml")
    never = all_states_strategy(lambda x, y, x2: False)
    assert_fails(verify(free, never), "liveness", "0 -> 2 -> 0")


def test_unreachable_nodes_are_checked_too(copy_spec):
    data = copy_strategy()
    data["nodes"].append({"id": 2, "state": {"x": F, "y": F}, "memory": 5, "next": [0]})
    assert_fails(verify(copy_spec, data), "inputs", "node 2")


# ------------------------------------------------------------------ schema


def schema_error(tmp_path, spec, data, *words: str) -> SpecError:
    path = tmp_path / "strategy.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    with pytest.raises(SpecError) as caught:
        load_strategy(str(path), spec)
    message = str(caught.value)
    assert str(path) in message
    for word in words:
        assert word in message, message
    # verify on the dict itself rejects it the same way (unless it is not JSON).
    if not isinstance(data, str):
        with pytest.raises(SpecError):
            verify(spec, data)
    return caught.value


def test_schema_wrong_format(tmp_path, copy_spec):
    data = copy_strategy()
    data["format"] = "slugs-strategy"
    schema_error(tmp_path, copy_spec, data, "format", "gr1split-strategy")


def test_schema_wrong_version(tmp_path, copy_spec):
    data = copy_strategy()
    data["version"] = 2
    schema_error(tmp_path, copy_spec, data, "version", "2")


def test_schema_missing_key(tmp_path, copy_spec):
    data = copy_strategy()
    del data["initial"]
    schema_error(tmp_path, copy_spec, data, "initial")


def test_schema_not_an_object(tmp_path, copy_spec):
    schema_error(tmp_path, copy_spec, [1, 2], "object")


def test_schema_unknown_variable(tmp_path, copy_spec):
    data = copy_strategy()
    data["env_vars"]["z"] = B
    schema_error(tmp_path, copy_spec, data, "'z'", "does not declare")


def test_schema_variable_of_the_wrong_owner(tmp_path, copy_spec):
    data = copy_strategy()
    data["env_vars"], data["sys_vars"] = {"x": B, "y": B}, {}
    schema_error(tmp_path, copy_spec, data, "'y'", "not a spec input")


def test_schema_missing_variable(tmp_path, copy_spec):
    data = copy_strategy()
    data["sys_vars"] = {}
    schema_error(tmp_path, copy_spec, data, "'y'")


def test_schema_domain_differs_from_the_spec(tmp_path, copy_spec):
    data = copy_strategy()
    data["sys_vars"]["y"] = [0, 1]
    schema_error(tmp_path, copy_spec, data, "sys_vars.y", "0..1", "bool")


def test_schema_unknown_variable_in_a_state(tmp_path, copy_spec):
    data = copy_strategy()
    data["nodes"][1]["state"]["z"] = True
    schema_error(tmp_path, copy_spec, data, "node 1", "'z'")


def test_schema_state_lacks_a_variable(tmp_path, copy_spec):
    data = copy_strategy()
    del data["nodes"][0]["state"]["y"]
    schema_error(tmp_path, copy_spec, data, "node 0", "'y'")


def test_schema_value_out_of_range(tmp_path):
    spec = spec_of(tmp_path, 'env_vars: {n: "0..3"}\nsys_vars: {m: [0, 3]}\n')
    data = strategy({"n": [0, 3]}, {"m": [0, 3]}, [0], [({"n": 0, "m": 4}, [])])
    schema_error(tmp_path, spec, data, "node 0", "m = 4", "0..3")


def test_schema_bool_given_as_a_number(tmp_path, copy_spec):
    data = copy_strategy()
    data["nodes"][0]["state"]["x"] = 0
    schema_error(tmp_path, copy_spec, data, "node 0", "x = 0", "true or false")


def test_schema_integer_given_as_a_bool(tmp_path):
    spec = spec_of(tmp_path, 'env_vars: {n: "0..3"}\nsys_vars: {m: [0, 3]}\n')
    data = strategy({"n": [0, 3]}, {"m": [0, 3]}, [0], [({"n": True, "m": 1}, [])])
    schema_error(tmp_path, spec, data, "n = true", "integer")


def _holder(data: dict, path: tuple):
    """The object that holds the member at ``path`` (keys and indices) of a document."""
    for key in path[:-1]:
        data = data[key]
    return data


def _set(path: tuple, value):
    """A change to a strategy document: the value at ``path``."""
    def change(data: dict) -> None:
        _holder(data, path)[path[-1]] = value
    return change


def _dropped(path: tuple):
    """A change to a strategy document: the member at ``path`` removed."""
    def change(data: dict) -> None:
        del _holder(data, path)[path[-1]]
    return change


SHAPES = [
    # the change, words of the message
    (_set(("env_vars",), ["x"]), ["'env_vars' must be an object"]),
    (_set(("sys_vars", "x"), B), ["'x' is in both env_vars and sys_vars"]),
    (_set(("sys_vars", "y"), [1, 0]), ["sys_vars.y", "[lo, hi] with integers lo <= hi"]),
    (_set(("nodes",), {"0": {}}), ['"nodes" must be a list']),
    (_set(("nodes", 1), [1]), ["nodes[1] must be an object"]),
    (_dropped(("nodes", 1, "next")), ["nodes[1] lacks the key 'next'"]),
    (_set(("nodes", 0, "next"), 1), ['node 0: "next" must be a list of node ids']),
    (_set(("nodes", 0, "state"), [False, False]), ["must be an object"]),
    (_set(("initial",), 0), ['"initial" must be a list of node ids']),
]


@pytest.mark.parametrize(("change", "words"), SHAPES, ids=[w[0] for _, w in SHAPES])
def test_schema_shape(tmp_path, copy_spec, change, words):
    data = copy_strategy()
    change(data)
    schema_error(tmp_path, copy_spec, data, *words)


def test_schema_bad_id(tmp_path, copy_spec):
    data = copy_strategy()
    data["nodes"][1]["id"] = 7
    schema_error(tmp_path, copy_spec, data, "nodes[1]", "id 7", "0..N-1")


def test_schema_successor_out_of_range(tmp_path, copy_spec):
    data = copy_strategy()
    data["nodes"][0]["next"] = [0, 2]
    schema_error(tmp_path, copy_spec, data, "node 0", "successor 2")


def test_schema_initial_out_of_range(tmp_path, copy_spec):
    data = copy_strategy()
    data["initial"] = [0, -1]
    schema_error(tmp_path, copy_spec, data, "initial node -1")


def test_schema_memory_must_be_an_integer(tmp_path, copy_spec):
    data = copy_strategy()
    data["nodes"][0]["memory"] = "one"
    schema_error(tmp_path, copy_spec, data, "node 0", "memory")


def test_schema_json_syntax_error_has_its_place(tmp_path, copy_spec):
    text = '{"format": "gr1split-strategy",\n  "version": 1,,}'
    error = schema_error(tmp_path, copy_spec, text, "JSON")
    assert (error.where.line, error.where.column) == (2, 16)


def one_node_a_line(data: dict) -> str:
    """``data`` laid out as gr1split's writer lays a strategy out: one node a line."""
    head = json.dumps({k: v for k, v in data.items() if k != "nodes"})[:-1]
    return head + ', "nodes": [\n' + ",\n".join(json.dumps(n) for n in data["nodes"]) + "\n]}\n"


def test_schema_error_of_a_node_is_at_its_line(tmp_path, copy_spec):
    """A node on a line of its own (the writer's layout) is named by that line, shown;
    laid out otherwise the file's problems stay at line 1, column 1."""
    data = copy_strategy()
    data["nodes"][1]["memory"] = "one"
    error = schema_error(tmp_path, copy_spec, one_node_a_line(data), "node 1", "memory")
    assert (error.where.line, error.where.column) == (3, 1)
    comma = "" if len(data["nodes"]) == 2 else ","  # none after the last node
    assert error.text == json.dumps(data["nodes"][1]) + comma
    error = schema_error(tmp_path, copy_spec, json.dumps(data, indent=2), "node 1", "memory")
    assert (error.where.line, error.where.column) == (1, 1) and error.text is None


def test_load_strategy_missing_file(tmp_path):
    with pytest.raises(SpecError, match="cannot read"):
        load_strategy(str(tmp_path / "nope.json"))


def test_load_strategy_without_spec_checks_the_files_own_domains(tmp_path):
    data = strategy({"n": [0, 3]}, {"y": B}, [0], [({"n": 5, "y": F}, [])])
    path = tmp_path / "s.json"
    path.write_text(json.dumps(data))
    with pytest.raises(SpecError, match="n = 5"):
        load_strategy(str(path))
    data["nodes"][0]["state"]["n"] = 3
    path.write_text(json.dumps(data))
    assert load_strategy(str(path)) == data


# ------------------------------------------------------------------ the graph search


def _goal_free_fair_walk(n, edges, m, j):
    """Brute force: some set of edges, none with ψj, strongly connected, covering every φi.

    Such a set is exactly the edge set of a closed walk that the environment
    keeps fair while ψj never holds. ``edges`` are (u, v, label), label bit i
    for φi and bit m + j for ψj.
    """
    usable = [e for e in edges if not e[2] >> (m + j) & 1]
    for size in range(1, len(usable) + 1):
        for chosen in itertools.combinations(usable, size):
            labels = 0
            for _, _, label in chosen:
                labels |= label
            if labels & ((1 << m) - 1) != (1 << m) - 1:
                continue
            nodes = {u for u, _, _ in chosen} | {v for _, v, _ in chosen}

            def reach(start, forward):
                seen, todo = {start}, [start]
                while todo:
                    a = todo.pop()
                    for u, v, _ in chosen:
                        b = v if forward and u == a else u if not forward and v == a else None
                        if b is not None and b not in seen:
                            seen.add(b)
                            todo.append(b)
                return seen

            first = next(iter(nodes))
            if reach(first, True) == nodes == reach(first, False):
                return True
    return False


def test_fair_part_search_matches_brute_force():
    import random

    from gr1split.output.graph import EdgeGraph as _Graph

    rng = random.Random(7)
    for _ in range(400):
        n, m, goals = rng.randint(1, 4), rng.randint(0, 2), rng.randint(1, 2)
        succ = [rng.sample(range(n), rng.randint(0, min(n, 2))) for _ in range(n)]
        label = [[rng.getrandbits(m + goals) for _ in vs] for vs in succ]
        edges = [(u, v, b) for u in range(n) for v, b in zip(succ[u], label[u])]
        graph = _Graph(succ, label, (1 << m) - 1)
        parts = graph.fair_parts(range(n), 0)
        for j in range(goals):
            bit = 1 << (m + j)
            found = [p for p, seen in parts if not seen & bit] or [
                inner[0][0] for p, seen in parts if (inner := graph.fair_parts(p, bit))
            ]
            assert bool(found) == _goal_free_fair_walk(n, edges, m, j)
            if found:
                cycle = graph.fair_cycle(found[0], bit)
                assert cycle[0] == cycle[-1] and len(cycle) >= 2
                taken = 0
                for a, b in zip(cycle, cycle[1:]):
                    bits = label[a][succ[a].index(b)]
                    assert not bits & bit
                    taken |= bits
                assert taken & ((1 << m) - 1) == (1 << m) - 1
