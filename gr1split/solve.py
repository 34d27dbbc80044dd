"""The library entry point for realizability: :func:`check`.

It encodes a spec once, picks the method (``auto`` takes the decomposition
whenever every guarantee is a singleton, else the general fixpoint) and
returns a :class:`CheckResult` that the CLI prints as a line or as JSON.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from gr1split.errors import Location, RunError, SpecError
from gr1split.game.bdd import make_manager
from gr1split.game.decompose import Decomposition, GameSpec, detect, play
from gr1split.game.encode import SymbolicGame
from gr1split.game.strategy import choose_moves, ranked_moves
from gr1split.lang.spec import Spec
from gr1split.output.automaton import Automaton, StateCodec, StrategyPlan, enumerate_automaton
from gr1split.run.progress import NoProgress
from gr1split.run.supervise import describe_failure, time_limit

if TYPE_CHECKING:
    from gr1split.output.aiger_format import AndInverterGraph
    from gr1split.output.symbolic import SymbolicStrategy

METHODS = ("auto", "monolithic", "decompose")
INIT_MODES = ("forall-exists", "all")


@dataclass
class CheckResult:
    """A verdict with what it took to reach it."""

    realizable: bool
    method: str
    seconds: float  # the whole check: backend start, encoding and solving
    encode_seconds: float  # the spec's formulas as BDDs, and the singleton detection
    solve_seconds: float
    variables: dict[str, str | list[int]]
    bdd_nodes: int
    backend: str
    iterations: int
    decomposition: Decomposition
    games: list[dict] = field(default_factory=list)
    workers: int = 1  # processes that played the decomposed games
    notes: list[str] = field(default_factory=list)
    warnings: list = field(default_factory=list)  # gr1split.game.vacuity.Vacuity
    vacuity_seconds: float = 0.0  # the vacuity tests, after the check
    # Loading the BDD package (dd) and starting its manager: start-up, not encoding.
    backend_seconds: float = 0.0

    def to_json(self) -> dict:
        """The ``--json`` object of ``gr1split check``."""
        out = {
            "realizable": self.realizable,
            "method": self.method,
            "seconds": round(self.seconds, 6),
            "backend_seconds": round(self.backend_seconds, 6),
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
            out["workers"] = self.workers
            out["game_results"] = self.games
        if self.notes:
            out["notes"] = self.notes
        out["warnings"] = [w.to_json() for w in self.warnings]
        out["vacuity_seconds"] = round(self.vacuity_seconds, 6)
        return out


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


@dataclass(frozen=True)
class Options:
    """How to solve: the options ``check`` and ``synthesize`` share."""

    method: str = "auto"
    init: str = "forall-exists"
    jobs: int | None = None  # None: $GR1SPLIT_JOBS, else the CPU count
    bdd: str | None = None  # None: cudd, falling back to autoref
    reorder: str = "auto"
    max_memory: int | None = None  # bytes, passed to CUDD
    timeout: float | None = None  # seconds for the whole run
    progress: object | None = None  # a sink of gr1split.run.progress
    scheduler: str | None = None  # a dask.distributed scheduler address for the games
    vacuity: bool = True  # run the vacuity tests (gr1split.game.vacuity) after the check


def check(spec: Spec, **options) -> CheckResult:
    """Decide whether ``spec`` is realizable (DESIGN sections 1 to 3).

    Keyword options are the fields of :class:`Options`.
    """
    settings = Options(**options)
    with guarded_run(settings):
        return _solve(spec, settings, strategy=False)[0]


@dataclass
class SynthResult:
    """A verdict and, when realizable, the explicit strategy automaton."""

    check: CheckResult
    automaton: Automaton | None
    strategy_seconds: float  # building the symbolic strategy from the rings
    enumerate_seconds: float  # walking it into the explicit automaton


def synthesize(spec: Spec, max_nodes: int | None = None, **options) -> SynthResult:
    """A winning strategy for ``spec`` as an explicit automaton (DESIGN section 4).

    Uses the method :func:`check` would use; the automaton is None when the
    spec is unrealizable. Past ``max_nodes`` nodes (None: no limit) it raises
    :class:`~gr1split.output.automaton.AutomatonTooLarge` (a RunError).
    Keyword options are the fields of :class:`Options`.
    """
    settings = Options(**options)
    with guarded_run(settings):
        result, game, plan, strategy_seconds = _solve(spec, settings, strategy=True,
                                                      edges=True, max_nodes=max_nodes)
        if plan is None:
            return SynthResult(result, None, strategy_seconds, 0.0)
        started = time.perf_counter()
        automaton = enumerate_automaton(game, plan, settings.init, max_nodes)
        return SynthResult(result, automaton, strategy_seconds, time.perf_counter() - started)


@dataclass
class SymbolicResult:
    """A verdict and, when realizable, the strategy as BDDs (and as a circuit)."""

    check: CheckResult
    strategy: SymbolicStrategy | None
    circuit: AndInverterGraph | None  # with ``circuit=True``
    strategy_seconds: float  # the plan and its relations
    circuit_seconds: float


def synthesize_symbolic(spec: Spec, circuit: bool = False, **options) -> SymbolicResult:
    """A winning strategy for ``spec`` as relations over BDDs, never enumerated.

    See :mod:`gr1split.output.symbolic`; with ``circuit`` also the AIGER
    controller of :mod:`gr1split.output.circuit`. Keyword options are the
    fields of :class:`Options`.
    """
    from gr1split.output.circuit import build_circuit
    from gr1split.output.symbolic import build_symbolic

    settings = Options(**options)
    with guarded_run(settings):
        result, game, plan, strategy_seconds = _solve(spec, settings, strategy=True)
        if plan is None:
            return SymbolicResult(result, None, None, strategy_seconds, 0.0)
        started = time.perf_counter()
        strategy = build_symbolic(game, plan, settings.init, result.method)
        built = time.perf_counter()
        graph = build_circuit(strategy) if circuit else None
        return SymbolicResult(result, strategy, graph, strategy_seconds + built - started,
                              time.perf_counter() - built)


@contextmanager
def guarded_run(settings: Options):
    """The time limit, and CUDD's out-of-memory answer turned into a RunError."""
    with time_limit(settings.timeout):
        try:
            yield
        except (MemoryError, ValueError) as exc:
            if isinstance(exc, ValueError) and "NULL" not in str(exc):
                raise
            raise RunError(describe_failure(exc)) from None


def _solve(spec: Spec, settings: Options, strategy: bool, edges: bool = False,
           max_nodes: int | None = None):
    """Encode, choose the method, solve; with ``strategy`` also plan the strategy.

    With ``edges`` the decomposed games also list their modes' edges for the
    explicit automaton (up to ``max_nodes`` states each), in parallel when
    the games are.
    """
    init = settings.init
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")
    progress = settings.progress or NoProgress()
    started = time.perf_counter()
    manager = make_manager(settings.bdd, settings.max_memory, settings.reorder)
    backend_ready = time.perf_counter()
    game = SymbolicGame(spec, manager)
    notes = []
    if game.manager.fell_back:
        notes.append("dd.cudd is not available: using the slower dd.autoref backend")
    decomposition = detect(game)
    chosen = choose_method(settings.method, decomposition, notes, spec)
    encoded = time.perf_counter()
    games: list[dict] = []
    workers = 1
    plan = None
    strategy_seconds = 0.0
    blocking_wins = None
    if chosen == "decompose":
        from gr1split.run.pool import default_jobs, solve_decomposed

        run = solve_decomposed(game, decomposition.states, init,
                               settings.jobs or default_jobs(), strategy=strategy,
                               progress=progress, scheduler=settings.scheduler,
                               blocking_too=settings.vacuity, edges=edges,
                               max_nodes=max_nodes)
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
        workers = run.workers
        blocking_wins = run.blocking_won
        if not run.chain_holds:
            notes.append("the goal chain fails: the verdict is the blocking game's")
        if strategy and realizable:
            plan = _decomposed_plan(game, decomposition, run, init)
    else:
        from gr1split.game.fixpoints import solve_gr1

        result = solve_gr1(game, init, keep_rings=strategy, progress=progress)
        realizable = result.realizable
        iterations = result.iterations
        if strategy and realizable:
            planned = time.perf_counter()
            plan = _monolithic_plan(game, result)
            strategy_seconds = time.perf_counter() - planned
    finished = time.perf_counter()
    warnings = []
    if settings.vacuity:
        from gr1split.game.vacuity import vacuity

        warnings = vacuity(game, init, realizable, blocking_wins)
    check_result = CheckResult(
        realizable=realizable,
        method=chosen,
        seconds=finished - started,
        backend_seconds=backend_ready - started,
        encode_seconds=encoded - backend_ready,
        solve_seconds=finished - encoded - strategy_seconds,
        variables={name: v.domain for name, v in spec.variables.items()},
        bdd_nodes=game.manager.node_count(),
        backend=game.manager.backend,
        iterations=iterations,
        decomposition=decomposition,
        games=games,
        workers=workers,
        notes=notes,
        warnings=warnings,
        vacuity_seconds=time.perf_counter() - finished,
    )
    return check_result, game, plan, strategy_seconds


def _decomposed_plan(game: SymbolicGame, decomposition: Decomposition, run,
                     init: str) -> StrategyPlan:
    """The merged strategy: memory k plays game A({s_k}); or B's strategy alone.

    When every mode listed its edges where its game was played, the plan is
    those tables (a game played in the pool then sends no strategy back).
    Otherwise some mode passed the node limit, and the plan's exact count
    decides (a mode's entries may be unreachable): it needs every mode's
    relation, and a game that sent none is played again here.
    """
    legal = game.env_trans
    if not run.chain_holds:
        blocking = run.results[-1]
        return StrategyPlan([[(blocking.moves & legal, 0)]], blocking.region)
    by_target = {r.game.target: r for r in run.results}
    count = len(decomposition.states)
    goal_values = [_state_values(game, s) for s in decomposition.states]
    listed = [by_target[k].edges for k in range(count)]
    if all(table is not None for table in listed):
        return StrategyPlan(None, by_target[0].region, goal_values, listed)
    for k in range(count):
        if by_target[k].moves is None:
            by_target[k] = play(game, decomposition.states, GameSpec(k, init), strategy=True)
    moves = [[(by_target[k].moves & legal, k)] for k in range(count)]
    return StrategyPlan(moves, by_target[0].region, goal_values)


def _monolithic_plan(game: SymbolicGame, result) -> StrategyPlan:
    """The standard GR(1) strategy: memory j chases ψj by goal j's rings.

    A move that takes a goal transition (ψj, into W) moves the memory to j⊕1.
    """
    winning_next = game.prime(result.winning)
    legal = game.env_trans
    count = len(game.sys_prog)
    moves = []
    for j, (goal, rings) in enumerate(zip(game.sys_prog, result.rings)):
        goal_moves = goal & winning_next
        chosen = choose_moves(game, ranked_moves(game, rings, goal_moves=goal_moves)) & legal
        moves.append([(chosen & goal_moves, (j + 1) % count), (chosen & ~goal_moves, j)])
    return StrategyPlan(moves, result.winning)


def _state_values(game: SymbolicGame, state) -> tuple:
    """The value tuple of a single-state BDD."""
    return StateCodec(game).values(game.bdd.pick(state, care_vars=game.state_bits), False)
