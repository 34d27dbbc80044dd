"""The library entry point for realizability: :func:`check`.

It encodes a spec once, picks the method (``auto`` takes the decomposition
whenever every guarantee is a singleton, else the general fixpoint) and
returns a :class:`CheckResult` that the CLI prints as a line or as JSON.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from gr1split.bdd import make_manager
from gr1split.decompose import Decomposition, detect
from gr1split.encode import SymbolicGame
from gr1split.errors import Location, SpecError
from gr1split.spec import Spec

METHODS = ("auto", "monolithic", "decompose")
INIT_MODES = ("forall-exists", "all")


@dataclass
class CheckResult:
    """A verdict with what it took to reach it."""

    realizable: bool
    method: str
    seconds: float  # the whole check: encoding and solving
    encode_seconds: float
    solve_seconds: float
    variables: dict[str, str | list[int]]
    bdd_nodes: int
    backend: str
    iterations: int
    decomposition: Decomposition
    games: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        """The ``--json`` object of ``gr1split check``."""
        out = {
            "realizable": self.realizable,
            "method": self.method,
            "seconds": round(self.seconds, 6),
            "encode_seconds": round(self.encode_seconds, 6),
            "solve_seconds": round(self.solve_seconds, 6),
            "variables": self.variables,
            "bdd_nodes": self.bdd_nodes,
            "bdd_backend": self.backend,
            "iterations": self.iterations,
            "guarantees": [
                {
                    "index": g.index + 1,
                    "formula": g.text,
                    "singleton": g.singleton,
                    "states": g.states,
                    **({"same_as": g.same_as + 1} if g.same_as is not None else {}),
                }
                for g in self.decomposition.goals
            ],
        }
        if self.method == "decompose":
            out["games"] = len(self.games)
            out["game_results"] = self.games
        if self.notes:
            out["notes"] = self.notes
        return out


def encode(spec: Spec, *, bdd: str | None = None, reorder: bool = True,
           max_memory: int | None = None) -> SymbolicGame:
    """Encode a spec as a symbolic game on a fresh manager."""
    manager = make_manager(bdd, max_memory)
    return SymbolicGame(spec, manager, reorder=reorder)


def choose_method(method: str, decomposition: Decomposition, notes: list[str],
                  spec: Spec) -> str:
    """Resolve ``auto``; refuse ``decompose`` on a spec it does not fit."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {METHODS}")
    if method == "monolithic":
        return method
    if decomposition.decomposable:
        return "decompose"
    if method == "decompose":
        culprit = next((g for g in decomposition.goals if not g.singleton), None)
        where = spec.sys_prog[culprit.index].where if culprit else Location(spec.source, 1, 1)
        raise SpecError(
            f"--method decompose needs singleton guarantees: {decomposition.reason()}", where
        )
    notes.append(f"not decomposable ({decomposition.reason()}): using the monolithic solver")
    return "monolithic"


def check(spec: Spec, *, method: str = "auto", init: str = "forall-exists",
          jobs: int | None = None, bdd: str | None = None, reorder: bool = True,
          max_memory: int | None = None) -> CheckResult:
    """Decide whether ``spec`` is realizable (DESIGN sections 1 to 3)."""
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")
    started = time.perf_counter()
    game = encode(spec, bdd=bdd, reorder=reorder, max_memory=max_memory)
    notes = []
    if game.manager.fell_back:
        notes.append("dd.cudd is not available: using the slower dd.autoref backend")
    decomposition = detect(game)
    chosen = choose_method(method, decomposition, notes, spec)
    encoded = time.perf_counter()
    games: list[dict] = []
    if chosen == "decompose":
        from gr1split.pool import default_jobs, solve_decomposed

        run = solve_decomposed(game, decomposition.states, init, jobs or default_jobs())
        realizable = run.realizable
        iterations = sum(r.iterations for r in run.results)
        for r in sorted(run.results, key=lambda r: (r.game.target is None, r.game.target)):
            games.append({
                "game": r.game.name,
                "won": r.won,
                "cancelled": r.cancelled,
                "seconds": round(r.seconds, 6),
                "iterations": r.iterations,
            })
        if not run.chain_holds:
            notes.append("the goal chain fails: the verdict is the blocking game's")
    else:
        from gr1split.fixpoints import solve_gr1

        result = solve_gr1(game, init)
        realizable = result.realizable
        iterations = result.iterations
    finished = time.perf_counter()
    return CheckResult(
        realizable=realizable,
        method=chosen,
        seconds=finished - started,
        encode_seconds=encoded - started,
        solve_seconds=finished - encoded,
        variables={name: v.domain for name, v in spec.variables.items()},
        bdd_nodes=game.manager.node_count(),
        backend=game.manager.backend,
        iterations=iterations,
        decomposition=decomposition,
        games=games,
        notes=notes,
    )
