"""A brute-force GR(1) solver over enumerated states: the test oracle.

This module is the independent reference that gr1split's symbolic solvers are
cross-checked against, so it is written from the math of ``DESIGN.md`` alone
and imports nothing from ``gr1split``.

A game is an :class:`ExplicitGame`: variable domains and Python callables for
θe, θs, ρe, ρs and the liveness formulas φ1..φm (assumptions) and ψ1..ψn
(guarantees). Every state (every variable inside its domain) is enumerated,
the transition table is built once, and the fixpoint of DESIGN section 7 is
run on sets of states:

    W = νZ. AND_j μY. OR_i νX. cpreT((ψj ∧ Z') ∨ Y' ∨ (¬φi ∧ X'))

    cpreT(P) = { s | for all x' in domain: ρe(s, x') ->
                     exists y' in domain: ρs(s, x', y') and P(s, (x', y')) }

Turns are Mealy: the environment picks the next inputs x' first, the system
sees them and picks the next outputs y'. A state where the environment has no
legal move is won by the system; a state where some legal input leaves the
system no legal output is lost. Liveness formulas read a transition (s, s');
a state goal simply ignores s', and then the fixpoint equals DESIGN section
2's ``νZ. AND_j μY. OR_i νX. (ψj ∧ cpre(Z)) ∨ cpre(Y) ∨ (¬φi ∧ cpre(X))``.
Empty ``env_prog`` means one assumption TRUE, empty ``sys_prog`` one
guarantee TRUE.

Inside, a set of states is a Python int used as a bit set over state indices
(bit k set = state k in the set): that keeps the fixpoints fast enough for
games of ~64 states with a few liveness formulas. The public functions take
and return ordinary ``set``s of state tuples.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

Domain = tuple[int, int] | None  # None: Boolean; (lo, hi): inclusive range
State = tuple  # values in the order of state_names(game): env vars, then sys vars
StateDict = dict  # variable name -> value (Python bool for Booleans)

INIT_MODES = ("forall-exists", "all")


@dataclass
class ExplicitGame:
    """A GR(1) game given by domains and Python predicates.

    ``env_init`` and ``sys_init`` read the current state (a dict name->value;
    ``env_init`` must read only env vars). ``env_safety`` and ``sys_safety``
    read ``(cur, nxt)``: both dicts hold every variable, but ``env_safety``
    must not read the next sys vars (checked). ``env_prog`` and ``sys_prog``
    read a transition ``(cur, nxt)``; a state goal ignores ``nxt``.
    """

    env_vars: dict[str, Domain]
    sys_vars: dict[str, Domain]
    env_init: Callable[[StateDict], bool] = lambda cur: True
    sys_init: Callable[[StateDict], bool] = lambda cur: True
    env_safety: Callable[[StateDict, StateDict], bool] = lambda cur, nxt: True
    sys_safety: Callable[[StateDict, StateDict], bool] = lambda cur, nxt: True
    env_prog: list[Callable[[StateDict, StateDict], bool]] = field(default_factory=list)
    sys_prog: list[Callable[[StateDict, StateDict], bool]] = field(default_factory=list)


def _true(cur: StateDict, nxt: StateDict) -> bool:
    return True


# ---------------------------------------------------------------- states


def domain_values(dom: Domain) -> tuple:
    """The values of one variable: ``(False, True)`` or ``lo..hi``."""
    if dom is None:
        return (False, True)
    lo, hi = dom
    if lo > hi:
        raise ValueError(f"empty range {lo}..{hi}")
    return tuple(range(lo, hi + 1))


def state_names(game: ExplicitGame) -> list[str]:
    """Variable names in state-tuple order: env vars, then sys vars."""
    overlap = set(game.env_vars) & set(game.sys_vars)
    if overlap:
        raise ValueError(f"declared as both env and sys: {sorted(overlap)}")
    return list(game.env_vars) + list(game.sys_vars)


def states(game: ExplicitGame) -> list[State]:
    """All states (every variable inside its domain), in a fixed order."""
    doms = [domain_values(d) for d in game.env_vars.values()]
    doms += [domain_values(d) for d in game.sys_vars.values()]
    return list(itertools.product(*doms))


def state_dict(game: ExplicitGame, state: State) -> StateDict:
    """The dict name->value of a state tuple."""
    return dict(zip(state_names(game), state))


def state_tuple(game: ExplicitGame, values: StateDict) -> State:
    """The state tuple of a dict name->value (every variable must be given)."""
    return tuple(values[name] for name in state_names(game))


def env_part(game: ExplicitGame, state: State) -> tuple:
    """The env values of a state tuple (x of s = (x, y))."""
    return state[: len(game.env_vars)]


# ------------------------------------------------------------ the arena


class Arena:
    """The enumerated states and the transition table of a game.

    - ``states[k]``: the k-th state tuple, ``dicts[k]`` its dict;
    - ``moves[k]``: one entry per legal env next value x' at state k (ρe
      holds; ``move_inputs[k]`` lists those x'), the bit set of the next
      states (x', y') that ρs allows;
      ``moves[k] == []`` is an env deadlock, an entry 0 a sys deadlock;
    - ``env_goal[i][k]``, ``sys_goal[j][k]``: the bit set of legal next states
      t with φi(k, t), resp. ψj(k, t).
    """

    def __init__(self, game: ExplicitGame):
        self.game = game
        self.names = state_names(game)
        self.states = states(game)
        self.index = {s: k for k, s in enumerate(self.states)}
        self.dicts = [dict(zip(self.names, s)) for s in self.states]
        self.all = (1 << len(self.states)) - 1
        self._build_moves()
        env_prog = game.env_prog or [_true]
        sys_prog = game.sys_prog or [_true]
        self.env_goal = [self._goal_sets(phi) for phi in env_prog]
        self.sys_goal = [self._goal_sets(psi) for psi in sys_prog]

    def _build_moves(self) -> None:
        n_env = len(self.game.env_vars)
        # next states grouped by their env part x', in state order
        by_env: dict[tuple, list[int]] = {}
        for t, s in enumerate(self.states):
            by_env.setdefault(s[:n_env], []).append(t)
        rho_e, rho_s = self.game.env_safety, self.game.sys_safety
        self.moves: list[list[int]] = []
        self.move_inputs: list[list[tuple]] = []  # the x' of each entry of moves
        self.legal_next: list[list[int]] = []  # every t on some legal move
        for k, cur in enumerate(self.dicts):
            moves, inputs, legal = [], [], []
            for x_next, ts in by_env.items():
                env_ok = {bool(rho_e(cur, self.dicts[t])) for t in ts}
                if len(env_ok) > 1:
                    raise ValueError(
                        f"env_safety reads next sys vars (state {self.states[k]}, "
                        f"env next {x_next})"
                    )
                if not env_ok.pop():
                    continue
                ys = [t for t in ts if rho_s(cur, self.dicts[t])]
                moves.append(self._bits(ys))
                inputs.append(x_next)
                legal += ys
            self.moves.append(moves)
            self.move_inputs.append(inputs)
            self.legal_next.append(legal)

    def _goal_sets(self, goal: Callable[[StateDict, StateDict], bool]) -> list[int]:
        return [
            self._bits(t for t in self.legal_next[k] if goal(cur, self.dicts[t]))
            for k, cur in enumerate(self.dicts)
        ]

    # -- bit sets <-> sets of state tuples

    @staticmethod
    def _bits(indices: Iterable[int]) -> int:
        bits = 0
        for k in indices:
            bits |= 1 << k
        return bits

    def to_set(self, bits: int) -> set[State]:
        return {s for k, s in enumerate(self.states) if bits >> k & 1}

    def from_set(self, subset: Iterable[State]) -> int:
        return self._bits(self.index[s] for s in subset)

    # -- predecessors

    def cpre_t(self, goal: Callable[[int], int]) -> int:
        """cpreT(P), with P given as ``goal(k)`` = the bit set of next states
        t such that P(k, t): the states from which, for every legal input,
        some legal output leads along a P transition."""
        result = 0
        for k, moves in enumerate(self.moves):
            targets = goal(k)
            if all(ys & targets for ys in moves):
                result |= 1 << k
        return result

    def cpre(self, Z: int) -> int:
        """cpre(Z) = cpreT(Z'), for a set of states Z."""
        return self.cpre_t(lambda k: Z)

    # -- the fixpoint

    def winning(self) -> int:
        """W = νZ. AND_j μY. OR_i νX. cpreT((ψj ∧ Z') ∨ Y' ∨ (¬φi ∧ X'))."""
        ALL = self.all
        not_phi = [[ALL & ~bits for bits in phi] for phi in self.env_goal]
        Z = ALL
        while True:  # νZ, from all states down
            Z_old, Z = Z, ALL
            for psi in self.sys_goal:  # AND_j
                Y = 0
                while True:  # μY, from the empty set up
                    Y_old, Y = Y, 0
                    for no_phi in not_phi:  # OR_i
                        X = ALL
                        while True:  # νX, from all states down
                            X_old = X
                            X = self.cpre_t(
                                lambda k: (psi[k] & Z_old) | Y_old | (no_phi[k] & X_old)
                            )
                            if X == X_old:
                                break
                        Y |= X
                    if Y == Y_old:
                        break
                Z &= Y
            if Z == Z_old:
                return Z

    # -- initial conditions

    def realizable(self, winning: int, init: str = "forall-exists") -> bool:
        """Whether the initial condition is inside ``winning`` (DESIGN sec. 1)."""
        if init not in INIT_MODES:
            raise ValueError(f"init must be one of {INIT_MODES}, not {init!r}")
        n_env = len(self.game.env_vars)
        theta_e: dict[tuple, bool] = {}
        for s, cur in zip(self.states, self.dicts):
            x, ok = s[:n_env], bool(self.game.env_init(cur))
            if theta_e.setdefault(x, ok) != ok:
                raise ValueError(f"env_init reads sys vars (env values {x})")
        good = {x: False for x in theta_e}  # x -> exists y: θs(x, y) and (x, y) in W
        for k, (s, cur) in enumerate(zip(self.states, self.dicts)):
            x = s[:n_env]
            if not theta_e[x] or not self.game.sys_init(cur):
                continue
            inside = bool(winning >> k & 1)
            if init == "all" and not inside:
                return False
            good[x] = good[x] or inside
        if init == "all":
            return True
        return all(good[x] for x, ok in theta_e.items() if ok)


# ----------------------------------------------------------- public API


Moves = list[tuple[tuple, list[State]]]  # [(x', [next states (x', y')])]


def transition_table(game: ExplicitGame) -> dict[State, Moves]:
    """For each state: one ``(x', [legal next states (x', y')])`` per legal
    env next value x'. No entries: an env deadlock; an entry with an empty
    list: a sys deadlock."""
    arena = Arena(game)
    return {
        s: [
            (x, sorted(arena.to_set(ys), key=arena.index.__getitem__))
            for x, ys in zip(inputs, moves)
        ]
        for s, inputs, moves in zip(arena.states, arena.move_inputs, arena.moves)
    }


def cpre(game: ExplicitGame, Z: Iterable[State]) -> set[State]:
    """cpre(Z) of DESIGN section 1, for a set of state tuples."""
    arena = Arena(game)
    return arena.to_set(arena.cpre(arena.from_set(Z)))


def winning_set(game: ExplicitGame) -> set[State]:
    """The GR(1) winning set W of DESIGN section 7 (see the module docstring)."""
    arena = Arena(game)
    return arena.to_set(arena.winning())


def realizable(game: ExplicitGame, init: str = "forall-exists") -> bool:
    """Realizability under ``init``:

    - ``"forall-exists"``: for every env-init x (θe(x)), exists y with
      θs(x, y) and (x, y) in W;
    - ``"all"``: every state with θe and θs is in W (vacuously true if none).
    """
    arena = Arena(game)
    return arena.realizable(arena.winning(), init)


def solve(game: ExplicitGame) -> tuple[set[State], dict[str, bool]]:
    """W and the verdict for both init modes, sharing one arena."""
    arena = Arena(game)
    W = arena.winning()
    return arena.to_set(W), {mode: arena.realizable(W, mode) for mode in INIT_MODES}
