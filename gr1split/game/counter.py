"""The environment's winning region and its counter-strategy (DESIGN section 9).

With the environment's predecessor (no legal system answer counts as landing
anywhere: the system is stuck)

    epre(P) = { s | ∃x'. ρe(s, x') ∧ ∀y'. ρs(s, x', y') → P(s, x', y') }

the environment wins exactly on

    ¬W = μZ. OR_j νY. AND_i μX. epre((¬ψj ∨ Z') ∧ (φi ∨ X') ∧ Y')

read on transitions as in DESIGN section 7 (a state formula ψj or φi reads the
current state). :func:`env_winning` computes it ring by ring and keeps the
rings: ``Z_0 = ∅ ⊆ Z_1 ⊆ ...``; per ring r and guarantee j the set ``Y[r][j]``
(the νY fixpoint with ``Z = Z_(r-1)``), and per assumption i the rings
``X[r][j][i][q]`` of its μX at that fixpoint.

:class:`CounterStrategy` turns the rings into the environment's moves. A
state's rank is the least r with the state in ``Z_r``. At a node with state s
of rank r and memory (j, i) (guarantee j kept false, assumption i worked
towards; s is in ``Y[r][j]``), let q be the least ring of ``X[r][j][i]``
holding s: the environment plays the least input (value order) after which
every legal system answer lands in ``(¬ψj ∨ Z_(r-1)') ∧ (φi ∨ X_(q-1)') ∧
Y[r][j]'``. So either the play drops to a smaller ring of Z (finitely often),
or it stays in ``Y[r][j]`` with ψj false, and within ``q`` steps it meets φi,
when the memory moves to i⊕1: every assumption holds infinitely often, ψj
fails from some point on, or the system gets stuck.

:func:`forced_deadlock` is the environment's attractor to a stuck system,
``μX. epre(X')``, for the explanation of a safety failure.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from gr1split.game.encode import SymbolicGame
from gr1split.game.strategy import least_output


@dataclass
class CounterRings:
    """The rings of the ¬W fixpoint (see the module doc).

    ``z[r]`` is Z_r (``z[0]`` FALSE); ``y[r][j]`` and ``x[r][j][i]`` (a list
    of rings, ``[0]`` FALSE) exist for r >= 1 and for the guarantees j
    computed in ring r (all of them, except in a ring cut short by ``stop``;
    the others are None).
    """

    z: list = field(default_factory=list)
    y: list[list] = field(default_factory=list)
    x: list[list[list[list]]] = field(default_factory=list)
    order: list[int] = field(default_factory=list)  # the guarantees in the order tried


@dataclass
class EnvWin:
    """The result of :func:`env_winning`."""

    region: object  # the last Z: all of ¬W when ``complete``
    rings: CounterRings
    complete: bool  # False when ``stop`` ended the iteration early
    iterations: int  # epre evaluations


def epre_inputs(game: SymbolicGame, p, stuck_answers):
    """The legal inputs after which every legal answer satisfies P: ``ρe ∧ ∀y'. ρs → P``.

    ``stuck_answers`` is ``¬ρs``. A relation over (s, x').
    """
    return game.env_trans & game.manager.or_forall(stuck_answers, p, game.sys_next)


def epre(game: SymbolicGame, p, stuck_answers):
    """epre(P) = ∃x'. ρe ∧ ∀y'. ρs → P (inside the domains); ``stuck_answers`` is ``¬ρs``."""
    every_answer = game.manager.or_forall(stuck_answers, p, game.sys_next)
    return game.manager.and_exists(game.env_trans, every_answer, game.env_next) & game.domain


def env_wins_initially(game: SymbolicGame, region, init: str) -> bool:
    """Whether the environment wins the initial condition inside ``region``.

    The negation of DESIGN section 1's test with W = ¬region: for
    ``forall-exists``, some x with θe(x) has every y with θs(x, y) in the
    region; for ``all``, some state with θe ∧ θs is in the region.
    """
    return not game.initially_winning(~region, init)


def env_winning(game: SymbolicGame, *, stop: Callable[[object], bool] | None = None,
                on_ring: Callable[[int], None] | None = None,
                order: list[int] | None = None) -> EnvWin:
    """¬W = μZ. OR_j νY. AND_i μX. epre((¬ψj ∨ Z') ∧ (φi ∨ X') ∧ Y'), with its rings.

    The guarantees are taken in ``order`` (default: spec order); the order
    changes the rings kept, never the region when run to the end.

    ``stop(z)``, when given, is asked before the first ring and after each
    guarantee's νY (with z the union so far, ``Z_(r-1) ∨ Y[r][j]`` over the
    guarantees done); when it answers True the iteration ends there (the ring
    is kept, cut short), and the region returned is that union, a subset of
    ¬W on which the counter-strategy of the kept rings is still sound: every
    state of ``Y[r][j]`` stays in ``Y[r][j]`` or drops below ring r.
    """
    bdd = game.bdd
    order = list(range(len(game.sys_prog))) if order is None else order
    stuck_answers = ~game.sys_trans
    rings = CounterRings([bdd.false], [[]], [[]], order)
    iterations = 0
    z = bdd.false
    if stop is not None and stop(z):
        return EnvWin(z, rings, False, iterations)
    while True:
        ys: list = [None] * len(game.sys_prog)
        xs: list = [None] * len(game.sys_prog)
        union = z
        stopped = False
        for j in order:
            ys[j], xs[j], work = keep_false(game, game.sys_prog[j], z, stuck_answers)
            iterations += work
            union = union | ys[j]
            if stop is not None and stop(union):
                stopped = True
                break
        if union == z and not stopped:
            return EnvWin(z, rings, True, iterations)
        game.manager.watch()
        rings.z.append(union)
        rings.y.append(ys)
        rings.x.append(xs)
        z = union
        if on_ring is not None:
            on_ring(len(rings.z) - 1)
        if stopped:
            return EnvWin(z, rings, False, iterations)


def keep_false(game: SymbolicGame, goal, z, stuck_answers):
    """νY. AND_i μX. epre((¬ψ ∨ Z') ∧ (φi ∨ X') ∧ Y') for the guarantee ψ = ``goal``.

    Computed as Y := Y ∧ AND_i μX. ..., which has the same greatest fixpoint,
    so each μX may stop as soon as it covers Y (the rest of it is cut by the
    conjunction, and the rings so far cover every state a node can be in).
    When ψ and every φi are state predicates, the epre splits by the current
    state: ``(¬ψ ∧ φi ∧ epre(Y')) ∨ (¬ψ ∧ ¬φi ∧ epre((X ∧ Y)')) ∨ (ψ ∧ φi ∧
    epre((Z ∧ Y)')) ∨ (ψ ∧ ¬φi ∧ epre((Z ∧ X ∧ Y)'))``, epres of next-state
    sets only (as the system's solver does with cpre). Returns Y, the rings
    of each μX at the fixpoint (``[0]`` FALSE), and the epre evaluations done.
    """
    bdd = game.bdd
    separated = not game.transition_assumptions and not game.uses_next(goal)
    escape = ~goal | game.prime(z)
    stuck_only = epre(game, bdd.false, stuck_answers)  # epre(∅'): a stuck system
    y = game.domain
    work = 0
    while True:
        if separated:
            free = epre(game, game.prime(y), stuck_answers)
            zy = z & y
            at_goal = stuck_only if zy == bdd.false else epre(game, game.prime(zy),
                                                              stuck_answers)
        else:
            inside = escape & game.prime(y)
        meet = y
        all_rings = []
        for assumption in game.env_prog:
            x = bdd.false
            x_rings = [x]
            if separated:
                met = (~goal & assumption & free) | (goal & assumption & at_goal)
            else:
                met = inside & assumption
            while (y & ~x) != bdd.false:  # until X covers Y (or its fixpoint)
                if separated:
                    xy = x & y
                    off_goal = epre(game, game.prime(xy), stuck_answers)
                    zxy = z & xy
                    on_goal = stuck_only if zxy == bdd.false else epre(
                        game, game.prime(zxy), stuck_answers)
                    x_new = met | (~assumption & ((~goal & off_goal) | (goal & on_goal)))
                else:
                    x_new = epre(game, met | (inside & game.prime(x)), stuck_answers)
                work += 1
                if x_new == x:
                    break
                x = x_new
                x_rings.append(x)
            all_rings.append(x_rings)
            meet = meet & x
        if meet == y:
            return y, all_rings, work
        y = meet


def reachable(game: SymbolicGame):
    """The states some play reaches: μR. (θe ∧ θs) ∨ post(R), on legal moves of both players."""
    bdd = game.bdd
    everything = game.state_bits
    r = game.env_init & game.sys_init
    while True:
        step = game.manager.and_exists(r & game.env_trans, game.sys_trans, everything)
        grown = r | bdd.let(game.to_current, step)
        if grown == r:
            return r
        r = grown


def guarantee_order(game: SymbolicGame) -> list[int]:
    """The guarantees to try first: those no play can ever meet, then the rest (spec order).

    A guarantee that holds in no reachable state (on no reachable transition,
    for a transition goal) the environment keeps false by just meeting its
    assumptions: it is the likeliest culprit, and its νY is the cheapest.
    """
    seen = reachable(game)
    on_moves = seen & game.env_trans & game.sys_trans & game.prime(seen)
    never = [j for j, goal in enumerate(game.sys_prog)
             if goal & (on_moves if game.uses_next(goal) else seen) == game.bdd.false]
    return never + [j for j in range(len(game.sys_prog)) if j not in never]


def forced_deadlock(game: SymbolicGame) -> list:
    """The rings of ``μX. epre(X')``: where the environment forces a stuck system.

    Ring 1 is the states with a legal input that leaves the system no legal
    answer; ring q the states from which the environment forces ring q-1 or
    lower in one step. Returns ``[FALSE, ring 1, ring 2, ...]`` to the fixpoint.
    """
    stuck_answers = ~game.sys_trans
    x = game.bdd.false
    out = [x]
    while True:
        x_new = epre(game, game.prime(x), stuck_answers)
        if x_new == x:
            return out
        x = x_new
        out.append(x)


def env_bits_msb_first(game: SymbolicGame, primed: bool) -> list[str]:
    """Input bits, most significant first per variable: least input in value order."""
    tail = "'" if primed else ""
    return [b + tail for v in game.spec.env_vars for b in reversed(game.bits[v])]


def least_input(game: SymbolicGame, relation):
    """Keep, for each assignment of the other bits, the least next input ``x'``."""
    return least_output(game, relation, env_bits_msb_first(game, True))


class CounterStrategy:
    """The environment's moves from the rings of :func:`env_winning`.

    :meth:`moves` gives, for ring r, guarantee j and assumption i, the
    relation ``E(s, x')``: for every state s of ``X[r][j][i]`` exactly one
    input, the least one (value order) that keeps the rank order of the
    module doc. Relations are built when first asked for.
    """

    def __init__(self, game: SymbolicGame, win: EnvWin):
        self.game = game
        self.win = win
        self.rings = win.rings
        self.stuck_answers = ~game.sys_trans
        self._moves: dict[tuple[int, int, int], object] = {}

    def moves(self, r: int, j: int, i: int):
        key = (r, j, i)
        if key not in self._moves:
            self._moves[key] = self._build(r, j, i)
        return self._moves[key]

    def _build(self, r: int, j: int, i: int):
        game, rings = self.game, self.rings
        bdd = game.bdd
        inside = (~game.sys_prog[j] | game.prime(rings.z[r - 1])) & game.prime(rings.y[r][j])
        met = inside & game.env_prog[i]
        x_rings = rings.x[r][j][i]
        chosen = bdd.false
        for q in range(1, len(x_rings)):
            fresh = x_rings[q] & ~x_rings[q - 1]
            target = met | (inside & game.prime(x_rings[q - 1]))
            chosen = chosen | (fresh & epre_inputs(game, target, self.stuck_answers))
        return least_input(game, chosen)

    def rank(self, holds: Callable[[object], bool], below: int | None = None) -> int:
        """The least r with the state in Z_r; ``holds(u)`` tells whether it is in u.

        ``below``: a ring known to hold the state (binary search under it).
        """
        z = self.rings.z
        lo, hi = 1, len(z) - 1 if below is None else below
        while lo < hi:
            mid = (lo + hi) // 2
            if holds(z[mid]):
                hi = mid
            else:
                lo = mid + 1
        return hi

    def guarantee(self, r: int, holds: Callable[[object], bool]) -> int:
        """The first guarantee j (in the order tried) with the state in ``Y[r][j]``."""
        ys = self.rings.y[r]
        return next(j for j in self.rings.order if ys[j] is not None and holds(ys[j]))

    def initial_input(self, init: str):
        """The initial input x0 the environment picks, as a BDD cube over input bits.

        ``forall-exists``: the least x with θe(x) whose every θs value is in
        the region; ``all``: the input of the least state of θe ∧ θs in it.
        """
        game = self.game
        region = self.win.region
        if init == "all":
            inputs = game.bdd.exist(game.sys_bits, game.env_init & game.sys_init & region)
        else:
            every = game.manager.or_forall(~game.sys_init, region, game.sys_bits)
            inputs = game.env_init & every
        return least_output(game, inputs, env_bits_msb_first(game, False))

    def initial_states(self, init: str, x0):
        """The initial states (a BDD): every θs value at x0 (``forall-exists``),
        or the least state of θe ∧ θs in the region with input x0 (``all``)."""
        game = self.game
        states = game.sys_init & x0
        if init == "all":
            states = least_output(game, states & self.win.region, game.sys_bits_msb_first)
        return states
