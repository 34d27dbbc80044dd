"""Moving BDDs between managers (a worker's and the parent's) as plain data.

``dd`` functions do not pickle. :func:`export` turns BDDs into a node table
keyed by variable *names* (so the two managers may order their variables
differently), and :func:`restore` rebuilds them in another manager that
declares the same names. Both work on ``dd.cudd`` and ``dd.autoref``, whose
nodes use complemented edges: an edge is ``2 * index + negated``, index 0 is
the constant TRUE.
"""

from __future__ import annotations


def export(roots: list) -> dict:
    """The node table of ``roots``: {"nodes": [(var, low, high), ...], "roots": [...]}."""
    nodes: list[tuple[str, int, int]] = [("", 0, 0)]  # index 0: TRUE
    index_of: dict[int, int] = {}

    def edge(u) -> int:
        negated = bool(u.negated)
        regular = ~u if negated else u
        if regular.var is None:
            return int(negated)  # a constant: TRUE or its complement FALSE
        key = int(regular)
        if key not in index_of:
            low, high = edge(regular.low), edge(regular.high)
            index_of[key] = len(nodes)
            nodes.append((regular.var, low, high))
        return 2 * index_of[key] + int(negated)

    return {"nodes": nodes, "roots": [edge(u) for u in roots]}


def restore(bdd, table: dict) -> list:
    """Rebuild the roots of an :func:`export` table in manager ``bdd``."""
    built = [bdd.true]
    for var, low, high in table["nodes"][1:]:
        built.append(bdd.ite(bdd.var(var), _edge(built, high), _edge(built, low)))
    return [_edge(built, e) for e in table["roots"]]


def _edge(built: list, e: int):
    u = built[e // 2]
    return ~u if e % 2 else u
