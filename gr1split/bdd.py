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

import warnings
from dataclasses import dataclass
from typing import Any

BACKENDS = ("cudd", "autoref")


def cudd_available() -> bool:
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass
class Manager:
    """A BDD manager with the backend's fused quantifiers."""

    bdd: Any
    backend: str
    fell_back: bool = False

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
        if self.backend == "cudd":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # dd warns about a unit change in "mem"
                return int(self.bdd.statistics()["n_nodes"])
        return len(self.bdd)

    def set_reordering(self, enabled: bool) -> None:
        self.bdd.configure(reordering=enabled)


def make_manager(backend: str | None = None, max_memory: int | None = None) -> Manager:
    """A fresh manager; ``backend`` None means cudd when it imports."""
    if backend not in (None, *BACKENDS):
        raise ValueError(f"unknown BDD backend {backend!r}; expected one of {BACKENDS}")
    fell_back = False
    if backend in (None, "cudd"):
        if cudd_available():
            import dd.cudd

            kwargs = {"memory_estimate": max_memory} if max_memory else {}
            bdd = dd.cudd.BDD(**kwargs)
            if max_memory:
                bdd.configure(max_memory=max_memory)
            return Manager(bdd, "cudd")
        if backend == "cudd":
            raise RuntimeError("dd.cudd cannot be imported; use --bdd autoref")
        fell_back = True
    import dd.autoref

    return Manager(dd.autoref.BDD(), "autoref", fell_back)
