"""The strategy as BDDs, never enumerated, and its file (schema ``gr1split-symbolic-strategy``).

:func:`build_symbolic` turns a :class:`~gr1split.output.automaton.StrategyPlan`
into three relations over the game's bits and the memory bits:

- ``strategy(s, m, x', y')``: at state ``s`` with memory ``m``, the answer
  ``y'`` to a legal input ``x'``; a function of ``(s, m, x')`` wherever it is
  defined (false on inputs ρe forbids and where the plan has no move);
- ``memory_update(s, m, x', y', m')``: the memory after the move, a function
  of ``(s, m, x', y')`` (for the decomposed solver it includes the arrival
  rule of DESIGN section 4: reaching goal k with memory k moves it to k⊕1);
  exact on the moves ``strategy`` allows, anything on the others (so it
  reads only the memory and the goal for the decomposed solver);
- ``initial(s, m)``: the initial nodes
  (:func:`~gr1split.game.strategy.initial_nodes`). ``forall-exists``: for
  each input allowed by θe, the least output (value order) allowed by θs
  inside the winning states; ``all``: every state with θe ∧ θs. The memory
  is 0, moved on by the arrival rule when the state is goal 0 itself.

The memory value ``m`` (0 .. count-1) is stored in the bits ``@memory@0 ..``
(least significant first, a name no spec variable can have), each with a
next copy ``@memory@k'``; with one memory value there are no memory bits.
With CUDD they are declared above every other bit, so each relation is a
decision on the memory over the per-memory BDDs: the union over memory values
costs a few nodes, not a pass over every move (40x40 gridworld, 10 goals:
the relations took 8.7 s with the memory bits at the bottom).

:func:`write_symbolic` writes the three BDDs in ``dd``'s JSON dump format
(what ``dd.cudd.BDD.load`` and ``dd.autoref.BDD.load`` read), node by node
to the stream, plus a header line; README.md documents the file.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import IO

from gr1split.game.encode import SymbolicGame
from gr1split.game.strategy import initial_nodes
from gr1split.output.automaton import StateCodec, StrategyPlan

FORMAT_NAME = "gr1split-symbolic-strategy"
FORMAT_VERSION = 1
MEMORY_PREFIX = "@memory@"
ROOTS = ("strategy", "memory_update", "initial")


@dataclass
class SymbolicStrategy:
    """A winning strategy as relations in the game's BDD manager (see the module doc)."""

    game: SymbolicGame
    init: str
    method: str
    memory_values: int
    memory_bits: list[str]  # least significant first; next copies end in "'"
    strategy: object
    memory_update: object
    initial: object

    @property
    def memory_next(self) -> list[str]:
        return [b + "'" for b in self.memory_bits]

    def memory_is(self, value: int, primed: bool):
        """The cube ``m = value`` over the current (or next) memory bits."""
        bdd = self.game.bdd
        cube = bdd.true
        for i, name in enumerate(self.memory_bits):
            bit = bdd.var(name + "'" if primed else name)
            cube &= bit if (value >> i) & 1 else ~bit
        return cube


def memory_bit_names(count: int) -> list[str]:
    """The bits that hold a memory value 0 .. count-1, least significant first."""
    return [f"{MEMORY_PREFIX}{i}" for i in range((count - 1).bit_length())]


def build_symbolic(game: SymbolicGame, plan: StrategyPlan, init: str,
                   method: str) -> SymbolicStrategy:
    """The relations of the module doc, from the plan's per-memory moves."""
    bdd = game.bdd
    count = len(plan.moves)
    names = memory_bit_names(count)
    if names and names[0] not in bdd.vars:  # (declared by an earlier build on this game)
        game.manager.declare_on_top([bit for name in names for bit in (name, name + "'")])
        for name in names:
            game.manager.pair(name, name + "'")
    built = SymbolicStrategy(game, init, method, count, names, bdd.false, bdd.false, bdd.false)
    codec = StateCodec(game)
    goal_cubes = None
    if plan.goal_states is not None:
        goal_cubes = []
        for state in plan.goal_states:
            cube = bdd.cube(codec.assignment(state))
            goal_cubes.append((cube, game.prime(cube)))

    def arrive(memory: int, primed: bool):
        """Memory ``memory`` after a move, with the arrival rule on the state reached."""
        if goal_cubes is None:
            return built.memory_is(memory, primed)
        at_goal = goal_cubes[memory][primed]
        moved_on = built.memory_is((memory + 1) % count, primed)
        return (at_goal & moved_on) | (~at_goal & built.memory_is(memory, primed))

    strategy = update = bdd.false
    for memory, moves in enumerate(plan.moves):
        here = built.memory_is(memory, False)
        for relation, after in moves:
            move = here & relation
            strategy |= move
            # With one move per memory the move need not be named: the update is
            # exact on the strategy's moves, and what it says elsewhere is never played.
            update |= (here if len(moves) == 1 else move) & arrive(after, True)
    built.strategy = strategy
    built.memory_update = update
    built.initial = initial_nodes(game, plan.start, init) & arrive(0, False)
    return built


def spec_digest(text: str) -> str:
    """The SHA-256 of the spec's text as read (UTF-8), hex."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def header(strategy: SymbolicStrategy) -> dict:
    """The ``gr1split`` header: variables, their bits, the memory, the spec's hash."""
    game = strategy.game
    spec = game.spec

    def declared(variables: dict) -> dict:
        return {
            name: {
                "domain": "bool" if v.is_bool else [v.lo, v.hi],
                "bits": game.bits[name],
            }
            for name, v in variables.items()
        }

    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "spec": {"source": spec.source, "sha256": spec_digest(spec.text)},
        "init": strategy.init,
        "method": strategy.method,
        "env_vars": declared(spec.env_vars),
        "sys_vars": declared(spec.sys_vars),
        "memory": {"values": strategy.memory_values, "bits": strategy.memory_bits},
        "roots": {
            "strategy": "s, m, x' -> y' (the answer to each legal input)",
            "memory_update": "s, m, x', y' -> m'",
            "initial": "s, m (the initial nodes)",
        },
    }


def write_symbolic(strategy: SymbolicStrategy, stream: IO[str]) -> int:
    """Write the strategy file to ``stream``; returns the number of BDD nodes written.

    The layout is ``dd``'s (``dd._copy.dump_json``): one JSON member a line,
    ``"level_of_var"`` first, then one line per node, ``"id": [level, low,
    high]`` (children before parents; an edge is a node id, negative when
    complemented, or ``"T"`` / ``"F"``), and ``"roots"`` last (1 is TRUE,
    -1 FALSE). Node ids count from 2 in writing order. The header shares the
    first line with ``"level_of_var"``: dd's reader takes a line's
    ``level_of_var`` and ignores the rest of it, so ``bdd.load`` reads the
    file as it is and ``json.load`` sees the header as the key ``gr1split``.
    """
    bdd = strategy.game.bdd
    # The file's levels: the manager's order without its scratch variables
    # (Manager.copies_below), numbered from 0.
    scratch = strategy.game.manager.scratch
    written = [var for var in sorted(bdd.vars, key=bdd.level_of_var) if var not in scratch]
    levels = {var: k for k, var in enumerate(written)}
    file_level = {bdd.level_of_var(var): k for var, k in levels.items()}
    stream.write("{\n")
    stream.write(f'"gr1split": {json.dumps(header(strategy))}, '
                 f'"level_of_var": {json.dumps(levels)},\n')
    lines: list[str] = []
    nodes_written = 0

    def signed(edge: int) -> int:
        """A fold value (2n, or 2n + 1 when complemented) as the file's number:
        n, or -n; TRUE is 1 and FALSE -1."""
        return -(edge >> 1) if edge & 1 else edge >> 1

    def text(edge: int) -> str:
        """An edge inside a node: "T", "F", or a signed node number."""
        return '"T"' if edge == 2 else '"F"' if edge == 3 else str(signed(edge))

    def line(level: int, low: int, high: int) -> int:
        nonlocal nodes_written
        nodes_written += 1
        number = nodes_written + 1  # numbered from 2, after its children
        lines.append(f'"{number}": [{file_level[level]}, {text(low)}, {text(high)}],\n')
        if len(lines) >= 10_000:
            stream.write("".join(lines))
            lines.clear()
        return 2 * number

    value = strategy.game.manager.post_order(line, 2)  # TRUE is 1, as a signed number
    roots = {name: signed(value(getattr(strategy, name))) for name in ROOTS}
    stream.write("".join(lines))
    stream.write(f'"roots": {json.dumps(roots)}\n}}\n')
    return nodes_written
