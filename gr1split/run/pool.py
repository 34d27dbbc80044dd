"""Running the n+1 games of the decomposition, in a process pool or in-process.

The pool is joblib's ``multiprocessing`` backend with the ``fork`` start
method: the parent encodes the spec once, stores the :class:`SymbolicGame` in
this module's table of built games, and only then starts the workers, which
inherit it copy-on-write. A task is a few bytes (which game, the init mode)
and so is its answer (verdicts, seconds, iterations); for ``synth`` the answer
also carries the game's strategy and region as plain data (CUDD's DDDMP
texts, :mod:`gr1split.game.bddio`), which the parent rebuilds in its own
manager. Such an answer goes through a file, and a worker holds SIGTERM
back while it writes an answer, so that no teardown waits forever
(:mod:`gr1split.run.forked`).

Scheduling (DESIGN section 3): the n chain games run first, in parallel once
they prove big enough to pay for the pool (:func:`solve_decomposed`). The
blocking game is needed only when some chain game fails; the first failure
sets a cancel flag that the other chain games read after every ring (``W = B``
whatever they would find), and the blocking game then runs alone. The games
handed to the pool go longest first by an estimate (:func:`longest_first`:
the system's distance to its target against the environment's), so that
the last one to start is a short one.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

from gr1split.game.decompose import GameResult, GameSpec, play, state_distance
from gr1split.game.encode import SymbolicGame
from gr1split.lean_import import import_joblib
from gr1split.run.progress import NoProgress
from gr1split.run.supervise import Board, interrupts_for_the_parent, watching

# Games built in this process, by key, with the cancel flag, the board of
# their run and the folder for large answers; forked workers inherit the table.
_BUILT: dict[int, tuple[SymbolicGame, list, object, Board, str]] = {}


# The pool's fixed cost here (importing joblib, forking, tearing down) is about
# 0.2 s. A chain game that runs longer in-process than this budget is
# cancelled and handed, with the rest, to the pool ...
SERIAL_BUDGET_SECONDS = 0.25
# ... and after each game played in-process, the rest go to the pool when
# they are estimated (games left times the mean game so far) to take longer
# than this: with 2 workers that saves about half of it, minus the fixed cost.
POOL_WORTH_SECONDS = 0.8
# A spec whose system transitions already take this many BDD nodes plays
# games past the budget: its games go to the pool at once, without spending
# the budget in-process first. Measured 2026-12-21 (check, 2 jobs, three
# runs each, medians, against the earlier 35,000): gridworlds of density
# 0.1 and 6 goals, arithmetic 24x24 (11,000 nodes) 1.45 s against 1.67 s
# and 30x30 (18,000) 2.56 against 2.85; per-cell 18x18 (18,000) 1.99 against
# 2.24, 20x20 (22,000) 2.48 against 2.80, 22x22 (29,000) 3.19 against 3.61,
# 24x24 (30,000) 3.31 against 3.37; synth at arithmetic 24x24 3.07 s against
# 3.43 and 30x30 6.19 against 6.91, per-cell 20x20 3.67 against 3.62. Below
# it, arithmetic 20x20 (8,400 nodes, games of 0.05 to 0.3 s) took 1.14 s at
# once against 1.08 s with the budget.
LARGE_TRANSITIONS_NODES = 10_000


def default_jobs() -> int:
    """Worker count: ``GR1SPLIT_JOBS``, else the CPU count."""
    value = os.environ.get("GR1SPLIT_JOBS", "")
    if value.isdigit() and int(value) > 0:
        return int(value)
    return os.cpu_count() or 1


def _run(key: int, slot: int, which: GameSpec, strategy: bool) -> GameResult:
    """The worker's task: play one game of a game built before the fork.

    Any exception becomes a :class:`GameFailed` that names the game; the
    answer is handed back as :func:`gr1split.run.forked.answer_in_worker` says.
    """
    from gr1split.run.forked import answer_in_worker

    game, states, cancel, board, folder = _BUILT[key]

    def play_it() -> GameResult:
        # The blocking game runs beside the chain for its verdict alone (see
        # solve_decomposed); the strategy is built only if the chain fails.
        build = strategy and which.target is not None
        result = play(game, states, which, strategy=build, cancelled=cancel.is_set,
                      on_ring=lambda ring: board.ring(slot, ring, game.manager.recent_node_count()))
        if not result.won and not result.cancelled and which.target is not None:
            cancel.set()  # a chain game lost: the others' answers are not needed
        result.pack(game.manager)
        return result

    return answer_in_worker(board, slot, folder, f"game {which.name}", play_it)


@dataclass
class DecomposedRun:
    """All games played for one verdict."""

    realizable: bool
    chain_holds: bool
    results: list[GameResult] = field(default_factory=list)
    workers: int = 1  # processes that played the chain games (1: in-process)
    blocking_won: bool | None = None  # whether B covers the initial condition, if played


def solve_decomposed(game: SymbolicGame, states: list, init: str, jobs: int,
                     strategy: bool = False, progress=None,
                     scheduler: str | None = None, blocking_too: bool = False,
                     edges: bool = False, max_nodes: int | None = None) -> DecomposedRun:
    """Decide realizability by the n+1 games, with up to ``jobs`` worker processes.

    The pool must pay for itself: the chain games start in-process. A game
    that runs past :data:`SERIAL_BUDGET_SECONDS` is cancelled and handed, with
    the rest, to the pool; after each game, the rest go to the pool when
    their estimated time exceeds :data:`POOL_WORTH_SECONDS`. Small specs never
    start a pool; large ones lose at most the budget, and those whose system
    transitions pass :data:`LARGE_TRANSITIONS_NODES` nothing. With
    ``strategy`` every game played returns its strategy and region, and with
    ``edges`` too the edges of its mode of the merged strategy (up to
    ``max_nodes`` states), listed where the game is played;
    ``progress`` hears of every ring (see :mod:`gr1split.run.progress`). With a
    ``scheduler`` address the games past the budget go to that Dask cluster
    instead of the local pool. ``blocking_too`` (the caller will need B's
    verdict, as the vacuity test does) plays the blocking game in the local
    pool too, first, beside the chain games, instead of after them in-process.
    """
    progress = progress or NoProgress()
    chain = [GameSpec(t, init, edges, max_nodes) for t in range(len(states))]
    parallel = jobs > 1 or scheduler is not None
    results: list[GameResult] = []
    workers = 1
    position = 0
    hand_over = parallel and len(chain) > 1 and len(game.sys_trans) >= LARGE_TRANSITIONS_NODES
    while not hand_over and position < len(chain):
        # The last game is never handed over: alone, it is no parallel work.
        handing_over = parallel and position < len(chain) - 1
        over_budget = _after(SERIAL_BUDGET_SECONDS) if handing_over else _never
        result = _play_here(game, states, chain[position], strategy, progress, over_budget)
        if result.cancelled:
            hand_over = True
            break
        results.append(result)
        if not result.won:
            break
        position += 1
        left = len(chain) - position
        mean = sum(r.seconds for r in results) / len(results)
        hand_over = parallel and left > 1 and mean * left > POOL_WORTH_SECONDS
    blocking = None
    if hand_over:
        rest = longest_first(game, states, chain[position:])
        if scheduler is not None:
            from gr1split.run.cluster import run_on_cluster

            played, workers = run_on_cluster(game, rest, strategy, scheduler, progress)
            results += played
        else:
            if blocking_too:
                rest.insert(0, GameSpec(None, init))
            workers = min(jobs, len(rest))
            results += _in_pool(game, states, rest, workers, strategy, progress)
            if blocking_too:
                blocking = results.pop(-len(rest))
    if any(not r.won and not r.cancelled for r in results):
        if blocking is None or (strategy and blocking.won and blocking.moves is None):
            blocking = _play_here(game, states, GameSpec(None, init), strategy, progress)
        return DecomposedRun(blocking.won, False, results + [blocking], workers, blocking.won)
    first = next(r for r in results if r.game.target == 0)
    return DecomposedRun(bool(first.init_covered), True, results, workers,
                         None if blocking is None else blocking.won)


def longest_first(game: SymbolicGame, states: list, chain: list[GameSpec]) -> list[GameSpec]:
    """The chain games by estimated cost, largest first (so two workers finish together).

    A chain game's rings grow from its target s_t until its start s_(t⊖1)
    is in cpre of one, and its cost is set by how many rings that takes.
    The estimate is a race between the two sides' parts of the two states
    (:func:`gr1split.game.decompose.state_distance` over each side's
    variables): the system's variables get from their start values to the
    target's by the system's own moves, the environment's only when the
    environment moves them there (as its assumptions make it, some time).
    A game whose system part is farther than its environment part cannot
    count on being at the target first; it takes another ring. Those games
    go first, then the others; within each group, the larger distance
    between the two states first; ties keep spec order.

    Measured (``check --jobs 1``, 2026-12-21) on five gridworlds of 24x24 to
    40x40 (density 0.1, 38 chain games): each game with the system's part
    farther took 1.4–1.9x the iterations of each other game of its spec
    (40x40: 846–1,042 against 574–589, a second ring), but for one of the
    others (30x30, seed 2: 471 iterations, as many as the first group's).
    The distance alone did not predict the cost: at 40x40 the game with
    the shortest one (14) was among the longest.
    """
    env_names, sys_names = list(game.spec.env_vars), list(game.spec.sys_vars)

    def estimate(which: GameSpec) -> tuple[bool, int]:
        start, target = states[which.target - 1], states[which.target]
        system = state_distance(game, start, target, sys_names)
        environment = state_distance(game, start, target, env_names)
        return system > environment, system + environment

    return sorted(chain, key=estimate, reverse=True)


def _after(seconds: float):
    """A test that answers True from ``seconds`` from now on."""
    deadline = time.perf_counter() + seconds
    return lambda: time.perf_counter() > deadline


def _never() -> bool:
    return False


def _play_here(game, states, which: GameSpec, strategy: bool, progress,
               cancelled=_never) -> GameResult:
    """Play one game in this process, reporting its rings."""

    def on_ring(ring: int) -> None:
        progress.game(which.name, "running", ring, game.manager.recent_node_count())

    result = play(game, states, which, strategy=strategy, on_ring=on_ring, cancelled=cancelled)
    if not result.cancelled:
        progress.game(which.name, "done", 0, game.manager.recent_node_count())
    return result


def _in_pool(game: SymbolicGame, states: list, chain: list[GameSpec], jobs: int,
             strategy: bool, progress) -> list[GameResult]:
    """Play ``chain`` in a forked joblib pool, watched for lost workers."""
    import multiprocessing  # here, not at start-up: most checks never start a pool

    import_joblib()
    from joblib import delayed

    from gr1split.outfile import scratch_folder
    from gr1split.run.forked import joblib_pool, joblib_settings, take_back

    context = multiprocessing.get_context("fork")
    key = id(game)
    board = Board(context, [which.name for which in chain])
    with scratch_folder() as folder:  # for large answers
        _BUILT[key] = (game, states, context.Event(), board, folder)
        try:
            with interrupts_for_the_parent(), watching(board, progress), \
                    joblib_settings(context, board):
                answers = joblib_pool(jobs)(
                    delayed(_run)(key, slot, which, strategy) for slot, which in enumerate(chain)
                )
            results = [take_back(answer) for answer in answers]
        finally:
            del _BUILT[key]
    for result in results:
        result.unpack(game.bdd)
    return results
