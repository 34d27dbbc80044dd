"""The bulk enumeration (gr1split.game.edges) against a node-by-node walk.

Both ways of listing the edges are checked: the plan's reachable sets
computed after the solve, and the edge tables each decomposed game lists
where it is played (in-process or in the pool).
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import gr1split
from gr1split.game import edges as edge_module
from gr1split.game.encode import encode_spec
from gr1split.output.automaton import (
    AutomatonTooLarge,
    StateCodec,
    enumerate_automaton,
    initial_states,
)
from gr1split.solve import Options, _solve
from tests.conftest import SPECS
from tests.randspec import specs

pytestmark = pytest.mark.usefixtures("eager_pool")

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def node_by_node(game, plan, init):
    """The automaton as a breadth-first walk that cofactors each node's moves and lists them."""
    codec = StateCodec(game)
    bdd = game.bdd
    goals = plan.goal_states
    index, states, memory, edges = {}, [], [], []

    def node(state, m):
        if goals is not None and state == goals[m]:
            m = (m + 1) % len(goals)
        if (state, m) not in index:
            index[(state, m)] = len(states)
            states.append(state)
            memory.append(m)
        return index[(state, m)]

    initial = [node(s, 0) for s in initial_states(game, plan.start, init)]
    done = 0
    while done < len(states):
        current = codec.assignment(states[done])
        successors = []
        for relation, after in plan.moves[memory[done]]:
            for picked in bdd.pick_iter(bdd.let(current, relation), care_vars=game.env_next
                                        + game.sys_next):
                successors.append((codec.values(picked, True), after))
        edges.append([node(s, m) for s, m in sorted(successors)])
        done += 1
    return states, memory, edges, initial


def planned(spec, method, init, edges=False, jobs=1):
    _, game, plan, _ = _solve(spec, Options(method=method, init=init, jobs=jobs, vacuity=False),
                              strategy=True, edges=edges)
    return game, plan


def assert_same_automaton(spec, method, init, edges=False, jobs=1):
    game, plan = planned(spec, method, init, edges, jobs)
    if plan is None:
        return
    assert (plan.tables is not None) == (edges and plan.goal_states is not None)
    automaton = enumerate_automaton(game, plan, init)
    if plan.moves is None:
        # A plan of edge tables carries no relations: walk those of a solve without tables.
        assert plan.tables is not None
        game, plan = planned(spec, method, init)
    states, memory, edges, initial = node_by_node(game, plan, init)
    assert automaton.states == states
    assert automaton.memory == memory
    assert automaton.next == edges
    assert automaton.initial == initial


@SETTINGS
@given(specs(), st.sampled_from(["forall-exists", "all"]))
def test_random_monolithic_plans_enumerate_as_node_by_node(random_spec, init):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    assert_same_automaton(spec, "monolithic", init)


@SETTINGS
@given(specs(singleton_goals=True), st.sampled_from(["forall-exists", "all"]),
       st.sampled_from([(False, 1), (True, 1), (True, 2)]))
def test_random_decomposed_plans_enumerate_as_node_by_node(random_spec, init, listing):
    spec = gr1split.parse_spec(random_spec.yaml(), "yaml", "random.yaml")
    edges, jobs = listing
    assert_same_automaton(spec, "decompose", init, edges, jobs)


@SETTINGS
@given(st.lists(st.tuples(st.integers(0, (1 << 24) - 1), st.sets(st.integers(0, 23), max_size=5)),
                min_size=1, max_size=12),
       st.sampled_from([1, 4, edge_module.LIST_LIMIT, 1 << 30]))
def test_the_path_reader_lists_every_minterm_once(cubes, limit):
    """The reader's masks against dd's minterms, lists and parts both (limit 1 << 30: all lists).

    Each cube fixes the current and next bits but a few (a value and the
    bits it leaves free), so the minterms stay few enough to list.
    """
    game = encode_spec(gr1split.load_spec(SPECS / "grid_5x5_n2.yaml"), reorder="never")
    bdd = game.bdd
    masks = edge_module.StateMasks(game)
    bits = game.state_bits + list(game.to_current)
    assert len(bits) == 24
    relation = bdd.false
    for value, free in cubes:
        relation = relation | bdd.cube({name: bool(value >> i & 1) for i, name in enumerate(bits)
                                        if i not in free})
    expected = sorted(sum(masks.flag[name] for name, value in minterm.items() if value)
                      for minterm in bdd.pick_iter(relation, care_vars=bits))
    old_limit = edge_module.LIST_LIMIT
    edge_module.LIST_LIMIT = limit
    try:
        found = edge_module._PathReader(bdd, masks).assignments(relation)
    finally:
        edge_module.LIST_LIMIT = old_limit
    assert sorted(found) == expected


def test_the_path_reader_lists_nothing_for_false():
    """FALSE has no assignment (and no bits above it to set every way: there are 2^24)."""
    game = encode_spec(gr1split.load_spec(SPECS / "grid_5x5_n2.yaml"), reorder="never")
    assert edge_module._PathReader(game.bdd, edge_module.StateMasks(game)).assignments(
        game.bdd.false) == []


@pytest.mark.parametrize("name", ["grid_5x5_n2.yaml", "grid_8x8_n4.yaml"])
@pytest.mark.parametrize(("method", "edges", "jobs"), [
    ("monolithic", False, 1), ("decompose", False, 1), ("decompose", True, 1),
    ("decompose", True, 2)])
def test_bundled_plans_enumerate_as_node_by_node(name, method, edges, jobs):
    assert_same_automaton(gr1split.load_spec(SPECS / name), method, "forall-exists", edges, jobs)


def test_node_limit_is_the_exact_count():
    game, plan = planned(gr1split.load_spec(SPECS / "grid_5x5_n2.yaml"), "decompose",
                         "forall-exists")
    size = len(enumerate_automaton(game, plan, "forall-exists").states)
    assert len(enumerate_automaton(game, plan, "forall-exists", max_nodes=size).states) == size
    with pytest.raises(AutomatonTooLarge, match=f"more than {size - 1} nodes"):
        enumerate_automaton(game, plan, "forall-exists", max_nodes=size - 1)


def test_a_mode_past_the_limit_leaves_the_count_to_the_plan():
    spec = gr1split.load_spec(SPECS / "grid_5x5_n2.yaml")
    _, game, plan, _ = _solve(spec, Options(method="decompose", jobs=1, vacuity=False),
                              strategy=True, edges=True, max_nodes=3)
    assert plan.tables is None  # some mode has more than 3 states
    with pytest.raises(AutomatonTooLarge):
        enumerate_automaton(game, plan, "forall-exists", max_nodes=3)


def test_modes_listed_in_the_pool_are_played_again_when_another_passes_the_limit(monkeypatch):
    """A pool game that listed its table sends no relation; the exact count needs them all."""
    import gr1split.solve as solve

    spec = gr1split.load_spec(SPECS / "grid_8x8_n4.yaml")
    game, plan = planned(spec, "decompose", "forall-exists", edges=True, jobs=2)
    assert plan.moves is None
    sizes = sorted(len(table) for table in plan.tables)
    assert sizes[0] < sizes[-1]
    replayed = []
    play = solve.play
    monkeypatch.setattr(solve, "play", lambda *a, **k: replayed.append(a[2]) or play(*a, **k))
    limit = sizes[-1] - 1  # the largest mode passes it, the smallest does not
    _, game, plan, _ = _solve(spec, Options(method="decompose", jobs=2, vacuity=False),
                              strategy=True, edges=True, max_nodes=limit)
    assert plan.tables is None and replayed
    reference_game, reference = planned(spec, "decompose", "forall-exists")
    assert enumerate_automaton(game, plan, "forall-exists") == enumerate_automaton(
        reference_game, reference, "forall-exists")
