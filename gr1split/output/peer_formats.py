"""Strategy automata in the JSON that gr1c and slugs write, for their readers.

``gr1c-json`` is gr1c's ``-t json`` automaton, format version 1 (gr1c's
``doc/formats.md``): ``ENV`` and ``SYS`` list one ``{name: domain}`` each, in
order, with the domain ``"boolean"`` or ``[lo, hi]`` (gr1c itself declares only
``[0, n]``); ``nodes`` maps a node id (a string) to its ``state`` (the values
in ``ENV`` then ``SYS`` order, Booleans as 0 and 1), ``mode`` (the goal the
strategy is chasing), ``rgrad`` (-1: no reach annotation), ``initial`` and
``trans`` (the ids of its successors). This is what TuLiP's
``tulip.interfaces.gr1c.load_aut_json`` reads.

``slugs-json`` is what ``slugs --explicitStrategy --jsonOutput`` writes:
``variables`` names the state bits, an integer ``x`` in ``lo..hi`` as slugs'
compiler names it (``x@0.lo.hi``, ``x@1``, ... least significant first, holding
``x - lo``); ``nodes`` maps a node number (a string) to its ``rank`` (the goal
chased), ``state`` (one 0 or 1 per bit) and ``trans`` (successor numbers). As
slugs does, the initial nodes come first (numbers 0..k-1): the format has no
other mark for them.

Both are written by :func:`gr1split.outfile.output`, as every output file is.
"""

from __future__ import annotations

import json

from gr1split.output.automaton import Automaton

GR1C_JSON_VERSION = 1
SLUGS_JSON_VERSION = 0


def to_gr1c_json(automaton: Automaton) -> str:
    """gr1c's JSON automaton (version 1) of ``automaton``, one node a line."""
    head = {
        "version": GR1C_JSON_VERSION,
        "extra": "written by gr1split",
        "ENV": [{n: _gr1c_domain(d)} for n, d in automaton.env_vars.items()],
        "SYS": [{n: _gr1c_domain(d)} for n, d in automaton.sys_vars.items()],
    }
    initial = set(automaton.initial)
    nodes = [
        (i, {
            "state": [int(v) for v in state],
            "mode": memory,
            "rgrad": -1,
            "initial": i in initial,
            "trans": [str(j) for j in successors],
        })
        for i, (state, memory, successors) in enumerate(
            zip(automaton.states, automaton.memory, automaton.next)
        )
    ]
    return _with_nodes(head, nodes)


def _with_nodes(head: dict, nodes: list[tuple[int, dict]]) -> str:
    """The JSON object ``head`` with a last member ``nodes``, one node a line."""
    body = ",\n".join(f"{json.dumps(str(k))}: {json.dumps(node)}" for k, node in nodes)
    return f'{json.dumps(head)[:-1]}, "nodes": {{\n{body}\n}}}}\n'


def _gr1c_domain(domain) -> str | list[int]:
    return "boolean" if domain == "bool" else list(domain)


def to_slugs_json(automaton: Automaton) -> str:
    """What ``slugs --explicitStrategy --jsonOutput`` writes for ``automaton``."""
    domains = [*automaton.env_vars.values(), *automaton.sys_vars.values()]
    variables = [bit for name, d in zip(automaton.names, domains) for bit in _bit_names(name, d)]
    order = automaton.initial + sorted(set(range(len(automaton.states))) - set(automaton.initial))
    number = {node: k for k, node in enumerate(order)}
    head = {"version": SLUGS_JSON_VERSION, "slugs": "0.0.1", "variables": variables}
    nodes = [
        (k, {
            "rank": automaton.memory[node],
            "state": [b for v, d in zip(automaton.states[node], domains) for b in _bits(v, d)],
            "trans": [number[j] for j in automaton.next[node]],
        })
        for k, node in enumerate(order)
    ]
    return _with_nodes(head, nodes)


def _bit_names(name: str, domain) -> list[str]:
    if domain == "bool":
        return [name]
    lo, hi = domain
    width = (hi - lo).bit_length()
    return [f"{name}@0.{lo}.{hi}" if i == 0 else f"{name}@{i}" for i in range(width)]


def _bits(value, domain) -> list[int]:
    if domain == "bool":
        return [int(value)]
    lo, hi = domain
    return [((value - lo) >> i) & 1 for i in range((hi - lo).bit_length())]
