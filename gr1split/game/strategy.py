"""Symbolic strategies from the rings of a reach fixpoint (DESIGN section 4).

A state's rank is the least pair (r, i), lexicographic, with the state in
X[r][i]; states of the target T rank below everything. For each input the
system picks an output whose successor has the least rank; a successor of the
*same* rank (r, i) must be reached by a transition on which ¬φi holds (for a
state assumption that is the current state's ¬φi, which holds there anyway).
Ranks never grow, so a play reaches T or settles at one rank forever with ¬φi
true: the system wins either way.

:func:`ranked_moves` lists the transition predicates of that order, best
first; :func:`choose_moves` turns the list into a deterministic relation
``M(s, x', y')``: for every state and input, exactly one output (the least
rank; ties broken by the least output in value order, so the answer does not
depend on the BDD variable order).
"""

from __future__ import annotations

from gr1split.game.encode import SymbolicGame
from gr1split.game.fixpoints import Rings


def ranked_moves(game: SymbolicGame, rings: Rings, target=None, goal_moves=None) -> list:
    """The transition predicates of the least-rank rule, best first.

    ``goal_moves`` (the GR(1) solver's ψj ∧ W') come first, then moves into
    ``target`` T, then, ring by ring and assumption by assumption, moves into
    the states first met at rank (r, i): for a transition assumption, those
    on which ¬φi holds before the others.
    """
    bdd = game.bdd
    levels = []
    if goal_moves is not None:
        levels.append(goal_moves)
    below = bdd.false
    if target is not None:
        levels.append(game.prime(target))
        below = target
    for r in range(1, len(rings.y)):
        for assumption, x in zip(game.env_prog, rings.x[r]):
            fresh = x & ~below
            if fresh == bdd.false:
                continue
            into = game.prime(fresh)
            if game.uses_next(assumption):
                levels.append(into & ~assumption)
                levels.append(into & assumption)
            else:
                # A state assumption: staying at rank (r, i) happens only from
                # states where ¬φi holds already, so one level suffices.
                levels.append(into)
            below = below | fresh
    return levels


def choose_moves(game: SymbolicGame, levels: list):
    """M(s, x', y'): for each (s, x') the least level's moves, one output each.

    The levels answer disjoint sets of (s, x'), so the least output is taken
    level by level, on BDDs smaller than their union (the same M; 40x40
    gridworld, the ten games: 5.2 s against 7.9 s for the least output and
    the union). ρs loses the answered pairs before it meets the level: on
    the per-cell 30x30 gridworld, whose ρs is three times the arithmetic
    one, the conjunctions took 1.6–1.9 s that way against 6.2–6.8 s with
    the level first (the same M).
    """
    bdd = game.bdd
    chosen = bdd.false
    answered = bdd.false  # the (s, x') pairs some earlier level answers
    for level in levels:
        moves = (game.sys_trans & ~answered) & level
        if moves == bdd.false:
            continue
        moves = least_output(game, moves, game.sys_next_msb_first)
        answered = answered | bdd.exist(game.sys_next, moves)
        chosen = chosen | moves
    return chosen


def least_output(game: SymbolicGame, relation, bits: list[str]):
    """Keep, for each assignment of the other variables, the least value of ``bits``.

    The value of ``bits`` is the binary number they spell, the first bit most
    significant. With CUDD, with a copy z_b of each bit b declared just below
    it (:meth:`~gr1split.game.bdd.Manager.copies_below`),

        least(R) = R ∧ ¬∃z. R[b := z_b] ∧ (z < b),

    the moves with no smaller value beside them: one and-exists over the
    relation renamed (40x40 gridworld, the ten games' relations: 11.3 s
    against 25.3 s bit by bit, the same BDDs). dd.autoref cannot place a copy
    beside its bit (a copy at the bottom makes the renaming crawl), so there
    the bits are fixed one at a time: a bit is 0 wherever the relation
    allows 0 for it, given the bits fixed before it.
    """
    if game.manager.backend == "cudd":
        return _least_by_comparison(game, relation, bits)
    return _least_bit_by_bit(game, relation, bits)


def _least_by_comparison(game: SymbolicGame, relation, bits: list[str]):
    if not bits:  # (a spec with no variables of that side)
        return relation
    bdd = game.bdd
    copies = game.manager.copies_below(bits)
    smaller = bdd.false  # z < b on the bits from k on, built from the last bit up
    for name in reversed(bits):
        b, z = bdd.var(name), bdd.var(copies[name])
        smaller = (~z & b) | (bdd.apply("equiv", z, b) & smaller)
    renamed = bdd.let({name: bdd.var(copy) for name, copy in copies.items()}, relation)
    beaten = game.manager.and_exists(renamed, smaller, list(copies.values()))
    return relation & ~beaten


def _least_bit_by_bit(game: SymbolicGame, relation, bits: list[str]):
    bdd = game.bdd
    for k, name in enumerate(bits):
        bit = bdd.var(name)
        can_be_zero = game.manager.and_exists(relation, ~bit, bits[k:])
        relation = relation & (~bit | ~can_be_zero)
    return relation


def initial_nodes(game: SymbolicGame, start, init: str):
    """The states a strategy over ``start`` starts in (DESIGN section 4).

    ``forall-exists``: for each initial input, the least initial output
    (value order) with the state in ``start``; ``all``: every state with
    θe ∧ θs.
    """
    if init == "all":
        return game.env_init & game.sys_init
    return least_output(game, game.env_init & game.sys_init & start, game.sys_bits_msb_first)
