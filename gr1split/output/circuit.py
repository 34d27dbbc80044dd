"""The strategy as a controller circuit, as SYNTCOMP takes one (AIGER).

The circuit's inputs are the environment's bits, its outputs the system's
bits, and its latches hold the last state (every bit of s), the goal memory
and one more latch, ``initialised``. Every step reads the input x' and
answers, in the same step (Mealy), the output y'. AIGER latches start at 0,
so the first step is told apart by ``initialised`` = 0:

- first step: the input is the initial input x0; the output is the initial
  answer y0 of the symbolic strategy's ``initial`` relation (for each x0 the
  least y0 it allows, value order), and the memory latches take the initial
  memory of (x0, y0);
- later steps: the output is ``strategy(s, m, x')``, the memory latches take
  ``memory_update(s, m, x', y')``;
- in both, the state latches take (x', y') and ``initialised`` takes 1.

Outside the strategy's domain D(s, m, x') = ∃y'. strategy (states outside
the region a memory value's moves cover, which no play reaches, and inputs
ρe forbids) a step's answer is never played, so each later
function is first restricted to D (CUDD's generalized cofactor: equal to the
function on D, whatever is smallest elsewhere), and each first-step function
to the initial inputs. On the 40x40 gridworld (10 goals) the functions
shrink from 1.68 million shared BDD nodes to 1.02 million.

Each function is a BDD read as a multiplexer tree: a BDD node on bit v with
children h, l is ITE(v, h, l), at most three AND gates, and the graph's
structural hashing shares equal gates across all functions. A BDD variable
becomes a literal: a current state or memory bit its latch, a next input bit
its input, a next output bit the output already built (the state latches
of the system's bits take those). No function reads an output: the memory's
next value has the answer folded in, ∃y'. strategy ∧ memory_update, so a
reader that builds BDDs gate by gate never composes one function into
another.
"""

from __future__ import annotations

from gr1split.game.strategy import least_output
from gr1split.output.aiger_format import TRUE, AndInverterGraph
from gr1split.output.symbolic import SymbolicStrategy, header

INITIALISED = "initialised"


def state_latch(bit: str) -> str:
    """The latch that holds state bit ``bit``."""
    return f"state:{bit}"


def memory_latch(k: int) -> str:
    """The latch that holds memory bit k (least significant first)."""
    return f"memory@{k}"


def build_circuit(strategy: SymbolicStrategy) -> AndInverterGraph:
    """The controller circuit of the module doc."""
    game = strategy.game
    bdd = game.bdd
    latch_bits = [*game.state_bits, *strategy.memory_bits]
    graph = AndInverterGraph(
        inputs=list(game.env_bits),
        latches=[*map(state_latch, game.state_bits),
                 *map(memory_latch, range(len(strategy.memory_bits))), INITIALISED],
    )
    literal = {b + "'": graph.input_literal(k) for k, b in enumerate(game.env_bits)}
    literal.update({b: graph.latch_literal(k) for k, b in enumerate(latch_bits)})
    initialised = graph.latch_literal(len(latch_bits))
    alive = []  # every converted BDD stays referenced (Manager.post_order's memo)
    by_level: list = []  # each level's literal, as of the current conversion
    graph_mux = graph.mux

    def mux(level: int, low: int, high: int) -> int:
        return graph_mux(by_level[level], high, low)

    literal_of = game.manager.post_order(mux, TRUE, high_first=True)

    def convert(u) -> int:
        """The literal of BDD ``u`` under ``literal``."""
        alive.append(u)
        # By level: no node is made while converting, so no reordering moves a level.
        # (None for the bits no function reads: the next memory bits.)
        by_level[:] = [literal.get(bdd.var_at_level(level)) for level in range(len(bdd.vars))]
        return literal_of(u)

    # The initial answer and memory, read on the next bits: on the first step
    # the input pins carry x0 and the output pins y0.
    initial_state = least_output(game, bdd.exist(strategy.memory_bits, strategy.initial),
                                 game.sys_bits_msb_first)
    initial = initial_state & strategy.initial
    first = game.prime(initial_state)
    domain = bdd.exist(game.sys_next, strategy.strategy)
    first_inputs = bdd.exist(game.sys_next, first)

    def later(function) -> int:
        return convert(game.manager.restrict(function, domain))

    def start(function) -> int:
        return convert(game.manager.restrict(function, first_inputs))

    # Each output bit's function ∃y'. strategy ∧ y'_b, fused (CUDD's AndAbstract):
    # the conjunction is never built (30x30 gridworld: 1.2 s against 2.2 s).
    and_exists = game.manager.and_exists
    outputs = []
    for bit in game.sys_bits:
        answer = bdd.var(bit + "'")
        outputs.append(graph.ite(initialised,
                                 later(and_exists(strategy.strategy, answer, game.sys_next)),
                                 start(and_exists(first, answer, game.sys_next))))
    for bit, lit in zip(game.sys_bits, outputs):
        literal[bit + "'"] = lit
        graph.outputs.append((bit, lit))
    # The memory's next value, with the answer folded in (y' is a function of s, m, x'),
    # so that no function reads an output: ∃y', m'. strategy ∧ memory_update ∧ m'_b.
    chosen = game.sys_next + strategy.memory_next
    memory_next = []
    for bit in strategy.memory_bits:
        memory = and_exists(strategy.strategy, strategy.memory_update & bdd.var(bit + "'"),
                            chosen)
        first_memory = game.prime(bdd.exist(game.sys_bits + strategy.memory_bits,
                                            initial & bdd.var(bit)))
        memory_next.append(graph.ite(initialised, later(memory), start(first_memory)))
    graph.latch_next = [
        *(literal[b + "'"] for b in game.state_bits),
        *memory_next,
        TRUE,
    ]
    info = header(strategy)
    graph.comments = [
        f"{info['format']} version {info['version']}: a controller written by gr1split",
        f"spec {info['spec']['source']} sha256 {info['spec']['sha256']}",
        f"init {strategy.init}, method {strategy.method}, "
        f"memory values {strategy.memory_values}",
        "inputs: environment bits; outputs: system bits (an integer x in lo..hi is "
        "x - lo in bits x@0.. least significant first)",
        "latches: state:BIT the last state, memory@K the goal memory, "
        "initialised 0 on the first step only",
    ]
    return graph
