"""The fixpoints: one reachability operator, and the general GR(1) solver on it.

References: Bloem, Jobstmann, Piterman, Pnueli, Sa'ar, "Synthesis of Reactive(1)
Designs", JCSS 2012 (the GR(1) fixpoint); Dathathri and Murray, "Decomposing
GR(1) Games with Singleton Liveness Guarantees" (the attractor games); DESIGN
sections 2, 3 and 7 fix the exact formulas computed here.

Both solvers are built on :func:`reach`,

    reach(T, ψ, Z) = μY. OR_i νX. T ∨ cpreT((ψ ∧ Z') ∨ Y' ∨ (¬φi ∧ X'))

which is

- the attractor ``A(T) = μY. OR_i νX. T ∨ cpre(Y) ∨ (¬φi ∧ cpre(X))`` of
  DESIGN section 3 with no ψ (``T`` stays inside the X fixpoint, as the
  design note requires), and
- goal j's inner fixpoint ``μY. OR_i νX. cpreT((ψj ∧ Z') ∨ Y' ∨ (¬φi ∧ X'))``
  of the general solver (DESIGN section 7) with ``T = FALSE``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from gr1split.game.encode import SymbolicGame


@dataclass
class Rings:
    """The rings of one reach fixpoint, for strategies (DESIGN section 4).

    ``y[r]`` is Y_r (``y[0]`` is FALSE), and ``x[r][i]`` is the set X[r][i]
    whose union over i is ``y[r]`` (``x[0]`` is empty).
    """

    y: list = field(default_factory=list)
    x: list[list] = field(default_factory=list)


@dataclass
class Reach:
    """The result of :func:`reach`: the set, its rings, and the work done."""

    value: object
    rings: Rings | None
    iterations: int  # steps of the inner νX fixpoints
    stopped_early: bool


def reach(game: SymbolicGame, target, goal=None, z=None, *, keep_rings: bool = False,
          bound: Rings | None = None, stop: Callable[[object], bool] | None = None,
          on_ring: Callable[[int], None] | None = None) -> Reach:
    """reach(T, ψ, Z) = μY. OR_i νX. T ∨ cpreT((ψ ∧ Z') ∨ Y' ∨ (¬φi ∧ X')).

    ``target`` is T (a set of states); ``goal`` ψ (a state or transition
    predicate) and ``z`` Z are both given or both None (then ψ ∧ Z' is FALSE).
    When ψ and every assumption φi are state predicates, the same Y comes out
    of DESIGN section 2's cheaper form, with one cpre of X alone an iteration,

        μY. OR_i νX. T ∨ (ψ ∧ cpre(Z)) ∨ cpre(Y) ∨ (¬φi ∧ cpre(X)),

    and that is the form used then. (With a transition predicate the system
    must be free to mix, input by input, a goal step with a step into Y or X,
    so those games keep the cpreT form.)

    ``bound``, when given, holds the rings of the same fixpoint computed for
    a larger Z (the general solver's previous Z iteration). Every set here is
    monotone in Z, so X[r][i] lies inside the bound's X[r][i] (inside its last
    Y past its last ring): each νX starts from that bound U instead of TRUE,
    as νX. U ∧ F(X), which has the same value since νX. F(X) ⊆ U. And a ring
    equal to the bound's last Y is already the fixpoint.

    ``stop(y)``, when given, is asked after every ring; when it answers True
    the iteration ends there (the early exit of DESIGN section 3): the value
    returned is then the last ring, a subset of the fixpoint.
    """
    bdd = game.bdd
    step = bdd.false if goal is None else goal & game.prime(z)
    separated = not game.transition_assumptions and (goal is None or not game.uses_next(goal))
    if separated:
        base = target if goal is None else target | (goal & game.cpre(z))
    always = [assumption == bdd.true for assumption in game.env_prog]  # φi TRUE
    y = bdd.false
    rings = Rings([y], [[]]) if keep_rings or bound is not None else None
    iterations = 0
    ring = 0
    while True:
        yold = y
        ring += 1
        if separated:
            unless = base | game.cpre(y)
        else:
            good = step | game.prime(y)
        y = bdd.false
        xs = []
        for i, (assumption, holds) in enumerate(zip(game.env_prog, always)):
            upper = _upper_bound(bound, len(rings.y), i) if bound is not None else bdd.true
            x = upper
            while True:
                xold = x
                if holds:
                    # ¬φi is FALSE: the step does not read X, one step is the fixpoint.
                    x = unless if separated else target | game.cpre_transition(good)
                elif separated:
                    x = unless | (~assumption & game.cpre(x))
                else:
                    x = target | game.cpre_transition(good | (~assumption & game.prime(x)))
                x = x & upper
                iterations += 1
                if x == xold or holds:
                    break
            xs.append(x)
            y = y | x
        if y == yold:
            return Reach(y, rings, iterations, False)
        game.manager.watch()
        if rings is not None:
            rings.y.append(y)
            rings.x.append(xs)
        if bound is not None and y == bound.y[-1]:
            return Reach(y, rings, iterations, False)
        if on_ring is not None:
            on_ring(ring)
        if stop is not None and stop(y):
            return Reach(y, rings, iterations, True)


def _upper_bound(bound: Rings, r: int, i: int):
    """A superset of X[r][i] from the rings of a larger Z."""
    if r < len(bound.x):
        return bound.x[r][i]
    return bound.y[-1]


@dataclass
class GR1Result:
    """The general solver's answer."""

    realizable: bool
    winning: object | None  # W, when computed to the end
    iterations: int  # steps of the inner νX fixpoints, over all reach fixpoints
    z_iterations: int
    rings: list[Rings] | None = None  # per guarantee j, at Z = W (for strategies)


def solve_gr1(game: SymbolicGame, init: str, *, keep_rings: bool = False,
              progress=None) -> GR1Result:
    """W = νZ. AND_j μY. OR_i νX. cpreT((ψj ∧ Z') ∨ Y' ∨ (¬φi ∧ X')), then the init test.

    Z shrinks from TRUE and every Z contains W, so as soon as a Z fails the
    initial-condition test the spec is unrealizable and the iteration stops
    (unless ``keep_rings``: a strategy needs W). Z is narrowed after each
    goal's Y fixpoint (``Z := Z ∧ Y_j``), which reaches the same greatest
    fixpoint sooner, and each goal's fixpoint starts from the bounds its rings
    gave in the previous Z iteration (see :func:`reach`). In the last
    iteration Z is W throughout, so its rings are the strategy's.
    ``progress``, when given, hears of every ring (see :mod:`gr1split.run.progress`).
    """
    bdd = game.bdd
    z = bdd.true
    iterations = 0
    z_iterations = 0
    previous: list[Rings | None] = [None] * len(game.sys_prog)
    while True:
        zold = z
        z_iterations += 1
        for j, goal in enumerate(game.sys_prog):
            on_ring = None
            if progress is not None:
                def on_ring(ring, name=f"goal {j + 1}", status=f"Z iteration {z_iterations}"):
                    progress.game(name, status, ring, game.manager.recent_node_count())
            # The other goals' rings are held for the next Z iteration's bounds:
            # results, not growth, for the "auto" reordering policy.
            game.manager.hold_results()
            result = reach(game, bdd.false, goal, z, keep_rings=True, bound=previous[j],
                           on_ring=on_ring)
            iterations += result.iterations
            previous[j] = result.rings
            z = z & result.value
            if not keep_rings and not game.initially_winning(z, init):
                return GR1Result(False, None, iterations, z_iterations)
        if z == zold:
            break
    realizable = game.initially_winning(z, init)
    rings = previous if keep_rings and realizable else None
    return GR1Result(realizable, z, iterations, z_iterations, rings)
