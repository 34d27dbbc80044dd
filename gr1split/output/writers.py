"""Writing strategy automata: JSON (schema ``gr1split-strategy`` version 1) and DOT.

Both are written node by node to the stream (never built whole in memory).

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
EXPLICIT_FORMATS = ("json", "dot")  # the enumerated automaton
SYMBOLIC_FORMATS = ("bdd", "aiger")  # never enumerated: gr1split/output/symbolic.py, circuit.py
OUTPUT_FORMATS = EXPLICIT_FORMATS + SYMBOLIC_FORMATS
AIGER_SUFFIXES = ("aag", "aig")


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
    names = automaton.names
    last = len(automaton.states) - 1
    for i, (state, memory, successors) in enumerate(
        zip(automaton.states, automaton.memory, automaton.next)
    ):
        node = {"id": i, "state": dict(zip(names, state)), "memory": memory, "next": successors}
        stream.write("\n" + json.dumps(node) + ("," if i < last else ""))
    stream.write("\n]}\n")


def write_dot(automaton: Automaton, stream: IO[str]) -> None:
    """Write the Graphviz DOT text of an automaton to ``stream``, one line at a time."""
    names = automaton.names
    stream.write('digraph strategy {\n  node [shape=box, fontname="monospace"];\n')
    for i, (state, memory) in enumerate(zip(automaton.states, automaton.memory)):
        values = ", ".join(f"{n}={_value(v)}" for n, v in zip(names, state))
        label = f"{i}: {values}\\nmemory {memory}"
        stream.write(f'  n{i} [label="{label}"];\n')
    for i in automaton.initial:
        stream.write(f'  init{i} [shape=point, label=""];\n  init{i} -> n{i};\n')
    for i, successors in enumerate(automaton.next):
        for j in successors:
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
    """Write an automaton in format ``fmt`` (json or dot) to ``stream``."""
    if fmt == "json":
        return write_json(automaton, stream)
    if fmt == "dot":
        return write_dot(automaton, stream)
    raise ValueError(f"unknown output format {fmt!r}; expected one of {EXPLICIT_FORMATS}")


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
