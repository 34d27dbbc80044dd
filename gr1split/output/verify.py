"""The independent check of an explicit strategy automaton (DESIGN section 5).

A strategy file (JSON, ``"format": "gr1split-strategy"``, version 1) lists the
nodes of a Mealy automaton: each node carries a full state ``s = (x, y)``, and
``next`` lists its successors, one per legal input (the successor's state
carries the input ``x'`` and the system's answer ``y'``). :func:`verify`
decides whether the automaton wins the spec's game, without the solver: it
enumerates explicit states and evaluates the spec's formulas on them
(:mod:`gr1split.output.predicates`: each formula compiled once, by
:func:`gr1split.lang.formula.compile_tree`, or walked when too deep). Its
checks, in order (the first violation found is the one reported):

1. **Initial.** Every initial node satisfies θe ∧ θs. With
   ``init="forall-exists"`` every input ``x`` (in its domain) with θe(x) is the
   input part of some initial node; with ``init="all"`` every state (in the
   domains) with θe ∧ θs is the state of some initial node.
2. **Inputs.** Every node answers every legal input: for each ``x'`` in the
   domain with ρe(s, x') some successor carries ``x'``; and no node has two
   successors for the same input (the automaton must be deterministic).
3. **Safety.** Every edge ``s -> s'`` satisfies ρs(s, s') (the domains hold
   already: the file's states are checked against them when it is read).
4. **Liveness.** On every cycle of legal edges on which each assumption φi
   holds somewhere, each guarantee ψj holds somewhere too. Every liveness
   formula is read on an edge ``(s, s')`` (a state formula ignores ``s'``; a
   transition goal of DESIGN section 7 reads both). For each ψj: drop the
   edges where ψj holds and look for a strongly connected part with at least
   one edge in which every φi holds on some inner edge; such a part contains
   a fair cycle that avoids ψj forever, so the strategy loses. Empty
   ``env_prog`` is one assumption TRUE, empty ``sys_prog`` one guarantee TRUE.

Every node of the file is checked, reachable from an initial node or not. A
node with no successors is fine when the environment has no legal move there
(the play ends; the system wins). Edges on inputs that ρe forbids are never
played: check 3 still holds them to ρs, but check 4 ignores them.

Formula values are cached per projection of the state on the variables the
formula reads, so each distinct (projection, next projection) pair is
evaluated once, however many nodes or edges share it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

from gr1split.lang.spec import Spec
from gr1split.output.graph import EdgeGraph
from gr1split.output.predicates import InputSpace, Predicate, conjunctions, lowest, predicates
from gr1split.output.strategy_file import (
    StrategyFile,
    load_strategy,
    read_strategy,
    show_state,
)

INIT_MODES = ("forall-exists", "all")

__all__ = ["INIT_MODES", "Verdict", "load_strategy", "read_strategy", "verify"]


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`verify`.

    ``failed`` names the check that failed ("init", "inputs", "safety",
    "liveness"), ``problem`` describes the first violation (the node, its
    state, the input and the formula), both None when ``ok``.
    """

    ok: bool
    problem: str | None
    failed: str | None
    nodes: int
    edges: int
    initial: int


# Nodes the liveness check's searches must cover in all before they are
# handed to a fan-out (forking the workers costs about 0.2 s; one search of
# the 30x30 gridworld's 92,000-node part takes about 0.5 s).
FAN_OUT_NODES = 100_000


class Violation(Exception):
    """The first violation a checker finds: which check failed, and how."""

    def __init__(self, failed: str, problem: str):
        super().__init__(problem)
        self.failed = failed
        self.problem = problem


def verify(spec: Spec, data: dict | StrategyFile, init: str = "forall-exists",
           source: str = "<strategy>", fan_out=None) -> Verdict:
    """Check the strategy ``data`` against ``spec``; see the module doc.

    ``data`` is the parsed JSON, or a file :func:`read_strategy` read and
    checked against this ``spec``. A schema problem (including declarations
    that differ from the spec's) is a :class:`SpecError` at ``source``; a
    losing strategy is a Verdict with ``ok`` False and the first violation
    in ``problem``. ``fan_out(task, items, names)``, when given, returns
    ``[task(item) for item in items]``, maybe in forked workers (the CLI's
    hands them to a :class:`gr1split.run.tasks.TaskPool`): on a large
    automaton the liveness check's searches, one per guarantee, go there.
    """
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")
    auto = checked(StrategyFile, data, source, spec)
    edges = sum(len(s) for s in auto.succ)
    try:
        checker = _Checker(spec, auto)
        checker.initial(init)
        legal = checker.inputs_answered()
        checker.safety()
        checker.liveness(legal, fan_out)
    except Violation as v:
        return Verdict(False, v.problem, v.failed, len(auto.states), edges, len(auto.initial))
    return Verdict(True, None, None, len(auto.states), edges, len(auto.initial))


def checked(kind: type, data, source: str, spec: Spec):
    """``data`` as a checked ``kind``: checked now, unless a reader did against ``spec``."""
    if not isinstance(data, StrategyFile):
        return kind(data, source, spec)
    if type(data) is not kind or data.spec is not spec:
        raise ValueError(f"a {type(data).__name__} read for another spec or schema; "
                         f"expected a {kind.__name__} read against this spec")
    return data


class _Checker:
    """The four checks of the module doc, on one automaton."""

    def __init__(self, spec: Spec, auto: StrategyFile):
        self.spec = spec
        self.auto = auto
        pos = auto.position
        self.n_env = len(auto.env_names)
        self.env_init = predicates(spec, "env_init", pos)
        self.sys_init = predicates(spec, "sys_init", pos)
        self.env_safety = predicates(spec, "env_safety", pos)
        self.sys_safety = predicates(spec, "sys_safety", pos)
        self.env_prog = predicates(spec, "env_prog", pos)
        self.sys_prog = predicates(spec, "sys_prog", pos)
        values = [
            [False, True] if d is None else list(range(d[0], d[1] + 1)) for d in auto.domains
        ]
        self.inputs = InputSpace(values[: self.n_env])
        self.sys_values = values[self.n_env:]
        numbers: dict[tuple, int] = {}  # input number per env part seen
        self.node_input = []  # the input each node carries, by number
        for state in auto.states:
            x = state[: self.n_env]
            if x not in numbers:
                numbers[x] = self.inputs.number(x)
            self.node_input.append(numbers[x])

    def show_input(self, k: int) -> str:
        return show_state(self.auto.env_names, self.inputs.decode(k), "'")

    # -- 1. initial

    def initial(self, init: str) -> None:
        auto, inputs = self.auto, self.inputs
        for u in auto.initial:
            state = auto.states[u]
            for pred in self.env_init + self.sys_init:
                if not pred.on_state(state):
                    raise Violation("init", f"initial {auto.show(u)} violates {pred}")
        allowed = inputs.every  # θe, as a set of inputs
        for pred in self.env_init:
            allowed &= inputs.where(pred.cur, pred.value)
        if init == "forall-exists":
            have = 0
            for u in auto.initial:
                have |= 1 << self.node_input[u]
            missing = allowed & ~have
            if missing:
                x = inputs.decode(lowest(missing))
                raise Violation(
                    "init",
                    f"the initial input {show_state(auto.env_names, x)} satisfies env_init, "
                    "but no initial node has it",
                )
            return
        have = {auto.states[u] for u in auto.initial}
        for k in inputs.numbers(allowed):
            x = inputs.decode(k)
            for y in itertools.product(*self.sys_values):
                state = x + y
                if state not in have and all(p.on_state(state) for p in self.sys_init):
                    raise Violation(
                        "init",
                        f"the state {show_state(auto.names, state)} satisfies env_init and "
                        "sys_init, but no initial node has it (--init all)",
                    )

    # -- 2. inputs

    def legal_inputs(self) -> list[int]:
        """Per node, the inputs ρe allows there, as a bit set (see :class:`InputSpace`).

        The formulas are taken in groups that read the same variables
        (:class:`~gr1split.output.predicates.Conjunction`), each group once
        per distinct current projection, with only the test its current
        values leave.
        """
        auto, inputs = self.auto, self.inputs
        constant = inputs.every  # the formulas that read no current value
        varying = []
        for group in conjunctions(self.env_safety):
            if not group.cur:
                constant &= inputs.where(group.nxt, lambda x, group=group: group.value((), x))
                continue
            cids, ckeys = auto.ids(group.cur)
            allowed = [inputs.passing(group.nxt, group.at(key)) for key in ckeys]
            varying.append((cids, allowed))
        masks = [constant] * len(auto.states)
        for cids, allowed in varying:
            masks = [mask & allowed[c] for mask, c in zip(masks, cids)]
        return masks

    def inputs_answered(self) -> list[int]:
        """Check 2; returns the legal-input bit set of every node."""
        auto = self.auto
        node_input = self.node_input
        legal = self.legal_inputs()
        for u, vs in enumerate(auto.succ):
            seen = 0
            first = {}
            for v in vs:
                k = node_input[v]
                if k in first:
                    raise Violation(
                        "inputs",
                        f"{auto.show(u)} has two successors for the input {self.show_input(k)}: "
                        f"nodes {first[k]} and {v} (the automaton must be deterministic)",
                    )
                first[k] = v
                seen |= 1 << k
            missing = legal[u] & ~seen
            if missing:
                k = lowest(missing)
                raise Violation(
                    "inputs",
                    f"{auto.show(u)} does not answer the legal input {self.show_input(k)}: "
                    "no successor carries it",
                )
        return legal

    # -- 3. safety

    def safety(self) -> None:
        """Check 3: ρs on every edge; reports the first edge in node order.

        The formulas that read the same variables (a gridworld's walls: one
        formula a cell, each reading x' and y') are checked together, in one
        pass over the edges, each distinct projection of an edge on their
        variables tested once on them all (30x30 gridworld, 92 formulas in 3
        groups: 0.2 s against 4.2 s a formula at a time). The violation
        reported is the first formula, in spec order, broken on the first
        edge that breaks one.
        """
        auto = self.auto
        first = None  # (u, position in succ[u]) of the first edge found broken
        for group in conjunctions(self.sys_safety):
            cids, ckeys = auto.ids(group.cur)
            nids, nkeys = auto.ids(group.nxt)
            width = len(nkeys)
            table: dict[int, bool] = {}
            found = None
            for u, vs in enumerate(auto.succ):
                if first is not None and u > first[0]:
                    break
                base = cids[u] * width
                for pos, v in enumerate(vs):
                    key = base + nids[v]
                    holds = table.get(key)
                    if holds is None:
                        holds = table[key] = group.value(ckeys[cids[u]], nkeys[nids[v]])
                    if not holds:
                        found = (u, pos)
                        break
                if found:
                    break
            if found and (first is None or found < first):
                first = found
        if first is not None:
            u, pos = first
            v = auto.succ[u][pos]
            state, successor = auto.states[u], auto.states[v]
            pred = next(
                pred for pred in self.sys_safety
                if not pred.value(tuple(state[i] for i in pred.cur),
                                  tuple(successor[i] for i in pred.nxt))
            )
            raise Violation(
                "safety",
                f"the edge from {auto.show(u)} to {auto.show(v)} "
                f"(input {self.show_input(self.node_input[v])}) "
                f"violates {pred}",
            )

    # -- 4. liveness

    def edge_labels(self, succ: list[list[int]]) -> list[list[int]]:
        """Per edge of ``succ``, the bit set of the liveness formulas that hold on it.

        Bit i is φi (i < m), bit m + j is ψj. A state formula is evaluated
        once per distinct projection of a node and labels all its out-edges;
        a transition formula is evaluated once per distinct projected edge.
        """
        auto = self.auto
        preds = self.env_prog + self.sys_prog
        at_node = [0] * len(succ)
        for bit_no, pred in enumerate(preds):
            if pred.primed:
                continue
            bit = 1 << bit_no
            cids, ckeys = auto.ids(pred.cur)
            holds = [pred.value(key) for key in ckeys]
            for u, c in enumerate(cids):
                if holds[c]:
                    at_node[u] |= bit
        labels = [[at_node[u]] * len(vs) for u, vs in enumerate(succ)]
        for bit_no, pred in enumerate(preds):
            if not pred.primed:
                continue
            bit = 1 << bit_no
            cids, ckeys = auto.ids(pred.cur)
            nids, nkeys = auto.ids(pred.nxt)
            width = len(nkeys)
            table: dict[int, bool] = {}
            for u, vs in enumerate(succ):
                base = cids[u] * width
                row = labels[u]
                for pos, v in enumerate(vs):
                    key = base + nids[v]
                    holds = table.get(key)
                    if holds is None:
                        holds = table[key] = pred.value(ckeys[cids[u]], nkeys[nids[v]])
                    if holds:
                        row[pos] |= bit
        return labels

    def liveness(self, legal: list[int], fan_out=None) -> None:
        """Check 4, per strongly connected part, on the legal edges.

        A fair cycle avoiding ψj lies in a fair strongly connected part of the
        whole graph, so only those parts are searched again, one guarantee at
        a time, without the edges where the guarantee holds. Those searches
        are independent: with ``fan_out`` (see :func:`verify`) and at least
        :data:`FAN_OUT_NODES` nodes to search in all, they run there, and
        the violation reported is the same, the first in (part, guarantee)
        order.
        """
        if not self.sys_prog:
            return  # one guarantee TRUE: holds on every edge
        auto = self.auto
        node_input = self.node_input
        succ = [
            [v for v in vs if legal[u] >> node_input[v] & 1] for u, vs in enumerate(auto.succ)
        ]
        m = len(self.env_prog)
        graph = EdgeGraph(succ, self.edge_labels(succ), (1 << m) - 1)
        parts = graph.fair_parts(range(len(succ)), 0)
        searches = [(k, m + j) for k, (part, seen) in enumerate(parts)
                    for j in range(len(self.sys_prog)) if seen & 1 << (m + j)]

        def inner_part(search: tuple[int, int]) -> list[int] | None:
            """For (k, bit): the nodes of the first fair part of part k without the
            edges labelled ``bit`` (a guarantee's), or None."""
            k, bit = search
            inner = graph.fair_parts(parts[k][0], 1 << bit)
            return inner[0][0] if inner else None

        size = sum(len(parts[k][0]) for k, _ in searches)
        if fan_out is not None and len(searches) > 1 and size >= FAN_OUT_NODES:
            names = [f"part {k + 1}, guarantee {bit - m + 1}" for k, bit in searches]
            found = dict(zip(searches, fan_out(inner_part, searches, names)))
        else:
            found = None  # searched below, in order, up to the first violation
        for k, (part, seen) in enumerate(parts):
            for j, goal in enumerate(self.sys_prog):
                bad = part  # ψj holds nowhere in the part: the part itself
                if seen & 1 << (m + j):
                    bad = found[(k, m + j)] if found is not None else inner_part((k, m + j))
                    if bad is None:
                        continue
                cycle = graph.fair_cycle(bad, 1 << (m + j))
                raise Violation("liveness", self.describe(bad, cycle, goal))

    def describe(self, part: list[int], cycle: list[int], goal: Predicate) -> str:
        shown = " -> ".join(str(u) for u in cycle[:24])
        if len(cycle) > 24:
            shown += " -> ..."
        fair = (
            "on which every env_prog assumption holds somewhere"
            if self.env_prog
            else "(env_prog is empty, so every cycle is fair)"
        )
        return (
            f"the guarantee {goal} never holds on a cycle {fair}: {self.auto.show(cycle[0])} "
            f"lies on the cycle {shown}, inside a strongly connected part of "
            f"{len(part)} node(s) where the play can stay forever"
        )
