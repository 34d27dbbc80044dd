"""Reading a controller for the symbolic verifier: a symbolic strategy file or an AIGER circuit.

:func:`load_controller` reads either form (told apart by their first bytes,
:func:`is_symbolic_strategy`) into a :class:`Controller` in a fresh manager
of its own, over the spec's encoding; a malformed file is a SpecError that
names it. :mod:`gr1split.output.symbolic_verify` checks what it returns.

**A controller** has bits of its own c (the file's memory bits, or one fresh
variable per latch of a circuit) and two relations:

- ``initial(s, c)``: the states it may start in, with its bits;
- ``step(s, c, x', y', c')``: at state s with bits c, on input x', it
  answers y' and moves its bits to c'.

A symbolic strategy file (:mod:`gr1split.output.symbolic`) gives
``initial`` and ``step = strategy ∧ memory_update``. A circuit (AIGER, read
by its symbol table: inputs named by the environment's bits, outputs by the
system's) gives ``step = ∧j (y'j ↔ outj(c, x')) ∧ ∧k (c'k ↔ nextk(c, x'))``
and, from its latches' reset values c0, ``initial`` = the step from c0 on
the initial input (the circuit chooses the first output itself).
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from gr1split.errors import Location, SpecError, place
from gr1split.game.bdd import make_manager
from gr1split.game.encode import SymbolicGame, bit_count, bit_name
from gr1split.lang.spec import Spec
from gr1split.output.aiger_format import AigerError, read_aiger

SYMBOLIC_FORMAT = "gr1split-symbolic-strategy"
SYMBOLIC_VERSION = 1
LATCH_PREFIX = "@latch@"


@dataclass
class Controller:
    """The relations of the module doc, in ``game``'s manager."""

    game: SymbolicGame
    bits: list[str]  # the controller's own current bits; next copies end in "'"
    initial: object
    step: object
    chooses_output: bool  # a circuit: it picks the first output itself
    shown: list[tuple[str, list[str]]]  # (name, bits LSB first) to show of c
    notes: list[str] = field(default_factory=list)
    # Own bits named after a state bit (a circuit's latch "state:BIT"): BIT by bit.
    copies: dict[str, str] = field(default_factory=dict)
    # Own bits said to hold the goal memory, least significant first: a hint
    # that the verifier's check 4 tests before it uses it (the memory certificate),
    # never trusts (gr1split.output.symbolic_verify).
    memory: list[str] = field(default_factory=list)


def is_symbolic_strategy(path: str) -> bool:
    """Whether ``path`` holds a circuit or a symbolic strategy (else an explicit one)."""
    try:
        with open(path, "rb") as stream:
            start = stream.read(64)
    except OSError:
        return False
    return start[:4] in (b"aag ", b"aig ") or start.lstrip(b"{ \r\n\t").startswith(b'"gr1split"')


def load_controller(path: str, spec: Spec, bdd: str | None = None) -> Controller:
    """Read a symbolic strategy or an AIGER circuit for ``spec`` (a SpecError if malformed)."""
    where = Location(path, 1, 1)
    try:
        with open(path, "rb") as stream:
            raw = stream.read()
    except OSError as exc:
        raise SpecError(f"cannot read the strategy: {exc.strerror}", where) from None
    if raw[:4] in (b"aag ", b"aig "):
        try:
            return _circuit_controller(raw, spec, bdd, where)
        except AigerError as exc:
            at = where if exc.line is None else Location(path, exc.line, 1)
            raise SpecError(f"AIGER: {exc}", at, exc.text) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = raw[:exc.start].decode("utf-8")  # what decodes, up to the bad byte
        at, _ = place(path, before, len(before))
        raise SpecError("the symbolic strategy is not JSON: it is not UTF-8 text "
                        f"(byte 0x{raw[exc.start]:02x})", at) from None
    written = _writer_layout(text)
    if written is None:
        data = _parse_json(text, where)
        return _file_controller(data, spec, bdd, where,
                                lambda var_at, manager: _read_nodes(data, var_at, manager,
                                                                    where, text))
    members, lines = written

    def read_nodes(var_at, manager):
        edge = _read_rows(lines, var_at, manager, where)
        if edge is None:  # a row the writer would not write: the JSON reader decides
            edge = _read_nodes(_parse_json(text, where), var_at, manager, where, text)
        return edge

    return _file_controller(members, spec, bdd, where, read_nodes)


def _parse_json(text: str, where: Location):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        at, line = place(where.source, text, exc.pos)
        raise SpecError(f"the symbolic strategy is not JSON: {exc.msg}", at, line) from None


def _node_location(text: str | None, key: str, where: Location) -> tuple[Location, str | None]:
    """Where node ``key`` starts a line of ``text`` (dd's files and gr1split's put
    one node a line), and that line; else ``where`` and no line."""
    found = -1 if text is None else text.find(f'\n"{key}":')
    if found < 0:
        return where, None
    return place(where.source, text, found + 1)


def _expect(condition: bool, message: str, where: Location) -> None:
    if not condition:
        raise SpecError(message, where)


def _file_controller(data, spec: Spec, backend, where: Location, read_nodes) -> Controller:
    """The controller of a symbolic strategy file (see gr1split.output.symbolic).

    ``data`` holds the file's members but its nodes, which ``read_nodes(var_at,
    bdd)`` builds, returning the BDD of an edge of the file (:func:`_read_nodes`).
    """
    head = data.get("gr1split") if isinstance(data, dict) else None
    _expect(isinstance(head, dict) and head.get("format") == SYMBOLIC_FORMAT,
            f"not a {SYMBOLIC_FORMAT} file (no gr1split header)", where)
    _expect(head.get("version") == SYMBOLIC_VERSION,
            f"{SYMBOLIC_FORMAT} version {head.get('version')!r} is not {SYMBOLIC_VERSION}", where)
    # The strategy was built in the file's order; CUDD's sifting, switched on
    # as the BDDs grow, made the check 3.5x slower (24x24 gridworld, 6 goals).
    game = SymbolicGame(spec, make_manager(backend, reorder="never"))
    for owner in ("env_vars", "sys_vars"):
        declared = {
            name: {"domain": "bool" if v.is_bool else [v.lo, v.hi], "bits": game.bits[name]}
            for name, v in getattr(spec, owner).items()
        }
        _expect(head.get(owner) == declared,
                f"the file's {owner} (domains and bits) differ from the spec's", where)
    memory = head.get("memory")
    count, bits = (memory.get("values"), memory.get("bits")) if isinstance(memory, dict) else (
        None, None)
    _expect(isinstance(count, int) and count >= 1 and bits == [
        f"@memory@{i}" for i in range((count - 1).bit_length())
    ], "the memory encoding of the header is not values N with bits @memory@0..", where)
    bdd = game.bdd
    for name in reversed(bits):
        bdd.declare(name, name + "'")
    known = set(bdd.vars)
    levels = data.get("level_of_var")
    _expect(isinstance(levels, dict) and set(levels) <= known,
            "level_of_var names a bit that is neither the spec's nor the memory's", where)
    if set(levels) == known and sorted(levels.values()) == list(range(len(known))):
        # The file's own order: each node read is then one new node, not an ITE.
        bdd.reorder(levels)
    var_at = {level: bdd.var(name) for name, level in levels.items()}
    edge = read_nodes(var_at, bdd)
    roots = data.get("roots")
    _expect(isinstance(roots, dict) and {"strategy", "memory_update", "initial"} <= set(roots),
            "roots must name strategy, memory_update and initial", where)
    written_for = head.get("spec")
    notes = _spec_text_notes(written_for.get("sha256") if isinstance(written_for, dict) else None,
                             spec)
    strategy, update, initial = (edge(roots[k]) for k in ("strategy", "memory_update", "initial"))
    return Controller(game, list(bits), initial, strategy & update, False,
                      [("memory", list(bits))] if bits else [], notes, memory=list(bits))


_NOT_NODES = ("gr1split", "level_of_var", "roots")  # a file's members that are no node
# A node line as gr1split's writer writes it (gr1split.output.symbolic), JSON's
# number syntax and nothing else: id, level, low and high edges.
_WRITTEN_EDGE = r'(-?(?:0|[1-9][0-9]*)|"[TF]")'
_WRITTEN_NODE = re.compile(
    rf'^"([0-9]+)": \[(0|[1-9][0-9]*), {_WRITTEN_EDGE}, {_WRITTEN_EDGE}\],$', re.M)


def _writer_layout(text: str):
    """A file laid out as gr1split's writer lays it out, read without a JSON parser.

    The writer's layout (:func:`gr1split.output.symbolic.write_symbolic`) is
    ``{``, a line of the other members but ``roots``, one line a node, the
    ``roots`` line and ``}``. Returns (the members but the nodes, the node
    lines' text), or None for any other layout; then the JSON parser reads
    the file. :func:`_read_rows` reads the node lines.
    """
    if not text.startswith("{\n"):
        return None
    head_end = text.find("\n", 2)
    roots_at = text.rfind('\n"roots": ')
    if head_end < 0 or roots_at < head_end or not text[:head_end].endswith(","):
        return None
    tail = text[roots_at + 1:].rstrip()
    if not tail.endswith("}"):
        return None
    try:
        members = json.loads("{" + text[2:head_end - 1] + "}")
        members.update(json.loads("{" + tail[:-1] + "}"))
    except json.JSONDecodeError:
        return None
    return members, text[head_end + 1:roots_at + 1]


def _read_rows(lines: str, var_at: dict, bdd, where: Location):
    """:func:`_read_nodes` on :func:`_writer_layout`'s node lines: ``edge(e)``, or None.

    Each line must match :data:`_WRITTEN_NODE` whole (so the file is JSON),
    one regular expression running over them all: a third of the JSON
    parser's time (40x40 gridworld: 0.34–0.48 s against 1.12–1.45 s). None
    at a line that does not match, or out of the writer's numbering, or
    with an edge to no earlier node: the JSON reader then says what is
    wrong, or reads what the writer would not have written.
    """
    level_var = {str(level): var for level, var in var_at.items()}
    constants = {'"T"': 1, '"F"': -1}
    numbered = [bdd.false, bdd.true]  # node n at index n; index 0 is never an edge
    ite = bdd.ite
    end = 0  # where the last line read ends
    for row in _WRITTEN_NODE.finditer(lines):
        key, level, low, high = row.groups()
        count = len(numbered)
        low = constants.get(low) or int(low)
        high = constants.get(high) or int(high)
        if row.start() != end or key != str(count) or level not in level_var or not (
                0 < abs(low) < count and 0 < abs(high) < count):
            return None
        numbered.append(ite(level_var[level], numbered[high] if high > 0 else ~numbered[-high],
                            numbered[low] if low > 0 else ~numbered[-low]))
        end = row.end() + 1  # past its newline
    if end != len(lines):
        return None
    return _numbered_edges(numbered, where)


def _numbered_edges(numbered: list, where: Location) -> Callable:
    """``edge(e)`` for the file's edges (the roots') over nodes kept by id in ``numbered``."""

    def edge(e):
        number = {"T": 1, "F": -1}.get(e, e) if type(e) is str else e
        if type(number) is not int or not 0 < abs(number) < len(numbered):
            raise SpecError(f"edge {e!r} names no earlier node", where)
        return numbered[number] if number > 0 else ~numbered[-number]

    return edge


def _read_nodes(data: dict, var_at: dict, bdd, where: Location,
               text: str | None = None) -> Callable:
    """Build a file's nodes in ``bdd``; returns ``edge(e)``, the BDD of an edge of the file.

    A node is ``"id": [level, low, high]``, its children earlier nodes. An
    edge is ``"T"``, ``"F"``, 1 (TRUE), -1 (FALSE), a node's id, or minus
    it for the node's complement. Complements are made where they are used:
    they are few (the 40x40 gridworld's 707,384 nodes have 42,751 in low
    edges and none in high edges; making both signs of every node took
    3.5 s against 2.1 s). Ids are any numbers from 2 (dd's own files number
    nodes by CUDD's pointers); gr1split's own layout is read by
    :func:`_read_rows` before this. A bad node is reported at its line of
    ``text``, the file, when given.
    """
    ite = bdd.ite
    built: dict = {"T": bdd.true, "F": bdd.false, 1: bdd.true}

    def child(e):
        if type(e) is not str and type(e) is not int:
            raise TypeError
        return built[e] if type(e) is str or e > 0 else ~built[-e]

    for key, entry in data.items():
        if key in _NOT_NODES:
            continue
        try:
            level, low, high = entry
            number = int(key)
            if number < 2 or number in built or not key.isdigit():
                raise ValueError
            built[number] = ite(var_at[level], child(high), child(low))
        except (TypeError, ValueError, KeyError):
            at, line = _node_location(text, key, where)
            raise SpecError(f"bad node {key!r}: {entry!r} (a level, or an edge to no "
                            "earlier node)", at, line) from None

    def edge(e):
        try:
            return child(e)
        except (TypeError, KeyError):
            raise SpecError(f"edge {e!r} names no earlier node", where) from None

    return edge


def _circuit_order(spec: Spec, latch_of: dict[str, int], backend):
    """A manager declaring each state bit with the latch named after it beside it.

    The order is b, latch_b, b', latch_b': the latch's current copy above
    every next bit, as b is in the order the strategy was built in (with
    b, b', latch_b, latch_b', an input's next bit came above the latch that
    holds its last value; 40x40 gridworld: reading and checking the circuit
    took 7 % longer, 84 s against 79 s).

    It never reorders: that order is the one a circuit of ours is checked
    fastest in, and sifting the closed loop's relation (2.1 million nodes
    for slugs' fastslow_ICRA, whose loop reaches 568 states) took 140 s of a
    check that takes 1 s without it.
    """
    manager = make_manager(backend, reorder="never")
    for variable in spec.variables.values():
        for i in reversed(range(bit_count(variable))):
            name = bit_name(variable, i)
            if name in latch_of:
                latch = f"{LATCH_PREFIX}{latch_of[name]}"
                manager.bdd.declare(name, latch, name + "'", latch + "'")
            else:
                manager.bdd.declare(name, name + "'")
    return manager


def _circuit_controller(raw: bytes, spec: Spec, backend, where: Location) -> Controller:
    """The controller of an AIGER circuit: inputs and outputs matched by their symbols."""
    circuit = read_aiger(raw)
    latch_names = [name or f"latch {k}" for k, name in enumerate(circuit.latch_names)]
    # A latch named state:BIT is declared beside BIT: the order only, not the meaning.
    latch_of = {name.removeprefix("state:"): k for k, name in enumerate(latch_names)
                if name.startswith("state:")}
    game = SymbolicGame(spec, _circuit_order(spec, latch_of, backend))
    bdd = game.bdd
    latches = [f"{LATCH_PREFIX}{k}" for k in range(len(circuit.latches))]
    # The other latches (a memory) go above every state bit: a circuit that
    # decides on its memory first (gr1split's do) is rebuilt there without
    # visiting the state bits below (40x40 gridworld: at the bottom, building
    # the gates' BDDs alone took over 600 s).
    others = [name for name in latches if name not in bdd.vars]
    game.manager.declare_on_top([b for name in others for b in (name, name + "'")])
    _expect(sorted(n or "" for n in circuit.input_names) == sorted(game.env_bits),
            f"the circuit's inputs must be named by the environment's bits {game.env_bits}",
            where)
    _expect(sorted(n or "" for n in circuit.output_names) == sorted(game.sys_bits),
            f"the circuit's outputs must be named by the system's bits {game.sys_bits}", where)
    value: dict[int, object] = {0: bdd.false}
    for lit, name in zip(circuit.inputs, circuit.input_names):
        value[lit >> 1] = bdd.var(name + "'")
    for (lit, _, _), name in zip(circuit.latches, latches):
        value[lit >> 1] = bdd.var(name)
    # The gates in the file's order, while each comes after its operands (a
    # binary file's always do): one AND each, no search. The rest on demand,
    # from a table of the gates made only then (40x40 gridworld: 2.2 million
    # entries, about a second, that a binary file never needs).
    get = value.get
    for lhs, a, b in circuit.ands:
        x, y = get(a >> 1), get(b >> 1)
        if x is None or y is None:
            break
        value[lhs >> 1] = (~x if a & 1 else x) & (~y if b & 1 else y)
    gates: dict[int, tuple[int, int]] = {}

    def literal(lit: int):
        var = lit >> 1
        if var not in value:
            if not gates:
                gates.update((lhs >> 1, (a, b)) for lhs, a, b in circuit.ands)
            _resolve(var, gates, value, bdd)
        return ~value[var] if lit & 1 else value[var]

    parts, answer = [], {}  # answer: an output's literal -> that output's next bit
    for lit, name in zip(circuit.outputs, circuit.output_names):
        parts.append(bdd.apply("equiv", bdd.var(name + "'"), literal(lit)))
        answer.setdefault(lit, bdd.var(name + "'"))
        answer.setdefault(lit ^ 1, ~bdd.var(name + "'"))
    for (_, nxt, _), name in zip(circuit.latches, latches):
        # A latch that takes an output's value (a state latch of ours) equals
        # that output's bit in the step: c' ↔ y', a few nodes, not the
        # output's function again.
        parts.append(bdd.apply("equiv", bdd.var(name + "'"),
                               answer[nxt] if nxt in answer else literal(nxt)))
    # In pairs, not one by one: each of the latches' small parts would cost a
    # pass over the whole step (40x40 gridworld: 7 s in pairs, 41 s in a chain).
    step = game.conjoin(parts)
    reset = {name: bool(r) for (_, _, r), name in zip(circuit.latches, latches)}
    first = bdd.let(reset, step) if reset else step
    to_current = {**game.to_current, **{n + "'": n for n in latches}}
    initial = bdd.let(to_current, first)
    shown = [(name, [bit]) for name, bit in zip(latch_names, latches)
             if not name.startswith("state:")]
    copies = {f"{LATCH_PREFIX}{k}": name for name, k in latch_of.items()}
    memory_of = {name: f"{LATCH_PREFIX}{k}" for k, name in enumerate(latch_names)}
    memory = []
    while f"memory@{len(memory)}" in memory_of:  # the latches memory@0, memory@1, ..
        memory.append(memory_of[f"memory@{len(memory)}"])
    digest = _written_digest(circuit.comments)  # None: not a circuit of gr1split's
    notes = [] if digest is None else _spec_text_notes(digest, spec)
    return Controller(game, latches, initial, step, True, shown, notes, copies=copies,
                      memory=memory)


def _written_digest(comments: list[str]) -> str | None:
    """The spec's sha256 that a circuit gr1split wrote names in its comments, if any."""
    for line in comments:
        found = re.fullmatch(r"spec .* sha256 ([0-9a-f]{64})", line)
        if found:
            return found.group(1)
    return None


def _spec_text_notes(digest, spec: Spec) -> list[str]:
    """A note unless ``digest``, the sha256 a file was written for, is that of the spec's text."""
    from gr1split.output.symbolic import spec_digest

    if digest == spec_digest(spec.text):
        return []
    return ["the file was written for a spec with another text (sha256 differs)"]


def _resolve(var: int, gates: dict, value: dict, bdd) -> None:
    """The BDD of AND gate ``var`` and every gate it needs, without recursion."""
    stack = [var]
    while stack:
        top = stack[-1]
        if top in value:
            stack.pop()
            continue
        if top not in gates:
            raise AigerError(f"variable {top} is used but never defined")
        a, b = gates[top]
        missing = [x >> 1 for x in (a, b) if x >> 1 not in value]
        if missing:
            if len(stack) > len(gates) + 1:
                raise AigerError("the AND gates form a cycle")
            stack.extend(missing)
            continue
        operands = [~value[x >> 1] if x & 1 else value[x >> 1] for x in (a, b)]
        value[top] = operands[0] & operands[1]
        stack.pop()
