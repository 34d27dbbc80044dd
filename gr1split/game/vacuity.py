"""Vacuity: a spec realizable for a trivial reason, or a guarantee that says nothing.

DESIGN section 9. Every test is symbolic, on the encoded game; "inside the
domains" means every variable in range (on a transition, the next values too).

- ``env_init_empty``: no initial input satisfies θe: every spec is realizable,
  vacuously.
- ``no_initial_state`` (``--init all`` only): no state satisfies θe ∧ θs, which
  that mode calls realizable, vacuously.
- ``env_deadlock``: a state reachable from θe ∧ θs by moves legal for both
  players, ``R = μR. (θe ∧ θs) ∨ post(R)`` with ``post(R)`` the states
  ``(x', y')`` such that ``∃s. R(s) ∧ ρe(s, x') ∧ ρs(s, x', y')``, in which the
  environment has no legal input (``∀x'. ¬ρe``): a play that gets there is won
  by the system because the environment broke its safety. Computed only when
  some state inside the domains has no legal input.
- ``assumption_false``: an assumption φi that no transition inside the domains
  satisfies: no play meets ``[]<> φi``, so the system wins every play.
- ``guarantee_true`` / ``guarantee_false``: a ``sys_init``, ``sys_safety`` or
  ``sys_prog`` formula that holds on every state (transition) inside the
  domains, so it constrains nothing (a formula written as the constant TRUE
  says so on purpose and is not reported), or on none, so it cannot be met.
- ``not_well_separated``: the game in which every guarantee ψj is FALSE is
  realizable, i.e. the blocking set ``B = A(∅) = μY. OR_i νX. cpre(Y) ∨
  (¬φi ∧ cpre(X))`` (DESIGN section 3: the system forces some φi to stop
  happening, or the environment into a state with no legal input) covers the
  initial condition. The spec is then realizable, but a strategy may win by
  making the environment fail. Since ``B ⊆ W``, only a realizable spec can be
  so. Not reported when ``env_init_empty``, ``no_initial_state`` or
  ``assumption_false`` is, which imply it and say why. The test costs one
  attractor, a fraction of the check (the decomposed solver has already
  played it when its chain failed).
"""

from __future__ import annotations

from dataclasses import dataclass

from gr1split.errors import Location
from gr1split.game.encode import SymbolicGame
from gr1split.game.fixpoints import reach
from gr1split.lang.formula import Const
from gr1split.lang.spec import GUARANTEE_SECTIONS

# Each of these implies that the spec is not well-separated, and says why more precisely.
_MORE_SPECIFIC = ("env_init_empty", "no_initial_state", "assumption_false")

# Every Vacuity.kind (the README lists what each means).
KINDS = ("env_init_empty", "no_initial_state", "env_deadlock", "assumption_false",
         "guarantee_true", "guarantee_false", "not_well_separated")


@dataclass(frozen=True)
class Vacuity:
    """One vacuity warning about the spec read from ``source``.

    ``where``, ``section`` and ``index`` name the formula it is about, if one.
    """

    kind: str  # one of KINDS
    message: str
    source: str
    where: Location | None = None
    section: str | None = None
    index: int | None = None

    def __str__(self) -> str:
        return f"{self.where or self.source}: warning: {self.message}"

    def to_json(self) -> dict:
        out = {"kind": self.kind, "message": self.message,
               "where": str(self.where) if self.where else None}
        if self.section is not None:
            out |= {"section": self.section, "index": self.index}
        return out


def vacuity(game: SymbolicGame, init: str, realizable: bool,
            blocking_wins: bool | None = None) -> list[Vacuity]:
    """Every vacuity warning of ``game`` under the init mode ``init`` (module docstring).

    ``realizable`` is the check's verdict; ``blocking_wins``, when the solver
    knows it, whether the blocking set covers the initial condition.
    """
    found = _initial(game, init)
    found += _deadlock(game)
    found += _formulas(game)
    if realizable and not any(w.kind in _MORE_SPECIFIC for w in found):
        if blocking_wins is None:
            blocking_wins = game.initially_winning(reach(game, game.bdd.false).value, init)
        if blocking_wins:
            found.append(Vacuity(
                "not_well_separated",
                "the spec is not well-separated: the system can win by forcing the "
                "environment to violate its assumptions (the game with every sys_prog "
                "FALSE is realizable), so a strategy may win by making the environment fail",
                game.spec.source,
            ))
    return found


def _first(game: SymbolicGame, section: str) -> Location | None:
    formulas = game.spec.section(section)
    return formulas[0].where if formulas else None


def _initial(game: SymbolicGame, init: str) -> list[Vacuity]:
    false = game.bdd.false
    if game.env_init == false:
        return [Vacuity("env_init_empty", "env_init holds for no input inside the domains: "
                        "the spec is realizable for a trivial reason",
                        game.spec.source, _first(game, "env_init"))]
    if init == "all" and game.env_init & game.sys_init == false:
        return [Vacuity("no_initial_state", "no state satisfies both env_init and sys_init: "
                        "under --init all the spec is realizable for a trivial reason",
                        game.spec.source, _first(game, "sys_init"))]
    return []


def _deadlock(game: SymbolicGame) -> list[Vacuity]:
    """A reachable state with no legal input, if any (module docstring)."""
    manager = game.manager
    stuck = game.domain & ~manager.and_exists(game.bdd.true, game.env_trans, game.env_next)
    if stuck == game.bdd.false:
        return []
    moves = game.env_trans & game.sys_trans
    reached = frontier = game.env_init & game.sys_init
    while frontier != game.bdd.false and frontier & stuck == game.bdd.false:
        image = game.bdd.let(game.to_current,
                             manager.and_exists(frontier, moves, game.state_bits))
        frontier = image & ~reached
        reached = reached | frontier
    if frontier & stuck == game.bdd.false:
        return []
    state = describe_state(game, frontier & stuck)
    return [Vacuity("env_deadlock", f"the environment has no legal input in the reachable "
                    f"state {state}: a play that gets there is won by breaking the "
                    "environment's safety", game.spec.source, _first(game, "env_safety"))]


def describe_state(game: SymbolicGame, states) -> str:
    """One state of the non-empty set ``states``, as ``name=value`` pairs."""
    bits = game.bdd.pick(states, care_vars=game.state_bits)
    values = []
    for name, variable in game.spec.variables.items():
        if variable.is_bool:
            values.append(f"{name}={'TRUE' if bits[name] else 'FALSE'}")
        else:
            offset = sum(1 << i for i, b in enumerate(game.bits[name]) if bits[b])
            values.append(f"{name}={variable.lo + offset}")
    return ", ".join(values)


def _formulas(game: SymbolicGame) -> list[Vacuity]:
    """Assumptions that hold nowhere; guarantees that hold everywhere or nowhere."""
    bdd = game.bdd
    states = game.domain
    transitions = game.domain & game.env_next_domain & game.sys_next_domain
    found = []
    for index, (formula, phi) in enumerate(zip(game.spec.env_prog, game.env_prog)):
        if phi & transitions == bdd.false:
            found.append(Vacuity("assumption_false", "this assumption holds nowhere inside "
                                 "the domains: no play meets it, so the system wins every play",
                                 game.spec.source, formula.where, "env_prog", index))
    parts = {"sys_init": game.parts["sys_init"], "sys_safety": game.parts["sys_safety"],
             "sys_prog": game.sys_prog[:len(game.spec.sys_prog)]}
    for section in GUARANTEE_SECTIONS:
        inside = states if section == "sys_init" else transitions
        for index, (formula, part) in enumerate(zip(game.spec.section(section), parts[section])):
            if part & inside == bdd.false:
                found.append(Vacuity("guarantee_false", "this guarantee holds nowhere inside "
                                     "the domains: it cannot be met", game.spec.source,
                                     formula.where, section, index))
            elif inside & ~part == bdd.false and not _written_true(formula):
                found.append(Vacuity("guarantee_true", "this guarantee holds everywhere "
                                     "inside the domains: it constrains nothing",
                                     game.spec.source, formula.where, section, index))
    return found


def _written_true(formula) -> bool:
    return isinstance(formula.tree, Const) and formula.tree.value

