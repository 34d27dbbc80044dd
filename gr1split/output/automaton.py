"""The explicit strategy automaton: the part of a strategy reachable from the start.

A :class:`StrategyPlan` is a strategy in symbolic form: for each memory value
m, relations ``M(s, x', y')`` (deterministic in y', already cut to the legal
inputs) each with the memory that follows a move of it; and, for the
decomposed solver, the goal states, where arriving at goal m with memory m
moves the memory on to m⊕1 (DESIGN section 4). :func:`enumerate_automaton`
walks it breadth-first from the initial nodes; nodes, and each node's
successors, come in value order, so the same spec gives the same automaton
whatever the BDD variable order or the number of workers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from gr1split.errors import RunError
from gr1split.game.edges import StateMasks, edge_tables, reached_by_memory
from gr1split.game.encode import SymbolicGame
from gr1split.game.strategy import initial_nodes


class AutomatonTooLarge(RunError):
    """The explicit automaton passed its node limit (exit status 3)."""


@dataclass
class StrategyPlan:
    """A symbolic strategy with memory, ready to be enumerated."""

    # Per memory: (relation, memory after); None when ``tables`` holds the edges.
    moves: list[list[tuple[object, int]]] | None
    start: object  # states the strategy may start in (with memory 0)
    goal_states: list[tuple] | None = None  # decomposition: arrival moves memory on
    # Decomposition: per memory k, the edges of mode k as its game listed them
    # (gr1split.game.edges.mode_edges), when it did.
    tables: list | None = None


@dataclass
class Automaton:
    """Nodes (state, memory) with their successors, one per legal input."""

    env_vars: dict[str, str | list[int]]
    sys_vars: dict[str, str | list[int]]
    states: list[tuple] = field(default_factory=list)  # values, env vars then sys vars
    memory: list[int] = field(default_factory=list)
    next: list[list[int]] = field(default_factory=list)
    initial: list[int] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [*self.env_vars, *self.sys_vars]


class StateCodec:
    """Converts between value tuples and bit assignments of a game."""

    def __init__(self, game: SymbolicGame):
        self.bdd = game.bdd
        self.variables = list(game.spec.variables.values())
        bits = [game.bits[v.name] for v in self.variables]
        self._lows = [v.lo or 0 for v in self.variables]
        self._booleans = [i for i, v in enumerate(self.variables) if v.is_bool]
        # (bit name, variable position, weight), for current and for next bits.
        self._weights = {
            primed: [
                (b + primed, position, 1 << i)
                for position, names in enumerate(bits)
                for i, b in enumerate(names)
            ]
            for primed in ("", "'")
        }
        # Next bits: name -> (variable position, weight, flag in a mask of all next bits).
        self._next_bits = {
            name: (position, weight, 1 << k)
            for k, (name, position, weight) in enumerate(self._weights["'"])
        }
        self._all_next = (1 << len(self._next_bits)) - 1
        # Caches of :meth:`next_states`: paths per BDD node, completions per
        # mask of free bits, state tuples per mask of next bits.
        self._memo: dict[tuple, list[tuple[int, int]]] = {}
        self._completions: dict[int, list[int]] = {}
        self._state_of: dict[int, tuple] = {}

    @property
    def lows(self) -> list[int]:
        """Every variable at its least value (Booleans as 0)."""
        return self._lows.copy()

    def next_bit(self, name: str) -> tuple[int, int, int]:
        """A next bit's (variable position, weight, flag)."""
        return self._next_bits[name]

    def typed(self, values: list[int]) -> tuple:
        """Integer values as a state tuple (Booleans as bool)."""
        for position in self._booleans:
            values[position] = bool(values[position])
        return tuple(values)

    def values(self, assignment: dict, primed: bool) -> tuple:
        out = self._lows.copy()
        for name, position, weight in self._weights["'" if primed else ""]:
            if assignment[name]:
                out[position] += weight
        for position in self._booleans:
            out[position] = bool(out[position])
        return tuple(out)

    def assignment(self, values: tuple) -> dict:
        return {
            name: bool((values[position] - self._lows[position]) & weight)
            for name, position, weight in self._weights[""]
        }

    def next_states(self, u) -> list[tuple]:
        """The next states (value tuples) of a BDD over next bits only, in no set order.

        Reads the BDD's paths to TRUE (:meth:`_paths`) and expands the next
        bits a path leaves free; it is the hot loop of :func:`enumerate_automaton`.
        """
        out = []
        state_of, completions = self._state_of, self._completions
        for ones, seen in self._paths(u, True):
            free = self._all_next & ~seen
            for extra in completions.get(free) or self._complete(free):
                mask = ones | extra
                out.append(state_of.get(mask) or self._typed_state(mask))
        return out

    def _paths(self, node, value: bool) -> list[tuple[int, int]]:
        """The paths of ``node`` (negated when not ``value``) to TRUE, as bit masks.

        A path is ``(ones, seen)``: the next bits it sets to 1 and the next
        bits it reads. Walks the BDD directly (complemented edges flip the
        value, as in dd's own enumeration) and remembers the answer per
        node: the BDDs of successive states share most of their nodes. The
        paths of a BDD are a disjoint cover of its TRUE assignments, so an
        answer stays right for the function even if CUDD reorders meanwhile;
        the memo holds the nodes it keys, so CUDD cannot free and reuse them.
        """
        key = (node, value)
        known = self._memo.get(key)
        if known is not None:
            return known
        if node.negated:
            value = not value
        if node.var is None:
            found = [(0, 0)] if value else []
        else:
            _, low, high = self.bdd.succ(node)
            flag = self._next_bits[node.var][2]
            found = [(ones, seen | flag) for ones, seen in self._paths(low, value)]
            found += [(ones | flag, seen | flag) for ones, seen in self._paths(high, value)]
        self._memo[key] = found
        return found

    def _complete(self, free: int) -> list[int]:
        """Every assignment of the next bits in mask ``free``, as masks."""
        masks = [0]
        for flag in (1 << k for k in range(len(self._next_bits))):
            if free & flag:
                masks += [mask | flag for mask in masks]
        self._completions[free] = masks
        return masks

    def _typed_state(self, mask: int) -> tuple:
        """The value tuple of a full assignment of the next bits, given as a mask."""
        values = self._lows.copy()
        for position, weight, flag in self._next_bits.values():
            if mask & flag:
                values[position] += weight
        state = self.typed(values)
        self._state_of[mask] = state
        return state


def initial_states(game: SymbolicGame, start, init: str) -> list[tuple]:
    """The initial states (:func:`~gr1split.game.strategy.initial_nodes`), in value order."""
    codec = StateCodec(game)
    nodes = initial_nodes(game, start, init)
    picked = game.bdd.pick_iter(nodes, care_vars=game.state_bits)
    return sorted(codec.values(a, False) for a in picked)


def enumerate_automaton(game: SymbolicGame, plan: StrategyPlan, init: str,
                        max_nodes: int | None = None) -> Automaton:
    """The automaton of ``plan`` reachable from the initial nodes.

    The edges come in bulk (:mod:`gr1split.game.edges`): from the plan's own
    tables when its games listed them, else from the reachable sets computed
    here, whose size is checked before any edge is listed. The walk here
    numbers the nodes breadth-first. Raises :class:`AutomatonTooLarge` when
    there are more than ``max_nodes`` nodes (None: no limit).
    """
    masks = StateMasks(game)
    starts = [masks.mask(s) for s in initial_states(game, plan.start, init)]
    goals = [masks.mask(g) for g in plan.goal_states] if plan.goal_states else None
    if plan.tables is not None:
        tables = [[(table, memory)] for memory, table in enumerate(plan.tables)]
    else:
        reached = reached_by_memory(game, plan.moves, masks, starts, goals)
        _check_size(sum(int(game.bdd.count(s, nvars=len(game.state_bits))) for s in reached),
                    max_nodes)
        tables = []
        for memory, moves in enumerate(plan.moves):
            listed = edge_tables(game, masks, [reached[memory] & r for r, _ in moves])
            tables.append(list(zip(listed, (after for _, after in moves))))
    spec = game.spec
    automaton = Automaton(
        {n: v.domain for n, v in spec.env_vars.items()},
        {n: v.domain for n, v in spec.sys_vars.items()},
    )
    # Per memory value, the node of each state mask seen with it.
    index: list[dict[int, int]] = [{} for _ in tables]
    node_masks: list[int] = []

    def node(mask: int, memory: int) -> int:
        """The node (mask, memory) reached by a move into ``mask`` that keeps ``memory``."""
        if goals is not None and mask == goals[memory]:
            memory = (memory + 1) % len(goals)
        known = index[memory].get(mask)
        if known is None:
            _check_size(len(node_masks) + 1, max_nodes)
            known = index[memory][mask] = len(node_masks)
            node_masks.append(mask)
            automaton.states.append(masks.state(mask))
            automaton.memory.append(memory)
        return known

    for mask in starts:
        automaton.initial.append(node(mask, 0))
    done = 0
    while done < len(node_masks):
        source = node_masks[done]
        moves = tables[automaton.memory[done]]
        # In value order, so by input first: one successor per legal input.
        # (A table lists each source's targets in value order already.)
        if len(moves) == 1:
            table, after = moves[0]
            seen, goal = index[after], goals[after] if goals is not None else None
            successors = []
            for target in table.get(source, ()):
                known = seen.get(target) if target != goal else None
                successors.append(node(target, after) if known is None else known)
        else:
            successors = [node(target, after) for target, after in
                          sorted((target, after) for table, after in moves
                                 for target in table.get(source, ()))]
        automaton.next.append(successors)
        done += 1
    return automaton


def _check_size(nodes: int, max_nodes: int | None) -> None:
    if max_nodes is not None and nodes > max_nodes:
        raise AutomatonTooLarge(
            f"the strategy automaton has more than {max_nodes} nodes (--max-nodes): "
            "write it symbolically with --format bdd|aiger, or raise --max-nodes"
        )
