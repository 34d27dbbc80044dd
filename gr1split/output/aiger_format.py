"""And-inverter graphs and the AIGER format (ASCII ``.aag`` and binary ``.aig``).

A literal is ``2 * variable + negated``; 0 is FALSE, 1 is TRUE. Variables
are numbered inputs first (1 .. I), then latches (I+1 .. I+L), then AND
gates (I+L+1 .. M) in the order they were made, each gate's operands made
before it: the order the binary format requires, so one numbering serves both
forms. Latches reset to 0 (AIGER 1.0: no reset field). Symbols name every
input, latch and output; comments follow a ``c`` line.

:class:`AndInverterGraph` builds a graph with structural hashing (one gate
per pair of operands, constants folded); :func:`write_aiger` writes it
(binary when asked); :func:`read_aiger` reads either form back, for the
verifier. Format: Armin Biere, "The AIGER And-Inverter Graph (AIG) Format,
Version 20071012".
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import IO

FALSE, TRUE = 0, 1


@dataclass
class AndInverterGraph:
    """A sequential circuit: inputs, latches (next literals), outputs, AND gates."""

    inputs: list[str]  # symbol names, in variable order
    latches: list[str]
    latch_next: list[int] = field(default_factory=list)
    outputs: list[tuple[str, int]] = field(default_factory=list)  # (name, literal)
    ands: list[tuple[int, int]] = field(default_factory=list)  # (rhs0, rhs1), rhs0 >= rhs1
    comments: list[str] = field(default_factory=list)
    _gates: dict[tuple[int, int], int] = field(default_factory=dict, repr=False)

    def input_literal(self, k: int) -> int:
        return 2 * (1 + k)

    def latch_literal(self, k: int) -> int:
        return 2 * (1 + len(self.inputs) + k)

    @property
    def max_variable(self) -> int:
        return len(self.inputs) + len(self.latches) + len(self.ands)

    def conj(self, a: int, b: int) -> int:
        """The literal of a ∧ b, folding constants and reusing an equal gate."""
        if a < b:
            a, b = b, a
        if b <= TRUE:  # a ∧ FALSE, a ∧ TRUE
            return a if b == TRUE else FALSE
        if a ^ b <= 1:  # a ∧ a, a ∧ ¬a
            return a if a == b else FALSE
        gate = self._gates.get((a, b))
        if gate is None:
            ands = self.ands
            ands.append((a, b))
            gate = self._gates[(a, b)] = 2 * (len(self.inputs) + len(self.latches) + len(ands))
        return gate

    def ite(self, c: int, t: int, e: int) -> int:
        """The literal of (c ∧ t) ∨ (¬c ∧ e)."""
        if t == e:
            return t
        if t <= TRUE:  # c ∨ e, ¬c ∧ e
            return self.conj(c ^ 1, e ^ 1) ^ 1 if t == TRUE else self.conj(c ^ 1, e)
        if e <= TRUE:  # ¬c ∨ t, c ∧ t
            return self.conj(c, t ^ 1) ^ 1 if e == TRUE else self.conj(c, t)
        conj = self.conj
        return conj(conj(c, t) ^ 1, conj(c ^ 1, e) ^ 1) ^ 1

    def mux(self, c: int, t: int, e: int) -> int:
        """:meth:`ite` with the usual case inline: the same gates, made in the same order.

        The usual case, a BDD node's (c its bit's literal, t and e its
        children's): no operand is a constant, t and e differ, and neither is
        c or ¬c, so none of the three conjunctions folds, and the two inner gates
        (on different operands) differ. The three gates are then looked up
        and made here, without the six calls :meth:`ite` makes (the 40x40
        gridworld's controller: 2.2 million gates).
        """
        if c <= TRUE or t <= TRUE or e <= TRUE or t == e or c ^ t <= 1 or c ^ e <= 1:
            return self.ite(c, t, e)
        gates, ands = self._gates, self.ands
        offset = len(self.inputs) + len(self.latches)
        key = (c, t) if c > t else (t, c)
        both = gates.get(key)  # c ∧ t
        if both is None:
            ands.append(key)
            both = gates[key] = 2 * (offset + len(ands))
        c ^= 1
        key = (c, e) if c > e else (e, c)
        neither = gates.get(key)  # ¬c ∧ e
        if neither is None:
            ands.append(key)
            neither = gates[key] = 2 * (offset + len(ands))
        key = (both ^ 1, neither ^ 1) if both > neither else (neither ^ 1, both ^ 1)
        gate = gates.get(key)
        if gate is None:
            ands.append(key)
            gate = gates[key] = 2 * (offset + len(ands))
        return gate ^ 1


def write_aiger(graph: AndInverterGraph, stream: IO[bytes], binary: bool) -> None:
    """Write ``graph`` as ``aig`` (binary) or ``aag`` (ASCII) to a byte stream."""
    n_in, n_latch, n_out = len(graph.inputs), len(graph.latches), len(graph.outputs)
    mode = "aig" if binary else "aag"
    lines = [f"{mode} {graph.max_variable} {n_in} {n_latch} {n_out} {len(graph.ands)}"]
    if not binary:
        lines += [str(graph.input_literal(k)) for k in range(n_in)]
    for k, nxt in enumerate(graph.latch_next):
        lines.append(str(nxt) if binary else f"{graph.latch_literal(k)} {nxt}")
    lines += [str(lit) for _, lit in graph.outputs]
    stream.write(("\n".join(lines) + "\n").encode("ascii"))
    first_gate = n_in + n_latch + 1
    if binary:
        _write_binary_ands(graph.ands, 2 * first_gate, stream)
    else:
        chunk: list[bytes] = []
        for k, (a, b) in enumerate(graph.ands):
            chunk.append(f"{2 * (first_gate + k)} {a} {b}\n".encode("ascii"))
            if len(chunk) >= 65536:
                stream.write(b"".join(chunk))
                chunk.clear()
        stream.write(b"".join(chunk))
    symbols = [f"i{k} {name}" for k, name in enumerate(graph.inputs)]
    symbols += [f"l{k} {name}" for k, name in enumerate(graph.latches)]
    symbols += [f"o{k} {name}" for k, (name, _) in enumerate(graph.outputs)]
    tail = "\n".join(symbols) + "\n"
    if graph.comments:
        tail += "c\n" + "\n".join(graph.comments) + "\n"
    stream.write(tail.encode("utf-8"))


def _write_binary_ands(ands: list[tuple[int, int]], first_lhs: int, stream: IO[bytes]) -> None:
    """Each gate as its two deltas lhs - rhs0 and rhs0 - rhs1 in AIGER's code: 7 bits a
    byte, least significant first, the high bit set on every byte but the last."""
    out = bytearray()
    append = out.append
    lhs = first_lhs
    for a, b in ands:
        for value in (lhs - a, a - b):
            while value >= 0x80:
                append(value & 0x7F | 0x80)
                value >>= 7
            append(value)
        lhs += 2
        if len(out) >= 1 << 20:
            stream.write(bytes(out))
            out.clear()
    stream.write(bytes(out))


class AigerError(ValueError):
    """A file that is not a well-formed AIGER circuit (the message says where).

    ``line`` and ``text``: the line (from 1) and its text, for a line that
    does not read (a header, input, latch, output, ASCII gate or symbol
    line); None for the binary gates and for what the whole file decides.
    """

    def __init__(self, message: str, line: int | None = None, text: str | None = None):
        super().__init__(message)
        self.line, self.text = line, text


@dataclass
class Circuit:
    """A circuit as read: gate definitions by variable, names by position."""

    inputs: list[int]  # literals
    latches: list[tuple[int, int, int]]  # (literal, next literal, reset value 0/1)
    outputs: list[int]
    ands: list[tuple[int, int, int]]  # (lhs, rhs0, rhs1), in file order
    input_names: list[str | None]
    latch_names: list[str | None]
    output_names: list[str | None]
    comments: list[str]


def read_aiger(data: bytes) -> Circuit:
    """Parse an ``aag`` or ``aig`` file (the whole file's bytes)."""
    position = 0
    lines_read = 0

    def line() -> str:
        nonlocal position, lines_read
        end = data.find(b"\n", position)
        if end < 0:
            raise AigerError(f"unexpected end of file at byte {position}", lines_read + 1)
        text = data[position:end].decode("ascii", errors="replace")
        position = end + 1
        lines_read += 1
        return text

    def numbers(text: str, count: tuple[int, ...], what: str) -> list[int]:
        try:
            values = [int(t) for t in text.split()]
        except ValueError:
            values = []
        if len(values) not in count or any(v < 0 for v in values):
            raise AigerError(f"bad {what} line: {text!r}", lines_read, text)
        return values

    first = line()
    head = first.split()
    if len(head) != 6 or head[0] not in ("aag", "aig") or not all(t.isdigit() for t in head[1:]):
        raise AigerError("the first line is not an AIGER header 'aag|aig M I L O A'", 1, first)
    binary = head[0] == "aig"
    m, n_in, n_latch, n_out, n_and = map(int, head[1:])
    if binary:
        inputs = [2 * (k + 1) for k in range(n_in)]
    else:
        inputs = [numbers(line(), (1,), "input")[0] for _ in range(n_in)]
    latches = []
    for k in range(n_latch):
        values = numbers(line(), (1, 2) if binary else (2, 3), "latch")
        if binary:
            values = [2 * (n_in + k + 1), *values]
        reset = values[2] if len(values) == 3 else 0
        if reset not in (0, 1):
            raise AigerError(f"latch {k} has a reset value other than 0 or 1 ({reset})",
                             lines_read)
        latches.append((values[0], values[1], reset))
    outputs = [numbers(line(), (1,), "output")[0] for _ in range(n_out)]
    if binary:
        if m != n_in + n_latch + n_and:
            raise AigerError(f"a binary file needs M = I + L + A, not {m}")
        ands, position = _binary_ands(data, position, 2 * (n_in + n_latch), n_and)
    else:
        ands = [tuple(numbers(line(), (3,), "AND gate")) for _ in range(n_and)]
    names = {"i": [None] * n_in, "l": [None] * n_latch, "o": [None] * n_out}
    comments: list[str] = []
    rest = data[position:].decode("utf-8", errors="replace").splitlines()
    for k, text in enumerate(rest):
        if text == "c":
            comments = rest[k + 1:]
            break
        kind, _, name = text.partition(" ")
        table = names.get(kind[:1])
        if table is None or not kind[1:].isdigit() or int(kind[1:]) >= len(table):
            # (After binary gates a line number would count bytes of theirs.)
            raise AigerError(f"bad symbol line: {text!r}",
                             None if binary else lines_read + 1 + k, text)
        table[int(kind[1:])] = name
    circuit = Circuit(inputs, latches, outputs, ands, names["i"], names["l"], names["o"],
                      comments)
    if binary:
        _check_binary_literals(circuit, m)
    else:
        _check_literals(circuit, m)
    return circuit


# A varint: bytes with the high bit set, then one without (its last, most significant, 7 bits).
_VARINT = re.compile(rb"[\x80-\xff]*[\x00-\x7f]")


def _binary_ands(data: bytes, position: int, last_defined: int,
                 count: int) -> tuple[list[tuple[int, int, int]], int]:
    """The ``count`` AND gates of a binary file from byte ``position``, and the position after.

    Gate k defines lhs = last_defined + 2(k + 1) and is stored as two varints,
    lhs - rhs0 and rhs0 - rhs1, 7 bits a byte, least significant first. One
    regular expression splits the bytes into varints (40x40 gridworld, 2.2
    million gates: 3.5 s against 6.8 s byte by byte); the symbol table after
    them is split too and ignored. Varints of up to three bytes (values below
    2**21: all but 15 % of that circuit's) are read inline, the others by
    :func:`_varint_value` (its 4.5 million varints: 1.7–1.8 s against
    2.3–2.8 s all through the function). A gate with lhs <= rhs0 or
    rhs0 < rhs1 is an error: the format requires lhs > rhs0 >= rhs1.
    """
    tokens = _VARINT.findall(data, position)
    if len(tokens) < 2 * count:
        raise AigerError("the binary AND gates end early")
    del tokens[2 * count:]
    end = position + sum(map(len, tokens))
    deltas = [t[0] if len(t) == 1
              else (t[0] & 0x7F) | (t[1] << 7) if len(t) == 2
              else (t[0] & 0x7F) | ((t[1] & 0x7F) << 7) | (t[2] << 14) if len(t) == 3
              else _varint_value(t)
              for t in tokens]
    ands = []
    lhs = last_defined
    for k in range(0, 2 * count, 2):
        lhs += 2
        delta0, delta1 = deltas[k], deltas[k + 1]
        rhs0 = lhs - delta0
        if delta0 == 0 or rhs0 < delta1:
            raise AigerError(f"AND gate {lhs} is not stored as lhs > rhs0 >= rhs1")
        ands.append((lhs, rhs0, rhs0 - delta1))
    return ands, end


def _varint_value(token: bytes) -> int:
    value = 0
    for k, byte in enumerate(token):
        value |= (byte & 0x7F) << (7 * k)
    return value


def _check_binary_literals(circuit: Circuit, m: int) -> None:
    """A binary file defines every variable 1 .. M in order (M = I + L + A, each gate's
    operands below it): only the latches' next literals and the outputs can be undefined."""
    for lit in [*(n for _, n, _ in circuit.latches), *circuit.outputs]:
        if lit >> 1 > m:
            raise AigerError(f"literal {lit} is used but never defined")


def _check_literals(circuit: Circuit, m: int) -> None:
    """Every variable defined once, within M; every literal used is defined."""
    defined: set[int] = set()
    for lit in [*circuit.inputs, *(lt for lt, _, _ in circuit.latches),
                *(lhs for lhs, _, _ in circuit.ands)]:
        var = lit >> 1
        if lit & 1 or var == 0 or var > m or var in defined:
            raise AigerError(f"literal {lit} cannot be defined here (M = {m})")
        defined.add(var)
    used = [*(n for _, n, _ in circuit.latches), *circuit.outputs,
            *(r for _, a, b in circuit.ands for r in (a, b))]
    for lit in used:
        if lit >> 1 and lit >> 1 not in defined:
            raise AigerError(f"literal {lit} is used but never defined")
