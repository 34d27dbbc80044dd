"""The edges of a strategy's reachable automaton, found in bulk.

An edge table answers, for every state of a set S, the states a move
relation M(s, x', y') leads to from it: it reads every path of
``S(s) ∧ M(s, x', y')`` once, as integers whose bits are the state's current
and next bits (:class:`StateMasks`), and files each edge under its source.
Reading a path costs a few integer operations per BDD node on it, shared
between paths through the same node; one cofactor and one path walk per
state (the way before) cost about three times as much in Python.

The sets S come from forward fixpoints over the strategy, with
post_M(S)(s') = ∃s. S(s) ∧ M(s, x', y') (x'y' renamed to s'):

- :func:`reached_by_memory`, for any plan of moves with memory: per memory
  value m, the states reached with memory m, where a successor equal to goal
  state g_m arrives with memory m⊕1 (the decomposed plan's rule, applied
  once, as the enumeration does);
- :func:`mode_edges`, for one memory value of the decomposed plan, played
  wherever its game is played (a worker, in parallel with the others):
  S = μS. E ∪ (post_M(S) ∖ {g}), from its entry states E, never leaving
  through its goal g.
"""

from __future__ import annotations

from gr1split.game.encode import SymbolicGame

EdgeTable = dict[int, list[int]]  # source mask: next-state masks, in value order

# A path reader's node keeps its assignments as a list up to this many (see
# _PathReader).
LIST_LIMIT = 16


class StateMasks:
    """States as integers whose order is the value order of the state tuples.

    The first variable's most significant bit is the mask's highest bit, the
    last variable's least significant bit is bit 0 (a variable holds its
    value minus its lower bound), so sorting masks sorts states as
    :class:`~gr1split.output.automaton.Automaton` lists them. For a state
    bit with flag f, its next copy has flag f << width.
    """

    def __init__(self, game: SymbolicGame):
        self.bdd = game.bdd
        variables = list(game.spec.variables.values())
        self.flag: dict[str, int] = {}
        shifts = {}
        width = 0
        for position in reversed(range(len(variables))):
            shifts[position] = width
            for i, name in enumerate(game.bits[variables[position].name]):
                self.flag[name] = 1 << (width + i)
            width += len(game.bits[variables[position].name])
        # Per variable, in tuple order: its bits' place in a mask (a shift and
        # the field's mask), its lower bound, whether it is a Boolean.
        self._fields = [
            (shifts[p], (1 << len(game.bits[v.name])) - 1, v.lo or 0, v.is_bool)
            for p, v in enumerate(variables)
        ]
        self.names = list(self.flag)
        self.width = width
        self.flag.update({name + "'": flag << self.width for name, flag in list(self.flag.items())})
        self.current_part = (1 << self.width) - 1
        self._states: dict[int, tuple] = {}

    def mask(self, values: tuple) -> int:
        """The mask of a state given as a value tuple."""
        mask = 0
        for value, (shift, _, low, _) in zip(values, self._fields):
            mask |= (int(value) - low) << shift
        return mask

    def state(self, mask: int) -> tuple:
        """The value tuple of a state mask (Booleans as bool)."""
        known = self._states.get(mask)
        if known is not None:
            return known
        state = self._states[mask] = tuple(
            mask >> shift & 1 == 1 if boolean else low + (mask >> shift & field)
            for shift, field, low, boolean in self._fields
        )
        return state

    def cube(self, mask: int):
        """The BDD of the one state ``mask``."""
        return self.bdd.cube({name: bool(mask & self.flag[name]) for name in self.names})


def post(game: SymbolicGame, states, relation):
    """post_M(S): the states one move of ``relation`` leads to from ``states``."""
    image = game.manager.and_exists(states, relation, game.state_bits)
    return game.bdd.let(game.to_current, image)


def reached_by_memory(game: SymbolicGame, moves: list, masks: StateMasks, initial: list[int],
                      goal_masks: list[int] | None) -> list:
    """Per memory m, the states reached with memory m (module docstring).

    ``moves`` holds per memory its (relation, memory after) pairs, as a
    strategy plan does; ``initial`` the initial states and ``goal_masks``
    the goal states g_m (None: no goal rule), as masks.
    """
    bdd = game.bdd
    count = len(moves)
    goals = [masks.cube(g) for g in goal_masks] if goal_masks is not None else None
    reached = [bdd.false] * count
    fresh = [bdd.false] * count

    def arrive(states, memory: int) -> None:
        if goals is not None:
            at_goal = states & goals[memory]
            states = states & ~goals[memory]
            settle(at_goal, (memory + 1) % count)
        settle(states, memory)

    def settle(states, memory: int) -> None:
        new = states & ~reached[memory]
        if new != bdd.false:
            reached[memory] = reached[memory] | new
            fresh[memory] = fresh[memory] | new

    for mask in initial:
        arrive(masks.cube(mask), 0)
    while any(f != bdd.false for f in fresh):
        for memory in range(count):
            frontier, fresh[memory] = fresh[memory], bdd.false
            if frontier == bdd.false:
                continue
            for relation, after in moves[memory]:
                arrive(post(game, frontier, relation), after)
    return reached


def mode_edges(game: SymbolicGame, relation, entries, goal,
               max_states: int | None) -> EdgeTable | None:
    """S = μS. E ∪ (post_M(S) ∖ {g}) and the edge table of S ∧ M (module docstring).

    ``entries`` E and ``goal`` g are BDDs of states. Past ``max_states``
    states (None: no limit) there is no table: None.
    """
    bdd = game.bdd
    reached = frontier = entries
    while frontier != bdd.false:
        frontier = post(game, frontier, relation) & ~goal & ~reached
        reached = reached | frontier
    if max_states is not None and bdd.count(reached, nvars=len(game.state_bits)) > max_states:
        return None
    return edge_tables(game, StateMasks(game), [reached & relation])[0]


def edge_tables(game: SymbolicGame, masks: StateMasks, relations: list) -> list[EdgeTable]:
    """The edge table of each relation (over s, x', y'), its sources' targets in value order.

    Each walk reads the levels when it starts; it builds no BDD, so CUDD
    cannot reorder under it.
    """
    tables = []
    current, width = masks.current_part, masks.width
    for relation in relations:
        table: EdgeTable = {}
        # A reader a relation: its memo is the walk's memory (about 20
        # integers an edge), and different relations share few nodes.
        for mask in _PathReader(game.bdd, masks).assignments(relation):
            table.setdefault(mask & current, []).append(mask >> width)
        for targets in table.values():
            targets.sort()  # value order (StateMasks)
        tables.append(table)
    return tables


class _PathReader:
    """Every satisfying assignment of the state bits of a BDD, as masks (:class:`StateMasks`).

    Below a node, the assignments of the state bits at its level and lower
    (a bit a path skips takes both values) number
    ``count(u) = count(low)·2^(skipped) + count(high)·2^(skipped)``. A node
    with at most :data:`LIST_LIMIT` of them keeps them as a list, built from
    its children's lists; a node with more keeps only its two children (a
    part), and the assignments are written out top-down from the root, each
    part's lists extended by the bits chosen above it. Each assignment is
    built once, in a list of the lowest part holding it; building every
    node's whole list, as the bits of current and next states alternate in
    the order, built each assignment at about twenty levels (the 30x30
    gridworld's first mode: 2.8 million list items for 118,258 edges).

    A function is known by its integer (``int(u)``: CUDD's pointer, whose
    lowest bit marks a complement, so ``int(¬u) = int(u) ^ 1``); what was
    read below it is remembered under that integer, so a node shared by
    many paths is read once. Integers hold no reference: the nodes stay
    alive as the root holds them, and no BDD is built while a reader is in
    use, so CUDD frees none and the levels stay put.
    """

    def __init__(self, bdd, masks: StateMasks):
        self.bdd = bdd
        self.levels = len(bdd.vars)
        flags = [masks.flag.get(bdd.var_at_level(level), 0) for level in range(self.levels)]
        self.flag_at = flags
        # The flags of the state bits at each level and below (index levels: none).
        self.from_level = [0] * (self.levels + 1)
        for level in range(self.levels - 1, -1, -1):
            self.from_level[level] = self.from_level[level + 1] | flags[level]
        true = int(bdd.true)
        # Per function: its level, its count and its list or part.
        self._memo: dict[int, tuple[int, int, object]] = {
            true: (self.levels, 1, [0]), true ^ 1: (self.levels, 0, [])}
        self._completions: dict[int, list[int]] = {0: [0]}

    def assignments(self, u) -> list[int]:
        level, count, part = self._below(u, int(u))
        found: list[int] = []
        if count == 0:  # FALSE: no bit above it to set
            return found
        for extra in self._every_way(self.from_level[0] & ~self.from_level[level]):
            self._write(part, extra, found)
        return found

    def _below(self, node, ident: int) -> tuple[int, int, object]:
        """Function ``ident`` (``node`` or its complement): level, count, list or part."""
        known = self._memo.get(ident)
        if known is not None:
            return known
        level, low, high = self.bdd.succ(node)
        complement = ident & 1  # of the node's regular function, which succ reads
        low_level, low_count, low_part = self._below(low, int(low) ^ complement)
        high_level, high_count, high_part = self._below(high, int(high) ^ complement)
        inner = self.from_level[level + 1]
        low_free = inner & ~self.from_level[low_level]
        high_free = inner & ~self.from_level[high_level]
        count = (low_count << low_free.bit_count()) + (high_count << high_free.bit_count())
        flag = self.flag_at[level]
        if count <= LIST_LIMIT:  # then both children hold lists
            ones = self._expand(high_part, high_free)
            part = self._expand(low_part, low_free) + [mask | flag for mask in ones]
        else:
            part = (low_part if low_count else None, low_free,
                    high_part if high_count else None, high_free, flag)
        found = self._memo[ident] = (level, count, part)
        return found

    def _write(self, part, prefix: int, found: list[int]) -> None:
        """Append the assignments of ``part``, each with the bits of ``prefix``."""
        if type(part) is list:
            found.extend([prefix | mask for mask in part] if prefix else part)
            return
        low, low_free, high, high_free, flag = part
        if low is not None:
            for extra in self._every_way(low_free):
                self._write(low, prefix | extra, found)
        if high is not None:
            for extra in self._every_way(high_free):
                self._write(high, prefix | flag | extra, found)

    def _every_way(self, free: int) -> list[int]:
        """The bits of ``free`` set every way, as masks."""
        extras = self._completions.get(free)
        if extras is None:
            extras = [0]
            rest = free
            while rest:
                flag = rest & -rest
                rest ^= flag
                extras += [extra | flag for extra in extras]
            self._completions[free] = extras
        return extras

    def _expand(self, masks: list[int], free: int) -> list[int]:
        """``masks`` with the bits of ``free`` set every way."""
        if not free or not masks:
            return masks
        extras = self._every_way(free)
        return [mask | extra for mask in masks for extra in extras]
