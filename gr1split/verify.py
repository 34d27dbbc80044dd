"""The independent check of an explicit strategy automaton (DESIGN section 5).

A strategy file (JSON, ``"format": "gr1split-strategy"``, version 1) lists the
nodes of a Mealy automaton: each node carries a full state ``s = (x, y)``, and
``next`` lists its successors, one per legal input (the successor's state
carries the input ``x'`` and the system's answer ``y'``). :func:`verify`
decides whether the automaton wins the spec's game, without the solver: it
enumerates explicit states and evaluates the spec's formula trees with
:func:`gr1split.formula.evaluate`. Its checks, in order (the first violation
found is the one reported):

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
import json
import sys
from collections import deque
from dataclasses import dataclass
from operator import itemgetter

from gr1split.errors import Location, SpecError
from gr1split.formula import Formula, evaluate, names
from gr1split.spec import Spec

FORMAT = "gr1split-strategy"
VERSION = 1
INIT_MODES = ("forall-exists", "all")
_NODE_KEYS = ("id", "state", "memory", "next")
_TOP_KEYS = ("format", "version", "env_vars", "sys_vars", "initial", "nodes")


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


# ------------------------------------------------------------------ reading


def load_strategy(path: str, spec: Spec | None = None) -> dict:
    """Read a strategy file (``-`` is standard input) and check its schema.

    Returns the JSON data. A problem with the file is a :class:`SpecError`
    naming the file: JSON syntax (at its line and column), a wrong format or
    version, a missing key, an id out of order, a value outside its declared
    domain, a successor id out of range. With ``spec``, the declared
    variables and domains must also be the spec's.
    """
    source = "<stdin>" if path == "-" else path
    start = Location(source, 1, 1)
    try:
        if path == "-":
            raw = sys.stdin.buffer.read()
        else:
            with open(path, "rb") as stream:
                raw = stream.read()
    except OSError as exc:
        raise SpecError(f"cannot read the strategy: {exc.strerror}", start) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError("the strategy file is not UTF-8 text", start) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        where = Location(source, exc.lineno, exc.colno)
        raise SpecError(f"JSON syntax: {exc.msg}", where) from None
    _Automaton(data, source, spec)
    return data


def _spec_domain(variable) -> tuple[int, int] | None:
    return None if variable.is_bool else (variable.lo, variable.hi)


def _show_domain(domain: tuple[int, int] | None) -> str:
    return "bool" if domain is None else f"{domain[0]}..{domain[1]}"


def _show_value(value) -> str:
    if value is True:
        return "true"
    if value is False:
        return "false"
    return str(value)


def _show_state(names: list[str], values, prime: str = "") -> str:
    return ", ".join(f"{n}{prime}={_show_value(v)}" for n, v in zip(names, values))


class _Automaton:
    """The checked contents of a strategy file, states as tuples.

    A state tuple lists the values of the env variables, then the sys
    variables, in the spec's declaration order (the file's, without a spec).
    Every schema problem is a :class:`SpecError` at line 1, column 1 of the
    file (the JSON parser keeps no places).
    """

    def __init__(self, data, source: str, spec: Spec | None):
        self.source = source
        if not isinstance(data, dict):
            raise self.error("the top level must be a JSON object")
        for key in _TOP_KEYS:
            if key not in data:
                raise self.error(f"missing key {key!r}")
        if data["format"] != FORMAT:
            found = json.dumps(data["format"])
            raise self.error(f"\"format\" is {found}, expected \"{FORMAT}\"")
        if type(data["version"]) is not int or data["version"] != VERSION:
            raise self.error(
                f"\"version\" is {json.dumps(data['version'])}; "
                f"this gr1split reads version {VERSION}"
            )
        declared = {}
        for owner in ("env_vars", "sys_vars"):
            table = data[owner]
            if not isinstance(table, dict):
                raise self.error(f"{owner!r} must be an object: name -> domain")
            for name, domain in table.items():
                if name in declared:
                    raise self.error(f"variable {name!r} is in both env_vars and sys_vars")
                declared[name] = self.domain(domain, f"{owner}.{name}")
        if spec is None:
            self.env_names = list(data["env_vars"])
            self.sys_names = list(data["sys_vars"])
        else:
            self.compare(data, declared, spec)
            self.env_names = list(spec.env_vars)
            self.sys_names = list(spec.sys_vars)
        self.names = self.env_names + self.sys_names
        self.position = {name: k for k, name in enumerate(self.names)}
        self.domains = [declared[name] for name in self.names]
        self.read_nodes(data["nodes"])
        self.read_initial(data["initial"])
        self._ids: dict[tuple[int, ...], tuple[list[int], list]] = {}

    def error(self, message: str) -> SpecError:
        return SpecError(f"not a {FORMAT} file: {message}", Location(self.source, 1, 1))

    def domain(self, value, where: str) -> tuple[int, int] | None:
        """A declared domain: None for "bool", (lo, hi) for [lo, hi]."""
        if value == "bool":
            return None
        if (
            isinstance(value, list)
            and len(value) == 2
            and all(type(v) is int for v in value)
            and value[0] <= value[1]
        ):
            return (value[0], value[1])
        raise self.error(
            f"{where}: a domain is \"bool\" or [lo, hi] with integers lo <= hi, "
            f"not {json.dumps(value)}"
        )

    def compare(self, data: dict, declared: dict, spec: Spec) -> None:
        """The file's declarations must be the spec's, owner and domain."""

        def differ(message: str) -> SpecError:
            where = Location(self.source, 1, 1)
            return SpecError(f"the strategy does not fit the spec: {message}", where)

        sides = (("env_vars", spec.env_vars, "input"), ("sys_vars", spec.sys_vars, "output"))
        for owner, mine, word in sides:
            for name in data[owner]:
                if name not in spec.env_vars and name not in spec.sys_vars:
                    raise differ(f"{owner} declares {name!r}, which the spec does not declare")
                if name not in mine:
                    raise differ(f"{owner} declares {name!r}, which is not a spec {word}")
            for name, variable in mine.items():
                if name not in data[owner]:
                    raise differ(f"{owner} lacks the spec's {word} {name!r}")
                if declared[name] != _spec_domain(variable):
                    raise differ(
                        f"{owner}.{name} has domain {_show_domain(declared[name])}, "
                        f"but the spec says {_show_domain(_spec_domain(variable))}"
                    )

    def read_nodes(self, nodes) -> None:
        if not isinstance(nodes, list):
            raise self.error("\"nodes\" must be a list")
        count = len(nodes)
        wanted = set(self.names)
        checks = []
        for name, domain in zip(self.names, self.domains):
            if domain is None:
                checks.append((name, lambda v: type(v) is bool, "true or false"))
            else:
                lo, hi = domain
                checks.append((
                    name,
                    lambda v, lo=lo, hi=hi: type(v) is int and lo <= v <= hi,
                    f"an integer in {lo}..{hi}",
                ))
        self.states: list[tuple] = []
        self.succ: list[list[int]] = []
        for k, node in enumerate(nodes):
            if not isinstance(node, dict):
                raise self.error(f"nodes[{k}] must be an object")
            for key in _NODE_KEYS:
                if key not in node:
                    raise self.error(f"nodes[{k}] lacks the key {key!r}")
            if type(node["id"]) is not int or node["id"] != k:
                raise self.error(
                    f"nodes[{k}] has id {json.dumps(node['id'])}; "
                    "ids must be 0..N-1 in list order"
                )
            if type(node["memory"]) is not int:
                raise self.error(f"node {k}: \"memory\" must be an integer")
            state = node["state"]
            if not isinstance(state, dict):
                raise self.error(f"node {k}: \"state\" must be an object")
            if len(state) != len(wanted) or not wanted.issuperset(state):
                unknown = sorted(set(state) - wanted)
                if unknown:
                    raise self.error(f"node {k}: state assigns {unknown[0]!r}, undeclared")
                missing = [name for name in self.names if name not in state]
                raise self.error(f"node {k}: state lacks a value for {missing[0]!r}")
            values = []
            for name, ok, expected in checks:
                value = state[name]
                if not ok(value):
                    shown = json.dumps(value)
                    raise self.error(f"node {k}: {name} = {shown} is not {expected}")
                values.append(value)
            self.states.append(tuple(values))
            nxt = node["next"]
            if not isinstance(nxt, list):
                raise self.error(f"node {k}: \"next\" must be a list of node ids")
            for v in nxt:
                if type(v) is not int or not 0 <= v < count:
                    raise self.error(
                        f"node {k}: successor {json.dumps(v)} is not a node id "
                        f"(there are {count} nodes)"
                    )
            self.succ.append(list(nxt))

    def read_initial(self, initial) -> None:
        if not isinstance(initial, list):
            raise self.error("\"initial\" must be a list of node ids")
        for v in initial:
            if type(v) is not int or not 0 <= v < len(self.states):
                raise self.error(
                    f"initial node {json.dumps(v)} is not a node id "
                    f"(there are {len(self.states)} nodes)"
                )
        self.initial = list(initial)

    def ids(self, indices: tuple[int, ...]) -> tuple[list[int], list]:
        """Intern every node's projection on ``indices``: (id per node, key per id)."""
        if indices not in self._ids:
            self._ids[indices] = _intern(self.states, indices)
        return self._ids[indices]

    def show(self, node: int) -> str:
        """``node 3 (x=true, n=2, y=false)``."""
        return f"node {node} ({_show_state(self.names, self.states[node])})"


def _intern(rows: list[tuple], indices: tuple[int, ...]) -> tuple[list[int], list]:
    """Number the distinct projections of ``rows`` on ``indices``."""
    if not indices:
        return [0] * len(rows), [()]
    get = itemgetter(*indices)
    table: dict = {}
    ids = [table.setdefault(get(row), len(table)) for row in rows]
    keys = list(table)
    if len(indices) == 1:
        keys = [(key,) for key in keys]
    return ids, keys


# ------------------------------------------------------------------ formulas


class _Predicate:
    """One spec formula, read through the variables it mentions.

    ``cur`` and ``nxt`` are the positions (in a state tuple) of the variables
    read unprimed and primed; :meth:`value` evaluates the tree on their
    values, once per distinct pair.
    """

    def __init__(self, formula: Formula, section: str, position: dict[str, int]):
        self.formula = formula
        self.section = section
        read = list(names(formula.tree))
        cur = sorted({n.name for n in read if not n.primed}, key=position.__getitem__)
        nxt = sorted({n.name for n in read if n.primed}, key=position.__getitem__)
        self.cur_names, self.nxt_names = cur, nxt
        self.cur = tuple(position[n] for n in cur)
        self.nxt = tuple(position[n] for n in nxt)
        self.primed = bool(nxt)
        self._memo: dict = {}

    def value(self, cur_key: tuple, nxt_key: tuple = ()) -> bool:
        """The formula on the projected values (``cur_key``, ``nxt_key``)."""
        key = (cur_key, nxt_key)
        hit = self._memo.get(key)
        if hit is None:
            hit = bool(
                evaluate(
                    self.formula.tree,
                    dict(zip(self.cur_names, cur_key)),
                    dict(zip(self.nxt_names, nxt_key)),
                )
            )
            self._memo[key] = hit
        return hit

    def on_state(self, state: tuple) -> bool:
        return self.value(tuple(state[i] for i in self.cur))

    def __str__(self) -> str:
        return f"{self.section} formula \"{self.formula.text}\" ({self.formula.where})"


def _predicates(spec: Spec, section: str, position: dict[str, int]) -> list[_Predicate]:
    return [_Predicate(f, section, position) for f in spec.section(section)]


# ------------------------------------------------------------------ inputs


class _Inputs:
    """The environment's inputs: every assignment x of the env variables.

    Input number k is x read in mixed radix (the first variable most
    significant, each digit the index of a value in its domain), so a set of
    inputs is a Python int used as a bit set, and the set of inputs where one
    variable has one value is a regular pattern built in a few big-int steps.
    """

    def __init__(self, domains: list[list]):
        self.domains = domains
        self.position = [{value: a for a, value in enumerate(d)} for d in domains]
        self.strides = []
        size = 1
        for d in reversed(domains):
            self.strides.append(size)
            size *= len(d)
        self.strides.reverse()
        self.size = size
        self.every = (1 << size) - 1
        self._values: dict[tuple[int, int], int] = {}

    def number(self, x: tuple) -> int:
        return sum(p[v] * s for p, v, s in zip(self.position, x, self.strides))

    def decode(self, k: int) -> tuple:
        return tuple(d[k // s % len(d)] for d, s in zip(self.domains, self.strides))

    @staticmethod
    def numbers(mask: int):
        """The members of a bit set, in increasing order."""
        while mask:
            low = mask & -mask
            yield low.bit_length() - 1
            mask ^= low

    def having(self, i: int, a: int) -> int:
        """The inputs whose variable i has its a-th value."""
        key = (i, a)
        if key not in self._values:
            stride, period = self.strides[i], self.strides[i] * len(self.domains[i])
            pattern = ((1 << stride) - 1) << (a * stride)  # the first period
            periods, total = 1, self.size // period
            while periods < total:
                more = min(periods, total - periods)
                pattern |= (pattern & ((1 << (more * period)) - 1)) << (periods * period)
                periods += more
            self._values[key] = pattern
        return self._values[key]

    def where(self, indices: tuple[int, ...], test) -> int:
        """The inputs whose values at ``indices`` (env positions) pass ``test``."""
        if not indices:
            return self.every if test(()) else 0
        good, bad = [], []
        for values in itertools.product(*(self.domains[i] for i in indices)):
            (good if test(values) else bad).append(values)
        if not good or not bad:
            return self.every if good else 0

        def combined(rows):
            union = 0
            for values in rows:
                cell = self.every
                for i, v in zip(indices, values):
                    cell &= self.having(i, self.position[i][v])
                union |= cell
            return union

        return self.every & ~combined(bad) if len(bad) <= len(good) else combined(good)


def _lowest(mask: int) -> int:
    """The least member of a non-empty bit set."""
    return (mask & -mask).bit_length() - 1


# ------------------------------------------------------------------ the check


class _Violation(Exception):
    def __init__(self, failed: str, problem: str):
        super().__init__(problem)
        self.failed = failed
        self.problem = problem


def verify(spec: Spec, data: dict, init: str = "forall-exists",
           source: str = "<strategy>") -> Verdict:
    """Check the strategy ``data`` (parsed JSON) against ``spec``; see the module doc.

    A schema problem (including declarations that differ from the spec's) is
    a :class:`SpecError` at ``source``; a losing strategy is a Verdict with
    ``ok`` False and the first violation in ``problem``.
    """
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")
    auto = _Automaton(data, source, spec)
    edges = sum(len(s) for s in auto.succ)
    try:
        checker = _Checker(spec, auto)
        checker.initial(init)
        legal = checker.inputs_answered()
        checker.safety()
        checker.liveness(legal)
    except _Violation as v:
        return Verdict(False, v.problem, v.failed, len(auto.states), edges, len(auto.initial))
    return Verdict(True, None, None, len(auto.states), edges, len(auto.initial))


class _Checker:
    """The four checks of the module doc, on one automaton."""

    def __init__(self, spec: Spec, auto: _Automaton):
        self.spec = spec
        self.auto = auto
        pos = auto.position
        self.n_env = len(auto.env_names)
        self.env_init = _predicates(spec, "env_init", pos)
        self.sys_init = _predicates(spec, "sys_init", pos)
        self.env_safety = _predicates(spec, "env_safety", pos)
        self.sys_safety = _predicates(spec, "sys_safety", pos)
        self.env_prog = _predicates(spec, "env_prog", pos)
        self.sys_prog = _predicates(spec, "sys_prog", pos)
        values = [
            [False, True] if d is None else list(range(d[0], d[1] + 1)) for d in auto.domains
        ]
        self.inputs = _Inputs(values[: self.n_env])
        self.sys_values = values[self.n_env:]
        numbers: dict[tuple, int] = {}  # input number per env part seen
        self.node_input = []  # the input each node carries, by number
        for state in auto.states:
            x = state[: self.n_env]
            if x not in numbers:
                numbers[x] = self.inputs.number(x)
            self.node_input.append(numbers[x])

    def show_input(self, k: int) -> str:
        return _show_state(self.auto.env_names, self.inputs.decode(k), "'")

    # -- 1. initial

    def initial(self, init: str) -> None:
        auto, inputs = self.auto, self.inputs
        for u in auto.initial:
            state = auto.states[u]
            for pred in self.env_init + self.sys_init:
                if not pred.on_state(state):
                    raise _Violation("init", f"initial {auto.show(u)} violates {pred}")
        allowed = inputs.every  # θe, as a set of inputs
        for pred in self.env_init:
            allowed &= inputs.where(pred.cur, pred.value)
        if init == "forall-exists":
            have = 0
            for u in auto.initial:
                have |= 1 << self.node_input[u]
            missing = allowed & ~have
            if missing:
                x = inputs.decode(_lowest(missing))
                raise _Violation(
                    "init",
                    f"the initial input {_show_state(auto.env_names, x)} satisfies env_init, "
                    "but no initial node has it",
                )
            return
        have = {auto.states[u] for u in auto.initial}
        for k in inputs.numbers(allowed):
            x = inputs.decode(k)
            for y in itertools.product(*self.sys_values):
                state = x + y
                if state not in have and all(p.on_state(state) for p in self.sys_init):
                    raise _Violation(
                        "init",
                        f"the state {_show_state(auto.names, state)} satisfies env_init and "
                        "sys_init, but no initial node has it (--init all)",
                    )

    # -- 2. inputs

    def legal_inputs(self) -> list[int]:
        """Per node, the inputs ρe allows there, as a bit set (see :class:`_Inputs`)."""
        auto, inputs = self.auto, self.inputs
        constant = inputs.every  # the formulas that read no current value
        varying = []
        for pred in self.env_safety:
            if not pred.cur:
                constant &= inputs.where(pred.nxt, lambda x, pred=pred: pred.value((), x))
                continue
            cids, ckeys = auto.ids(pred.cur)
            allowed = [
                inputs.where(pred.nxt, lambda x, pred=pred, key=key: pred.value(key, x))
                for key in ckeys
            ]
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
                    raise _Violation(
                        "inputs",
                        f"{auto.show(u)} has two successors for the input {self.show_input(k)}: "
                        f"nodes {first[k]} and {v} (the automaton must be deterministic)",
                    )
                first[k] = v
                seen |= 1 << k
            missing = legal[u] & ~seen
            if missing:
                k = _lowest(missing)
                raise _Violation(
                    "inputs",
                    f"{auto.show(u)} does not answer the legal input {self.show_input(k)}: "
                    "no successor carries it",
                )
        return legal

    # -- 3. safety

    def safety(self) -> None:
        """Check 3: ρs on every edge; reports the first edge in node order."""
        auto = self.auto
        worst = None  # (u, position in succ[u], predicate)
        for pred in self.sys_safety:
            cids, ckeys = auto.ids(pred.cur)
            nids, nkeys = auto.ids(pred.nxt)
            width = len(nkeys)
            table: dict[int, bool] = {}
            found = None
            for u, vs in enumerate(auto.succ):
                if worst is not None and u > worst[0]:
                    break
                base = cids[u] * width
                for pos, v in enumerate(vs):
                    key = base + nids[v]
                    holds = table.get(key)
                    if holds is None:
                        holds = table[key] = pred.value(ckeys[cids[u]], nkeys[nids[v]])
                    if not holds:
                        found = (u, pos)
                        break
                if found:
                    break
            if found and (worst is None or found < worst[:2]):
                worst = (*found, pred)
        if worst is not None:
            u, pos, pred = worst
            v = auto.succ[u][pos]
            raise _Violation(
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

    def liveness(self, legal: list[int]) -> None:
        """Check 4, per strongly connected part, on the legal edges.

        A fair cycle avoiding ψj lies in a fair strongly connected part of the
        whole graph, so only those parts are searched again, one guarantee at
        a time, without the edges where the guarantee holds.
        """
        if not self.sys_prog:
            return  # one guarantee TRUE: holds on every edge
        auto = self.auto
        node_input = self.node_input
        succ = [
            [v for v in vs if legal[u] >> node_input[v] & 1] for u, vs in enumerate(auto.succ)
        ]
        m = len(self.env_prog)
        graph = _Graph(succ, self.edge_labels(succ), (1 << m) - 1)
        for part, seen in graph.fair_parts(range(len(succ)), 0):
            for j, goal in enumerate(self.sys_prog):
                bit = 1 << (m + j)
                bad = part  # ψj holds nowhere in the part: the part itself
                if seen & bit:
                    inner = graph.fair_parts(part, bit)
                    if not inner:
                        continue
                    bad = inner[0][0]
                cycle = graph.fair_cycle(bad, bit)
                raise _Violation("liveness", self.describe(bad, cycle, goal))

    def describe(self, part: list[int], cycle: list[int], goal: _Predicate) -> str:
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


# ------------------------------------------------------------------ graphs


class _Graph:
    """An edge-labelled graph and strongly connected parts of its subgraphs.

    ``succ[u]`` lists u's successors, ``label[u][k]`` is the bit set of the
    edge to ``succ[u][k]``; the bits in ``fair`` are the assumptions. The
    work arrays of Tarjan's algorithm are allocated once and reset after each
    search, so searching many small parts costs only their size.
    """

    def __init__(self, succ: list[list[int]], label: list[list[int]], fair: int):
        n = len(succ)
        self.succ = succ
        self.label = label
        self.fair = fair
        self.index = [-1] * n
        self.low = [0] * n
        self.on_stack = [False] * n
        self.comp = [-1] * n  # a component number, unique over all searches
        self.mark = [0] * n  # which subgraph a node is in
        self.marks = 0
        self.comps = 0

    def components(self, nodes, drop: int) -> list[list[int]]:
        """Tarjan's algorithm, iterative, on ``nodes`` minus the edges meeting ``drop``."""
        succ, label = self.succ, self.label
        index, low, on_stack = self.index, self.low, self.on_stack
        comp, mark = self.comp, self.mark
        self.marks += 1
        tag = self.marks
        for u in nodes:
            mark[u] = tag
        stack: list[int] = []
        found: list[list[int]] = []
        counter = 0
        for root in nodes:
            if index[root] != -1:
                continue
            index[root] = low[root] = counter
            counter += 1
            stack.append(root)
            on_stack[root] = True
            work = [(root, zip(succ[root], label[root]))]
            while work:
                v, edges = work[-1]
                for w, bits in edges:
                    if bits & drop or mark[w] != tag:
                        continue
                    if index[w] == -1:
                        index[w] = low[w] = counter
                        counter += 1
                        stack.append(w)
                        on_stack[w] = True
                        work.append((w, zip(succ[w], label[w])))
                        break
                    if on_stack[w] and index[w] < low[v]:
                        low[v] = index[w]
                else:
                    work.pop()
                    if work:
                        u = work[-1][0]
                        if low[v] < low[u]:
                            low[u] = low[v]
                    if low[v] == index[v]:
                        part = []
                        while True:
                            w = stack.pop()
                            on_stack[w] = False
                            comp[w] = self.comps
                            part.append(w)
                            if w == v:
                                break
                        self.comps += 1
                        found.append(part)
        for u in nodes:
            index[u] = -1
        return found

    def fair_parts(self, nodes, drop: int) -> list[tuple[list[int], int]]:
        """The fair strongly connected parts of ``nodes`` minus the edges meeting ``drop``.

        A part is fair when it has an inner edge and every assumption holds
        on some inner edge. Returns (its nodes, sorted; the union of its
        inner edges' labels), ordered by least node.
        """
        succ, label, comp = self.succ, self.label, self.comp
        out = []
        for part in self.components(nodes, drop):
            c = comp[part[0]]
            inner = False
            seen = 0
            for u in part:
                for w, bits in zip(succ[u], label[u]):
                    if comp[w] == c and not bits & drop:
                        inner = True
                        seen |= bits
            if inner and seen & self.fair == self.fair:
                out.append((sorted(part), seen))
        out.sort(key=lambda item: item[0][0])
        return out

    def fair_cycle(self, part: list[int], drop: int) -> list[int]:
        """A cycle in a fair part (edges meeting ``drop`` left out) that takes an
        edge for each assumption; it starts and ends at the part's least node."""
        inside = set(part)
        succ, label = self.succ, self.label

        def edges(u):
            for w, bits in zip(succ[u], label[u]):
                if w in inside and not bits & drop:
                    yield w, bits

        def path(a, b):
            """A shortest path a .. b of such edges (just [a] when a == b)."""
            parent = {a: None}
            queue = deque([a])
            while queue and b not in parent:
                u = queue.popleft()
                for w, _ in edges(u):
                    if w not in parent:
                        parent[w] = u
                        queue.append(w)
            out = [b]
            while out[-1] != a:
                out.append(parent[out[-1]])
            return out[::-1]

        wanted = [1 << i for i in range(self.fair.bit_length())] or [0]
        cycle = [part[0]]
        for bit in wanted:
            a, b = next((u, w) for u in part for w, bits in edges(u) if not bit or bits & bit)
            cycle += path(cycle[-1], a)[1:]
            cycle.append(b)
        cycle += path(cycle[-1], part[0])[1:]
        return cycle
