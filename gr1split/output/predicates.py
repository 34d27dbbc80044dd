"""Spec formulas evaluated on explicit states, and the environment's input space.

Explicit evaluation for the checkers (no BDDs): a :class:`Predicate` evaluates
one formula tree on the values of the variables it reads, once per distinct
projection; an :class:`InputSpace` numbers the environment's inputs so that a
set of inputs is a Python int used as a bit set.
"""

from __future__ import annotations

import itertools

from gr1split.lang.formula import Formula, evaluate, names
from gr1split.lang.spec import Spec


class Predicate:
    """One spec formula, read through the variables it mentions.

    ``cur`` and ``nxt`` are the positions (in a state tuple) of the variables
    read unprimed and primed; :meth:`value` evaluates the tree on their
    values, once per distinct pair.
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

    def value(self, cur_key: tuple, nxt_key: tuple = ()) -> bool:
        """The formula on the projected values (``cur_key``, ``nxt_key``)."""
        key = (cur_key, nxt_key)
        hit = self._memo.get(key)
        if hit is None:
            hit = bool(
                evaluate(
                    self.formula.tree,
                    dict(zip(self.cur_names, cur_key)),
                    dict(zip(self.nxt_names, nxt_key)),
                )
            )
            self._memo[key] = hit
        return hit

    def on_state(self, state: tuple) -> bool:
        return self.value(tuple(state[i] for i in self.cur))

    def __str__(self) -> str:
        return f"{self.section} formula \"{self.formula.text}\" ({self.formula.where})"


def predicates(spec: Spec, section: str, position: dict[str, int]) -> list[Predicate]:
    return [Predicate(f, section, position) for f in spec.section(section)]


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
