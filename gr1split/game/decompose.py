"""The singleton fast path of DESIGN section 3: detection and the n+1 games.

When every liveness guarantee ψj holds in exactly one state (inside the
domains), the GR(1) game splits into independent reachability games. With the
distinct goal states s1..sn (in spec order, repeats merged) and k⊕1 the next
index cyclically:

- the chain game for target s_t computes ``A({s_t})`` and asks whether its
  start state s_(t⊖1) is in ``cpre(A({s_t}))`` (a strict step: with n = 1 the
  system must *return* to s1);
- the blocking game computes ``B = A(∅)``.

If every chain game succeeds, ``W = A({s1})``; otherwise ``W = B``. The
attractor ``A`` is :func:`gr1split.game.fixpoints.reach` with no goal.

Each game needs only the symbolic game (transitions and assumptions), its
target and its start: :func:`play` runs one of them, anywhere.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from gr1split.game.bddio import export, restore
from gr1split.game.edges import EdgeTable, mode_edges
from gr1split.game.encode import SymbolicGame
from gr1split.game.fixpoints import Reach, reach
from gr1split.game.strategy import choose_moves, initial_nodes, ranked_moves


@dataclass(frozen=True)
class GoalReport:
    """One liveness guarantee as the singleton detection saw it."""

    index: int  # position in sys_prog (0-based)
    text: str
    states: int | None  # states (inside the domains) satisfying it; None: transition goal
    singleton: bool
    same_as: int | None  # index of an earlier guarantee with the same state


@dataclass
class Decomposition:
    """The goal states of a decomposable spec, or why it does not decompose."""

    goals: list[GoalReport]
    states: list  # the distinct goal states s1..sn, as BDD cubes, in spec order

    @property
    def decomposable(self) -> bool:
        return bool(self.goals) and all(g.singleton for g in self.goals)

    def reason(self) -> str:
        """Why the spec does not decompose (for messages)."""
        if not self.goals:
            return "the spec has no liveness guarantee (one guarantee TRUE)"
        for goal in self.goals:
            if not goal.singleton:
                what = (
                    "a transition goal (it primes variables)"
                    if goal.states is None
                    else f"satisfied by {goal.states} states"
                )
                return f"guarantee {goal.index + 1} ({goal.text!r}) is not a singleton: {what}"
        return "every guarantee is a singleton"


def detect(game: SymbolicGame) -> Decomposition:
    """Count, per guarantee, the states inside the domains that satisfy it."""
    bdd = game.bdd
    reports: list[GoalReport] = []
    states: list = []
    first_index: dict = {}
    for index, formula in enumerate(game.spec.sys_prog):
        goal = game.sys_prog[index]
        if game.uses_next(goal):
            reports.append(GoalReport(index, formula.text, None, False, None))
            continue
        inside = goal & game.domain
        count = int(bdd.count(inside, nvars=len(game.state_bits))) if game.state_bits else (
            1 if inside == bdd.true else 0
        )
        same_as = None
        if count == 1:
            if inside in first_index:
                same_as = first_index[inside]
            else:
                first_index[inside] = index
                states.append(inside)
        reports.append(GoalReport(index, formula.text, count, count == 1, same_as))
    return Decomposition(reports, states)


@dataclass(frozen=True)
class GameSpec:
    """Which of the n+1 games to play: ``target`` t (0-based) or None for B."""

    target: int | None
    init: str
    # With a strategy: also list the edges of the game's mode of the merged
    # strategy (gr1split.game.edges.mode_edges), up to max_nodes states.
    edges: bool = False
    max_nodes: int | None = None

    @property
    def name(self) -> str:
        return "blocking" if self.target is None else f"chain {self.target + 1}"


def state_distance(game: SymbolicGame, a, b, variables=None) -> int:
    """The L1 distance between two single states: sum over variables of |a - b|.

    Over ``variables`` (names), all the spec's by default; a Boolean counts
    0 or 1. The scheduler's estimate of a chain game's cost
    (:func:`gr1split.run.pool.longest_first`).
    """
    names = list(game.spec.variables) if variables is None else list(variables)
    values = []
    for state in (a, b):
        bits = game.bdd.pick(state, care_vars=game.state_bits)
        values.append([sum(bits[name] << i for i, name in enumerate(game.bits[variable]))
                       for variable in names])
    return sum(abs(x - y) for x, y in zip(*values))


@dataclass
class GameResult:
    """What one game found, small enough to send back from a worker."""

    game: GameSpec
    won: bool  # chain game: start in cpre(A); blocking game: init covered by B
    init_covered: bool | None  # game 1 and B: whether the initial condition holds
    seconds: float
    iterations: int
    cancelled: bool = False  # stopped because another chain game failed
    moves: object | None = None  # the game's strategy M(s, x', y'), when asked for
    region: object | None = None  # the set the strategy covers (the last ring)
    # The mode's edges, when the game spec asks for them and they are few enough.
    edges: EdgeTable | None = None

    def pack(self, manager) -> None:
        """Make the result fit to leave its process: region and strategy as plain data.

        BDDs do not pickle; :func:`~gr1split.game.bddio.export` writes them
        and :meth:`unpack` rebuilds them in the receiving manager. A game
        that listed its mode's edges leaves its strategy behind (the edges
        are what the receiver reads), so it arrives with ``moves`` None.
        """
        if self.moves is not None:
            roots = [self.region] if self.edges is not None else [self.region, self.moves]
            self.moves = export(manager, roots)
        self.region = None

    def unpack(self, bdd) -> None:
        """Rebuild a :meth:`pack`-ed region (and strategy, if sent) in manager ``bdd``."""
        if self.moves is not None:
            restored = restore(bdd, self.moves)
            self.region = restored[0]
            self.moves = restored[1] if self.edges is None else None  # as pack sent it


def play(game: SymbolicGame, states: list, which: GameSpec, strategy: bool = False,
         on_ring=None, cancelled=lambda: False) -> GameResult:
    """Play one of the n+1 games of DESIGN section 3.

    A chain game with target s_t stops at the first ring Y_r with its start
    s_(t⊖1) in cpre(Y_r) (the early exit); the game with target s1 also waits
    until Y_r covers the initial condition, since then W = A({s1}). A chain
    game also stops, lost and marked cancelled, as soon as ``cancelled()``
    answers True (another chain game failed, so its answer is not needed).
    With ``strategy`` the result carries the game's ring strategy (DESIGN
    section 4) and the region it covers.
    """
    started = time.perf_counter()
    bdd = game.bdd
    if strategy:
        game.manager.hold_results()  # the strategies of the games played before
    if which.target is None:
        result = reach(game, bdd.false, keep_rings=strategy, on_ring=on_ring)
        covered = game.initially_winning(result.value, which.init)
        moves = choose_moves(game, ranked_moves(game, result.rings)) if strategy else None
        return GameResult(which, covered, covered, time.perf_counter() - started,
                          result.iterations, False, moves, result.value)

    target = states[which.target]
    start = states[which.target - 1]  # t ⊖ 1, cyclically (index -1 is s_n)
    start_steps = _StartSteps(game, start)
    needs_init = which.target == 0

    stopped_by_cancel = []

    def done(y) -> bool:
        if cancelled():
            stopped_by_cancel.append(True)
            return True
        if not start_steps.reaches(y):
            return False
        return not needs_init or game.initially_winning(y, which.init)

    result: Reach = reach(game, target, keep_rings=strategy, stop=done, on_ring=on_ring)
    if stopped_by_cancel:
        elapsed = time.perf_counter() - started
        return GameResult(which, False, None, elapsed, result.iterations, True)
    won = result.stopped_early or start_steps.reaches(result.value)
    covered = game.initially_winning(result.value, which.init) if needs_init else None
    moves = edges = None
    if strategy and won:
        moves = choose_moves(game, ranked_moves(game, result.rings, target=target))
        if which.edges:
            edges = _mode_edges(game, states, which, moves, result.value)
    elapsed = time.perf_counter() - started
    return GameResult(which, won, covered, elapsed, result.iterations, False, moves,
                      result.value, edges)


def _mode_edges(game: SymbolicGame, states: list, which: GameSpec, moves,
                region) -> EdgeTable | None:
    """The edges of mode t of the merged strategy, which plays this game's ``moves``.

    The mode is entered at s_(t⊖1), and mode 0 also at the initial states;
    it is left on arriving at s_t (DESIGN section 4). Entries no play
    reaches only add edges that the enumeration never visits.
    """
    entries = states[which.target - 1]
    if which.target == 0:
        entries = entries | initial_nodes(game, region, which.init)
    return mode_edges(game, moves & game.env_trans, entries, states[which.target],
                      which.max_nodes)


class _StartSteps:
    """Decides ``s ∈ cpre(Y)`` for one fixed state s, on transitions cut to s."""

    def __init__(self, game: SymbolicGame, state):
        self.game = game
        values = game.bdd.pick(state, care_vars=game.state_bits)
        self.env_trans = game.bdd.let(values, game.env_trans)
        self.sys_trans = game.bdd.let(values, game.sys_trans)

    def reaches(self, y) -> bool:
        game = self.game
        exists_y = game.manager.and_exists(self.sys_trans, game.prime(y), game.sys_next)
        holds = game.manager.or_forall(~self.env_trans, exists_y, game.env_next)
        return holds == game.bdd.true
