"""Moving BDDs between managers as node tables (gr1split.game.bddio).

What one manager exports and another of the same backend, ordering the
same variables differently, restores must be the same functions: checked by
their satisfying assignments, which do not depend on either order, on both
backends (CUDD's DDDMP texts, dd.autoref's node tables).
"""

from __future__ import annotations

import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gr1split.game.bdd import cudd_available, make_manager
from gr1split.game.bddio import export, restore
from tests.conftest import managers_left_in_cycles

NAMES = ["a", "b", "c", "d", "e"]
BACKENDS = ["cudd", "autoref"] if cudd_available() else ["autoref"]


def manager_with(backend: str, order: list[str]):
    manager = make_manager(backend, reorder="never")
    manager.bdd.declare(*order)
    return manager


def build(bdd, cubes: list[dict[str, bool]], negate: bool):
    """A union of cubes, complemented when ``negate`` (so roots may be complemented edges)."""
    union = bdd.false
    for cube in cubes:
        union |= bdd.cube(cube)
    return ~union if negate else union


def models(bdd, u) -> set[tuple]:
    return {tuple(sorted(m.items())) for m in bdd.pick_iter(u, care_vars=NAMES)}


cubes = st.lists(st.dictionaries(st.sampled_from(NAMES), st.booleans()), max_size=5)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(cubes, st.booleans()), min_size=1, max_size=4),
       st.permutations(NAMES), st.sampled_from(BACKENDS))
def test_a_table_rebuilds_the_same_functions_in_another_order(roots, order, backend):
    there = manager_with(backend, NAMES)
    here = manager_with(backend, list(order))
    sent = [build(there.bdd, c, negate) for c, negate in roots]
    table = pickle.loads(pickle.dumps(export(there, sent)))  # as it travels
    received = restore(here.bdd, table)
    assert [models(here.bdd, u) for u in received] == [models(there.bdd, u) for u in sent]


@pytest.mark.parametrize("backend", BACKENDS)
def test_constants_need_no_nodes(backend):
    manager = manager_with(backend, NAMES)
    bdd = manager.bdd
    table = export(manager, [bdd.true, bdd.false, bdd.var("c")])
    if backend == "cudd":
        assert table["dddmp"][:2] == [True, False] and isinstance(table["dddmp"][2], bytes)
    else:
        assert table["roots"][:2] == [0, 1]
        assert len(table["nodes"]) == 2  # TRUE's slot and the node of c
    assert restore(bdd, table) == [bdd.true, bdd.false, bdd.var("c")]


def test_a_cudd_manager_that_sifts_restores_the_same_functions():
    if "cudd" not in BACKENDS:
        pytest.skip("dd.cudd is not available")
    there = manager_with("cudd", NAMES)
    here = manager_with("cudd", list(reversed(NAMES)))
    here.set_reordering(True)
    sent = [there.bdd.add_expr(r"(a /\ ~ e) \/ (b <=> d)"), there.bdd.add_expr(r"~ (c \/ a)")]
    received = restore(here.bdd, pickle.loads(pickle.dumps(export(there, sent))))
    assert [models(here.bdd, u) for u in received] == [models(there.bdd, u) for u in sent]
    assert here.bdd.configure()["reordering"]  # switched back on after the load


def evaluate(calls: list, edge: int, bdd, assignment: dict) -> bool:
    """Follow the fold's node values (2 * index, complement in the low bit) down to a constant."""
    parity = 0
    while edge >> 1:
        parity ^= edge & 1
        level, low, high = calls[(edge >> 1) - 1]
        edge = high if assignment[bdd.var_at_level(level)] else low
    return (parity ^ edge) == 0  # TRUE is 0, FALSE 1


@settings(max_examples=60, deadline=None)
@given(cubes, st.booleans(), st.sampled_from(BACKENDS), st.booleans())
def test_post_order_numbers_each_node_once_after_its_children(cube_list, negate, backend,
                                                              high_first):
    manager = manager_with(backend, NAMES)
    bdd = manager.bdd
    u = build(bdd, cube_list, negate)
    calls: list = []

    def on_node(level, low, high):
        for child in (low, high):
            assert child >> 1 <= len(calls)  # a constant, or a node numbered before
        calls.append((level, low, high))
        return 2 * len(calls)

    value = manager.post_order(on_node, 0, high_first)
    root = value(u)
    assert value(~u) == root ^ 1 and len(calls) == len({c for c in calls})
    for bits in range(2 ** len(NAMES)):
        assignment = {name: bool(bits >> k & 1) for k, name in enumerate(NAMES)}
        assert evaluate(calls, root, bdd, assignment) == (bdd.let(assignment, u) == bdd.true)


@pytest.mark.parametrize("backend", BACKENDS)
def test_post_order_takes_the_high_child_first_when_asked(backend):
    manager = manager_with(backend, NAMES)
    bdd = manager.bdd
    u = bdd.ite(bdd.var("a"), bdd.var("b"), bdd.var("c"))
    for high_first, first in ((False, "c"), (True, "b")):
        levels: list[int] = []
        manager.post_order(lambda level, low, high: levels.append(level) or 2 * len(levels),
                           0, high_first)(u)
        assert [bdd.var_at_level(level) for level in levels] == [first, *{"b", "c"} - {first}, "a"]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_fold_leaves_no_cycle_that_keeps_the_manager(backend):
    """A dropped fold frees the manager it holds at once, not in a cycle collection.

    A fold that held itself (a recursive closure) would keep the manager
    alive until a collection, which frees a cycle's objects in any order: a
    CUDD manager freed before its BDDs makes dd raise where that collection
    happens to run (in joblib's collect before it forks, once).
    """
    def fold_and_drop():
        manager = manager_with(backend, NAMES)
        bdd = manager.bdd
        manager.post_order(lambda level, low, high: 2 * level + 2, 0)(
            bdd.ite(bdd.var("a"), bdd.var("b"), ~bdd.var("c")))

    assert managers_left_in_cycles(fold_and_drop) == []


class _RefusingLoads:
    """A manager whose DDDMP load fails as dd's does when CUDD returns NULL.

    At module level: a class made inside a test is a reference cycle, which
    would hold the manager until the cycle collector frees the two in any
    order (and a manager freed before its BDDs makes dd raise).
    """

    def __init__(self, bdd):
        self._bdd = bdd

    def __getattr__(self, name):
        return getattr(self._bdd, name)

    def load(self, path):
        raise RuntimeError("failed to load DDDMP file.")


def test_a_load_that_cudd_refuses_is_out_of_memory():
    """dd's DDDMP loader raises RuntimeError when CUDD returns NULL (no node could be made)."""
    if "cudd" not in BACKENDS:
        pytest.skip("dd.cudd is not available")
    there, here = manager_with("cudd", NAMES), manager_with("cudd", NAMES)
    table = export(there, [there.bdd.add_expr(r"a /\ b")])
    with pytest.raises(MemoryError):
        restore(_RefusingLoads(here.bdd), table)
    assert here.bdd.configure()["reordering"] is False  # as it was before the load
