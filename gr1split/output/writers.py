"""Writing strategy automata: JSON (schema ``gr1split-strategy`` version 1) and DOT.

Both are written node by node to the stream (never built whole in memory).
The peers' JSON automata (``gr1c-json``, ``slugs-json``) are in
:mod:`gr1split.output.peer_formats`.

JSON: ``{"format": "gr1split-strategy", "version": 1, "env_vars": {...},
"sys_vars": {...}, "initial": [ids], "nodes": [{"id", "state", "memory",
"next"}, ...]}`` with a domain ``"bool"`` or ``[lo, hi]``, node ids 0..N-1 in
list order, one node a line. DOT: one Graphviz node per automaton node,
labelled with its state and memory, and an arrow into each initial node.

The stream is :func:`gr1split.outfile.output`'s, which every command uses
for every file it writes. An AIGER path (``.aag``, ``.aig``) chooses the
``aiger`` format; ``bdd`` is chosen by name only (its file is JSON too).
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import IO

from gr1split.output.automaton import Automaton

FORMAT_NAME = "gr1split-strategy"
FORMAT_VERSION = 1
EXPLICIT_FORMATS = ("json", "dot", "gr1c-json", "slugs-json")  # the enumerated automaton
SYMBOLIC_FORMATS = ("bdd", "aiger")  # never enumerated: gr1split/output/symbolic.py, circuit.py
OUTPUT_FORMATS = EXPLICIT_FORMATS + SYMBOLIC_FORMATS
AIGER_SUFFIXES = ("aag", "aig")
# The file name ending of each explicit format, for the files a batch names itself.
SUFFIXES = {"json": "json", "dot": "dot", "gr1c-json": "gr1c.json", "slugs-json": "slugs.json"}


def write_json(automaton: Automaton, stream: IO[str]) -> None:
    """Write the JSON text of an automaton to ``stream``, one node at a time."""
    head = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "env_vars": automaton.env_vars,
        "sys_vars": automaton.sys_vars,
        "initial": automaton.initial,
    }
    stream.write(json.dumps(head)[:-1] + ', "nodes": [')
    # Each node line is what json.dumps writes for {"id", "state", "memory",
    # "next"}, filled into one template: 3x faster than dumping a dict a node.
    pairs = ", ".join(json.dumps(name).replace("%", "%%") + ": %s" for name in automaton.names)
    line = '\n{"id": %d, "state": {' + pairs + '}, "memory": %d, "next": [%s]}'
    booleans = "bool" in automaton.env_vars.values() or "bool" in automaton.sys_vars.values()
    last = len(automaton.states) - 1
    for i, (state, memory, successors) in enumerate(
        zip(automaton.states, automaton.memory, automaton.next)
    ):
        values = tuple(map(_json_value, state)) if booleans else state
        stream.write(line % (i, *values, memory, ", ".join(map(str, successors)))
                     + ("," if i < last else ""))
    stream.write("\n]}\n")


def _json_value(value: bool | int) -> str:
    if value is True:
        return "true"
    if value is False:
        return "false"
    return str(value)


def write_dot(automaton: Automaton, stream: IO[str]) -> None:
    """Write the Graphviz DOT text of an automaton to ``stream``, one line at a time."""
    names = automaton.names
    write_dot_graph(stream, "strategy", (
        f'  n{i} [label="{i}: ' + ", ".join(f"{n}={_value(v)}" for n, v in zip(names, state))
        + f'\\nmemory {memory}"];'
        for i, (state, memory) in enumerate(zip(automaton.states, automaton.memory))
    ), automaton.initial, automaton.next)


def write_dot_graph(stream: IO[str], name: str, nodes, initial: list[int],
                    successors: list[list[int]], head: tuple[str, ...] = ()) -> None:
    """A DOT graph of node lines ``n<id>`` (any iterable), an arrow into each
    initial node, and the edges, written to ``stream`` line by line."""
    stream.write(f'digraph {name} {{\n  node [shape=box, fontname="monospace"];\n')
    for line in (*head, *nodes):
        stream.write(line + "\n")
    for i in initial:
        stream.write(f'  init{i} [shape=point, label=""];\n  init{i} -> n{i};\n')
    for i, targets in enumerate(successors):
        for j in targets:
            stream.write(f"  n{i} -> n{j};\n")
    stream.write("}\n")


def to_json(automaton: Automaton) -> str:
    """The JSON text of an automaton (what :func:`write_json` writes)."""
    return _text(write_json, automaton)


def to_dot(automaton: Automaton) -> str:
    """The DOT text of an automaton (what :func:`write_dot` writes)."""
    return _text(write_dot, automaton)


def _text(writer, automaton: Automaton) -> str:
    buffer = io.StringIO()
    writer(automaton, buffer)
    return buffer.getvalue()


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def write(automaton: Automaton, fmt: str, stream: IO[str]) -> None:
    """Write an automaton in an explicit format ``fmt`` to ``stream``."""
    if fmt == "json":
        return write_json(automaton, stream)
    if fmt == "dot":
        return write_dot(automaton, stream)
    if fmt in ("gr1c-json", "slugs-json"):
        from gr1split.output import peer_formats

        writer = peer_formats.to_gr1c_json if fmt == "gr1c-json" else peer_formats.to_slugs_json
        return stream.write(writer(automaton))
    raise ValueError(f"unknown output format {fmt!r}; expected one of {EXPLICIT_FORMATS}")


def render(automaton: Automaton, fmt: str) -> str:
    """The text of an automaton in format ``fmt`` (what :func:`write` writes)."""
    return _text(lambda auto, stream: write(auto, fmt, stream), automaton)


def format_for(path: str | None, fmt: str | None) -> str:
    """The output format: ``fmt`` if given, else from the extension, else JSON."""
    if fmt is not None:
        return fmt
    if path and path != "-":
        suffix = Path(path).suffix.lower().lstrip(".")
        if suffix in EXPLICIT_FORMATS:
            return suffix
        if suffix == "gv":
            return "dot"
        if suffix in AIGER_SUFFIXES:
            return "aiger"
    return "json"
