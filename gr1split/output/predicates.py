"""Spec formulas evaluated on explicit states, and the environment's input space.

Explicit evaluation for the checkers (no BDDs): a :class:`Predicate` evaluates
one formula tree on the values of the variables it reads, once per distinct
projection; an :class:`InputSpace` numbers the environment's inputs so that a
set of inputs is a Python int used as a bit set.
"""

from __future__ import annotations

import itertools

from gr1split.lang.formula import (
    Binary,
    Formula,
    compile_tree,
    evaluate,
    forbidden,
    guard,
    names,
    specialize,
)
from gr1split.lang.spec import Spec


class Predicate:
    """One spec formula, read through the variables it mentions.

    ``cur`` and ``nxt`` are the positions (in a state tuple) of the variables
    read unprimed and primed; :meth:`value` evaluates the formula on their
    values, once per distinct pair: by the tree compiled to one Python
    expression (:func:`~gr1split.lang.formula.compile_tree`; 30x30
    gridworld, the 729,000 values of the environment's move: 0.7 s against
    8 s walking the tree), or by walking the tree when it nests too deeply
    to compile.
    """

    def __init__(self, formula: Formula, section: str, position: dict[str, int]):
        self.formula = formula
        self.section = section
        read = list(names(formula.tree))
        cur = sorted({n.name for n in read if not n.primed}, key=position.__getitem__)
        nxt = sorted({n.name for n in read if n.primed}, key=position.__getitem__)
        self.cur_names, self.nxt_names = cur, nxt
        self.cur = tuple(position[n] for n in cur)
        self.nxt = tuple(position[n] for n in nxt)
        self.primed = bool(nxt)
        self._memo: dict = {}
        self._compiled = None  # compiled at the first value asked (False: too deep)
        self._given: dict = {}

    def value(self, cur_key: tuple, nxt_key: tuple = ()) -> bool:
        """The formula on the projected values (``cur_key``, ``nxt_key``)."""
        key = (cur_key, nxt_key)
        hit = self._memo.get(key)
        if hit is None:
            if self._compiled is None:
                self._compiled = compile_tree(
                    self.formula.tree, {n: k for k, n in enumerate(self.cur_names)},
                    {n: k for k, n in enumerate(self.nxt_names)}) or False
            if self._compiled:
                hit = bool(self._compiled(cur_key, nxt_key))
            else:
                hit = bool(evaluate(self.formula.tree, dict(zip(self.cur_names, cur_key)),
                                    dict(zip(self.nxt_names, nxt_key))))
            self._memo[key] = hit
        return hit

    def on_state(self, state: tuple) -> bool:
        return self.value(tuple(state[i] for i in self.cur))

    def given(self, cur_key: tuple):
        """The formula with the current values ``cur_key`` fixed: True, False,
        or a tree over the primed names (:func:`~gr1split.lang.formula.specialize`)."""
        hit = self._given.get(cur_key)
        if hit is None:
            hit = specialize(self.formula.tree, dict(zip(self.cur_names, cur_key)))
            if isinstance(hit, (bool, int)):
                hit = bool(hit)
            self._given[cur_key] = hit
        return hit

    def __str__(self) -> str:
        return f"{self.section} formula \"{self.formula.text}\" ({self.formula.where})"


def predicates(spec: Spec, section: str, position: dict[str, int]) -> list[Predicate]:
    return [Predicate(f, section, position) for f in spec.section(section)]


class Conjunction:
    """Formulas that read the same current and next variables, tested together.

    A spec written cell by cell has hundreds of such formulas (one rule a
    cell, each reading x, y, x', y'); in one current state nearly all of them
    are TRUE whatever comes next. The rules ``x = 3 & y = 4 -> ...``
    (:func:`~gr1split.lang.formula.guard`) are filed by the values of their
    premise, so that only the state's own cell's are read; the others are
    folded (:meth:`Predicate.given`). :meth:`at` keeps, per distinct current
    projection, only what is left for the next values, as one test (see
    :meth:`_test`). `verify` of per-cell gridworld strategies, 2026-12-21:
    14x14, 0.7-0.9 s against 83 s with each formula evaluated on each edge;
    30x30, 7.6-7.9 s against 12.2 s with every rule folded in every state.
    """

    def __init__(self, preds: list[Predicate]):
        self.preds = preds
        self.cur, self.nxt = preds[0].cur, preds[0].nxt
        self._nxt_position = {name: k for k, name in enumerate(preds[0].nxt_names)}
        self._at: dict = {}
        self._tests: dict = {}  # one test per distinct list of trees left, by their ids
        # The rules ``x = c & ... -> body`` (:func:`~gr1split.lang.formula.guard`),
        # filed by the places of their premise's names in a current key and
        # the values there; the others are looked at in every state.
        names = preds[0].cur_names
        place = {name: k for k, name in enumerate(names)}
        self._guarded: dict[tuple, dict[tuple, list[int]]] = {}
        self._unguarded: list[int] = []
        for k, pred in enumerate(preds):
            fixed = guard(pred.formula.tree)
            if fixed is None:
                self._unguarded.append(k)
                continue
            places = tuple(sorted(place[name] for name in fixed))
            values = tuple(fixed[names[at]] for at in places)
            self._guarded.setdefault(places, {}).setdefault(values, []).append(k)

    def at(self, cur_key: tuple):
        """With the current values ``cur_key``: False when some formula is FALSE
        whatever the next values, True when all are TRUE, else the test of the
        next values, a function of ``nxt_key``."""
        hit = self._at.get(cur_key)
        if hit is not None:
            return hit
        about = list(self._unguarded)  # the rules that can say anything here
        for places, filed in self._guarded.items():
            about += filed.get(tuple(cur_key[at] for at in places), ())
        about.sort()  # in spec order, so that the same rules give the same test
        left = []
        for k in about:
            tree = self.preds[k].given(cur_key)
            if tree is False:
                left = False
                break
            if tree is not True:
                left.append(tree)
        if left is False:
            hit = False
        elif not left:
            hit = True
        else:
            key = tuple(map(id, left))  # the trees live on in the predicates' tables
            hit = self._tests.get(key)
            if hit is None:
                hit = self._tests[key] = self._test(left)
        self._at[cur_key] = hit
        return hit

    def _test(self, trees: list):
        """One function of the next values: the conjunction of ``trees``.

        The clauses ``!(x' = c & ...)`` (:func:`~gr1split.lang.formula.forbidden`)
        become sets of forbidden next values, one set lookup for them all;
        the other trees one compiled expression.
        """
        names = self.preds[0].nxt_names
        banned: dict[tuple, set] = {}
        rest = []
        for tree in trees:
            values = forbidden(tree)
            if values is None:
                rest.append(tree)
                continue
            places = tuple(sorted(self._nxt_position[name] for name in values))
            banned.setdefault(places, set()).add(tuple(values[names[at]] for at in places))
        sets = list(banned.items())
        others = self._compiled(rest) if rest else None

        def test(nxt_key: tuple) -> bool:
            for places, values in sets:
                if tuple(nxt_key[at] for at in places) in values:
                    return False
            return others is None or others(nxt_key)

        return test

    def _compiled(self, trees: list):
        """The conjunction of ``trees`` as one compiled function of the next values."""
        where = trees[0].where
        chain = trees[0]
        for tree in trees[1:]:
            chain = Binary("&", chain, tree, where)
        compiled = compile_tree(chain, {}, self._nxt_position)
        if compiled is not None:
            return lambda nxt_key: bool(compiled((), nxt_key))
        names = self.preds[0].nxt_names
        return lambda nxt_key: all(evaluate(tree, {}, dict(zip(names, nxt_key)))
                                   for tree in trees)

    def value(self, cur_key: tuple, nxt_key: tuple) -> bool:
        test = self.at(cur_key)
        return test if isinstance(test, bool) else test(nxt_key)


def conjunctions(preds: list[Predicate]) -> list[Conjunction]:
    """``preds`` grouped by the variables they read (first appearance order)."""
    groups: dict[tuple, list[Predicate]] = {}
    for pred in preds:
        groups.setdefault((pred.cur, pred.nxt), []).append(pred)
    return [Conjunction(group) for group in groups.values()]


class InputSpace:
    """The environment's inputs: every assignment x of the env variables.

    Input number k is x read in mixed radix (the first variable most
    significant, each digit the index of a value in its domain), so a set of
    inputs is a Python int used as a bit set, and the set of inputs where one
    variable has one value is a regular pattern built in a few big-int steps.
    """

    def __init__(self, domains: list[list]):
        self.domains = domains
        self.position = [{value: a for a, value in enumerate(d)} for d in domains]
        self.strides = []
        size = 1
        for d in reversed(domains):
            self.strides.append(size)
            size *= len(d)
        self.strides.reverse()
        self.size = size
        self.every = (1 << size) - 1
        self._values: dict[tuple[int, int], int] = {}

    def number(self, x: tuple) -> int:
        return sum(p[v] * s for p, v, s in zip(self.position, x, self.strides))

    def decode(self, k: int) -> tuple:
        return tuple(d[k // s % len(d)] for d, s in zip(self.domains, self.strides))

    @staticmethod
    def numbers(mask: int):
        """The members of a bit set, in increasing order."""
        while mask:
            low = mask & -mask
            yield low.bit_length() - 1
            mask ^= low

    def having(self, i: int, a: int) -> int:
        """The inputs whose variable i has its a-th value."""
        key = (i, a)
        if key not in self._values:
            stride, period = self.strides[i], self.strides[i] * len(self.domains[i])
            pattern = ((1 << stride) - 1) << (a * stride)  # the first period
            periods, total = 1, self.size // period
            while periods < total:
                more = min(periods, total - periods)
                pattern |= (pattern & ((1 << (more * period)) - 1)) << (periods * period)
                periods += more
            self._values[key] = pattern
        return self._values[key]

    def passing(self, indices: tuple[int, ...], test, given: tuple = ()) -> int:
        """The members whose values at ``indices`` pass ``test``, an answer of
        :meth:`Conjunction.at`: True (all), False (none), or a function of the
        values ``given`` followed by those at ``indices``."""
        if isinstance(test, bool):
            return self.every if test else 0
        return self.where(indices, lambda values: test(given + values))

    def where(self, indices: tuple[int, ...], test) -> int:
        """The inputs whose values at ``indices`` (env positions) pass ``test``."""
        if not indices:
            return self.every if test(()) else 0
        good, bad = [], []
        for values in itertools.product(*(self.domains[i] for i in indices)):
            (good if test(values) else bad).append(values)
        if not good or not bad:
            return self.every if good else 0

        def combined(rows):
            union = 0
            for values in rows:
                cell = self.every
                for i, v in zip(indices, values):
                    cell &= self.having(i, self.position[i][v])
                union |= cell
            return union

        return self.every & ~combined(bad) if len(bad) <= len(good) else combined(good)


def lowest(mask: int) -> int:
    """The least member of a non-empty bit set."""
    return (mask & -mask).bit_length() - 1
