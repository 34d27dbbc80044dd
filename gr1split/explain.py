"""Why a spec is unrealizable: the counter-strategy and the explanation (DESIGN section 9).

:func:`counter_strategy` computes the environment's winning region (stopping
at the first ring that wins the initial condition) and enumerates its
counter-strategy automaton. :func:`explain` builds the account that
``gr1split check --explain`` prints: for a decomposed spec, the first link of
the goal chain that fails (or that the initial condition lies outside W); for
every spec, the initial input the environment plays and, per initial system
value, the guarantee it keeps false forever while meeting its assumptions;
and, when the environment can force a state where the system has no legal
move, the shortest such forced run. Formulas are named by file:line.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from gr1split.game.counter import (
    CounterStrategy,
    env_bits_msb_first,
    env_winning,
    env_wins_initially,
    epre_inputs,
    forced_deadlock,
    guarantee_order,
    keep_false,
    least_input,
)
from gr1split.game.decompose import GameSpec, detect, play
from gr1split.game.encode import SymbolicGame, encode_spec
from gr1split.game.strategy import least_output
from gr1split.lang.formula import Formula
from gr1split.lang.spec import Spec
from gr1split.output.automaton import StateCodec
from gr1split.output.counter_automaton import CounterAutomaton, enumerate_counter, input_values
from gr1split.output.strategy_file import show_state
from gr1split.solve import INIT_MODES, CheckResult, Options, guarded_run


@dataclass
class CounterResult:
    """A verdict and, when unrealizable, the environment's counter-strategy."""

    realizable: bool
    automaton: CounterAutomaton | None
    encode_seconds: float
    solve_seconds: float  # the ¬W fixpoint
    enumerate_seconds: float
    rings: int  # rings of Z computed
    backend: str
    notes: list[str] = field(default_factory=list)


def counter_strategy(spec: Spec, **options) -> CounterResult:
    """The environment's counter-strategy for ``spec`` (None when realizable).

    Keyword options are the fields of :class:`gr1split.solve.Options`; the
    counter-strategy uses ``init``, ``bdd``, ``reorder``, ``max_memory``,
    ``timeout`` and ``progress`` (it plays no decomposed games, so the
    automaton is the same for any ``jobs``).
    """
    settings = Options(**options)
    _check_init(settings.init)
    with guarded_run(settings):
        started = time.perf_counter()
        game = _encode(spec, settings)
        encoded = time.perf_counter()
        win, strategy = _env_win(game, settings)
        solved = time.perf_counter()
        notes = _notes(game)
        if strategy is None:
            return CounterResult(True, None, encoded - started, solved - encoded, 0.0,
                                 len(win.rings.z) - 1, game.manager.backend, notes)
        automaton = enumerate_counter(strategy, settings.init)
        return CounterResult(False, automaton, encoded - started, solved - encoded,
                             time.perf_counter() - solved, len(win.rings.z) - 1,
                             game.manager.backend, notes)


def _check_init(init: str) -> None:
    if init not in INIT_MODES:
        raise ValueError(f"unknown init mode {init!r}; expected one of {INIT_MODES}")


def _encode(spec: Spec, settings: Options) -> SymbolicGame:
    return encode_spec(spec, bdd=settings.bdd, reorder=settings.reorder,
                       max_memory=settings.max_memory)


def _notes(game: SymbolicGame) -> list[str]:
    if game.manager.fell_back:
        return ["dd.cudd is not available: using the slower dd.autoref backend"]
    return []


def _env_win(game: SymbolicGame, settings: Options):
    """The ¬W rings up to the first that wins the initial condition, and the strategy."""
    progress = settings.progress

    def on_ring(ring: int) -> None:
        if progress is not None:
            progress.game("counter-strategy", "Z ring", ring, game.manager.recent_node_count())

    win = env_winning(game, stop=lambda z: env_wins_initially(game, z, settings.init),
                      on_ring=on_ring, order=guarantee_order(game))
    if not env_wins_initially(game, win.region, settings.init):
        return win, None
    return win, CounterStrategy(game, win)


# ------------------------------------------------------------ the explanation


@dataclass
class Explanation:
    """The account of an unrealizable spec: ``lines`` for stderr, ``data`` for JSON."""

    lines: list[str]
    data: dict


def explain(spec: Spec, result: CheckResult, **options) -> Explanation:
    """Why ``spec`` is unrealizable, after ``result`` (its check) said so.

    The answer depends on the spec and the init mode only (never on how many
    workers played the games): a failing chain link is the first one in goal
    order, replaying in-process the games the check cancelled.
    """
    settings = Options(**options)
    _check_init(settings.init)
    with guarded_run(settings):
        game = _encode(spec, settings)
        codec = StateCodec(game)
        env_names, names = list(spec.env_vars), list(spec.variables)
        lines: list[str] = []
        data: dict = {"init": settings.init}
        if result.method == "decompose":
            data["chain"] = _chain(game, result, settings.init, codec, lines)
        win, strategy = _env_win(game, settings)
        if strategy is None:  # cannot happen after an unrealizable check
            raise RuntimeError("the environment does not win the initial condition")
        x0 = strategy.initial_input(settings.init)
        x0_values = input_values(game, codec, x0)
        data["initial_input"] = dict(zip(env_names, x0_values))
        starts = _states(game, codec, strategy.initial_states(settings.init, x0))
        data["initial_states"] = [dict(zip(names, s)) for s in starts]
        shown_input = show_state(env_names, x0_values)
        if not starts:
            lines.append(f"no initial system value satisfies sys_init for the initial input "
                         f"{shown_input}: the spec is lost at the start")
        deadlock = _deadlock_run(game, codec, settings.init)
        data["deadlock"] = deadlock
        alone = _kept_alone(game, win)
        somewhere = [j for j in win.rings.order if alone[j] != game.bdd.false]
        kept = []
        for state in starts:
            holds = _holds(game, codec.assignment(state))
            # The guarantee kept false from the start on; else the one (or those) the
            # environment forces the play to keep false from some point on.
            from_start = [j for j in win.rings.order if holds(alone[j])]
            chosen = from_start[:1] or (somewhere if len(somewhere) == 1 else [])
            entry = {"state": dict(zip(names, state)),
                     "guarantee": _element(spec, "sys_prog", chosen[0]) if chosen else None}
            if not chosen:
                entry["one_of"] = [_element(spec, "sys_prog", j) for j in somewhere]
            kept.append(entry)
        data["kept_false"] = kept
        if deadlock is None and kept:
            lines.append(_kept_text(spec, shown_input, starts, kept, names))
        if deadlock is not None:
            lines.append(_deadlock_text(deadlock, env_names, names))
        return Explanation(lines, data)


def _holds(game: SymbolicGame, assignment: dict):
    return lambda u: game.bdd.let(assignment, u) == game.bdd.true


def _states(game: SymbolicGame, codec: StateCodec, u) -> list[tuple]:
    return sorted(codec.values(a, False) for a in game.bdd.pick_iter(u, care_vars=game.state_bits))


def _element(spec: Spec, section: str, index: int) -> dict:
    """A formula of a section as the JSON names it (TRUE when the section is empty)."""
    formulas: list[Formula] = spec.section(section)
    if not formulas:
        return {"section": section, "index": 0, "line": None, "formula": "TRUE"}
    f = formulas[index]
    return {"section": section, "index": index, "line": f.where.line, "formula": f.text}


def _named(spec: Spec, element: dict) -> str:
    """``guarantee 2 (spec.yaml:14: "x & y")``."""
    if element["line"] is None:
        return f"the {element['section']} formula TRUE ({element['section']} is empty)"
    number = element["index"] + 1
    word = "guarantee" if element["section"] == "sys_prog" else "assumption"
    return f"{word} {number} ({spec.source}:{element['line']}: \"{element['formula']}\")"


def _kept_alone(game: SymbolicGame, win) -> list:
    """Per guarantee j, where the environment keeps ψj false forever while meeting its
    assumptions: ``νY. AND_i μX. epre(¬ψj ∧ (φi ∨ X') ∧ Y')``, ring 1 of ¬W, completed
    for the guarantees the early exit skipped."""
    stuck_answers = ~game.sys_trans
    ring = win.rings.y[1] if len(win.rings.y) > 1 else [None] * len(game.sys_prog)
    return [y if y is not None else keep_false(game, goal, game.bdd.false, stuck_answers)[0]
            for goal, y in zip(game.sys_prog, ring)]


def _kept_text(spec: Spec, shown_input: str, starts: list, kept: list, names) -> str:
    assumptions = "while meeting every assumption" if spec.env_prog else (
        "(env_prog is empty: every play meets the assumptions)")
    chosen = {k["guarantee"]["index"] if k["guarantee"] else None for k in kept}
    if len(chosen) == 1 and None not in chosen:
        which = _named(spec, kept[0]["guarantee"])
        return (f"from the initial input {shown_input}, the environment keeps {which} false "
                f"from some point on, forever, {assumptions}, whatever the system does")
    shown = [f"{show_state(names, state)}: " + (
        f"guarantee {k['guarantee']['index'] + 1}" if k["guarantee"] else
        "one of guarantees " + ", ".join(str(g["index"] + 1) for g in k["one_of"]) +
        " as the play goes") for state, k in zip(starts[:5], kept[:5])]
    more = f"; and {len(kept) - 5} more" if len(kept) > 5 else ""
    named = {}
    for k in kept:
        for g in [k["guarantee"]] if k["guarantee"] else k["one_of"]:
            named.setdefault(g["index"], _named(spec, g))
    return (f"from the initial input {shown_input}, the environment keeps a guarantee false "
            f"from some point on, forever, {assumptions}, which one depending on the system's "
            "values "
            f"({'; '.join(shown)}{more}); the guarantees: "
            + ", ".join(named[g] for g in sorted(named)))


def _chain(game: SymbolicGame, result: CheckResult, init: str, codec: StateCodec,
           lines: list[str]) -> dict:
    """The first failing chain link in goal order, or the initial condition outside W."""
    spec = game.spec
    decomposition = detect(game)
    states = decomposition.states
    firsts = [g.index for g in decomposition.goals if g.same_as is None]
    decided = {}
    for entry in result.games:
        if entry["game"].startswith("chain ") and not entry["cancelled"]:
            decided[int(entry["game"].split()[1]) - 1] = entry["won"]
    failing = None
    for target in range(len(states)):
        won = decided.get(target)
        if won is None:
            won = play(game, states, GameSpec(target, init)).won
        if not won:
            failing = target
            break
    if failing is None:
        lines.append("the goal chain holds, but the initial condition lies outside "
                     f"W = A({{s1}}), the states from which the system forces a visit to goal "
                     f"1's state ({_named(spec, _element(spec, 'sys_prog', firsts[0]))})")
        return {"holds": True, "initial_outside_w": True}
    start = (failing - 1) % len(states)

    def goal(k: int) -> dict:
        element = _element(spec, "sys_prog", firsts[k])
        value = codec.values(game.bdd.pick(states[k], care_vars=game.state_bits), False)
        return {**element, "state": dict(zip(spec.variables, value))}

    link = {"from": goal(start), "to": goal(failing)}
    lines.append(f"the goal chain fails at the link {start + 1} -> {failing + 1}: the system at "
                 f"the state of {_named(spec, link['from'])} cannot force a visit to the "
                 f"state of {_named(spec, link['to'])}; so W is the blocking set, and the "
                 "initial condition lies outside it")
    return {"holds": False, "link": link}


def _deadlock_run(game: SymbolicGame, codec: StateCodec, init: str) -> dict | None:
    """The shortest run the environment forces into a stuck system, or None.

    The environment picks the initial input (and, with ``all``, the initial
    state) of least rank in ``μX. epre(X')``; the system the initial value
    and answers of greatest rank (it delays as long as it can), least in
    value order among them; the environment each time the least input into
    the rings below. The run has exactly ``rank`` steps.
    """
    bdd = game.bdd
    rings = forced_deadlock(game)
    region = rings[-1]
    if not env_wins_initially(game, region, init) or env_wins_initially(game, bdd.false, init):
        return None  # no forced deadlock, or lost before any move (no initial output)
    names, env_names = list(game.spec.variables), list(game.spec.env_vars)
    # The least ring the environment can start in.
    first = next(q for q in range(1, len(rings)) if env_wins_initially(game, rings[q], init))
    if init == "all":
        start_set = least_output(game, game.env_init & game.sys_init & rings[first],
                                 env_bits_msb_first(game, False) + game.sys_bits_msb_first)
    else:
        every = game.manager.or_forall(~game.sys_init, rings[first], game.sys_bits)
        x0 = least_output(game, game.env_init & every, env_bits_msb_first(game, False))
        start_set = _worst(game, game.sys_init & x0, rings, first, game.sys_bits_msb_first)
    state = _states(game, codec, start_set)[0]
    run = []
    stuck_answers = ~game.sys_trans
    for q in range(first, 0, -1):
        current = codec.assignment(state)
        into = epre_inputs(game, game.prime(rings[q - 1]), stuck_answers)
        move = bdd.let(current, least_input(game, into))
        picked = bdd.pick(move, care_vars=game.env_next + game.sys_next)
        x = codec.values(picked, True)[: len(env_names)]
        run.append({"state": dict(zip(names, state)), "input": dict(zip(env_names, x))})
        if q == 1:
            break
        answers = bdd.let(current, game.sys_trans) & bdd.cube(
            {b: picked[b] for b in game.env_next})
        worst = _worst(game, bdd.let(game.to_current, answers), rings, q - 1,
                       game.sys_bits_msb_first)
        state = _states(game, codec, worst)[0]
    return {"steps": len(run), "run": run}


def _worst(game: SymbolicGame, choices, rings: list, top: int, bits: list[str]):
    """Among ``choices`` (states), those of the greatest ring <= top, the least by ``bits``."""
    for q in range(top, 0, -1):
        fresh = choices & rings[q] & ~rings[q - 1]
        if fresh != game.bdd.false:
            return least_output(game, fresh, bits)
    raise AssertionError("a forced successor outside the deadlock attractor")


def _deadlock_text(deadlock: dict, env_names: list[str], names: list[str]) -> str:
    steps = []
    for step in deadlock["run"]:
        state = show_state(names, step["state"].values())
        played = show_state(env_names, step["input"].values(), "'")
        steps.append(f"({state}) --[{played}]-->")
    return (f"safety failure: the environment forces, in {deadlock['steps']} step(s) whatever "
            f"the system answers, a state where the system has no legal move (sys_safety and "
            f"the output domains rule out every answer): {' '.join(steps)} stuck")


__all__ = ["CounterResult", "Explanation", "counter_strategy", "explain"]
