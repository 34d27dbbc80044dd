"""Symbolic verification of a strategy file or a controller circuit, never enumerated.

It shares no code with the solver: it uses the spec's encoding
(:mod:`gr1split.game.encode`, the spec and not the solver, and the manager of
:mod:`gr1split.game.bdd`), but nothing of ``fixpoints``, ``decompose`` or
``strategy``, and none of the writers' objects: it reads the file.

**A controller** (:class:`~gr1split.output.controller_file.Controller`, read by
:func:`~gr1split.output.controller_file.load_controller`) has bits of its own c and
two relations, ``initial(s, c)`` and ``step(s, c, x', y', c')``: at state s
with bits c, on input x', it answers y' and moves its bits to c'.

**The closed loop** of spec and controller moves from (s, c) to
(s', c') = ((x', y'), c') when ρe(s, x') ∧ step. The checks, in order (the
first one that fails is reported, with a run from an initial state):

1. *init*: every initial state played (θe holds) satisfies θs; with
   ``forall-exists`` every input allowed by θe has one; with ``all`` every
   state allowed by θe ∧ θs is one (a circuit, which picks its first output,
   is held to θs on the inputs that θs can answer at all);
2. *inputs*: every reachable (s, c) answers every legal input;
3. *safety*: every answer to a legal input, from a reachable (s, c), obeys ρs
   (which holds the outputs' domains);
4. *liveness*: no reachable (s, c) starts a fair run that misses a guarantee
   ψj from then on. Per j, with E_j the loop's edges on which ψj fails (every
   liveness formula is read on an edge: a state formula on its source), the
   states that start such a run are the Emerson-Lei fixpoint

       F_j = νZ. R ∧ ⋀i μY. Z ∧ (pre(E_j ∧ φi, Z) ∨ pre(E_j, Y))

   (pre(A, Q): the states with an A edge into Q; R the reachable states):
   from each state of F_j some E_j path inside F_j takes an edge where φi
   holds, for every i, and so on forever. F_j is empty for every j exactly
   when every fair run meets every guarantee infinitely often.

   All the F_j, and for each the m inner fixpoints, are computed at once:
   the indices i and j are bits of their own (``@assumption@..``,
   ``@guarantee@..``), Z is a set of pairs (state, j) and Y of triples
   (state, i, j), E_j ∧ φi is one relation over the edges and both indices,
   and ⋀i is ∀i. So the iterations number about the longest backward
   distance, not that times n·m; the inner μY grows by its last ring only.

   Before that, the *memory certificate* (``_certificate_plan``): when
   the controller names bits as its goal memory, and on the reachable loop
   the memory only ever moves from v to v⊕1 on an edge that meets ψv, and
   no fair run keeps the memory from some point on, every fair run meets
   every guarantee. That is one fixpoint over (state, memory), without the
   index j. It is tested, not trusted: when it does not hold, the F_j decide.

Reachability is kept in rings (the states first reached at each distance),
so a violation comes with a shortest run to it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import reduce

from gr1split.game.bdd import make_manager
from gr1split.game.encode import SymbolicGame
from gr1split.output.controller_file import Controller

# fan_out(task, items, names) -> [task(item) for item in items] (verify_symbolic)
FanOut = Callable[[Callable, list, list], list]
# The memory certificate hands its fixpoints to fan_out when the edges that
# keep the memory take this many BDD nodes (see _certificate_plan): at
# 40x40 (707,026 nodes; 430,737 cut to the reachable states) two workers
# took 2.8-3.0 s against 5.15 s on one core; 35x35 (610,461) gains too; at
# 30x30 (215,758) they gained nothing.
FAN_OUT_NODES = 300_000
# The search by memory value (_correct_by_memory_values) runs from this many
# BDD nodes of edges that keep the memory, on as many workers as the fan-out
# has: the whole check in-process, after loading, two workers against the
# rings and the certificate, medians of three: 24x24 (111,192 nodes) 1.12 s
# against 1.57 s, 30x30 (215,941) 1.31 s against 1.79 s; per-cell 20x20
# (73,391) 0.78 s against 0.69 s and 20x20 (44,036) 0.63 s against 0.64 s,
# where starting the workers costs what they save.
BY_VALUE_NODES = 100_000
# It takes a value's entry states one by one: past this many for one value
# it leaves the loop to the rings. (gr1split's decomposed strategies enter
# each value at one state, its goal.)
ENTRY_STATES = 16


@dataclass(frozen=True)
class SymbolicVerdict:
    """``ok``, or the check that ``failed``, the ``problem`` and the ``run`` to it."""

    ok: bool
    failed: str | None
    problem: str | None
    run: list[str]  # the states of the counterexample, from an initial one
    reachable: int  # (state, controller bits) pairs reachable
    by_memory: bool = False  # liveness shown by the memory certificate (module doc)


class _Violation(Exception):
    def __init__(self, failed: str, problem: str, bad):
        super().__init__(problem)
        self.failed, self.problem, self.bad = failed, problem, bad


class _ClosedLoop:
    """The closed loop of the module doc and its operators."""

    def __init__(self, controller: Controller):
        game = controller.game
        self.game, self.controller = game, controller
        self.bdd = game.bdd
        self.current = game.state_bits + controller.bits
        self.next = game.env_next + game.sys_next + [b + "'" for b in controller.bits]
        self.to_next = {**game.to_next, **{b: b + "'" for b in controller.bits}}
        self.to_current = {v: k for k, v in self.to_next.items()}
        self.moves = game.env_trans & controller.step
        # ∃y', c'. step: the (s, c, x') the controller answers; the moves that break ρs.
        self.answered = self.bdd.exist(game.sys_next + [b + "'" for b in controller.bits],
                                       controller.step)
        self.breaking = self.moves & ~game.sys_trans
        # With a goal memory m: the moves that keep it (m' = m) and those that change it.
        self.staying = self.changing = None
        if controller.memory:
            bdd = self.bdd
            kept = game.conjoin(bdd.apply("equiv", bdd.var(m), bdd.var(m + "'"))
                                for m in controller.memory)
            self.staying, self.changing = self.moves & kept, self.moves & ~kept

    def post(self, z, edges=None):
        """The (s', c') one move of the loop (one of ``edges``, if given) leads to from Z."""
        after = self.game.manager.and_exists(z, self.moves if edges is None else edges,
                                             self.current)
        return self.bdd.let(self.to_current, after)

    def pre(self, edges, z):
        """pre(edges, Z): the (s, c) with an edge of ``edges`` into Z."""
        return self.game.manager.and_exists(edges, self.bdd.let(self.to_next, z), self.next)

    def rings(self, start) -> tuple[list, object]:
        """The states first reached at distance 0, 1, 2, ... from ``start``, and their union."""
        rings, reached = [], self.bdd.false
        frontier = start
        while frontier != self.bdd.false:
            self.game.manager.watch()  # CUDD's reordering once the BDDs grow large
            rings.append(frontier)
            reached |= frontier
            frontier = self.post(frontier) & ~reached
        return rings, reached

    def show(self, assignment: dict) -> str:
        spec = self.game.spec
        parts = []
        for name, v in spec.variables.items():
            number = _number(self.game.bits[name], assignment)
            parts.append(f"{name}={'true' if number else 'false'}" if v.is_bool
                         else f"{name}={v.lo + number}")
        for name, bits in self.controller.shown:
            parts.append(f"{name}={_number(bits, assignment)}")
        return ", ".join(parts)

    def run_to(self, rings: list, bad) -> list[str]:
        """A shortest run from an initial state into ``bad`` (states over current bits)."""
        bdd = self.bdd
        k = next((i for i, ring in enumerate(rings) if ring & bad != bdd.false), None)
        if k is None:
            return []
        state = bdd.pick(rings[k] & bad, care_vars=self.current)
        run = [state]
        for ring in reversed(rings[:k]):
            before = ring & self.pre(self.moves, bdd.cube(run[-1]))
            run.append(bdd.pick(before, care_vars=self.current))
        return [self.show(a) for a in reversed(run)]


def verify_symbolic(controller: Controller, init: str = "forall-exists",
                    fan_out: FanOut | None = None) -> SymbolicVerdict:
    """The checks of the module doc on ``controller``'s closed loop with its spec.

    ``fan_out(task, items, names)``, when given, returns ``[task(item) for
    item in items]`` and may share the items among processes (the CLI maps
    them over a :class:`gr1split.run.tasks.TaskPool`); the memory certificate
    hands it its fixpoints, one per memory value, when they are large, and
    the checks of inputs and safety with them.
    """
    circuit = controller.chooses_output
    controller = _without_copies(controller)
    if circuit:  # the manager is full of the gates' BDDs
        controller = _moved_to_a_fresh_manager(controller)
    loop = _ClosedLoop(controller)
    game, bdd = loop.game, loop.bdd
    played = controller.initial & game.env_init
    if controller.chooses_output and init == "all":
        played &= bdd.exist(game.sys_bits, game.sys_init)
    rings = [played]
    try:
        _initial(loop, played, init)
        reachable = _correct_by_memory_values(loop, played, fan_out)
        if reachable is not None:
            return SymbolicVerdict(True, None, None, [], reachable, True)
        rings, reached = loop.rings(played)
        certified = _safety_and_liveness_by_memory(loop, reached, fan_out)
        if not certified:
            _liveness(loop, reached)
    except _Violation as v:
        return SymbolicVerdict(False, v.failed, v.problem, loop.run_to(rings, v.bad), 0)
    return SymbolicVerdict(True, None, None, [], int(bdd.count(reached, nvars=len(loop.current))),
                           certified)


def _without_copies(controller: Controller) -> Controller:
    """The controller without its copies of state bits, when they are copies.

    A copy bit (a circuit's latch named after a state bit) is a copy when
    equality with its bit is an inductive invariant of the closed loop:
    every initial (s, c) has it, and every move from a pair that has it
    leads to one that has it. The second part holds at once when every step
    sets each copy to its bit's next value (gr1split's circuits do: one
    conjunction with the step, whose result is false); otherwise it is
    checked on the loop's moves. Then every reachable pair is fixed by its
    other parts, and the loop over those (the copies replaced by their bits
    in the step) has the same runs: every check runs there, with half the
    variables of a circuit's loop. Returns the controller itself when there
    are no copies, or the equality is not inductive (then the copies are
    checked as the bits they are).
    """
    bdd = controller.game.bdd
    if not controller.copies:
        return controller
    same = same_next = bdd.true
    for copy, bit in controller.copies.items():
        same &= bdd.apply("equiv", bdd.var(copy), bdd.var(bit))
        same_next &= bdd.apply("equiv", bdd.var(copy + "'"), bdd.var(bit + "'"))
    step, false = controller.step, bdd.false
    if controller.initial & ~same != false:
        return controller
    if step & ~same_next != false:
        if same & controller.game.env_trans & step & ~same_next != false:
            return controller
    manager = controller.game.manager
    copies = list(controller.copies)
    return Controller(controller.game,
                      [b for b in controller.bits if b not in controller.copies],
                      manager.and_exists(controller.initial, same, copies),
                      manager.and_exists(step, same & same_next,
                                         copies + [c + "'" for c in copies]),
                      controller.chooses_output, controller.shown, controller.notes,
                      memory=controller.memory)


def _moved_to_a_fresh_manager(controller: Controller) -> Controller:
    """The controller in a new manager with the same variable order.

    Rebuilding a circuit gate by gate leaves CUDD's unique table and cache
    sized for every gate's BDD (40x40 gridworld: 4.8 million nodes at the
    peak, 1.2 million live once the step is built). The checks' fixpoints
    run faster in a manager that holds the loop alone: there the memory
    certificate took 10–11 s against 15–16 s, for 1.2 s of copying.
    """
    old = controller.game.bdd
    manager = make_manager(controller.game.manager.backend, reorder="never")
    manager.bdd.declare(*(old.var_at_level(level) for level in range(len(old.vars))))
    return replace(controller, game=SymbolicGame(controller.game.spec, manager),
                   initial=old.copy(controller.initial, manager.bdd),
                   step=old.copy(controller.step, manager.bdd))


def _initial(loop: _ClosedLoop, played, init: str) -> None:
    game, bdd = loop.game, loop.bdd
    wrong = played & ~game.sys_init
    if wrong != bdd.false:
        raise _Violation("init", "an initial state violates sys_init (or a domain)", wrong)
    own = loop.controller.bits
    if init == "all" and not loop.controller.chooses_output:
        missing = game.env_init & game.sys_init & ~bdd.exist(own, played)
        what = "a state allowed by env_init and sys_init is no initial state (--init all)"
        care = game.state_bits
    else:
        inputs = game.env_init
        if init == "all":  # a circuit: the inputs θs can answer at all
            inputs &= bdd.exist(game.sys_bits, game.sys_init)
        missing = inputs & ~bdd.exist(game.sys_bits + own, played)
        what = "an initial input allowed by env_init has no initial state"
        care = game.env_bits
    if missing != bdd.false:
        example = bdd.pick(missing, care_vars=care)
        shown = ", ".join(f"{k}={int(v)}" for k, v in sorted(example.items()))
        raise _Violation("init", f"{what}: bits {shown}", bdd.false)


def _inputs_and_safety(loop: _ClosedLoop, reached) -> None:
    """Checks 2 and 3 of the module doc: raise the first one's violation, if any."""
    unanswered = _unanswered(loop, reached)
    if unanswered != loop.bdd.false:
        raise _Violation("inputs", "a reachable state does not answer a legal input",
                         loop.bdd.exist(loop.game.env_next, unanswered))
    unsafe = _unsafe(loop, reached)
    if unsafe != loop.bdd.false:
        raise _Violation("safety", "an answer to a legal input violates sys_safety "
                         "(or an output's domain)", loop.bdd.exist(loop.next, unsafe))


def _safe(loop: _ClosedLoop, reached) -> bool:
    """Whether checks 2 and 3 hold (one bit, as a forked worker answers)."""
    bdd = loop.bdd
    return _unanswered(loop, reached) == bdd.false and _unsafe(loop, reached) == bdd.false


def _unanswered(loop: _ClosedLoop, reached):
    """The (s, c, x') of a reachable (s, c) and a legal input x' it does not answer."""
    return reached & loop.game.env_trans & ~loop.answered


def _unsafe(loop: _ClosedLoop, reached):
    """The moves from a reachable (s, c) that break ρs.

    The moves that break ρs first, then the reachable ones among them: few
    moves break it, and the reachable moves are the whole loop (40x40
    gridworld, separate processes: 0.18–0.20 s against 0.65–0.91 s for the
    file, 0.59–0.62 s against 0.83–1.57 s for the circuit).
    """
    return reached & loop.breaking


def _index_bits(manager, prefix: str, count: int) -> tuple[list[str], list]:
    """Bits for an index 0 .. count-1 and the cube of each value.

    The bits go above the state bits: a set over states and indices is then
    one BDD per index value under a few decision nodes, and each image step
    works on those one by one (24x24 gridworld, 6 goals: the liveness check
    took 20 s with the index bits at the bottom, 4.8 s at the top).
    """
    bdd = manager.bdd
    names = [f"{prefix}{k}" for k in range((count - 1).bit_length())]
    manager.declare_on_top([name for name in names if name not in bdd.vars])
    return names, [_value_cube(bdd, names, value) for value in range(count)]


def _value_cube(bdd, names: list[str], value: int):
    """The cube that says the bits ``names`` (least significant first) hold ``value``."""
    cube = bdd.true
    for k, name in enumerate(names):
        cube &= bdd.var(name) if value >> k & 1 else ~bdd.var(name)
    return cube


def _fair_states(loop: _ClosedLoop, edges, z):
    """νZ. z ∧ ⋀i μY. Z ∧ (pre(edges ∧ φi, Z) ∨ pre(edges, Y)), the index i as bits.

    The states (with whatever other indices ``edges`` and ``z`` carry) that
    start a run on ``edges`` inside the result meeting every assumption φi
    infinitely often. ``z`` ⊆ R, and ``edges`` matters from R only.
    """
    game, bdd = loop.game, loop.bdd
    false = bdd.false
    i_bits, i_cubes = _index_bits(game.manager, "@assumption@", len(game.env_prog))
    any_i = reduce(lambda a, b: a | b, i_cubes, false)
    phi = reduce(lambda a, b: a | b, (c & f for c, f in zip(i_cubes, game.env_prog)), false)
    fair_step = edges & phi  # edges ∧ φi, over the edges, i and the other indices
    while True:
        y = frontier = z & any_i & loop.pre(fair_step, z)
        while frontier != false:
            game.manager.watch()
            frontier = z & loop.pre(edges, frontier) & ~y
            y |= frontier
        new = z & bdd.forall(i_bits, ~any_i | y)
        if new == z:
            return z
        z = new


def _liveness(loop: _ClosedLoop, reached) -> None:
    """Check 4: the F_j of the module doc, all j and all i at once."""
    game, bdd = loop.game, loop.bdd
    false = bdd.false
    j_bits, j_cubes = _index_bits(game.manager, "@guarantee@", len(game.sys_prog))
    psi = reduce(lambda a, b: a | b, (c & f for c, f in zip(j_cubes, game.sys_prog)), false)
    # E_j, over the edges and j. Every pre is cut to Z ⊆ R at once, so the
    # edges matter from reachable sources only: restricted to those, the
    # relation is smaller (40x40 gridworld: 717,000 nodes to 435,000).
    missing_goal = game.manager.restrict(loop.moves & ~psi, reached)
    z = _fair_states(loop, missing_goal, reached & reduce(lambda a, b: a | b, j_cubes, false))
    if z != false:
        example = bdd.pick(z, care_vars=j_bits)
        j = _number(j_bits, example)
        formula = game.spec.sys_prog[j].text if game.spec.sys_prog else "TRUE"
        raise _Violation(
            "liveness",
            f"a reachable state starts a run that keeps every assumption but never "
            f"again meets guarantee {j + 1} ({formula})", bdd.let(example, z))


def _safety_and_liveness_by_memory(loop: _ClosedLoop, reached,
                                   fan_out: FanOut | None = None) -> bool:
    """Checks 2 and 3 (raising their violation), then whether the memory certificate holds.

    The certificate's fixpoints and the checks of inputs and safety are
    independent, so they go to ``fan_out`` together, the checks first (40x40
    gridworld, two workers: the checks took 1.1–1.2 s alone, and the two
    steps 5.4–6.2 s one after the other against 4.8–5.4 s together, three
    rounds alternating). A failed check is computed again here for its
    violation, and reported before anything of check 4.
    """
    plan = _certificate_plan(loop, reached)
    if plan is None:
        _inputs_and_safety(loop, reached)
        return False
    no_fair_stay, values, size = plan
    checks = ["safety"] + values

    def task(item) -> bool:
        return _safe(loop, reached) if item == "safety" else no_fair_stay(item)

    run = fan_out if fan_out is not None and size >= FAN_OUT_NODES else _here
    answers = run(task, checks, ["inputs and safety"] + [f"memory value {v}" for v in values])
    if not answers[0]:
        _inputs_and_safety(loop, reached)
        raise AssertionError("inputs and safety failed in a worker and held here")
    return all(answers[1:])


def _certificate_plan(loop: _ClosedLoop, reached):
    """The memory certificate's advance and witness conditions, and its fixpoints to run.

    None when the controller has no goal memory or a condition fails, else
    (``no_fair_stay(v)``, the memory values v to ask it of, largest first,
    the size in BDD nodes of the edges that keep the memory).

    Let m be the bits said to hold the goal memory and K + 1 the number of
    its values, K the largest one on a reachable state. Three conditions on
    the reachable loop prove liveness:

    - *advance*: every edge that changes m moves it from some v to v⊕1
      (v + 1 mod K + 1);
    - *witness*: each guarantee ψj is witnessed by some v: every edge that
      moves m on from v meets ψj, on the edge or, ψj a state formula, on
      the state it reaches (so on the edge that leaves it). A v that no
      reachable edge moves on from witnesses every ψj;
    - *no fair stay*: ``_fair_states`` on the edges that keep m is empty.
      Those edges keep m, so the fixpoint splits into one per value v, on
      the states and edges with m = v; each is computed alone (largest
      first, through ``fan_out`` when the edges are large: see
      :func:`verify_symbolic`), and all must be empty.

    Then a fair run changes m infinitely often, so m runs through every value
    forever, leaving each v on an edge that witnesses its guarantees: every ψj
    is met infinitely often (a v never left would end every fair run that
    reaches it, so no fair run does). This is one fixpoint over (state, m);
    check 4 proper carries the index j as well, about n times the work. When
    a condition fails or there is no memory, check 4 proper decides (a wrong
    strategy, or one whose memory means something else, is judged by it).
    """
    game, bdd = loop.game, loop.bdd
    memory = loop.controller.memory
    if not memory or reached == bdd.false:
        return None

    count = 1 + next(v for v in reversed(range(1 << len(memory)))
                     if reached & _value_cube(bdd, memory, v) != bdd.false)
    # The moves that change the memory first, then the reachable ones (40x40
    # gridworld: under 0.01 s against 0.7-1.1 s the other way round).
    changes = reached & loop.changing
    witnesses = _witnesses(game)
    unwitnessed = set(range(len(witnesses)))
    for value in range(count):
        leaving = changes & _value_cube(bdd, memory, value)
        if not _advances(loop, leaving, value, count):
            return None
        unwitnessed -= _witnessed(loop, leaving, witnesses, unwitnessed)
    if unwitnessed:
        return None
    staying = loop.staying
    _index_bits(game.manager, "@assumption@", len(game.env_prog))  # declared before any fork
    cubes = [_value_cube(bdd, memory, value) for value in range(count)]
    reached_with = [reached & cube for cube in cubes]  # per value, its reachable states
    sizes = [bdd.count(states, nvars=len(loop.current)) for states in reached_with]
    values = sorted((v for v in range(count) if sizes[v] > 0), key=lambda v: -sizes[v])

    def no_fair_stay(value: int) -> bool:
        # The edges matter from the reachable states only: cut to those (CUDD's
        # restrict), value by value, where the fixpoint runs (40x40 gridworld,
        # two workers: a verification after loading 13.6-14.4 s against
        # 15.6-16.4 s with the edges of all values cut at once beforehand).
        edges = game.manager.restrict(staying & cubes[value], reached_with[value])
        return _fair_states(loop, edges, reached_with[value]) == bdd.false

    return no_fair_stay, values, len(staying)


def _witnesses(game: SymbolicGame) -> list:
    """Each ψj read on an edge: a transition formula as it is, a state formula at either end."""
    return [goal if game.uses_next(goal) else goal | game.prime(goal) for goal in game.sys_prog]


def _advances(loop: _ClosedLoop, leaving, value: int, count: int) -> bool:
    """The certificate's advance condition on the edges ``leaving`` memory ``value``:
    each moves it to value ⊕ 1 (mod ``count``)."""
    memory_next = [m + "'" for m in loop.controller.memory]
    return leaving & ~_value_cube(loop.bdd, memory_next, (value + 1) % count) == loop.bdd.false


def _witnessed(loop: _ClosedLoop, leaving, witnesses: list, among) -> set[int]:
    """The guarantees j of ``among`` that every edge of ``leaving`` meets (``witnesses[j]``)."""
    return {j for j in among if leaving & ~witnesses[j] == loop.bdd.false}


def _correct_by_memory_values(loop: _ClosedLoop, played, fan_out: FanOut | None) -> int | None:
    """The reachable (s, c) pairs' number when the loop, searched value by value, is correct.

    None when it cannot tell; then the caller searches the loop as one, in
    rings, and checks it as before (a violation needs a shortest run
    anyway). It runs only on a controller with a goal memory m whose edges
    that keep m take :data:`BY_VALUE_NODES` nodes, given a fan-out; and not
    for a circuit,
    whose functions are free where the strategy has no move (gr1split's own
    are restricted to its domain), so that memory changes from unreachable
    states enter values anywhere (the 40x40 controller: a million entry
    states for six of its ten values).

    Every run enters each memory value v it visits either at its start
    (the played states with m = v) or on an edge that changes m, at one of
    the states E_v that such edges lead to, from any state. So, with
    ``post_v`` the image under the edges that keep m = v, the sets

        R̂_v = μS. (played ∧ m = v) ∨ E_v ∨ post_v(S)

    hold every reachable pair, and each is searched alone, in its own task,
    from its *blocks*: the played states with m = v, then each state of E_v
    on its own (at most :data:`ENTRY_STATES` of them; a block's part is what
    its closure adds to those before it, maybe nothing). A block is *live*
    when it is a played one or an edge that changes m leads into it from a
    live block's part; a live block's part is reachable. When every block
    with a part is live, R̂ = ⋃ R̂_v is exactly the reachable set R (an entry
    that only unreachable states lead to makes R̂ larger: then this cannot
    tell), and the checks split by value: inputs and safety hold state by
    state; the certificate's advance and witness conditions
    (``_certificate_plan``) are conditions on each value's leaving edges, and
    its fixpoint is one per value already. Each task answers whether its
    checks hold, its count, the blocks each of its parts enters, and the
    guarantees its leaving edges witness; the count is returned only when
    every task's checks hold, every block with a part is live and every
    guarantee is witnessed.
    """
    game, bdd = loop.game, loop.bdd
    memory = loop.controller.memory
    if not memory or fan_out is None or loop.controller.chooses_output:
        return None
    false = bdd.false
    staying, changing = loop.staying, loop.changing
    if len(staying) < BY_VALUE_NODES:
        return None
    entered = bdd.let(loop.to_current, bdd.exist(loop.current, changing))
    cubes = [_value_cube(bdd, memory, v) for v in range(1 << len(memory))]
    blocks: list[tuple[int, object]] = []  # (memory value, states), the played ones first
    for v, cube in enumerate(cubes):
        if played & cube != false:
            blocks.append((v, played & cube))
    initial_blocks = len(blocks)
    entry_points: dict[int, list[dict]] = {}  # per value, its entry states as assignments
    for v, cube in enumerate(cubes):
        states = entered & cube
        if bdd.count(states, nvars=len(loop.current)) > ENTRY_STATES:
            return None
        entry_points[v] = list(bdd.pick_iter(states, care_vars=loop.current))
        blocks += [(v, bdd.cube(a)) for a in entry_points[v]]
    if not blocks:
        return None
    count = 1 + max(v for v, _ in blocks)
    values = _longest_first(loop, {v for v, _ in blocks[:initial_blocks]},
                            {v for v, _ in blocks}, entry_points, count)
    witnesses = _witnesses(game)
    _index_bits(game.manager, "@assumption@", len(game.env_prog))  # declared before any fork

    def task(value: int):
        """(checks hold, |R̂_v|, the blocks each part of v enters, the ψj witnessed)."""
        edges = staying & cubes[value]
        reached = false
        entering = {}
        for k, (v, states) in enumerate(blocks):
            if v != value:
                continue
            part = frontier = states & ~reached
            if part == false:  # inside the parts before it: it adds nothing
                continue
            while frontier != false:
                reached |= frontier
                frontier = loop.post(frontier, edges) & ~reached
                part |= frontier
            arrivals = loop.post(part, changing)
            entering[k] = [j for j, (_, entry) in enumerate(blocks)
                           if j >= initial_blocks and arrivals & entry != false]
        leaving = reached & changing
        holds = (_safe(loop, reached) and _advances(loop, leaving, value, count)
                 and _fair_states(loop, game.manager.restrict(edges, reached), reached) == false)
        witnessed = _witnessed(loop, leaving, witnesses, range(len(witnesses)))
        return holds, int(bdd.count(reached, nvars=len(loop.current))), entering, witnessed

    answers = fan_out(task, values, [f"the states with memory {v}" for v in values])
    if not all(holds for holds, _, _, _ in answers):
        return None
    # Per block with a part of its own, the blocks its part enters.
    entering = {k: into for _, _, by_block, _ in answers for k, into in by_block.items()}
    live, news = set(range(initial_blocks)), list(range(initial_blocks))
    while news:
        news = [j for k in news for j in entering.get(k, ()) if j not in live]
        live.update(news)
    witnessed = set().union(*(w for _, _, _, w in answers))
    if not live.issuperset(entering) or (len(values) == count
                                         and len(witnessed) < len(witnesses)):
        return None
    return sum(n for _, n, _, _ in answers)


def _longest_first(loop: _ClosedLoop, played: set[int], values: set[int],
                   entry_points: dict[int, list[dict]], count: int) -> list[int]:
    """The memory values, by the estimated cost of their search, largest first.

    The values played at the start first (their initial states are many),
    then by the longest walk of the system's variables from an entry of the
    value to an entry of the next one (the L1 distance of their values),
    which its runs make before they move on. The 40x40 gridworld's ten
    searches took 0.23-3.64 s; in value order the two workers ended 1.7 s
    apart, in this order 0.2 s.
    """
    game = loop.game

    def system_values(a: dict) -> list[int]:
        return [_number(game.bits[name], a) for name in game.spec.sys_vars]

    def walk(v: int) -> int:
        ends = [system_values(a) for a in entry_points.get((v + 1) % count, [])]
        return max((sum(abs(x - y) for x, y in zip(system_values(a), end))
                    for a in entry_points.get(v, []) for end in ends), default=0)

    return sorted(values, key=lambda v: (v not in played, -walk(v), v))


def _number(bits: list[str], assignment: dict) -> int:
    """The number that ``bits`` (least significant first) spell in ``assignment``."""
    return sum(1 << i for i, b in enumerate(bits) if assignment[b])


def _here(task: Callable, items: list, names: list) -> list:
    """The fan-out of :func:`verify_symbolic` that runs everything in this process."""
    return [task(item) for item in items]
