"""Writing strategy automata: JSON (schema ``gr1split-strategy`` version 1) and DOT.

JSON: ``{"format": "gr1split-strategy", "version": 1, "env_vars": {...},
"sys_vars": {...}, "initial": [ids], "nodes": [{"id", "state", "memory",
"next"}, ...]}`` with a domain ``"bool"`` or ``[lo, hi]``, node ids 0..N-1 in
list order, one node a line. DOT: one Graphviz node per automaton node,
labelled with its state and memory, and an arrow into each initial node.

Files are written atomically: to a temporary file beside the target, then
renamed over it, so a reader never sees half a file and a failed run leaves
nothing behind.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

from gr1split.output.automaton import Automaton

FORMAT_NAME = "gr1split-strategy"
FORMAT_VERSION = 1
OUTPUT_FORMATS = ("json", "dot")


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
    lines = ["digraph strategy {", '  node [shape=box, fontname="monospace"];']
    for i, (state, memory) in enumerate(zip(automaton.states, automaton.memory)):
        values = ", ".join(f"{n}={_value(v)}" for n, v in zip(names, state))
        label = f"{i}: {values}\\nmemory {memory}"
        lines.append(f'  n{i} [label="{label}"];')
    for i in automaton.initial:
        lines.append(f'  init{i} [shape=point, label=""];')
        lines.append(f"  init{i} -> n{i};")
    for i, successors in enumerate(automaton.next):
        for j in successors:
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


def write_atomically(path: str, text: str) -> None:
    """Write ``text`` to ``path`` (``-`` or None: standard output) all at once."""
    if path in (None, "-"):
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    target = Path(path)
    fd, temporary = tempfile.mkstemp(dir=target.parent or ".", prefix=f".{target.name}.",
                                     suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(temporary, 0o666 & ~umask)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
