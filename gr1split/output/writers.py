"""Writing strategy automata: JSON (schema ``gr1split-strategy`` version 1) and DOT.

The peers' JSON automata (``gr1c-json``, ``slugs-json``) are in
:mod:`gr1split.output.peer_formats`.

JSON: ``{"format": "gr1split-strategy", "version": 1, "env_vars": {...},
"sys_vars": {...}, "initial": [ids], "nodes": [{"id", "state", "memory",
"next"}, ...]}`` with a domain ``"bool"`` or ``[lo, hi]``, node ids 0..N-1 in
list order, one node a line. DOT: one Graphviz node per automaton node,
labelled with its state and memory, and an arrow into each initial node.

The text is written by :func:`gr1split.outfile.output`, which every
command uses for every file it writes.
"""

from __future__ import annotations

import json
from pathlib import Path

from gr1split.output.automaton import Automaton

FORMAT_NAME = "gr1split-strategy"
FORMAT_VERSION = 1
OUTPUT_FORMATS = ("json", "dot", "gr1c-json", "slugs-json")
# The file name ending of each format, for the files a batch names itself.
SUFFIXES = {"json": "json", "dot": "dot", "gr1c-json": "gr1c.json", "slugs-json": "slugs.json"}


def to_json(automaton: Automaton) -> str:
    """The JSON text of an automaton."""
    head = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "env_vars": automaton.env_vars,
        "sys_vars": automaton.sys_vars,
        "initial": automaton.initial,
    }
    lines = [json.dumps(head)[:-1] + ', "nodes": [']
    names = automaton.names
    last = len(automaton.states) - 1
    for i, (state, memory, successors) in enumerate(
        zip(automaton.states, automaton.memory, automaton.next)
    ):
        node = {"id": i, "state": dict(zip(names, state)), "memory": memory, "next": successors}
        lines.append(json.dumps(node) + ("," if i < last else ""))
    lines.append("]}")
    return "\n".join(lines) + "\n"


def to_dot(automaton: Automaton) -> str:
    """The Graphviz DOT text of an automaton."""
    names = automaton.names
    nodes = []
    for i, (state, memory) in enumerate(zip(automaton.states, automaton.memory)):
        values = ", ".join(f"{n}={_value(v)}" for n, v in zip(names, state))
        label = f"{i}: {values}\\nmemory {memory}"
        nodes.append(f'  n{i} [label="{label}"];')
    return dot_text("strategy", nodes, automaton.initial, automaton.next)


def dot_text(name: str, nodes: list[str], initial: list[int], successors: list[list[int]],
             head: tuple[str, ...] = ()) -> str:
    """A DOT graph of node lines ``n<id>``, an arrow into each initial node, and the edges."""
    lines = [f"digraph {name} {{", '  node [shape=box, fontname="monospace"];', *head, *nodes]
    for i in initial:
        lines.append(f'  init{i} [shape=point, label=""];')
        lines.append(f"  init{i} -> n{i};")
    for i, targets in enumerate(successors):
        for j in targets:
            lines.append(f"  n{i} -> n{j};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def render(automaton: Automaton, fmt: str) -> str:
    if fmt == "json":
        return to_json(automaton)
    if fmt == "dot":
        return to_dot(automaton)
    if fmt in ("gr1c-json", "slugs-json"):
        from gr1split.output import peer_formats

        if fmt == "gr1c-json":
            return peer_formats.to_gr1c_json(automaton)
        return peer_formats.to_slugs_json(automaton)
    raise ValueError(f"unknown output format {fmt!r}; expected one of {OUTPUT_FORMATS}")


def format_for(path: str | None, fmt: str | None) -> str:
    """The output format: ``fmt`` if given, else from the extension, else JSON."""
    if fmt is not None:
        return fmt
    if path and path != "-":
        suffix = Path(path).suffix.lower().lstrip(".")
        if suffix in OUTPUT_FORMATS:
            return suffix
        if suffix == "gv":
            return "dot"
    return "json"
