"""The independent check of an explicit counter-strategy (DESIGN section 9).

A counter-strategy file (JSON, ``"format": "gr1split-counterstrategy"``,
version 1) lists the nodes of the environment's automaton: each node carries a
state ``s``, the input ``x'`` the environment plays there, and ``next``, one
successor per system answer legal after that input (the successor's state is
``(x', y')``). :func:`verify_counter` decides whether the automaton wins for
the environment, without the solver: it enumerates explicit values and
evaluates the spec's formula trees. Its checks, in order (the first violation
found is the one reported):

1. **Initial.** With ``init="forall-exists"``: ``initial_input`` satisfies θe;
   every initial node has that input and satisfies θs; and every system value
   y with θs(x0, y) (in its domain) is the state of some initial node (none:
   the spec is lost at the start). With ``init="all"``: some initial node
   exists, and every initial node satisfies θe ∧ θs.
2. **Inputs.** Every node's input satisfies ρe at its state.
3. **Answers.** Every successor of a node holds the node's input and an
   answer y' with ρs(s, x', y'); no two successors hold the same answer; and
   every legal answer has a successor. A node with no legal answer (``"next":
   []``) is a win for the environment: the system is stuck.
4. **Liveness**, on the nodes reachable from the initial ones, every formula
   read on an edge ``(s, s')`` (a state formula ignores ``s'``): for each
   assumption φi the edges where φi fails form no cycle (every infinite play
   meets φi infinitely often); and no strongly connected part has, for every
   guarantee ψj, an inner edge where ψj holds (every infinite play misses some
   ψj from some point on). Empty ``env_prog`` is one assumption TRUE, empty
   ``sys_prog`` one guarantee TRUE.

Formula values are cached per projection, and a node's legal answers are
found as a bit set over the answers, one formula at a time (as the strategy
verifier finds legal inputs).
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass

from gr1split.lang.spec import Spec
from gr1split.output.graph import EdgeGraph
from gr1split.output.predicates import (
    InputSpace,
    Predicate,
    conjunctions,
    lowest,
    predicates,
)
from gr1split.output.strategy_file import StrategyFile, load_strategy, read_strategy, show_state
from gr1split.output.verify import INIT_MODES, Violation, checked

FORMAT = "gr1split-counterstrategy"


class CounterFile(StrategyFile):
    """The checked contents of a counter-strategy file: states, inputs, successors."""

    FORMAT = FORMAT
    NODE_KEYS = ("id", "state", "input", "memory", "next")
    TOP_KEYS = ("format", "version", "env_vars", "sys_vars", "initial_input", "initial",
                "nodes")

    def __init__(self, data, source: str, spec: Spec | None, text: str | None = None):
        self.inputs: list[tuple] = []
        super().__init__(data, source, spec, text)
        self.initial_input = self.read_values("initial_input", data["initial_input"],
                                              self.env_names)

    def read_memory(self, k: int, memory) -> None:
        if not isinstance(memory, dict):
            raise self.error(f"node {k}: \"memory\" must be an object")

    def read_node(self, k: int, node: dict) -> None:
        self.inputs.append(self.read_values(f"node {k}: input", node["input"], self.env_names))


def load_counter(path: str, spec: Spec | None = None) -> dict:
    """Read a counter-strategy file and check its schema (see :func:`load_strategy`)."""
    return load_strategy(path, spec, CounterFile)


def read_counter(path: str, spec: Spec | None = None) -> CounterFile:
    """Read a counter-strategy file and check its schema (see :func:`read_strategy`)."""
    return read_strategy(path, spec, CounterFile)


@dataclass(frozen=True)
class CounterVerdict:
    """The outcome of :func:`verify_counter`; ``failed`` names the check
    ("init", "inputs", "answers", "liveness"), ``problem`` the first violation."""

    ok: bool
    problem: str | None
    failed: str | None
    nodes: int
    reachable: int


def verify_counter(spec: Spec, data: dict | CounterFile, init: str = "forall-exists",
                   source: str = "<counter-strategy>") -> CounterVerdict:
    """Check the counter-strategy ``data`` against ``spec``; see the module doc.

    ``data`` is the parsed JSON, or a file :func:`read_counter` read and
    checked against this ``spec``.
    """
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")
    auto = checked(CounterFile, data, source, spec)
    checker = _Checker(spec, auto)
    reachable = checker.reachable()
    try:
        checker.initial(init)
        checker.inputs_legal()
        checker.answers()
        checker.liveness(reachable)
    except Violation as v:
        return CounterVerdict(False, v.problem, v.failed, len(auto.states), len(reachable))
    return CounterVerdict(True, None, None, len(auto.states), len(reachable))


class _Checker:
    """The four checks of the module doc, on one counter-strategy."""

    def __init__(self, spec: Spec, auto: CounterFile):
        self.spec = spec
        self.auto = auto
        pos = auto.position
        self.n_env = len(auto.env_names)
        self.section = {name: predicates(spec, name, pos) for name in
                        ("env_init", "sys_init", "env_safety", "sys_safety", "env_prog",
                         "sys_prog")}
        values = [
            [False, True] if d is None else list(range(d[0], d[1] + 1)) for d in auto.domains
        ]
        self.answer_space = InputSpace(values[self.n_env:])
        self.answer_rules = conjunctions(self.section["sys_safety"])

    def show_input(self, x: tuple) -> str:
        return show_state(self.auto.env_names, x, "'")

    def reachable(self) -> list[int]:
        auto = self.auto
        seen = set(auto.initial)
        queue = deque(sorted(seen))
        while queue:
            u = queue.popleft()
            for v in auto.succ[u]:
                if v not in seen:
                    seen.add(v)
                    queue.append(v)
        return sorted(seen)

    # -- 1. initial

    def initial(self, init: str) -> None:
        auto = self.auto
        env_init, sys_init = self.section["env_init"], self.section["sys_init"]
        for u in auto.initial:
            for pred in env_init + sys_init:
                if not pred.on_state(auto.states[u]):
                    raise Violation("init", f"initial {auto.show(u)} violates {pred}")
        if init == "all":
            if not auto.initial:
                raise Violation("init", "there is no initial node (--init all needs one "
                                 "state allowed by env_init and sys_init)")
            return
        x0 = auto.initial_input
        shown = show_state(auto.env_names, x0)
        for pred in env_init:
            if not pred.on_state(x0):  # env_init reads the inputs only
                raise Violation("init", f"the initial input {shown} violates {pred}")
        have = set()
        for u in auto.initial:
            state = auto.states[u]
            if state[: self.n_env] != x0:
                raise Violation("init", f"initial {auto.show(u)} does not hold the initial "
                                 f"input {shown}")
            have.add(state)
        for y in itertools.product(*self.answer_space.domains):
            state = x0 + y
            if state not in have and all(p.on_state(state) for p in sys_init):
                raise Violation(
                    "init",
                    f"the initial system value {show_state(auto.sys_names, y)} satisfies "
                    f"sys_init with the initial input {shown}, but no initial node has it",
                )

    # -- 2. inputs

    def inputs_legal(self) -> None:
        auto = self.auto
        for pred in self.section["env_safety"]:
            for u, (state, x) in enumerate(zip(auto.states, auto.inputs)):
                cur = tuple(state[i] for i in pred.cur)
                if not pred.value(cur, tuple(x[i] for i in pred.nxt)):
                    raise Violation("inputs", f"{auto.show(u)} plays the input "
                                     f"{self.show_input(x)}, which violates {pred}")

    # -- 3. answers

    def legal_answers(self, state: tuple, x: tuple, memo: dict) -> int:
        """The answers y' (numbers of :attr:`answer_space`) with ρs(s, x', y').

        The sys_safety formulas go in groups that read the same variables
        (:class:`~gr1split.output.predicates.Conjunction`), each with only
        the test its current values leave.
        """
        space, n_env = self.answer_space, self.n_env
        legal = space.every
        for k, group in enumerate(self.answer_rules):
            cur = tuple(state[i] for i in group.cur)
            given = tuple(x[i] for i in group.nxt if i < n_env)  # the env's next values
            key = (k, cur, given)
            if key not in memo:
                wanted = tuple(i - n_env for i in group.nxt if i >= n_env)
                memo[key] = space.passing(wanted, group.at(cur), given)
            legal &= memo[key]
        return legal

    def answers(self) -> None:
        auto, space, n_env = self.auto, self.answer_space, self.n_env
        memo: dict = {}
        for u, (state, x, vs) in enumerate(zip(auto.states, auto.inputs, auto.succ)):
            legal = self.legal_answers(state, x, memo)
            seen = {}
            for v in vs:
                succ = auto.states[v]
                if succ[:n_env] != x:
                    raise Violation("answers", f"{auto.show(u)} plays {self.show_input(x)}, "
                                     f"but its successor {auto.show(v)} holds another input")
                k = space.number(succ[n_env:])
                if not legal >> k & 1:
                    raise Violation(
                        "answers", f"the successor {auto.show(v)} of {auto.show(u)} holds an "
                        "answer that sys_safety (or a domain) forbids after the input "
                        f"{self.show_input(x)}")
                if k in seen:
                    raise Violation("answers", f"{auto.show(u)} has two successors for one "
                                     f"answer: nodes {seen[k]} and {v}")
                seen[k] = v
            missing = legal & ~sum(1 << k for k in seen)
            if missing:
                y = show_state(auto.sys_names, space.decode(lowest(missing)), "'")
                raise Violation(
                    "answers", f"{auto.show(u)} plays {self.show_input(x)}, and the legal "
                    f"answer {y} has no successor")

    # -- 4. liveness

    def labels(self, succ: list[list[int]], preds: list[Predicate]) -> list[list[int]]:
        """Per edge, the bit set of ``preds`` that hold on it (none given: one TRUE)."""
        auto = self.auto
        if not preds:
            return [[1] * len(vs) for vs in succ]
        out = [[0] * len(vs) for vs in succ]
        for bit_no, pred in enumerate(preds):
            bit = 1 << bit_no
            for u, vs in enumerate(succ):
                cur = tuple(auto.states[u][i] for i in pred.cur)
                row = out[u]
                for pos, v in enumerate(vs):
                    if pred.value(cur, tuple(auto.states[v][i] for i in pred.nxt)):
                        row[pos] |= bit
        return out

    def liveness(self, reachable: list[int]) -> None:
        auto = self.auto
        succ = auto.succ
        env_prog, sys_prog = self.section["env_prog"], self.section["sys_prog"]
        if env_prog:
            graph = EdgeGraph(succ, self.labels(succ, env_prog), 0)
            for i, pred in enumerate(env_prog):
                parts = graph.fair_parts(reachable, 1 << i)
                if parts:
                    cycle = graph.fair_cycle(parts[0][0], 1 << i)
                    raise Violation("liveness", f"the assumption {pred} fails all along the "
                                     f"cycle {self.shown(cycle)}: the environment breaks its "
                                     "liveness there")
        count = max(1, len(sys_prog))
        graph = EdgeGraph(succ, self.labels(succ, sys_prog), (1 << count) - 1)
        parts = graph.fair_parts(reachable, 0)
        if parts:
            part = parts[0][0]
            cycle = graph.fair_cycle(part, 0)
            which = "every guarantee holds" if sys_prog else "the guarantee TRUE holds"
            raise Violation("liveness", f"{which} somewhere on the cycle {self.shown(cycle)} "
                             f"(in a strongly connected part of {len(part)} node(s)): the "
                             "system wins the plays that stay there")

    def shown(self, cycle: list[int]) -> str:
        text = " -> ".join(str(u) for u in cycle[:24]) + (" -> ..." if len(cycle) > 24 else "")
        return f"{text} (from {self.auto.show(cycle[0])})"
