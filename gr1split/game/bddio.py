"""Moving BDDs between managers (a worker's and the parent's) as plain data.

``dd`` functions do not pickle. :func:`export` turns BDDs into data keyed by
variable *names* (so the two managers may order their variables
differently), and :func:`restore` rebuilds them in another manager of the
same backend that declares the same names.

- With CUDD each root travels as a DDDMP text (CUDD's own format,
  written and read in C by ``dd``'s ``dump`` and ``load``, which match
  variables by name). That is 3x faster to export and 1.7x faster to rebuild
  than a node table walked in Python (40x40 gridworld, a game's strategy of
  162,263 nodes: 0.35 s against 1.02 s, 0.32 s against 0.55 s). ``dd``
  dumps and loads files only, so the texts pass through a scratch folder
  (:func:`gr1split.outfile.scratch_folder`).
- With dd.autoref, as a node table: an edge is ``2 * index + negated``,
  index 0 is the constant TRUE (both backends use complemented edges).
"""

from __future__ import annotations

import os


def export(manager, roots: list) -> dict:
    """``roots`` (BDDs of ``manager``, a :class:`~gr1split.game.bdd.Manager`) as plain data.

    CUDD: {"dddmp": [text or constant, ...]}, a root's DDDMP file as bytes,
    or True / False for a constant (DDDMP stores nodes). dd.autoref: the node
    table {"nodes": [(var, low, high), ...], "roots": [...]}, children
    before parents.
    """
    bdd = manager.bdd
    if manager.backend == "cudd":
        return {"dddmp": _dddmp_texts(bdd, roots)}
    var_at_level = {bdd.level_of_var(var): var for var in bdd.vars}
    nodes: list[tuple[str, int, int]] = [("", 0, 0)]  # index 0: TRUE

    def add(level: int, low: int, high: int) -> int:
        nodes.append((var_at_level[level], low, high))
        return 2 * (len(nodes) - 1)

    edge = manager.post_order(add, 0)  # TRUE is 0, FALSE 1
    return {"nodes": nodes, "roots": [edge(u) for u in roots]}


def restore(bdd, table: dict) -> list:
    """Rebuild the roots of an :func:`export` table in manager ``bdd`` (the exporter's backend)."""
    if "dddmp" in table:
        return _load_dddmp(bdd, table["dddmp"])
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


def _dddmp_texts(bdd, roots: list) -> list:
    """Each root's DDDMP file as bytes (a constant as True or False)."""
    # Here, not at start-up: a check never moves a strategy (tempfile alone
    # would add about 5 ms to every run).
    from gr1split.outfile import scratch_folder

    texts: list = []
    with scratch_folder() as folder:
        path = os.path.join(folder, "root.dddmp")
        for u in roots:
            if u == bdd.true or u == bdd.false:
                texts.append(u == bdd.true)
                continue
            bdd.dump(path, [u], filetype="dddmp")
            with open(path, "rb") as stream:
                texts.append(stream.read())
    return texts


def _load_dddmp(bdd, texts: list) -> list:
    """The roots of :func:`_dddmp_texts`, rebuilt in CUDD manager ``bdd``."""
    from gr1split.outfile import scratch_folder, write_scratch

    # No sifting while CUDD's loader holds the nodes it has read (as dd's own
    # helper for DDDMP files does).
    reordering = bdd.configure(reordering=False)["reordering"]
    roots = []
    try:
        with scratch_folder() as folder:
            path = os.path.join(folder, "root.dddmp")
            for text in texts:
                if isinstance(text, bool):
                    roots.append(bdd.true if text else bdd.false)
                    continue
                write_scratch(path, text)
                try:
                    roots.extend(bdd.load(path))
                except RuntimeError as exc:  # CUDD returned NULL: out of memory
                    raise MemoryError(f"CUDD could not rebuild a BDD: {exc}") from None
    finally:
        bdd.configure(reordering=reordering)
    return roots
