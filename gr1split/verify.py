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
    try:
        if path == "-":
            raw = sys.stdin.buffer.read()
        else:
            with open(path, "rb") as stream:
                raw = stream.read()
    except OSError as exc:
        raise SpecError(f"cannot read the strategy: {exc.strerror}", Location(source, 1, 1)) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError("the strategy file is not UTF-8 text", Location(source, 1, 1)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SpecError(f"JSON syntax: {exc.msg}", Location(source, exc.lineno, exc.colno)) from None
    _Automaton(data, source, spec)
    return data


def _schema_error(source: str, message: str) -> SpecError:
    return SpecError(f"not a {FORMAT} file: {message}", Location(source, 1, 1))


def _read_domain(value, where: str, source: str) -> tuple[int, int] | None:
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
    raise _schema_error(
        source, f"{where}: a domain is \"bool\" or [lo, hi] with integers lo <= hi, not {json.dumps(value)}"
    )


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


class _Automaton:
    """The checked contents of a strategy file, states as tuples.

    A state tuple lists the values of the env variables, then the sys
    variables, in the spec's declaration order (the file's, without a spec).
    """

    def __init__(self, data, source: str, spec: Spec | None):
        self.source = source
        if not isinstance(data, dict):
            raise _schema_error(source, "the top level must be a JSON object")
        for key in _TOP_KEYS:
            if key not in data:
                raise _schema_error(source, f"missing key {key!r}")
        if data["format"] != FORMAT:
            raise _schema_error(source, f"\"format\" is {json.dumps(data['format'])}, expected \"{FORMAT}\"")
        if type(data["version"]) is not int or data["version"] != VERSION:
            raise _schema_error(
                source, f"\"version\" is {json.dumps(data['version'])}; this gr1split reads version {VERSION}"
            )
        declared = {}
        for owner in ("env_vars", "sys_vars"):
            table = data[owner]
            if not isinstance(table, dict):
                raise _schema_error(source, f"{owner!r} must be an object: name -> domain")
            for name, domain in table.items():
                if name in declared:
                    raise _schema_error(source, f"variable {name!r} is declared in both env_vars and sys_vars")
                declared[name] = _read_domain(domain, f"{owner}.{name}", source)
        if spec is None:
            self.env_names = list(data["env_vars"])
            self.sys_names = list(data["sys_vars"])
        else:
            self._compare(data, declared, spec)
            self.env_names = list(spec.env_vars)
            self.sys_names = list(spec.sys_vars)
        self.names = self.env_names + self.sys_names
        self.position = {name: k for k, name in enumerate(self.names)}
        self.domains = [declared[name] for name in self.names]
        self._read_nodes(data["nodes"])
        self._read_initial(data["initial"])
        self._ids: dict[tuple[int, ...], tuple[list[int], list]] = {}

    def _compare(self, data: dict, declared: dict, spec: Spec) -> None:
        """The file's declarations must be the spec's, owner and domain."""
        for owner, mine, word in (("env_vars", spec.env_vars, "input"), ("sys_vars", spec.sys_vars, "output")):
            for name in data[owner]:
                if name not in spec.env_vars and name not in spec.sys_vars:
                    raise _schema_error(self.source, f"{owner} declares {name!r}, which the spec does not declare")
                if name not in mine:
                    raise _schema_error(
                        self.source, f"{owner} declares {name!r}, which is not an {word} in the spec"
                    )
            for name, variable in mine.items():
                if name not in data[owner]:
                    raise _schema_error(self.source, f"{owner} lacks the spec's {word} {name!r}")
                if declared[name] != _spec_domain(variable):
                    raise _schema_error(
                        self.source,
                        f"{owner}.{name} has domain {_show_domain(declared[name])}, "
                        f"but the spec says {_show_domain(_spec_domain(variable))}",
                    )

    def _read_nodes(self, nodes) -> None:
        source = self.source
        if not isinstance(nodes, list):
            raise _schema_error(source, "\"nodes\" must be a list")
        count = len(nodes)
        wanted = set(self.names)
        checks = []
        for name, domain in zip(self.names, self.domains):
            if domain is None:
                checks.append((name, lambda v: type(v) is bool, "true or false"))
            else:
                lo, hi = domain
                checks.append(
                    (name, lambda v, lo=lo, hi=hi: type(v) is int and lo <= v <= hi, f"an integer in {lo}..{hi}")
                )
        self.states: list[tuple] = []
        self.succ: list[list[int]] = []
        for k, node in enumerate(nodes):
            if not isinstance(node, dict):
                raise _schema_error(source, f"nodes[{k}] must be an object")
            for key in _NODE_KEYS:
                if key not in node:
                    raise _schema_error(source, f"nodes[{k}] lacks the key {key!r}")
            if type(node["id"]) is not int or node["id"] != k:
                raise _schema_error(
                    source, f"nodes[{k}] has id {json.dumps(node['id'])}; ids must be 0..N-1 in list order"
                )
            if type(node["memory"]) is not int:
                raise _schema_error(source, f"node {k}: \"memory\" must be an integer")
            state = node["state"]
            if not isinstance(state, dict):
                raise _schema_error(source, f"node {k}: \"state\" must be an object")
            if len(state) != len(wanted) or not wanted.issuperset(state):
                unknown = sorted(set(state) - wanted)
                if unknown:
                    raise _schema_error(source, f"node {k}: state assigns {unknown[0]!r}, which is not declared")
                missing = [name for name in self.names if name not in state]
                raise _schema_error(source, f"node {k}: state lacks a value for {missing[0]!r}")
            values = []
            for name, ok, expected in checks:
                value = state[name]
                if not ok(value):
                    raise _schema_error(
                        source, f"node {k}: {name} = {json.dumps(value)} is not {expected}"
                    )
                values.append(value)
            self.states.append(tuple(values))
            nxt = node["next"]
            if not isinstance(nxt, list):
                raise _schema_error(source, f"node {k}: \"next\" must be a list of node ids")
            for v in nxt:
                if type(v) is not int or not 0 <= v < count:
                    raise _schema_error(
                        source, f"node {k}: successor {json.dumps(v)} is not a node id (0..{count - 1})"
                    )
            self.succ.append(list(nxt))

    def _read_initial(self, initial) -> None:
        if not isinstance(initial, list):
            raise _schema_error(self.source, "\"initial\" must be a list of node ids")
        for v in initial:
            if type(v) is not int or not 0 <= v < len(self.states):
                raise _schema_error(
                    self.source, f"initial node {json.dumps(v)} is not a node id (0..{len(self.states) - 1})"
                )
        self.initial = list(initial)

    # -- projections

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


def _show_state(names: list[str], values, prime: str = "") -> str:
    return ", ".join(f"{n}{prime}={_show_value(v)}" for n, v in zip(names, values))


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


# ------------------------------------------------------------------ the check


class _Violation(Exception):
    def __init__(self, failed: str, problem: str):
        super().__init__(problem)
        self.failed = failed
        self.problem = problem


def verify(spec: Spec, data: dict, init: str = "forall-exists", source: str = "<strategy>") -> Verdict:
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
        legal = checker.inputs()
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
        env_domains = [
            [False, True] if d is None else range(d[0], d[1] + 1) for d in auto.domains[: self.n_env]
        ]
        sys_domains = [
            [False, True] if d is None else range(d[0], d[1] + 1) for d in auto.domains[self.n_env:]
        ]
        self.sys_values = sys_domains
        # Every input x (env values, in declaration order), numbered.
        self.inputs_all = list(itertools.product(*env_domains))
        self.input_index = {x: k for k, x in enumerate(self.inputs_all)}

    def show_input(self, x: tuple) -> str:
        return _show_state(self.auto.env_names, x, "'")

    # -- 1. initial

    def initial(self, init: str) -> None:
        auto = self.auto
        for u in auto.initial:
            state = auto.states[u]
            for pred in self.env_init + self.sys_init:
                if not pred.on_state(state):
                    raise _Violation("init", f"initial {auto.show(u)} violates {pred}")
        if init == "forall-exists":
            have = {auto.states[u][: self.n_env] for u in auto.initial}
            for x in self.inputs_all:
                if x not in have and all(p.on_state(x) for p in self.env_init):
                    raise _Violation(
                        "init",
                        f"the initial input {_show_state(auto.env_names, x)} satisfies env_init, "
                        "but no initial node has it",
                    )
        else:
            have = {auto.states[u] for u in auto.initial}
            for x in self.inputs_all:
                if not all(p.on_state(x) for p in self.env_init):
                    continue
                for y in itertools.product(*self.sys_values):
                    state = x + y
                    if state not in have and all(p.on_state(state) for p in self.sys_init):
                        raise _Violation(
                            "init",
                            f"the state {_show_state(auto.names, state)} satisfies env_init and "
                            "sys_init, but no initial node has it (--init all)",
                        )

    # -- 2. inputs

    def legal_inputs(self):
        """Per node, the legal inputs as a bit set over :attr:`inputs_all`."""
        auto = self.auto
        everything = (1 << len(self.inputs_all)) - 1
        masks = [everything] * len(auto.states)
        for pred in self.env_safety:
            cids, ckeys = auto.ids(pred.cur)
            nids, nkeys = _intern(self.inputs_all, pred.nxt)  # primed env vars only
            per_cur: dict[int, int] = {}
            for u, c in enumerate(cids):
                mask = per_cur.get(c)
                if mask is None:
                    mask = 0
                    ckey = ckeys[c]
                    holds = [pred.value(ckey, nkey) for nkey in nkeys]
                    for k, n in enumerate(nids):
                        if holds[n]:
                            mask |= 1 << k
                    per_cur[c] = mask
                masks[u] &= mask
        return masks

    def inputs(self) -> list[int]:
        """Check 2; returns the legal-input bit set of every node."""
        auto = self.auto
        n_env = self.n_env
        index = self.input_index
        node_input = [index[s[:n_env]] for s in auto.states]
        self.node_input = node_input
        legal = self.legal_inputs()
        for u, vs in enumerate(auto.succ):
            seen = 0
            first = {}
            for v in vs:
                bit = 1 << node_input[v]
                if seen & bit:
                    x = auto.states[v][:n_env]
                    other = first[node_input[v]]
                    raise _Violation(
                        "inputs",
                        f"{auto.show(u)} has two successors for the input {self.show_input(x)}: "
                        f"nodes {other} and {v} (the automaton must be deterministic)",
                    )
                seen |= bit
                first[node_input[v]] = v
            missing = legal[u] & ~seen
            if missing:
                k = (missing & -missing).bit_length() - 1
                raise _Violation(
                    "inputs",
                    f"{auto.show(u)} does not answer the legal input "
                    f"{self.show_input(self.inputs_all[k])}: no successor carries it",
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
            x = auto.states[v][: self.n_env]
            raise _Violation(
                "safety",
                f"the edge from {auto.show(u)} to {auto.show(v)} (input {self.show_input(x)}) "
                f"violates {pred}",
            )

    # -- 4. liveness

    def edge_labels(self, preds: list[_Predicate], succ: list[list[int]]) -> list[list[int]]:
        """Per edge of ``succ``, the bit set of the predicates that hold on it."""
        auto = self.auto
        labels = [[0] * len(vs) for vs in succ]
        for bit_no, pred in enumerate(preds):
            bit = 1 << bit_no
            cids, ckeys = auto.ids(pred.cur)
            if not pred.primed:
                at = [pred.value(key) for key in ckeys]
                for u, vs in enumerate(succ):
                    if vs and at[cids[u]]:
                        row = labels[u]
                        for pos in range(len(vs)):
                            row[pos] |= bit
                continue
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
        """Check 4, per strongly connected part, on the legal edges."""
        if not self.sys_prog:
            return  # one guarantee TRUE: holds on every edge
        auto = self.auto
        node_input = self.node_input
        succ = [[v for v in vs if legal[u] >> node_input[v] & 1] for u, vs in enumerate(auto.succ)]
        phi = self.edge_labels(self.env_prog, succ)
        psi = self.edge_labels(self.sys_prog, succ)
        all_phi = (1 << len(self.env_prog)) - 1
        for part, psi_seen in _fair_parts(None, succ, phi, psi, all_phi, 0):
            for j, goal in enumerate(self.sys_prog):
                bit = 1 << j
                if psi_seen & bit:
                    inner = _fair_parts(part, succ, phi, psi, all_phi, bit)
                    if not inner:
                        continue
                    bad = inner[0][0]
                else:
                    bad = part
                raise _Violation("liveness", self.describe_cycle(bad, succ, phi, psi, bit, goal))

    def describe_cycle(self, part: list[int], succ, phi, psi, bit: int, goal: _Predicate) -> str:
        auto = self.auto
        cycle = _fair_cycle(part, succ, phi, psi, len(self.env_prog), bit)
        shown = " -> ".join(str(u) for u in cycle[:24]) + (" -> ..." if len(cycle) > 24 else "")
        fair = (
            "on which every env_prog assumption holds somewhere"
            if self.env_prog
            else "(env_prog is empty, so every cycle is fair)"
        )
        return (
            f"the guarantee {goal} never holds on a cycle {fair}: {auto.show(cycle[0])} "
            f"lies on the cycle {shown}, inside a strongly connected part of "
            f"{len(part)} node(s) where the play can stay forever"
        )


# ------------------------------------------------------------------ graphs


def _tarjan(adj: list[list[int]]) -> tuple[list[int], int]:
    """Strongly connected components, iteratively: (component per node, count)."""
    n = len(adj)
    index = [-1] * n
    low = [0] * n
    on_stack = [False] * n
    comp = [-1] * n
    stack: list[int] = []
    counter = 0
    count = 0
    for root in range(n):
        if index[root] != -1:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = True
        work = [(root, iter(adj[root]))]
        while work:
            v, successors = work[-1]
            for w in successors:
                if index[w] == -1:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = True
                    work.append((w, iter(adj[w])))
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
                    while True:
                        w = stack.pop()
                        on_stack[w] = False
                        comp[w] = count
                        if w == v:
                            break
                    count += 1
    return comp, count


def _subgraph(members, succ, phi, psi, drop: int):
    """Local adjacency and labels of the graph on ``members`` minus the edges in ``drop``.

    ``members`` None is every node, unrenamed. An edge is dropped when its ψ
    label meets ``drop``.
    """
    if members is None and drop == 0:
        return list(range(len(succ))), succ, phi, psi
    if members is None:
        members = list(range(len(succ)))
    local = {u: i for i, u in enumerate(members)}
    adj, lphi, lpsi = [], [], []
    for u in members:
        a, p, q = [], [], []
        for v, pm, qm in zip(succ[u], phi[u], psi[u]):
            if qm & drop:
                continue
            i = local.get(v)
            if i is not None:
                a.append(i)
                p.append(pm)
                q.append(qm)
        adj.append(a)
        lphi.append(p)
        lpsi.append(q)
    return members, adj, lphi, lpsi


def _fair_parts(members, succ, phi, psi, all_phi: int, drop: int) -> list[tuple[list[int], int]]:
    """The fair strongly connected parts of a subgraph (see :func:`_subgraph`).

    A part is fair when it has an inner edge and every assumption (every bit
    of ``all_phi``) holds on some inner edge. Returns, ordered by least node,
    (its nodes, the union of its inner edges' ψ labels).
    """
    members, adj, lphi, lpsi = _subgraph(members, succ, phi, psi, drop)
    comp, count = _tarjan(adj)
    has_edge = [False] * count
    phi_seen = [0] * count
    psi_seen = [0] * count
    for i, vs in enumerate(adj):
        c = comp[i]
        for w, pm, qm in zip(vs, lphi[i], lpsi[i]):
            if comp[w] == c:
                has_edge[c] = True
                phi_seen[c] |= pm
                psi_seen[c] |= qm
    fair = {c for c in range(count) if has_edge[c] and phi_seen[c] & all_phi == all_phi}
    if not fair:
        return []
    parts: dict[int, list[int]] = {c: [] for c in fair}
    for i, c in enumerate(comp):
        if c in parts:
            parts[c].append(members[i])
    found = [(sorted(nodes), psi_seen[c]) for c, nodes in parts.items()]
    found.sort(key=lambda item: item[0][0])
    return found


def _fair_cycle(part: list[int], succ, phi, psi, m: int, drop: int) -> list[int]:
    """A cycle inside a fair part that takes an edge for each assumption.

    Only edges inside ``part`` whose ψ label misses ``drop`` are used. The
    cycle starts at the part's least node and returns to it.
    """
    inside = set(part)

    def allowed(u):
        for v, pm, qm in zip(succ[u], phi[u], psi[u]):
            if v in inside and not qm & drop:
                yield v, pm

    def path(a, b):
        """Nodes a..b (a shortest path of allowed edges, a == b allowed)."""
        if a == b:
            return [a]
        parent = {a: None}
        queue = deque([a])
        while queue:
            u = queue.popleft()
            for v, _ in allowed(u):
                if v not in parent:
                    parent[v] = u
                    if v == b:
                        out = [b]
                        while out[-1] != a:
                            out.append(parent[out[-1]])
                        return out[::-1]
                    queue.append(v)
        raise AssertionError("not strongly connected")

    start = part[0]
    # Edges to take: one per assumption, or any inner edge when there are none.
    wanted = []
    for i in range(max(m, 1)):
        bit = 1 << i if m else 0
        for u in part:
            edge = next(((u, v) for v, pm in allowed(u) if not bit or pm & bit), None)
            if edge:
                wanted.append(edge)
                break
    cycle = [start]
    for a, b in wanted:
        cycle += path(cycle[-1], a)[1:]
        cycle.append(b)
    cycle += path(cycle[-1], start)[1:]
    return cycle
