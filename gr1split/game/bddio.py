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
    split = manager.edge_splitter()
    var_at_level = {bdd.level_of_var(var): var for var in bdd.vars}
    true_key, true_negated = split(bdd.true)
    nodes: list[tuple[str, int, int]] = [("", 0, 0)]  # index 0: TRUE
    index_of: dict[int, int] = {}  # a regular node (by its key) -> its index

    def edge(u) -> int:
        key, negated = split(u)
        if key == true_key:
            return negated ^ true_negated  # a constant: TRUE or its complement FALSE
        found = index_of.get(key)
        if found is None:
            level, low, high = bdd.succ(u)  # the regular node's children, either polarity
            low, high = edge(low), edge(high)
            found = index_of[key] = len(nodes)
            nodes.append((var_at_level[level], low, high))
        return 2 * found + negated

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
