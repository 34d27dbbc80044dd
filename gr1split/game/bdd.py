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

from dataclasses import dataclass
from typing import Any

BACKENDS = ("cudd", "autoref")


def cudd_available() -> bool:
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return False
    return True


REORDER_MODES = ("auto", "always", "never")
# Live nodes past which the "auto" mode switches CUDD's dynamic reordering on.
# Small games run faster in the declared order (current and next bits
# interleaved, integers most significant bit first); large ones need sifting
# (slugs' basicEvasion: 85 s without it, 22 s with it on this machine).
AUTO_REORDER_NODES = 50_000


@dataclass
class Manager:
    """A BDD manager with the backend's fused quantifiers and reordering policy."""

    bdd: Any
    backend: str
    fell_back: bool = False
    reorder: str = "auto"
    reordering: bool = False
    max_memory: int | None = None  # bytes, as asked for (CUDD only)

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

    def node_count(self) -> int:
        """Live nodes in the manager."""
        return len(self.bdd)

    def pair(self, current: str, primed: str) -> None:
        """Keep a bit and its next copy adjacent when CUDD reorders (autoref: no-op)."""
        if self.backend == "cudd":
            assert self.bdd.level_of_var(primed) == self.bdd.level_of_var(current) + 1
            self.bdd.group({current: 2})

    def set_reordering(self, enabled: bool) -> None:
        self.reordering = enabled
        self.bdd.configure(reordering=enabled)

    def watch(self) -> None:
        """In "auto" mode, switch dynamic reordering on once the BDDs grow large."""
        if (self.reorder == "auto" and not self.reordering and self.backend == "cudd"
                and len(self.bdd) > AUTO_REORDER_NODES):
            self.set_reordering(True)


def make_manager(backend: str | None = None, max_memory: int | None = None,
                 reorder: str = "auto") -> Manager:
    """A fresh manager; ``backend`` None means cudd when it imports.

    ``reorder``: "always" (CUDD's dynamic reordering from the start),
    "never", or "auto" (off until the BDDs outgrow :data:`AUTO_REORDER_NODES`).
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
    import dd.autoref

    manager = Manager(dd.autoref.BDD(), "autoref", fell_back, reorder)
    manager.set_reordering(reorder == "always")
    return manager
