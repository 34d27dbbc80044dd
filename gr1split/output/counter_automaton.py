"""The explicit counter-strategy automaton and its files (DESIGN section 9).

:func:`enumerate_counter` walks a :class:`gr1split.game.counter.CounterStrategy`
breadth-first from its initial nodes. A node is a state with the memory
(guarantee j kept false, assumption i worked towards; its ring r of Z is the
state's rank), the input the environment plays there, and one successor per
system answer legal after that input, in value order (none: the system is
stuck). The memory moves to i⊕1 on a transition where φi holds, and to a
fresh guarantee (the least j whose ``Y[r'][j]`` holds the state) when the
play drops to a smaller ring r'. Nodes come in discovery order, successors in
value order, so the automaton depends on the spec alone.

JSON (schema ``gr1split-counterstrategy`` version 1): ``{"format", "version",
"env_vars", "sys_vars", "initial_input": {...}, "initial": [ids], "nodes":
[{"id", "state", "input", "memory": {"guarantee", "assumption", "ring"},
"next"}]}``, one node a line; indices are 0-based positions in sys_prog and
env_prog (an empty list is one formula TRUE, index 0). DOT: one Graphviz node
per automaton node, labelled with its state, input and memory.
"""

from __future__ import annotations

import io
import json
from dataclasses import dataclass, field

from gr1split.game.counter import CounterStrategy
from gr1split.output.automaton import StateCodec
from gr1split.output.strategy_file import show_value
from gr1split.output.writers import write_dot_graph

FORMAT_NAME = "gr1split-counterstrategy"
FORMAT_VERSION = 1


@dataclass
class CounterAutomaton:
    """Nodes (state, memory) with the environment's input and the successors."""

    env_vars: dict[str, str | list[int]]
    sys_vars: dict[str, str | list[int]]
    initial_input: tuple = ()
    states: list[tuple] = field(default_factory=list)  # env vars then sys vars
    inputs: list[tuple] = field(default_factory=list)  # the input played at the node
    memory: list[tuple[int, int, int]] = field(default_factory=list)  # (j, i, r)
    next: list[list[int]] = field(default_factory=list)
    initial: list[int] = field(default_factory=list)


def enumerate_counter(strategy: CounterStrategy, init: str) -> CounterAutomaton:
    """The automaton of ``strategy`` reachable from its initial nodes under ``init``."""
    game = strategy.game
    bdd = game.bdd
    spec = game.spec
    codec = StateCodec(game)
    n_env = len(spec.env_vars)
    auto = CounterAutomaton({n: v.domain for n, v in spec.env_vars.items()},
                            {n: v.domain for n, v in spec.sys_vars.items()})
    x0 = strategy.initial_input(init)
    auto.initial_input = input_values(game, codec, x0)
    index: dict[tuple, int] = {}
    known: dict[tuple, tuple[dict, int]] = {}  # state -> (its bits, its rank)

    def in_set(assignment: dict):
        return lambda u: bdd.let(assignment, u) == bdd.true

    def seen(state: tuple) -> tuple[dict, int]:
        if state not in known:
            assignment = codec.assignment(state)
            known[state] = (assignment, strategy.rank(in_set(assignment)))
        return known[state]

    def node(state: tuple, j: int, i: int, r: int) -> int:
        key = (state, j, i)
        if key not in index:
            index[key] = len(auto.states)
            auto.states.append(state)
            auto.memory.append((j, i, r))
            auto.next.append([])
            auto.inputs.append(())
        return index[key]

    starts = sorted(codec.values(a, False) for a in
                    bdd.pick_iter(strategy.initial_states(init, x0), care_vars=game.state_bits))
    for state in starts:
        assignment, r = seen(state)
        auto.initial.append(node(state, strategy.guarantee(r, in_set(assignment)), 0, r))

    answers_at = _Cofactors(game, game.sys_trans)  # over (x', y')
    met_at = [_Cofactors(game, assumption) for assumption in game.env_prog]
    no_input = bdd.cube(dict.fromkeys(game.env_next, False))
    answer_lists: dict = {}  # the BDD of the legal y' -> their values, in value order
    count = len(game.env_prog)
    done = 0
    while done < len(auto.states):
        state = auto.states[done]
        current = seen(state)[0]
        j, i, r = auto.memory[done]
        played = bdd.let(current, strategy.moves(r, j, i))  # one input x': a cube
        x, x_bits = _cube_values(codec, played)
        x = x[:n_env]
        auto.inputs[done] = x
        legal = bdd.let(x_bits, answers_at.at(state, current))  # over y'
        if legal not in answer_lists:
            answer_lists[legal] = sorted(v[n_env:] for v in codec.next_states(legal & no_input))
        met_here = met_at[i].at(state, current)
        successors = []
        for y in answer_lists[legal]:
            nxt = x + y
            assignment, r_next = seen(nxt)
            met = met_here == bdd.true or (
                met_here != bdd.false and bdd.let(_primed(assignment), met_here) == bdd.true)
            i_next = (i + 1) % count if met else i
            j_next = strategy.guarantee(r_next, in_set(assignment)) if r_next < r else j
            successors.append(node(nxt, j_next, i_next, r_next))
        auto.next[done] = successors
        done += 1
    return auto


class _Cofactors:
    """``u`` with the current bits of a state fixed, cached by the values of the
    variables ``u`` reads (most states share a few projections)."""

    def __init__(self, game, u):
        support = game.bdd.support(u)
        self.read = [k for k, name in enumerate(game.spec.variables)
                     if any(b in support for b in game.bits[name])]
        self.bdd = game.bdd
        self.u = u
        self.cache: dict[tuple, object] = {}

    def at(self, state: tuple, current: dict):
        key = tuple(state[k] for k in self.read)
        hit = self.cache.get(key)
        if hit is None:
            hit = self.cache[key] = self.bdd.let(current, self.u)
        return hit


def input_values(game, codec: StateCodec, cube) -> tuple:
    """The input values of a cube over the current input bits."""
    picked = game.bdd.pick(cube, care_vars=game.env_bits)
    return codec.values({**picked, **dict.fromkeys(game.sys_bits, False)}, False)[
        : len(game.spec.env_vars)]


def _cube_values(codec: StateCodec, cube) -> tuple[tuple, dict]:
    """The next values fixed by a cube over next bits (bits it leaves free read 0),
    and the bits it fixes."""
    succ = codec.bdd.succ
    values = codec.lows
    bits = {}
    node, value = cube, True
    while True:
        if node.negated:
            value = not value
        if node.var is None:
            assert value, "not a cube"
            return codec.typed(values), bits
        _, low, high = succ(node)
        raised = low.var is None and value == low.negated  # the low branch is FALSE
        bits[node.var] = raised
        if raised:
            position, weight, _ = codec.next_bit(node.var)
            values[position] += weight
            node = high
        else:
            node = low


def _primed(assignment: dict) -> dict:
    return {name + "'": value for name, value in assignment.items()}


def to_json(auto: CounterAutomaton) -> str:
    """The JSON text of a counter-strategy, one node a line."""
    env_names, names = list(auto.env_vars), [*auto.env_vars, *auto.sys_vars]
    head = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "env_vars": auto.env_vars,
        "sys_vars": auto.sys_vars,
        "initial_input": dict(zip(env_names, auto.initial_input)),
        "initial": auto.initial,
    }
    lines = [json.dumps(head)[:-1] + ', "nodes": [']
    last = len(auto.states) - 1
    for k, (state, x, (j, i, r), successors) in enumerate(
        zip(auto.states, auto.inputs, auto.memory, auto.next)
    ):
        node = {"id": k, "state": dict(zip(names, state)), "input": dict(zip(env_names, x)),
                "memory": {"guarantee": j, "assumption": i, "ring": r}, "next": successors}
        lines.append(json.dumps(node) + ("," if k < last else ""))
    lines.append("]}")
    return "\n".join(lines) + "\n"


def to_dot(auto: CounterAutomaton) -> str:
    """The Graphviz DOT text of a counter-strategy; a stuck node is drawn red."""
    env_names, names = list(auto.env_vars), [*auto.env_vars, *auto.sys_vars]

    def show(pairs) -> str:
        return ", ".join(f"{n}={show_value(v)}" for n, v in pairs)

    nodes = []
    for k, (state, x, (j, i, r)) in enumerate(zip(auto.states, auto.inputs, auto.memory)):
        label = (f"{k}: {show(zip(names, state))}\\ninput {show(zip(env_names, x))}"
                 f"\\nguarantee {j}, assumption {i}, ring {r}")
        stuck = ", color=red" if not auto.next[k] else ""
        nodes.append(f'  n{k} [label="{label}"{stuck}];')
    head = (f'  label="initial input {show(zip(env_names, auto.initial_input))}";',)
    text = io.StringIO()
    write_dot_graph(text, "counterstrategy", nodes, auto.initial, auto.next, head)
    return text.getvalue()


def render(auto: CounterAutomaton, fmt: str) -> str:
    if fmt == "json":
        return to_json(auto)
    if fmt == "dot":
        return to_dot(auto)
    raise ValueError(f"unknown output format {fmt!r}; expected json or dot")
