"""The BDD backend: ``dd.cudd`` where it imports, else ``dd.autoref``.

Both managers implement dd's common interface (``dd._abc.BDD``), which is all
the symbolic layer uses, plus two fused operations that CUDD has natively and
that are written out here for the pure-Python manager:

- ``and_exists(u, v, qvars)`` = ∃ qvars. u ∧ v
- ``or_forall(u, v, qvars)``  = ∀ qvars. u ∨ v

The fallback is never silent: :func:`make_manager` reports it through the
``fell_back`` flag so the CLI can say so.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Any

from gr1split.lean_import import import_dd

BACKENDS = ("cudd", "autoref")


def cudd_available() -> bool:
    import_dd()
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return False
    return True


REORDER_MODES = ("auto", "always", "never")
# The "auto" policy. The declared order (current and next bits interleaved,
# integers most significant bit first, variables as declared) suits the
# encodings that stay about as large as their encoding: there sifting
# rearranges for the sets live at the moment and the fixpoints then run
# slower (the 30x30 per-cell gridworld: 5 s in the declared order, 23 s
# after two group siftings). A game whose BDDs keep growing needs sifting
# (slugs' basicEvasion: 85 s without it, 23 s with it). So "auto" leaves
# the order alone while encoding, and switches CUDD's dynamic reordering on
# once the live nodes pass both AUTO_REORDER_NODES and AUTO_REORDER_GROWTH
# times the live nodes the encoding left (scripts/bench.py --reorder-table
# measures the policy against "never" and "always"). The sooner sifting
# starts on a growing game the better its order: basicEvasion (10,546 nodes
# encoded) passes these bounds within its first goal's fixpoint, at about
# 1.5 s, and 50,000 nodes only at about 13 s; it took 1.03-1.30x "always"
# (median 1.15) against 1.63x with 50,000 and 4x (2026-12-24). No benchmark
# gridworld's game grows past 1.6x its start with over 20,000 nodes (the
# Fig. 5 ones reach 2.1x, under 10,000 nodes).
AUTO_REORDER_NODES = 20_000
AUTO_REORDER_GROWTH = 2
# While encoding, "auto" reorders only past this many live nodes (a guard
# against an encoding that blows up in the declared order; no benchmark
# spec comes near it).
AUTO_REORDER_ENCODING_NODES = 1_000_000
# Counting CUDD's live nodes walks the whole unique table (a millisecond or
# more on a large one); the watchers, called per formula and per ring, reuse
# a count this many seconds old.
NODE_COUNT_SECONDS = 0.05
# Below this many live nodes (as last counted) CUDD's nodes are counted by
# walking them, which is cheaper there than CUDD's statistics (node_count).
LEN_COUNT_NODES = 4_000
# Scratch variables (Manager.copies_below): a prefix no spec variable can have.
SCRATCH_PREFIX = "@copy@"


@dataclass
class Manager:
    """A BDD manager with the backend's fused quantifiers and reordering policy."""

    bdd: Any
    backend: str
    fell_back: bool = False
    reorder: str = "auto"
    reordering: bool = False
    max_memory: int | None = None  # bytes, as asked for (CUDD only)
    # Live nodes "auto" measures growth from: those the encoding left, plus
    # results held since (see :meth:`hold_results`).
    baseline_nodes: int | None = None
    scratch: set[str] = field(default_factory=set)  # see copies_below
    # (when, live nodes) of the last count. A new manager holds no BDD: the
    # count 0 of its creation stands for NODE_COUNT_SECONDS, so a small spec's
    # encoding (14x14 per-cell, n = 2: 20 ms) is not counted twice.
    _counted: tuple[float, int] = field(default_factory=lambda: (time.perf_counter(), 0))


    def and_exists(self, u, v, qvars):
        if self.backend == "cudd":
            import dd.cudd

            return dd.cudd.and_exists(u, v, qvars)
        return self.bdd.exist(qvars, u & v)

    def or_forall(self, u, v, qvars):
        if self.backend == "cudd":
            import dd.cudd

            return dd.cudd.or_forall(u, v, qvars)
        return self.bdd.forall(qvars, u | v)

    def restrict(self, u, care):
        """A BDD equal to ``u`` wherever ``care`` holds, anything elsewhere; usually smaller.

        CUDD's generalized cofactor (``Cudd_bddRestrict``); the pure-Python
        manager returns ``u`` itself.
        """
        if self.backend == "cudd":
            import dd.cudd

            return dd.cudd.restrict(u, care)
        return u

    def copies_below(self, names: list[str]) -> dict[str, str]:
        """For each of ``names``, a scratch variable just below it (CUDD only): name -> copy.

        Each copy is declared once, below its bit, or below the bit's next
        copy when that follows it (a bit and its next copy stay one group).
        Copies are for BDDs that a computation quantifies away before it
        returns (:func:`gr1split.game.strategy.least_output`); the names are
        in :attr:`scratch`, which the strategy file leaves out.
        """
        bdd = self.bdd
        copies = {name: SCRATCH_PREFIX + name for name in names}
        for name, copy in copies.items():
            if copy in self.scratch:
                continue
            level = bdd.level_of_var(name) + 1
            if level < len(bdd.vars) and bdd.var_at_level(level) == name + "'":
                level += 1
            bdd.insert_var(copy, level)
            self.scratch.add(copy)
        return copies

    def post_order(self, on_node, true_value: int, high_first: bool = False):
        """A fold over BDD nodes, children first: a function ``value(u)``, memoized.

        Each value is an int whose lowest bit stands for complement:
        ``value(TRUE) = true_value``, a complemented edge's value is its
        regular node's value ``^ 1`` (so ``value(FALSE) = true_value ^ 1``),
        and a regular node's value is ``on_node(level, value(low),
        value(high))``, asked once per node, after its low child's and then
        its high child's (the other way round with ``high_first``): a node
        table's ``2 * index``, an AIGER literal. The memo is by node id, so
        the caller keeps every BDD it folds alive while it folds more (a freed
        node's id could be reused).
        """
        # An edge's id, complement in the lowest bit: CUDD's is the node's
        # pointer so marked; dd.autoref's is signed, negative when complemented.
        edge_id = int if self.backend == "cudd" else _signed_to_marked
        succ = self.bdd.succ
        true_id = edge_id(self.bdd.true)
        done = {true_id | 1: true_value ^ (true_id & 1)}  # by node: the id, low bit set
        get = done.get

        # The recursion passes the function to itself: a closure that named
        # itself would be a reference cycle, which would keep the manager alive
        # until Python's cycle collector runs, and free it there in any order
        # with the BDDs of the same cycle.
        def visit(u, visit) -> int:
            k = edge_id(u)
            found = get(k | 1)
            if found is None:
                level, low, high = succ(u)  # the regular node's children, either polarity
                if high_first:
                    high = visit(high, visit)
                    found = done[k | 1] = on_node(level, visit(low, visit), high)
                else:
                    low = visit(low, visit)
                    found = done[k | 1] = on_node(level, low, visit(high, visit))
            return found ^ (k & 1)

        def value(u) -> int:
            return visit(u, visit)

        return value

    def node_count(self) -> int:
        """Live nodes in the manager.

        For CUDD, the live-node count of ``statistics`` (dead nodes cleared
        first: the same number as ``len``), about ten times cheaper than
        ``len``, which visits every node (155,000 nodes: 6 ms against 68 ms),
        but for a small manager: ``statistics`` costs about 0.4 ms whatever
        the size, ``len`` 30 us up to a thousand nodes and about 70 ns a
        node past that, so below :data:`LEN_COUNT_NODES` (as last counted)
        ``len`` is the cheaper (slugs' firefighting, whose check counts 12
        times for "auto": 20 ms against 15 ms for "never" with
        ``statistics``, 16.5 ms against 16.4 ms with ``len``).
        """
        if self.backend != "cudd" or self._counted[1] < LEN_COUNT_NODES:
            count = len(self.bdd)
        else:
            with warnings.catch_warnings():  # dd's note on the unit of "mem", unused here
                warnings.simplefilter("ignore")
                count = self.bdd.statistics(exact_node_count=True)["n_nodes"]
        self._counted = (time.perf_counter(), count)
        return count

    def recent_node_count(self) -> int:
        """Live nodes, as counted at most :data:`NODE_COUNT_SECONDS` ago."""
        when, count = self._counted
        if time.perf_counter() - when > NODE_COUNT_SECONDS:
            return self.node_count()
        return count

    def pair(self, current: str, primed: str) -> None:
        """Keep a bit and its next copy adjacent when CUDD reorders (autoref, "never": no-op)."""
        if self.backend == "cudd" and self.reorder != "never":
            assert self.bdd.level_of_var(primed) == self.bdd.level_of_var(current) + 1
            self.bdd.group({current: 2})

    def declare_on_top(self, names: list[str]) -> None:
        """Declare ``names`` above every variable declared so far, in this order.

        CUDD inserts them at levels 0, 1, ...: a BDD that tests them first is
        a decision over the BDDs below, built without visiting those. The
        pure-Python manager declares them at the bottom. Names already
        declared are an error.
        """
        if self.backend == "cudd":
            for name in reversed(names):
                self.bdd.insert_var(name, 0)
        else:
            self.bdd.declare(*names)

    def set_reordering(self, enabled: bool) -> None:
        self.reordering = enabled
        self.bdd.configure(reordering=enabled)

    def encoding_done(self) -> None:
        """Record the size the encoding left: "auto" measures growth from it."""
        self.baseline_nodes = self.node_count()

    def hold_results(self) -> None:
        """Count the live nodes now as results held, not as growth, for "auto".

        A decomposed synthesis keeps each game's strategy while the next games
        run (24x24 gridworld: 140,000 live nodes by the last game against
        16,000 encoded); that is no sign that a game outgrows its encoding,
        and sifting for it made the run 1.6x slower. The general solver keeps
        every goal's rings, for the next Z iteration's bounds, while it
        solves the next goal: on the arithmetic gridworlds (20x20 to 30x30)
        they pass twice the encoding, and sifting for them made the
        monolithic check 1.15-1.33x slower. (Only while "auto" may still
        switch sifting on: the count costs up to a millisecond.)
        """
        if self._auto_may_switch():
            self.baseline_nodes = self.node_count()

    def auto_reorder_limit(self) -> int:
        """Live nodes past which "auto" switches dynamic reordering on."""
        if self.baseline_nodes is None:
            return AUTO_REORDER_ENCODING_NODES
        return max(AUTO_REORDER_NODES, AUTO_REORDER_GROWTH * self.baseline_nodes)

    def watch(self) -> None:
        """In "auto" mode, switch dynamic reordering on once the BDDs outgrow the encoding."""
        if self._auto_may_switch() and self.recent_node_count() > self.auto_reorder_limit():
            self.set_reordering(True)

    def _auto_may_switch(self) -> bool:
        """Whether "auto" may still switch CUDD's dynamic reordering on."""
        return self.reorder == "auto" and not self.reordering and self.backend == "cudd"


def make_manager(backend: str | None = None, max_memory: int | None = None,
                 reorder: str = "auto") -> Manager:
    """A fresh manager; ``backend`` None means cudd when it imports.

    ``reorder``: "always" (CUDD's dynamic reordering from the start),
    "never", or "auto" (off until the BDDs outgrow the encoding: see
    :meth:`Manager.auto_reorder_limit`).
    """
    if backend not in (None, *BACKENDS):
        raise ValueError(f"unknown BDD backend {backend!r}; expected one of {BACKENDS}")
    if reorder not in REORDER_MODES:
        raise ValueError(f"unknown reordering mode {reorder!r}; expected one of {REORDER_MODES}")
    fell_back = False
    if backend in (None, "cudd"):
        if cudd_available():
            import dd.cudd

            kwargs = {"memory_estimate": max_memory} if max_memory else {}
            bdd = dd.cudd.BDD(**kwargs)
            if max_memory:
                bdd.configure(max_memory=max_memory)
            manager = Manager(bdd, "cudd", reorder=reorder, max_memory=max_memory)
            manager.set_reordering(reorder == "always")
            return manager
        if backend == "cudd":
            raise RuntimeError("dd.cudd cannot be imported; use --bdd autoref")
        fell_back = True
    import_dd()
    import dd.autoref

    manager = Manager(dd.autoref.BDD(), "autoref", fell_back, reorder)
    manager.set_reordering(reorder == "always")
    return manager


def _signed_to_marked(u) -> int:
    """A dd.autoref edge's id as CUDD spells one: 2 * node + 1 when complemented."""
    k = int(u)
    return 2 * -k + 1 if k < 0 else 2 * k
