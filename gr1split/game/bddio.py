"""Moving BDDs between managers (a worker's and the parent's) as plain data.

``dd`` functions do not pickle. :func:`export` turns BDDs into a node table
keyed by variable *names* (so the two managers may order their variables
differently), and :func:`restore` rebuilds them in another manager that
declares the same names. Both work on ``dd.cudd`` and ``dd.autoref``, whose
nodes use complemented edges: an edge is ``2 * index + negated``, index 0 is
the constant TRUE.
"""

from __future__ import annotations


def export(manager, roots: list) -> dict:
    """The node table of ``roots`` (BDDs of ``manager``, a :class:`~gr1split.game.bdd.Manager`):
    {"nodes": [(var, low, high), ...], "roots": [...]}, children before parents."""
    bdd = manager.bdd
    var_at_level = {bdd.level_of_var(var): var for var in bdd.vars}
    nodes: list[tuple[str, int, int]] = [("", 0, 0)]  # index 0: TRUE

    def add(level: int, low: int, high: int) -> int:
        nodes.append((var_at_level[level], low, high))
        return 2 * (len(nodes) - 1)

    edge = manager.post_order(add, 0)  # TRUE is 0, FALSE 1
    return {"nodes": nodes, "roots": [edge(u) for u in roots]}


def restore(bdd, table: dict) -> list:
    """Rebuild the roots of an :func:`export` table in manager ``bdd``."""
    variables: dict[str, object] = {}
    built = [bdd.true]
    for name, low, high in table["nodes"][1:]:
        var = variables.get(name)
        if var is None:
            var = variables[name] = bdd.var(name)
        low_node, high_node = built[low >> 1], built[high >> 1]
        built.append(bdd.ite(var, ~high_node if high & 1 else high_node,
                             ~low_node if low & 1 else low_node))
    return [~built[e >> 1] if e & 1 else built[e >> 1] for e in table["roots"]]
